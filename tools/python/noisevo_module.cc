// The extension of the Python package `noisevo` (pybind11; tools/python/package/__init__.py re-exports it):
// simulate a pair, estimate one, run a sweep. It calls the same functions as the command line (the `estimate`
// JSON is built by cli::EstimateJson, the sweep by cli::RunSweepCommand), so its numbers are the CLI's; a user
// error raises ValueError with the CLI's exit-2 message. Long calls release the GIL. docs/python.md.
#include <glog/logging.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "estimators/geometry/two_view_point.h"
#include "sim/eval/pair_metrics.h"
#include "sim/eval/statistics.h"
#include "sim/eval/trajectory_metrics.h"
#include "sim/simulator.h"
#include "tools/commands.h"
#include "tools/io/input_error.h"
#include "tools/io/scenario_yaml.h"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace noisevo::python {
namespace {

// Typed conversions that name the option: a wrong type is a TypeError naming it, a value out of range a
// ValueError (the CLI's exit 2). Python's bool is an int, so it is refused where a number is meant; numpy
// scalars are accepted where their kind fits (np.int64 as an int, np.float64 as a float).
std::string TypeName(const py::handle& v) { return py::str(py::type::handle_of(v).attr("__name__")); }

bool IsBool(const py::handle& v) {
  if (PyBool_Check(v.ptr())) return true;
  return py::hasattr(v, "dtype") && py::str(v.attr("dtype").attr("kind")).cast<std::string>() == "b";
}

[[noreturn]] void WrongType(const std::string& name, const char* expected, const py::handle& v) {
  throw py::type_error(name + ": expects " + expected + ", got " + TypeName(v));
}

std::string AsString(const py::handle& v, const std::string& name) {
  if (!py::isinstance<py::str>(v)) WrongType(name, "a str", v);
  return v.cast<std::string>();
}

// A numpy scalar of a real number's kind (float16/32/64, signed and unsigned ints); bool is not a number.
bool IsNumpyReal(const py::handle& v) {
  if (!py::hasattr(v, "dtype")) return false;
  const std::string kind = py::str(v.attr("dtype").attr("kind"));
  return kind == "f" || kind == "i" || kind == "u";
}

double AsNumber(const py::handle& v, const std::string& name) {
  if (IsBool(v) || !(PyFloat_Check(v.ptr()) || PyIndex_Check(v.ptr()) || IsNumpyReal(v))) WrongType(name, "a number", v);
  return py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>();
}

// A whole number in [0, 2^64 - 1] (a seed, a trial): every uint64 is a value, none is clamped.
std::uint64_t AsUnsigned64(const py::handle& v, const std::string& name) {
  if (IsBool(v) || !PyIndex_Check(v.ptr())) WrongType(name, "an int", v);
  const py::int_ i(py::reinterpret_borrow<py::object>(v));
  if (i < py::int_(0) || i > py::int_(std::numeric_limits<std::uint64_t>::max()))
    throw io::InputError(name + ": " + py::repr(i).cast<std::string>() + " is outside [0, 18446744073709551615]");
  return i.cast<std::uint64_t>();
}

long long AsWhole(const py::handle& v, const std::string& name, long long lo, long long hi) {
  if (IsBool(v) || !PyIndex_Check(v.ptr())) WrongType(name, "an int", v);
  const py::int_ i(py::reinterpret_borrow<py::object>(v));
  if (i < py::int_(lo) || i > py::int_(hi))
    throw io::InputError(name + ": " + py::repr(i).cast<std::string>() + " is outside [" + std::to_string(lo) +
                         ", " + std::to_string(hi) + "]");
  return i.cast<long long>();
}

bool AsBool(const py::handle& v, const std::string& name) {
  if (!IsBool(v)) WrongType(name, "a bool", v);
  return v.cast<bool>();
}

// A scenario from None (the embedded kitti_like), a path, or a dict (as JSON, which is YAML).
sim::Scenario ScenarioOf(const py::object& scenario) {
  if (scenario.is_none()) return io::ParseScenario(io::EmbeddedDefaultScenarioYaml(), "(embedded kitti_like.yaml)", "/");
  if (py::isinstance<py::dict>(scenario)) {
    // numpy scalars and arrays (np.int64, np.float64, np.array) become their Python values.
    const py::cpp_function to_python([](const py::object& o) -> py::object {
      if (py::hasattr(o, "tolist")) return o.attr("tolist")();
      throw py::type_error("scenario: a value of type " + TypeName(o) + " is not a scenario value");
    });
    const std::string text =
        py::module_::import("json").attr("dumps")(scenario, py::arg("default") = to_python).cast<std::string>();
    return io::ParseScenario(text, "(dict)", fs::current_path());
  }
  return io::LoadScenarioFile(py::str(scenario).cast<std::string>());
}

py::array_t<double> Matrix(const std::vector<double>& v, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<double> a({rows, cols});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::dict Simulate(const py::object& scenario, const py::object& frame_arg, const py::object& trial_arg, py::object seed) {
  sim::Scenario s = ScenarioOf(scenario);
  if (!seed.is_none()) s.seed = AsUnsigned64(seed, "seed");
  const int frame = static_cast<int>(AsWhole(frame_arg, "frame", 1, std::numeric_limits<int>::max()));
  const std::uint64_t trial = AsUnsigned64(trial_arg, "trial");
  sim::SimulatedPair pair;
  Matrix6d crlb;
  int frames = 0;
  {
    py::gil_scoped_release release;
    const sim::SequenceSimulator simulator(s);
    frames = simulator.num_frames();
    if (frame < 1 || frame >= frames)
      throw io::InputError("frame: " + std::to_string(frame) + " is not a pair of the scenario's " +
                           std::to_string(frames) + " frames (1 .. frames - 1)");
    pair = simulator.SimulatePair(frame, trial);
    crlb = eval::PairCramerRaoBound(s, pair);
  }
  const py::ssize_t n = static_cast<py::ssize_t>(pair.matches.size());
  std::vector<double> z, clean, point, distance;
  py::array_t<bool> inlier(n);
  py::array_t<std::int64_t> track(n);
  py::list kind;
  for (py::ssize_t i = 0; i < n; ++i) {
    const StereoMatch& m = pair.matches[i];
    const sim::MatchTruth& t = pair.truth[i];
    for (const Eigen::Vector3d* v : {&m.prev, &m.curr}) z.insert(z.end(), v->data(), v->data() + 3);
    for (const Eigen::Vector3d* v : {&t.clean_prev, &t.clean_curr}) clean.insert(clean.end(), v->data(), v->data() + 3);
    point.insert(point.end(), t.point_prev.data(), t.point_prev.data() + 3);
    distance.push_back(m.distance);
    inlier.mutable_at(i) = t.inlier;
    track.mutable_at(i) = t.track;
    kind.append(sim::ToString(t.kind));
  }
  const Eigen::Matrix3d R = pair.curr_from_prev.R();
  std::vector<double> r(9);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) r[3 * a + b] = R(a, b);
  const Eigen::Vector3d& t = pair.curr_from_prev.translation;
  py::dict rig;
  rig["f"] = s.rig.f, rig["cx"] = s.rig.cx, rig["cy"] = s.rig.cy, rig["baseline"] = s.rig.baseline;
  rig["width"] = s.rig.width, rig["height"] = s.rig.height;
  py::dict d;
  d["matches"] = Matrix(z, n, 6);  // ul_prev, ur_prev, v_prev, ul, ur, v
  d["inlier"] = inlier;
  d["kind"] = kind;
  d["track"] = track;  // the feature track of each row (tracks: on), -1 for a row of this pair alone
  d["clean"] = Matrix(clean, n, 6);
  d["point_prev"] = Matrix(point, n, 3);
  d["distance"] = Matrix(distance, n, 1).attr("reshape")(n);
  d["R"] = Matrix(r, 3, 3);
  d["t"] = Matrix({t.x(), t.y(), t.z()}, 3, 1).attr("reshape")(3);
  d["rig"] = rig;
  d["frame"] = frame;
  d["trial"] = py::int_(trial);
  d["frames"] = frames;
  std::vector<double> c(36);
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) c[6 * a + b] = crlb(a, b);
  d["crlb"] = Matrix(c, 6, 6);  // the pair's Cramer-Rao bound on the tangent (w, t), rad and m
  return d;
}

StereoRig RigOf(const py::dict& d) {
  StereoRig rig;
  bool f = false, cx = false, cy = false, baseline = false, width = false, height = false;
  for (auto item : d) {
    if (!py::isinstance<py::str>(item.first)) WrongType("rig key", "a str", item.first);
    const std::string k = py::str(item.first);
    const std::string name = "rig['" + k + "']";
    if (k == "f") rig.f = AsNumber(item.second, name), f = true;
    else if (k == "cx") rig.cx = AsNumber(item.second, name), cx = true;
    else if (k == "cy") rig.cy = AsNumber(item.second, name), cy = true;
    else if (k == "baseline") rig.baseline = AsNumber(item.second, name), baseline = true;
    else if (k == "width") rig.width = static_cast<int>(AsWhole(item.second, name, 1, cli::kMaxImageSidePx)), width = true;
    else if (k == "height") rig.height = static_cast<int>(AsWhole(item.second, name, 1, cli::kMaxImageSidePx)), height = true;
    else throw io::InputError("rig: unknown key '" + k + "' (f, cx, cy, baseline, width, height)");
  }
  // No silent KITTI values: a rig states its own geometry (the image size defaults to 2cx x 2cy, as calib.txt).
  for (const auto& [given, key] : {std::pair{f, "f"}, {cx, "cx"}, {cy, "cy"}, {baseline, "baseline"}})
    if (!given) throw io::InputError(std::string("rig: '") + key + "' is required (f, cx, cy, baseline; width, height optional)");
  if (!(rig.cx > 0 && rig.cx < cli::kMaxImageSidePx && rig.cy > 0 && rig.cy < cli::kMaxImageSidePx))
    throw io::InputError("rig: cx and cy must lie in (0, " + std::to_string(cli::kMaxImageSidePx) + ") px");
  if (!width) rig.width = std::max(1, static_cast<int>(std::lround(2 * rig.cx)));
  if (!height) rig.height = std::max(1, static_cast<int>(std::lround(2 * rig.cy)));
  std::string why;
  if (!rig.IsValid(&why)) throw io::InputError("rig: " + why);
  return rig;
}

// Keyword options into the CLI's flags: the library's option table (estimators/options), checked by its type
// here (a TypeError naming the keyword) and then parsed by the table (a ValueError, as the CLI's exit 2).
cli::EstimatorFlags FlagsOf(const py::kwargs& kw) {
  cli::EstimatorFlags f;
  for (auto item : kw) {
    const std::string k = py::str(item.first);
    const py::handle v = item.second;
    if (k == "seed") {
      f.seed = AsUnsigned64(v, k);
      continue;
    }
    if (k == "protocol") {  // a named protocol (options()'s protocols, docs/command-line.md#protocols)
      try {
        f.Set(k, AsString(v, k));
      } catch (const io::InputError& e) {
        throw io::InputError(cli::FlagMessage(e.what()));
      }
      continue;
    }
    const OptionDescriptor* d = FindOption(k);
    if (!d) throw io::InputError("unknown option '" + k + "' (noisevo.options() lists them, and seed)");
    std::string text;
    switch (d->type) {
      case OptionType::kBool:
        text = AsBool(v, k) ? "true" : "false";
        break;
      case OptionType::kInt:
        text = std::to_string(AsWhole(v, k, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
        break;
      case OptionType::kNumber:  // None is how noisevo writes inf (options(), the JSON echo): read back as inf
        text = v.is_none() ? "inf" : FormatOptionValue(AsNumber(v, k));
        break;
      case OptionType::kChoice:
        text = AsString(v, k);
        break;
    }
    try {
      f.Set(k, text);
    } catch (const io::InputError& e) {
      throw io::InputError(cli::FlagMessage(e.what()));  // the CLI's message for the same mistake
    }
  }
  return f;
}

// An N x 6 array of rows (ul_prev, ur_prev, v_prev, ul, ur, v) as matches; `name` says which argument it is.
std::vector<StereoMatch> RowsOf(const py::array_t<double, py::array::c_style | py::array::forcecast>& a,
                                const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 6)
    throw io::InputError(std::string(name) + ": expected an N x 6 array (ul_prev, ur_prev, v_prev, ul, ur, v)");
  std::vector<StereoMatch> rows(a.shape(0));
  const double* p = a.data();
  for (size_t i = 0; i < rows.size(); ++i) {
    rows[i].prev = Eigen::Vector3d(p[6 * i], p[6 * i + 1], p[6 * i + 2]);
    rows[i].curr = Eigen::Vector3d(p[6 * i + 3], p[6 * i + 4], p[6 * i + 5]);
  }
  return rows;
}

py::dict Estimate(const py::array_t<double, py::array::c_style | py::array::forcecast>& matches,
                  const py::dict& rig_dict, const py::object& distance, const py::kwargs& kw) {
  std::vector<StereoMatch> rows = RowsOf(matches, "matches");
  const StereoRig rig = RigOf(rig_dict);
  const cli::EstimatorFlags flags = FlagsOf(kw);
  const py::ssize_t n = static_cast<py::ssize_t>(rows.size());
  if (n == 0) throw io::InputError("matches: no rows");
  if (!distance.is_none()) {
    const auto d = distance.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
    if (d.ndim() != 1 || d.shape(0) != n) throw io::InputError("distance: expected one value per row");
    for (py::ssize_t i = 0; i < n; ++i) {
      // NaN is an unknown distance, as an empty field of the matches file; anything else is >= 0 and finite.
      const double di = d.data()[i];
      if (!std::isnan(di) && !(di >= 0 && std::isfinite(di)))
        throw io::InputError("distance: row " + std::to_string(i) + " is " + std::to_string(di) +
                             " (a descriptor distance is >= 0 and finite; NaN: unknown)");
      rows[i].distance = di;
    }
  }
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = cli::EstimateJson(rows, rig, flags);
  }
  return py::module_::import("json").attr("loads")(j.dump()).cast<py::dict>();
}

py::tuple Sweep(const std::string& path, const std::string& out, const py::object& threads_arg) {
  const int threads = static_cast<int>(AsWhole(threads_arg, "threads", 0, 1024));  // 0: every core, as the CLI
  {
    py::gil_scoped_release release;
    cli::RunSweepCommand(path, out, threads, "");
  }
  const py::module_ pandas = py::module_::import("pandas");
  return py::make_tuple(pandas.attr("read_csv")((fs::path(out) / "results.csv").string()),
                        pandas.attr("read_csv")((fs::path(out) / "summary.csv").string()));
}

// A 4 x 4 (or 3 x 4) rigid transform.
Rigid3 TransformOf(const py::handle& h, const std::string& name) {
  const auto a = py::cast<py::array_t<double, py::array::c_style | py::array::forcecast>>(h);
  if (a.ndim() != 2 || a.shape(1) != 4 || (a.shape(0) != 3 && a.shape(0) != 4))
    throw io::InputError(name + ": expected a 4 x 4 (or 3 x 4) transform");
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = a.at(r, c);
    t(r) = a.at(r, 3);
  }
  if (!R.allFinite() || !t.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      R.determinant() < 0)
    throw io::InputError(name + ": not a finite rigid transform (R must be a rotation)");
  return Rigid3(Eigen::Quaterniond(R).normalized(), t);
}

// Each row's two-view point and residual under one motion (geometry/two_view_point.h: the structure half of
// two-view BA, the one implementation; plot.py's border figures and tools/real_study.py read it).
py::dict TwoViewResiduals(const py::array_t<double, py::array::c_style | py::array::forcecast>& matches,
                          const py::dict& rig_dict, const py::object& curr_from_prev) {
  const std::vector<StereoMatch> rows = RowsOf(matches, "matches");
  const StereoRig rig = RigOf(rig_dict);
  const Rigid3 motion = TransformOf(curr_from_prev, "curr_from_prev");
  const py::ssize_t n = static_cast<py::ssize_t>(rows.size());
  py::array_t<double> point({n, py::ssize_t{3}}), residual({n, py::ssize_t{6}});
  py::array_t<bool> ok(n);
  {
    auto P = point.mutable_unchecked<2>();
    auto E = residual.mutable_unchecked<2>();
    auto K = ok.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) {
      const TwoViewPoint p = RefinePointTwoView(rig, motion, rows[i]);
      K(i) = p.ok;
      for (int c = 0; c < 3; ++c) P(i, c) = p.ok ? p.point(c) : NAN;
      for (int c = 0; c < 6; ++c) E(i, c) = p.ok ? p.residual(c) : NAN;
    }
  }
  py::dict out;
  out["point"] = point;
  out["residual"] = residual;
  out["ok"] = ok;
  return out;
}

// Per-pair errors against a ground truth (eval::ErrorsAgainstTruth, what `vo` reports): world_from_cam poses.
py::dict PairErrorsOf(const py::sequence& truth, const py::sequence& estimate) {
  if (truth.size() != estimate.size())
    throw io::InputError("estimate: " + std::to_string(estimate.size()) + " poses, truth " +
                         std::to_string(truth.size()) + " (one pose a frame in both)");
  std::vector<Rigid3> gt, est;
  for (size_t k = 0; k < truth.size(); ++k) gt.push_back(TransformOf(truth[k], "truth[" + std::to_string(k) + "]"));
  for (size_t k = 0; k < estimate.size(); ++k)
    est.push_back(TransformOf(estimate[k], "estimate[" + std::to_string(k) + "]"));
  std::vector<Rigid3> motions;
  for (size_t k = 1; k < est.size(); ++k) motions.push_back(est[k].Inverse() * est[k - 1]);
  const eval::PairErrors e = eval::ErrorsAgainstTruth(gt, motions);
  py::dict out;
  out["trans_mm"] = py::array_t<double>(static_cast<py::ssize_t>(e.trans_mm.size()), e.trans_mm.data());
  out["rot_deg"] = py::array_t<double>(static_cast<py::ssize_t>(e.rot_deg.size()), e.rot_deg.data());
  out["step_ratio"] = py::array_t<double>(static_cast<py::ssize_t>(e.step_ratio.size()), e.step_ratio.data());
  return out;
}

// eval::Describe: n, mean, median, rmse, sd and the Student-t 95% CI half-width (None where undefined).
py::dict DescribeOf(const py::array_t<double, py::array::c_style | py::array::forcecast>& values) {
  if (values.ndim() != 1) throw io::InputError("values: expected a 1-D array");
  const eval::SampleStats st = eval::Describe(std::vector<double>(values.data(), values.data() + values.shape(0)));
  const auto number = [](double x) { return std::isnan(x) ? py::object(py::none()) : py::object(py::float_(x)); };
  py::dict out;
  out["n"] = st.n;
  out["mean"] = number(st.n ? st.mean : NAN);
  out["median"] = number(st.n ? st.median : NAN);
  out["rmse"] = number(st.n ? st.rmse : NAN);
  out["sd"] = number(st.sd);
  out["ci95"] = number(st.ci);
  return out;
}

// The options a configuration name shows, as estimate()'s keywords (ParseConfigurationName: the one parser).
py::dict ParseConfiguration(const std::string& name) {
  EstimatorOptions o;
  std::vector<std::string> given;
  const std::string why = ParseConfigurationName(name, &o, &given);
  if (!why.empty()) throw io::InputError("name: " + why);
  py::dict out;
  for (const std::string& option : given) {
    const OptionValue v = FindOption(option)->get(o);
    if (const bool* b = std::get_if<bool>(&v)) out[option.c_str()] = *b;
    else if (const long long* i = std::get_if<long long>(&v)) out[option.c_str()] = *i;
    else if (const double* x = std::get_if<double>(&v)) out[option.c_str()] = *x;
    else out[option.c_str()] = std::get<std::string>(v);
  }
  return out;
}

py::list Options() {
  return py::module_::import("json").attr("loads")(cli::OptionsTableJson().dump()).cast<py::list>();
}

}  // namespace
}  // namespace noisevo::python

PYBIND11_MODULE(_noisevo, m) {
  using namespace noisevo::python;
  FLAGS_minloglevel = google::GLOG_FATAL;  // Ceres' glog messages never reach the user's terminal
  m.doc() = "noisevo: simulation and test bench for the noise models of stereo visual odometry (docs/python.md)";
  // User errors are ValueError with the message the command line prints for exit 2.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const noisevo::io::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.def("simulate", &Simulate, py::arg("scenario") = py::none(), py::arg("frame") = 1, py::arg("trial") = 0,
        py::arg("seed") = py::none(),
        "One simulated pair (frame k-1 -> k of Monte-Carlo draw `trial`) of a scenario (None: the embedded "
        "kitti_like; a YAML path; or a dict of scenario keys): numpy arrays of the rows and their exact truth, and "
        "the true motion R, t.");
  m.def("estimate", &Estimate, py::arg("matches"), py::arg("rig"), py::arg("distance") = py::none(),
        "Initialise and refine one pair: matches N x 6, rig a dict (f, cx, cy, baseline, width, height), keyword "
        "options those of `noisevo estimate` (init, refine, threshold, seed, ...). Returns the CLI's JSON as a dict.");
  m.def("options", &Options,
        "Every estimator option (name, flag, type, default, values, applies_to and applies, units, help): the keywords of "
        "estimate(), the keys of a sweep configuration, the flags of `noisevo estimate` and `noisevo vo`.");
  m.def("parse_configuration", &ParseConfiguration, py::arg("name"),
        "The options a configuration name shows (as results.csv and the twin name them, e.g. "
        "'lo-msac(T=2)+propagated~adaptive/ba+viso2'), as estimate()'s keywords: estimate(M, rig, "
        "**parse_configuration(name)) runs that configuration. A name without +propagated is the isotropic model.");
  m.def("two_view_residuals", &TwoViewResiduals, py::arg("matches"), py::arg("rig"), py::arg("curr_from_prev"),
        "Each row's two-view point (in frame k-1) and its 6 residuals (prev uL, uR, v, then curr; measured minus "
        "projected) under a known motion (4 x 4): the structure half of two-view BA, as the library computes it. "
        "Returns {point: N x 3, residual: N x 6, ok: N} (a row without a point, e.g. a non-positive disparity, "
        "has ok False and NaN).");
  m.def("pair_errors", &PairErrorsOf, py::arg("truth"), py::arg("estimate"),
        "Per-pair errors of an estimated trajectory against a ground truth (sequences of 4 x 4 world_from_cam "
        "poses), as `noisevo vo` reports them: {trans_mm, rot_deg, step_ratio}, one value per pair.");
  m.def("describe", &DescribeOf, py::arg("values"),
        "n, mean, median (mean of the two middle values for an even count), rmse, sd and ci95 (the half-width of "
        "the mean's 95% CI by Student's t: the convention for means over trials) of a sample, as summary.csv "
        "computes them.");
  m.def("sweep", &Sweep, py::arg("path"), py::arg("out"), py::arg("threads") = 1,
        "Run (or resume) a sweep file into `out`; returns (results, summary) as pandas DataFrames.");
}
