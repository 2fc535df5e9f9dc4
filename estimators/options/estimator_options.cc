#include "estimators/options/estimator_options.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <type_traits>

namespace noisevo {

std::string EstimatorOptions::Check() const {
  const std::string why = init.Check();
  return why.empty() ? refine.Check() : why;
}

namespace {

template <typename T>
constexpr OptionType TypeOf() {
  if constexpr (std::is_same_v<T, bool>)
    return OptionType::kBool;
  else if constexpr (std::is_same_v<T, int>)
    return OptionType::kInt;
  else if constexpr (std::is_same_v<T, double>)
    return OptionType::kNumber;
  else
    return OptionType::kChoice;
}

template <typename T>
OptionValue ToValue(T v) {
  if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, double>)
    return v;
  else if constexpr (std::is_same_v<T, int>)
    return static_cast<long long>(v);
  else
    return std::string(ToString(v));
}

template <typename T>
T FromValue(const OptionValue& v) {
  if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, double>)
    return std::get<T>(v);
  else if constexpr (std::is_same_v<T, int>)
    return static_cast<int>(std::get<long long>(v));
  else {
    T e{};
    ParseEnum(std::get<std::string>(v), &e);  // the text was checked against the values by ParseOptionText
    return e;
  }
}

// A field of InitOptions or RefineOptions, bound by its member pointer; a number's `range` is the constant its
// Check() tests (robust/initialise.h, refine/refine.h), and its units are the range's.
template <typename Part, typename T>
OptionDescriptor Field(std::string name, Part EstimatorOptions::*part, T Part::*member, const ValueRange* range,
                       Applicability applies, std::string help) {
  OptionDescriptor d;
  d.name = std::move(name);
  d.type = TypeOf<T>();
  d.range = range;
  if (range) d.units = range->units;
  d.applies = std::move(applies);
  d.help = std::move(help);
  if constexpr (NamedEnum<T>) d.values = EnumNameList<T>();
  d.get = d.stored = [part, member](const EstimatorOptions& o) { return ToValue((o.*part).*member); };
  d.set = [part, member](const OptionValue& v, EstimatorOptions* o) { (o->*part).*member = FromValue<T>(v); };
  return d;
}

// A choice between two names stored as a bool: `values` in the order they are listed, `true_value` the one
// that sets it.
OptionDescriptor BoolChoice(std::string name, std::vector<std::string> values, std::string true_value,
                            std::function<bool(const EstimatorOptions&)> get,
                            std::function<void(bool, EstimatorOptions*)> set, Applicability applies,
                            std::string help) {
  OptionDescriptor d;
  d.name = std::move(name);
  d.type = OptionType::kChoice;
  d.applies = std::move(applies);
  d.help = std::move(help);
  d.values = values;
  const std::string false_value = values[0] == true_value ? values[1] : values[0];
  d.get = d.stored = [true_value, false_value, get](const EstimatorOptions& o) {
    return OptionValue(get(o) ? true_value : false_value);
  };
  d.set = [true_value, set](const OptionValue& v, EstimatorOptions* o) {
    set(std::get<std::string>(v) == true_value, o);
  };
  return d;
}

std::string Printf(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// The name parts. `format` has one %s for the value's text.
void PartWhenNotDefault(OptionDescriptor* d, std::string format) {
  d->name_part = [format, get = d->get](const EstimatorOptions& o, bool) {
    static const EstimatorOptions defaults;
    const OptionValue value = get(o);
    if (value == get(defaults)) return std::string();
    std::string text = format;
    const auto at = text.find("%s");
    if (at != std::string::npos) text.replace(at, 2, FormatOptionValue(value));
    return text;
  };
}
// The inverse of PartWhenNotDefault: the format's text before "%s", a value of the option, then the text after
// it; a format without "%s" (a bool's "+sprt") is the non-default value itself.
void ReadWhenNotDefault(OptionDescriptor* d, std::string format) {
  d->name_read = [format, row = *d](std::string_view text, EstimatorOptions* o, bool* given) -> std::size_t {
    const auto at = format.find("%s");
    if (at == std::string::npos) {
      if (text.substr(0, format.size()) != format) return 0;
      static const EstimatorOptions defaults;
      row.set(OptionValue(!std::get<bool>(row.get(defaults))), o);
      *given = true;
      return format.size();
    }
    const std::string before = format.substr(0, at), after = format.substr(at + 2);
    if (text.substr(0, before.size()) != before) return 0;
    const std::string_view rest = text.substr(before.size());
    std::string_view value;
    if (row.type == OptionType::kChoice) {  // the longest value followed by `after`
      for (const std::string& v : row.values)
        if (v.size() > value.size() && rest.substr(0, v.size()) == v &&
            rest.substr(v.size(), after.size()) == after)
          value = rest.substr(0, v.size());
    } else if (const auto end = after.empty() ? std::string_view::npos : rest.find(after);
               end != std::string_view::npos) {
      value = rest.substr(0, end);
    }
    OptionValue v;
    if (value.empty() || !ParseOptionText(row, value, &v).empty()) return 0;
    row.set(v, o);
    *given = true;
    return before.size() + value.size() + after.size();
  };
}
// A row with that name part, and its reader.
OptionDescriptor Named(OptionDescriptor d, std::string format) {
  PartWhenNotDefault(&d, format);
  ReadWhenNotDefault(&d, std::move(format));
  return d;
}

// The longest of `names` at the start of `text` ("" when none is).
std::string_view LongestAtStart(std::string_view text, const std::vector<std::string>& names) {
  std::string_view best;
  for (const std::string& n : names)
    if (n.size() > best.size() && text.substr(0, n.size()) == n) best = text.substr(0, n.size());
  return best;
}

// "(key=NUMBER)" at the start of `text` (as Printf("(key=%g)") writes it): the characters read, with the number
// in *value; 0 when it is not there.
std::size_t ReadNumberPart(std::string_view text, std::string_view key, double* value) {
  const std::string open = "(" + std::string(key) + "=";
  if (text.substr(0, open.size()) != open) return 0;
  const auto end = text.find(')', open.size());
  if (end == std::string_view::npos) return 0;
  const std::string_view digits = text.substr(open.size(), end - open.size());
  double v = 0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size() || std::isnan(v)) return 0;
  *value = v;
  return end + 1;
}
// The rows the table added: "(name=value)" when not the default.
OptionDescriptor Generic(OptionDescriptor d) {
  const std::string format = "(" + d.name + "=%s)";
  return Named(std::move(d), format);
}

// The applicability sets of the rows.
using enum InitMethod;
using enum RefineStrategy;
// robust/init_method.h's sets, as the rows' vectors.
const std::vector<InitMethod> kSampling(kSamplingMethods.begin(), kSamplingMethods.end());
const std::vector<InitMethod> kLocalOptimisation(kLocalOptimisationMethods.begin(), kLocalOptimisationMethods.end());
// Every strategy that refines (all but none).
const std::vector<RefineStrategy> kRefining = [] {
  std::vector<RefineStrategy> v = EnumValues<RefineStrategy>();
  v.erase(std::find(v.begin(), v.end(), kNone));
  return v;
}();
Applicability All() { return {}; }
Applicability Inits(std::vector<InitMethod> methods) {
  Applicability a;
  a.methods = std::move(methods);
  return a;
}
Applicability Strategies(std::vector<RefineStrategy> strategies) {
  Applicability a;
  a.strategies = std::move(strategies);
  return a;
}
Applicability Needs(Applicability a, std::string option, std::string value) {
  a.needs.emplace_back(std::move(option), std::move(value));
  return a;
}
Applicability OrWhen(Applicability a, std::string option, std::string value) {
  a.or_when.emplace_back(std::move(option), std::move(value));
  return a;
}

std::vector<OptionDescriptor> BuildTable() {
  using EO = EstimatorOptions;
  constexpr auto kInit = &EO::init;
  constexpr auto kRefine = &EO::refine;
  std::vector<OptionDescriptor> t;
  // The configuration name is built in this order: "lo-" init (T=..) (sigma_max=..) +sampling +sprt
  // +residual_noise ~adaptive [solver] (generic init parts) / refine (refine_cost) +weights :classification
  // @backend (nu=..) (em=..) (generic refinement parts).
  {
    auto d = Field("init", kInit, &InitOptions::method, nullptr, All(),
                   "robust initialiser (the paper's six, and magsacpp)");
    d.name_part = [](const EO& o, bool) { return std::string(ToString(o.init.method)); };
    d.name_read = [](std::string_view text, EO* o, bool* given) {
      const std::string_view name = LongestAtStart(text, EnumNameList<InitMethod>());
      *given = !name.empty() && ParseEnum(name, &o->init.method);
      return name.size();
    };
    t.push_back(d);
  }
  {
    auto d = Field("lo", kInit, &InitOptions::local_optimisation, nullptr, Inits(kLocalOptimisation),
                   "local optimisation of each new best model (LO-RANSAC, robust/local_optimisation.h)");
    d.name_part = [](const EO& o, bool) { return std::string(o.init.local_optimisation ? "lo-" : ""); };
    d.name_read = [](std::string_view text, EO* o, bool* given) -> std::size_t {
      if (text.substr(0, 3) != "lo-") return 0;
      *given = o->init.local_optimisation = true;
      return 3;
    };
    d.name_prefix = true;
    t.push_back(d);
  }
  {
    auto d = Field("threshold", kInit, &InitOptions::threshold_px, &kThresholdRange,
                   OrWhen(Inits({kRansac, kMsac, kErode, kViso2}), "sprt", "true"),
        "inlier threshold T on |e| with d = 3 (2.79 is the chi-square 95% value for sigma = 1 px); SPRT's "
        "and the two-view classification's too");
    d.name_part = [](const EO& o, bool given) { return given ? Printf("(T=%g)", o.init.threshold_px) : ""; };
    d.name_read = [](std::string_view text, EO* o, bool* given) {
      const std::size_t read = ReadNumberPart(text, "T", &o->init.threshold_px);
      *given = read > 0;
      return read;
    };
    t.push_back(d);
  }
  {
    auto d = Field("sigma_max", kInit, &InitOptions::magsac_sigma_max_px, &kSigmaMaxRange, Inits({kMagsacPlusPlus}),
                   "largest inlier sigma marginalised over (rows beyond 3.37 sigma_max have no weight)");
    d.name_part = [](const EO& o, bool) {
      return o.init.method == InitMethod::kMagsacPlusPlus &&
                     o.init.magsac_sigma_max_px != InitOptions{}.magsac_sigma_max_px
                 ? Printf("(sigma_max=%g)", o.init.magsac_sigma_max_px)
                 : "";
    };
    d.name_read = [](std::string_view text, EO* o, bool* given) {
      const std::size_t read = ReadNumberPart(text, "sigma_max", &o->init.magsac_sigma_max_px);
      *given = read > 0;
      return read;
    };
    t.push_back(d);
  }
  t.push_back(
      Named(Field("sampling", kInit, &InitOptions::sampling, nullptr, Inits(kSampling),
                  "minimal samples: uniform, or prosac (progressive, by the rows' descriptor distance)"),
            "+%s"));
  t.push_back(Named(Field("sprt", kInit, &InitOptions::sprt, nullptr, Inits(kSampling),
                          "SPRT: reject bad hypotheses early (rows consistent within --threshold)"),
                    "+sprt"));
  {
    // One setting for the scorers and motion-only refinement (which refines under the model the initialiser
    // scored, InitReport::residual_noise). isotropic is meaningful everywhere (ERODE's and LIBVISO2's model);
    // propagated with them is refused by InitOptions::Check, a value that cannot run.
    auto d = Field("residual_noise", kInit, &InitOptions::residual_noise, nullptr, All(),
                    "the residual's noise model: propagated (each row whitened by its covariance propagated "
                    "from both frames, at the prior for sampling and at the estimate after; "
                    "docs/noise-models.md#propagated), isotropic (the paper's), or auto");
    d.default_note = "auto: propagated, isotropic for erode and viso2";
    d.get = [](const EO& o) { return OptionValue(std::string(ToString(o.init.EffectiveResidualNoise()))); };
    // "+propagated" whenever the propagated model runs, given or by auto: a name says what ran, and a name
    // without it is the paper's isotropic model, as it was before auto became the default.
    d.name_part = [](const EO& o, bool) {
      return std::string(o.init.EffectiveResidualNoise() == ResidualNoise::kPropagated ? "+propagated" : "");
    };
    // Its absence says something too: the isotropic model, where auto would have propagated.
    d.name_read = [](std::string_view text, EO* o, bool* given) -> std::size_t {
      const bool shown = text.substr(0, 11) == "+propagated";
      const bool propagates = o->init.EffectiveResidualNoise() == ResidualNoise::kPropagated;
      if (shown != propagates) {
        o->init.residual_noise = shown ? ResidualNoise::kPropagated : ResidualNoise::kIsotropic;
        *given = true;
      }
      return shown ? 11 : 0;
    };
    t.push_back(d);
  }
  {
    auto d = Field("adaptive", kInit, &InitOptions::adaptive, nullptr, Inits(kSampling),
                   "stop sampling once --confidence is reached for the best inlier ratio (false: the paper's "
                   "fixed --iterations hypotheses)");
    // A name marks the adaptive stop ("~adaptive", "~exact") and a sampling method's name without it is the
    // paper's fixed hypotheses, as it was before adaptive became the default: shipped results keep their names.
    d.name_part = [](const EO& o, bool) {
      if (!IsOneOf(o.init.method, kSamplingMethods) || !o.init.adaptive) return std::string();
      return std::string(o.init.stopping == StoppingRule::kExact ? "~exact" : "~adaptive");
    };
    d.name_read = [](std::string_view text, EO* o, bool* given) -> std::size_t {
      if (!IsOneOf(o->init.method, kSamplingMethods)) return 0;
      for (const std::string_view part : {"~adaptive", "~exact"})
        if (text.substr(0, part.size()) == part) {
          o->init.adaptive = true;
          if (part == "~exact") o->init.stopping = StoppingRule::kExact;
          *given = true;
          return part.size();
        }
      // Its absence says something too: fixed hypotheses, where the default would stop adaptively.
      o->init.adaptive = false;
      *given = true;
      return 0;
    };
    t.push_back(d);
  }
  t.push_back(
      Field("stopping", kInit, &InitOptions::stopping, nullptr, Needs(Inits(kSampling), "adaptive", "true"),
            "the adaptive rule: standard (log(1-p)/log(1-w^4)) or exact (the all-inlier probability without "
            "replacement)"));
  t.push_back(Generic(Field("confidence", kInit, &InitOptions::confidence, &kConfidenceRange,
                            Needs(Inits(kSampling), "adaptive", "true"),
                            "confidence p of the adaptive termination, in (0, 1)")));
  t.push_back(Named(
      Field("solver", kInit, &InitOptions::solver, nullptr, Inits(kSampling),
            "minimal solver: gao (Gao P3P + 4th point, the paper's), lambdatwist (P3P) or stereo3d (3D-3D)"),
      "[%s]"));
  {
    OptionDescriptor d;
    d.name = "iterations";
    d.type = OptionType::kInt;
    d.range = &kIterationsRange;
    // every method: the samples, LIBVISO2's own samples, ERODE's optimiser
    d.help = "minimal samples drawn (the most, with --adaptive); erode: its optimiser's iterations, as "
             "erode_max_iterations";
    d.default_note = "viso2: 200, LIBVISO2's";
    d.get = d.stored = [](const EO& o) { return OptionValue(static_cast<long long>(o.init.Iterations())); };
    d.set = [](const OptionValue& v, EO* o) {
      o->init.iterations = static_cast<int>(std::get<long long>(v));
    };
    t.push_back(d);
  }
  t.push_back(Field("sigma", kInit, &InitOptions::mlesac_sigma_px, &kMlesacSigmaRange, Inits({kMlesac, kAmlesac}),
                    "MLESAC's isotropic inlier sigma, and AMLESAC's starting value"));
  t.push_back(Field("min_depth", kInit, &InitOptions::min_depth_m, &kMinDepthRange, Inits({kMlesac, kAmlesac, kAcRansac}),
                    "nearest depth of the outlier volume: disparity range D = f B / min_depth"));
  t.push_back(Field("orsa", kInit, &InitOptions::orsa, nullptr, Inits({kAcRansac}),
                    "ORSA: the last 10% of samples drawn from the best inliers"));
  t.push_back(Field("erode_b", kInit, &InitOptions::erode_b_px, &kErodeBRange, Inits({kErode}), "ERODE's pseudo-Huber b"));
  t.push_back(Generic(Field("acransac_max_threshold", kInit, &InitOptions::acransac_max_threshold_px, &kAcransacMaxThresholdRange,
                            Inits({kAcRansac}), "ignore residuals above this (OpenMVG's precision; inf: no limit)")));
  for (auto d : {Field("magsac_irls_iterations", kInit, &InitOptions::magsac_irls_iterations, &kMagsacIrlsIterationsRange, Inits({kMagsacPlusPlus}),
                       "rounds of MAGSAC++'s IRLS polish of the best model (0: none)"),
                 Field("mlesac_em_iterations", kInit, &InitOptions::mlesac_em_iterations, &kEmIterationsRange, Inits({kMlesac}),
                       "EM steps for MLESAC's inlier fraction gamma"),
                 Field("amlesac_em_iterations", kInit, &InitOptions::amlesac_em_iterations, &kEmIterationsRange, Inits({kAmlesac}),
                       "EM steps for AMLESAC's (gamma, Sigma)"),
                 Field("amlesac_min_sigma", kInit, &InitOptions::amlesac_min_sigma_px, &kAmlesacMinSigmaRange, Inits({kAmlesac}),
                       "floor of AMLESAC's Sigma eigenvalues, as a sigma"),
                 Field("erode_max_iterations", kInit, &InitOptions::erode_max_iterations, &kErodeIterationsRange, Inits({kErode}),
                       "IRLS iterations of ERODE's pseudo-Huber minimisation")}) {
    t.push_back(Generic(d));
  }
  {
    auto d =
        Field("refine", kRefine, &RefineOptions::strategy, nullptr, All(),
              "refinement: none, motion (motion only), ba (two-view BA), ba_noise (BA + the inlier noise), "
              "window (two-view BA, then a sliding-window BA over the tracks; vo only), window_noise (BA + "
              "noise, then the window with its inlier noise fitted)");
    d.name_part = [](const EO& o, bool) { return "/" + std::string(ToString(o.refine.strategy)); };
    d.name_read = [](std::string_view text, EO* o, bool* given) -> std::size_t {
      if (text.substr(0, 1) != "/") return 0;
      const std::string_view name = LongestAtStart(text.substr(1), EnumNameList<RefineStrategy>());
      if (name.empty() || !ParseEnum(name, &o->refine.strategy)) return 0;
      *given = true;
      return 1 + name.size();
    };
    t.push_back(d);
  }
  t.push_back(Named(
      Field("refine_cost", kRefine, &RefineOptions::cost, nullptr, Strategies({kMotion, kBundle, kWindow}),
            "refinement cost: fitted (the initialiser's own noise model, the paper's) or squared (least "
            "squares on its inliers, the same refinement for every initialiser)"),
      "(%s)"));
  t.push_back(
      Named(BoolChoice(
                "weights", {"none", "viso2"}, "viso2", [](const EO& o) { return o.init.viso2_weights; },
                [](bool w, EO* o) { o->init.viso2_weights = o->refine.viso2_weights = w; }, All(),
                "feature weights in scoring and refinement: none, or viso2 (LIBVISO2's, eq. viso_weight)"),
            "+%s"));
  t.push_back(Named(
      Field("classification", kRefine, &RefineOptions::classification, nullptr, Strategies(kRefining),
            "inliers during refinement: paper (the initialiser's) or two_view (re-classified by the two-view "
            "residual under the refined motion, docs/refinement.md)"),
      ":%s"));
  t.push_back(Named(
      Field("backend", kRefine, &RefineOptions::backend, nullptr, Strategies(kRefining),
            "refinement solver: gauss_newton (the dedicated Levenberg-Marquardt core, named so since its first "
            "version) or ceres (Ceres Solver, the reference; the "
            "same minimum)"),
      "@%s"));
  {
    auto d = Field("noise_dof", kRefine, &RefineOptions::noise_dof, &kNoiseDofRange, Strategies({kBundleNoise, kWindowNoise}),
                   "degrees of freedom of the Student-t noise model (1: the paper's Cauchy; 0: fitted)");
    d.name_part = [](const EO& o, bool) {
      const double nu = o.refine.noise_dof;
      return nu == RefineOptions{}.noise_dof ? "" : nu == 0 ? std::string("(nu=fit)") : Printf("(nu=%g)", nu);
    };
    d.name_read = [](std::string_view text, EO* o, bool* given) {
      constexpr std::string_view kFitted = "(nu=fit)";
      std::size_t read = 0;
      if (text.substr(0, kFitted.size()) == kFitted) {
        o->refine.noise_dof = 0;
        read = kFitted.size();
      } else {
        read = ReadNumberPart(text, "nu", &o->refine.noise_dof);
      }
      *given = read > 0;
      return read;
    };
    t.push_back(d);
  }
  t.push_back(Named(
      BoolChoice(
          "noise_em", {"squarem", "plain"}, "squarem", [](const EO& o) { return o.refine.accelerate_noise; },
          [](bool a, EO* o) { o->refine.accelerate_noise = a; }, Strategies({kBundleNoise, kWindowNoise}),
          "the EM for the inlier covariance: squarem (accelerated) or plain (the reference); the same fixed "
          "point"),
      "(em=%s)"));
  for (auto d :
       {Field("refine_iterations", kRefine, &RefineOptions::max_iterations, &kRefineIterationsRange, Strategies(kRefining),
              "iterations per solve (ba_noise: per BA solve inside its EM)"),
        Field("max_em_iterations", kRefine, &RefineOptions::max_em_iterations, &kMaxEmIterationsRange, Strategies({kBundleNoise, kWindowNoise}),
              "EM iterations of the inlier-noise fit at most; a fit that reaches the cap unconverged is a failed "
              "refinement"),
        Field("max_reclassifications", kRefine, &RefineOptions::max_reclassifications, &kMaxReclassificationsRange,
              Needs(Strategies(kRefining), "classification", "two_view"),
              "rounds of the two-view re-classification, each refitting the inliers-only costs when the "
              "inliers changed (0: none, the initialiser's inliers are kept)"),
        Field("window", kRefine, &RefineOptions::window_frames, &kWindowRange, Strategies({kWindow, kWindowNoise}),
              "frames in the sliding window (the oldest is the gauge; 2: two-view BA)"),
        Field("refine_tolerance", kRefine, &RefineOptions::tolerance, &kRefineToleranceRange, Strategies(kRefining),
              "function, gradient and parameter tolerance of each solve (both back ends)"),
        Field("autodiff", kRefine, &RefineOptions::autodiff, nullptr, Needs(Strategies(kRefining), "backend", "ceres"),
              "automatic instead of analytic Jacobians (for comparison and benchmarks)"),
        Field("motion_covariance", kRefine, &RefineOptions::estimate_covariance, nullptr,
              Strategies({kMotion, kBundle, kBundleNoise}),
              "compute the refined motion's covariance (the JSON's refinement.motion_covariance)")}) {
    t.push_back(Generic(d));
  }
  return t;
}

}  // namespace

std::string OptionDescriptor::Flag() const {
  std::string f = "--" + name;
  std::replace(f.begin(), f.end(), '_', '-');
  return f;
}

std::string OptionDescriptor::ValuesText(const char* separator) const {
  std::string s;
  for (const std::string& v : values) s += (s.empty() ? "" : separator) + v;
  return s;
}

std::string OptionDescriptor::DefaultText() const { return FormatOptionValue(stored(EstimatorOptions{})); }

std::string Applicability::Text() const {
  if (IsAll()) return "all";
  std::string s;
  const auto add = [&s](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  if (!methods.empty()) add(InitSetText(methods));
  if (strategies == kRefining) {
    add("refine other than none");
  } else if (!strategies.empty()) {
    std::string names;
    for (RefineStrategy r : strategies) names += (names.empty() ? "" : " ") + std::string(ToString(r));
    add("refine " + names);
  }
  for (const auto& [option, value] : needs) add("with " + option + "=" + value);
  for (const auto& [option, value] : or_when) s += (s.empty() ? "with " : ", or with ") + option + "=" + value;
  return s;
}

namespace {
bool Holds(const std::pair<std::string, std::string>& setting, const EstimatorOptions& o) {
  const OptionDescriptor* d = FindOption(setting.first);
  return d && FormatOptionValue(d->get(o)) == setting.second;
}
}  // namespace

std::string WhyNotApplicable(const OptionDescriptor& d, const EstimatorOptions& o) {
  const Applicability& a = d.applies;
  for (const auto& setting : a.or_when)
    if (Holds(setting, o)) return "";
  const std::string prefix = d.name + ": applies to " + a.Text() + "; not ";
  if (!a.methods.empty() && std::find(a.methods.begin(), a.methods.end(), o.init.method) == a.methods.end())
    return prefix + "to init " + ToString(o.init.method);
  if (!a.strategies.empty() &&
      std::find(a.strategies.begin(), a.strategies.end(), o.refine.strategy) == a.strategies.end())
    return prefix + "to refine " + ToString(o.refine.strategy);
  for (const auto& setting : a.needs)
    if (!Holds(setting, o))
      return prefix + "with " + setting.first + "=" + FormatOptionValue(FindOption(setting.first)->get(o));
  return "";
}

std::string CheckApplicability(const EstimatorOptions& options, const std::vector<std::string>& given) {
  static const EstimatorOptions defaults;
  for (const OptionDescriptor& d : EstimatorOptionTable())
    if (std::find(given.begin(), given.end(), d.name) != given.end() && d.stored(options) != d.stored(defaults))
      if (std::string why = WhyNotApplicable(d, options); !why.empty()) return why;
  return "";
}

std::string OptionDescriptor::RangeText() const { return range ? range->TextWithNote() : ""; }

const std::vector<OptionDescriptor>& EstimatorOptionTable() {
  static const std::vector<OptionDescriptor> table = BuildTable();
  return table;
}

const OptionDescriptor* FindOption(std::string_view name) {
  for (const OptionDescriptor& d : EstimatorOptionTable())
    if (d.name == name) return &d;
  return nullptr;
}

std::string ParseOptionText(const OptionDescriptor& d, std::string_view text, OptionValue* value) {
  const std::string quoted = "'" + std::string(text) + "'";
  switch (d.type) {
    case OptionType::kBool:
      if (text == "true" || text == "false") {
        *value = text == "true";
        return "";
      }
      return d.name + ": " + quoted + " is not true or false";
    case OptionType::kInt: {
      long long v = 0;
      const char* end = text.data() + text.size();
      const auto [ptr, ec] = std::from_chars(text.data(), end, v);
      if (text.empty() || ec != std::errc() || ptr != end || v < INT_MIN || v > INT_MAX)
        return d.name + ": " + quoted + " is not a whole number, in digits";
      *value = v;
      return "";
    }
    case OptionType::kNumber: {
      // from_chars: digits, an exponent, inf; no space. A leading '+' is allowed, NaN is not a value.
      const std::string_view digits = !text.empty() && text.front() == '+' ? text.substr(1) : text;
      double v = 0;
      const char* end = digits.data() + digits.size();
      const auto [ptr, ec] = std::from_chars(digits.data(), end, v);
      if (digits.empty() || ec != std::errc() || ptr != end || std::isnan(v))
        return d.name + ": " + quoted + " is not a number";
      *value = v;
      return "";
    }
    case OptionType::kChoice:
      if (std::find(d.values.begin(), d.values.end(), text) != d.values.end()) {
        *value = std::string(text);
        return "";
      }
      return d.name + ": " + quoted + " is not one of " + d.ValuesText(", ");
  }
  return d.name + ": unknown type";
}

std::string FormatOptionValue(const OptionValue& value) {
  if (const bool* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  if (const long long* i = std::get_if<long long>(&value)) return std::to_string(*i);
  if (const double* x = std::get_if<double>(&value)) {
    if (std::isinf(*x)) return *x > 0 ? "inf" : "-inf";
    char buf[64];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, *x);
    return std::string(buf, ec == std::errc() ? end : buf);
  }
  return std::get<std::string>(value);
}

std::string SetOption(std::string_view name, std::string_view text, EstimatorOptions* options) {
  const OptionDescriptor* d = FindOption(name);
  if (!d) {
    std::string list;
    for (const OptionDescriptor& o : EstimatorOptionTable()) list += (list.empty() ? "" : ", ") + o.name;
    return std::string(name) + ": unknown option (the options: " + list + ")";
  }
  OptionValue v;
  std::string why = ParseOptionText(*d, text, &v);
  if (why.empty()) d->set(v, options);
  return why;
}

std::string ConfigurationName(const EstimatorOptions& options, const std::vector<std::string>& given) {
  std::string prefix, rest;
  for (const OptionDescriptor& d : EstimatorOptionTable()) {
    if (!d.name_part) continue;
    const bool was_given = std::find(given.begin(), given.end(), d.name) != given.end();
    (d.name_prefix ? prefix : rest) += d.name_part(options, was_given);
  }
  return prefix + rest;
}

const std::vector<Protocol>& Protocols() {
  // The paper's hypothesise-and-test: a fixed number of hypotheses (1000; LIBVISO2 its own 200) scored under
  // the isotropic residual model. Both set `adaptive: false`: the library's default is the adaptive stop.
  static const std::vector<Protocol> protocols = {
      {"paper",
       "the paper's study: fixed hypotheses (no adaptive stop), the isotropic residual model, and the "
       "initialiser's inliers in refinement (classification paper)",
       {{"adaptive", "false"}, {"residual_noise", "isotropic"}, {"classification", "paper"}}},
      {"paper_noise",
       "the paper's noise model in noisevo's pipeline: fixed hypotheses and the isotropic residual model, "
       "with noisevo's two-view classification in refinement",
       {{"adaptive", "false"}, {"residual_noise", "isotropic"}}},
  };
  return protocols;
}

const Protocol* FindProtocol(std::string_view name) {
  for (const Protocol& p : Protocols())
    if (p.name == name) return &p;
  return nullptr;
}

std::string ApplyProtocol(std::string_view name, const std::vector<std::string>& given, EstimatorOptions* options) {
  const Protocol* p = FindProtocol(name);
  if (!p) {
    std::string list;
    for (const Protocol& q : Protocols()) list += (list.empty() ? "" : ", ") + q.name;
    return "protocol: '" + std::string(name) + "' is not one of " + list;
  }
  for (const auto& [option, text] : ProtocolSettings(*p, given))
    if (std::string why = SetOption(option, text, options); !why.empty()) return why;
  return "";
}

std::vector<std::pair<std::string, std::string>> ProtocolSettings(const Protocol& p,
                                                                  const std::vector<std::string>& given) {
  std::vector<std::pair<std::string, std::string>> set;
  for (const auto& setting : p.settings)
    if (std::find(given.begin(), given.end(), setting.first) == given.end()) set.push_back(setting);
  return set;
}

std::string ParseConfigurationName(std::string_view name, EstimatorOptions* options,
                                   std::vector<std::string>* given) {
  const std::string quoted = "'" + std::string(name) + "'";
  EstimatorOptions read;
  std::vector<std::string> named;
  std::size_t at = 0;
  for (const bool prefix : {true, false})  // the order ConfigurationName writes them in
    for (const OptionDescriptor& d : EstimatorOptionTable()) {
      if (!d.name_read || d.name_prefix != prefix) continue;
      bool was_given = false;
      at += d.name_read(name.substr(at), &read, &was_given);
      if (was_given) named.push_back(d.name);
    }
  if (at != name.size() || ConfigurationName(read, named) != name)
    return quoted + ": not a configuration name (as results name them, e.g. msac+propagated/ba or "
                    "lo-msac(T=2)+propagated~adaptive/motion+viso2" +
           (at < name.size() ? "; cannot read '" + std::string(name.substr(at)) + "'" : std::string()) + ")";
  if (const std::string why = read.Check(); !why.empty()) return quoted + ": " + why;
  *options = read;
  *given = named;
  return "";
}

}  // namespace noisevo
