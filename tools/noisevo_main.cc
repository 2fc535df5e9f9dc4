// The noisevo program: one binary, one subcommand per task (CONVENTIONS.md).
// Exit status: 0 done; 2 bad input or usage (one line on stderr naming the file, line or option); 1 internal
// failure.
#include <glog/logging.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>

#include "tools/commands.h"
#include "tools/frontend/stereo_frontend.h"
#include "tools/io/input_error.h"
#include "tools/sweep.h"

namespace noisevo::cli {
namespace {

// CLI11 reads "-1" into an unsigned 64-bit option as 2^64 - 1, and saturates a number past 2^64 - 1 to it, so
// that different seeds would collide silently: the text must be digits and fit in 64 bits.
const CLI::Validator kUint64Text(
    [](std::string& text) {
      std::uint64_t value = 0;
      const char* end = text.data() + text.size();
      const auto [stop, error] = std::from_chars(text.data(), end, value);
      if (text.empty() || !std::isdigit(static_cast<unsigned char>(text.front())) || stop != end)
        return "'" + text + "' is not a whole number >= 0, in digits";
      if (error == std::errc::result_out_of_range)
        return "'" + text + "' is out of range (a whole number from 0 to 18446744073709551615)";
      return std::string();
    },
    "UINT", "a 64-bit unsigned number");

// Returns the flags, so that a command can refuse them where no front end runs.
std::vector<CLI::Option*> AddFrontendFlags(CLI::App* cmd, frontend::FrontendOptions* o) {
  const std::size_t before = cmd->get_options().size();
  cmd->add_option("--akaze-threshold", o->akaze_threshold, "A-KAZE detector threshold")
      ->capture_default_str();
  cmd->add_option("--max-features", o->max_features, "keypoints kept per image, strongest first (0: all)")
      ->capture_default_str();
  cmd->add_option("--max-row-diff", o->max_row_diff_px, "stereo matches: |vL - vR| bound (px)")
      ->capture_default_str();
  cmd->add_option("--min-disparity", o->min_disparity_px, "stereo matches: smallest disparity (px)")
      ->capture_default_str();
  cmd->add_option("--max-disparity", o->max_disparity_px, "stereo matches: largest disparity (px)")
      ->capture_default_str();
  cmd->add_option("--bucket-size", o->bucket_size_px, "bucketing cell (px; 0: none)")->capture_default_str();
  cmd->add_option("--bucket-max", o->bucket_max, "matches kept per cell")->capture_default_str();
  cmd->add_option("--min-stereo-ncc", o->min_stereo_ncc,
                  "stereo matches: least left/right 11x11 patch correlation (0: off; 0.9 for CG images)")
      ->capture_default_str();
  const std::vector<CLI::Option*> all = cmd->get_options();
  return std::vector<CLI::Option*>(all.begin() + before, all.end());
}

// The estimator options shared by every estimating subcommand: one flag per row of the library's option table
// (estimators/options/estimator_options.h), read as text and set through the table after parsing, so that the
// parsing and the messages are the table's (and a sweep's and Python's).
struct EstimatorFlagBinding {
  struct Bound {
    const OptionDescriptor* option;
    CLI::Option* flag;
    std::string text;  // what CLI11 read
  };
  EstimatorFlags* flags = nullptr;
  std::deque<Bound> bound;  // a deque: CLI11 keeps the texts' addresses
  CLI::Option* protocol_flag = nullptr;
  std::string protocol_text;

  // After parsing: every flag given, through the table (InputError naming the flag).
  void Apply() const {
    for (const Bound& b : bound) {
      if (b.flag->count() == 0) continue;
      if (b.flag->count() > 1)
        throw io::InputError(b.option->Flag() + ": given twice (each option is set once)");

      try {
        flags->Set(b.option->name, b.text);
      } catch (const io::InputError& e) {
        throw io::InputError(FlagMessage(e.what()));
      }
    }
    // After the flags, so that it sets only what they did not (CLI11 refuses it twice).
    if (protocol_flag && protocol_flag->count() == 1) {
      try {
        flags->Set("protocol", protocol_text);
      } catch (const io::InputError& e) {
        throw io::InputError(FlagMessage(e.what()));
      }
    }
  }
};

std::string FlagHelp(const OptionDescriptor& d) {
  std::string help = d.help;
  if (!d.units.empty() && !d.range) help += " (" + d.units + ")";  // a range prints its units
  if (d.type == OptionType::kChoice) help += "; one of: " + d.ValuesText(" ");
  if (d.range) help += "; in " + d.RangeText();
  if (!d.applies.IsAll()) help += "; applies to: " + d.applies.Text();
  return help;
}

void AddEstimatorFlags(CLI::App* cmd, EstimatorFlags* f, EstimatorFlagBinding* binding) {
  binding->flags = f;
  for (const OptionDescriptor& d : EstimatorOptionTable()) {
    EstimatorFlagBinding::Bound& b =
        binding->bound.emplace_back(EstimatorFlagBinding::Bound{&d, nullptr, ""});
    const std::string default_text = d.DefaultText() + (d.default_note.empty() ? "" : "; " + d.default_note);
    if (d.type == OptionType::kBool) {
      // --lo sets true; --lo=false states the default explicitly.
      b.flag = cmd->add_flag(d.Flag(), b.text,
                             FlagHelp(d) + " [default: " + default_text + "; " + d.Flag() + "=true|false]");
      b.flag->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    } else {
      // CLI11's own type names, as every other option of the program prints.
      const char* type = d.type == OptionType::kNumber ? "FLOAT"
                         : d.type == OptionType::kInt  ? "INT"
                                                       : "TEXT";
      b.flag = cmd->add_option(d.Flag(), b.text, FlagHelp(d))->default_str(default_text)->type_name(type);
    }
  }
  // A named protocol, through the same Set (the options it fixes, but not those given as flags).
  std::string protocols;
  for (const Protocol& p : Protocols()) protocols += (protocols.empty() ? "" : "; ") + p.name + ": " + p.help;
  binding->protocol_flag = cmd->add_option("--protocol", binding->protocol_text,
                                           "a named protocol, setting every option it fixes that no other flag "
                                           "sets (" + protocols + ")");
  cmd->add_option("--seed", f->seed, "seed of the minimal-sample sequence")
      ->capture_default_str()
      ->check(kUint64Text);
  cmd->add_option("--image-size", f->image_size,
                  "WIDTHxHEIGHT in px (calib.txt has none; default 2cx x 2cy)");
}

// CLI11 says "Could not convert: --iterations = 1e3"; the user is told the option, the value and the type
// expected.
std::string ConversionMessage(const CLI::App& app, const std::string& what) {
  const std::string prefix = "Could not convert: ";
  const auto eq = what.find(" = ");
  if (what.rfind(prefix, 0) != 0 || eq == std::string::npos) return what;
  const std::string name = what.substr(prefix.size(), eq - prefix.size());
  const std::string value = what.substr(eq + 3);
  std::string expected = "a value of another type";
  for (const CLI::App* sub : app.get_subcommands()) {
    const CLI::Option* opt = sub->get_option_no_throw(name);
    if (!opt) continue;
    const std::string type = opt->get_type_name();
    const bool digits = !value.empty() && value.find_first_not_of("0123456789", value[0] == '-') == std::string::npos &&
                        value.size() > (value[0] == '-' ? 1u : 0u);
    if (digits && type.find("INT") != std::string::npos && type.find("UINT") == std::string::npos)
      expected = "in range (a whole number from -2147483648 to 2147483647)";
    else if (type.find("UINT") != std::string::npos)
      expected = "a whole number >= 0, in digits";
    else if (type.find("INT") != std::string::npos)
      expected = "a whole number, in digits";
    else if (type.find("FLOAT") != std::string::npos)
      expected = "a number";
  }
  return name + ": '" + value + "' is not " + expected;
}

}  // namespace
}  // namespace noisevo::cli

int main(int argc, char** argv) {
  using namespace noisevo;
  using namespace noisevo::cli;
  // Ceres logs through glog: nothing below FATAL reaches the terminal (a command prints its own one line).
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_stderrthreshold = google::GLOG_FATAL;
  frontend::SilenceOpenCvLog();
  CLI::App app{
      "noisevo: simulation and test bench for the noise models of feature-based stereo visual odometry"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "help for every subcommand");
  app.set_version_flag("--version", "noisevo " NOISEVO_VERSION);

  std::string scenario_path, out;
  std::optional<std::uint64_t> seed;
  auto* simulate =
      app.add_subcommand("simulate", "simulate a stereo sequence (CONVENTIONS.md sequence folder)");
  simulate->add_option("scenario", scenario_path, "scenario YAML (default: the embedded kitti_like scenario)")
      ->check(CLI::ExistingFile);
  simulate->add_option("--out", out, "output sequence folder")->required();
  simulate->add_option("--seed", seed, "replaces the scenario's seed")->check(kUint64Text);

  std::string demo_out = "results/demo";
  auto* demo =
      app.add_subcommand("demo", "the main job: the embedded default scenario, simulated and summarised");
  demo->add_option("--out", demo_out, "output folder")->capture_default_str();

  std::string calib, matches;
  EstimatorFlags flags;
  EstimatorFlagBinding estimate_binding, vo_binding;
  auto* estimate =
      app.add_subcommand("estimate", "estimate one pair's motion from a matches file; prints JSON");
  estimate->add_option("--calib", calib, "KITTI calib.txt (P0, P1)")->required()->check(CLI::ExistingFile);
  estimate->add_option("--matches", matches, "matches CSV")->required()->check(CLI::ExistingFile);
  AddEstimatorFlags(estimate, &flags, &estimate_binding);

  std::string options_format = "text";
  auto* options_cmd = app.add_subcommand(
      "options",
      "the estimator options (of estimate, vo, sweep configurations and Python): name, type, default, "
      "values, applies_to, help");
  options_cmd->add_flag("--json{json},--markdown{markdown}", options_format,
                        "print as JSON, or as the Markdown table of "
                        "docs/command-line.md");

  VoFlags vo_flags;
  auto* vo =
      app.add_subcommand("vo", "run stereo VO pair by pair over a sequence; writes the estimated poses");
  vo->add_option("--sequence", vo_flags.sequence, "sequence folder (CONVENTIONS.md: calib.txt, matches/)");
  vo->add_option("--kitti", vo_flags.kitti_root, "KITTI Odometry root (with --seq)");
  vo->add_option("--seq", vo_flags.seq, "KITTI sequence number, e.g. 00");
  vo->add_option("--out", vo_flags.out, "estimated poses file (KITTI format)")->required();
  vo->add_option("--report", vo_flags.report, "also write a per-pair JSON report here");
  AddEstimatorFlags(vo, &vo_flags.estimator, &vo_binding);
  FrontendFlags vo_frontend;
  vo->add_option("--tsukuba", vo_frontend.tsukuba_root,
                 "New Tsukuba root (illumination/..., groundtruth/camera_track.txt)");
  vo->add_option("--illumination", vo_frontend.illumination, "New Tsukuba illumination")
      ->capture_default_str();
  std::vector<CLI::Option*> vo_frontend_flags = AddFrontendFlags(vo, &vo_frontend.options);
  vo_frontend_flags.push_back(
      vo->add_option("--first", vo_frontend.first, "--kitti, --tsukuba: first frame")->capture_default_str());
  vo_frontend_flags.push_back(
      vo->add_option("--last", vo_frontend.last, "--kitti, --tsukuba: last frame (-1: the last)")->capture_default_str());
  vo_frontend_flags.push_back(vo->get_option("--illumination"));
  CLI::Option* const vo_seq_flag = vo->get_option("--seq");

  FrontendFlags mf;
  auto* matches_cmd = app.add_subcommand(
      "matches", "the A-KAZE front end's matches of a KITTI sequence, as a sequence folder");
  matches_cmd->add_option("--kitti", mf.kitti_root, "KITTI Odometry root");
  matches_cmd->add_option("--seq", mf.seq, "sequence number, e.g. 00");
  matches_cmd->add_option("--tsukuba", mf.tsukuba_root, "or a New Tsukuba root");
  matches_cmd->add_option("--illumination", mf.illumination, "New Tsukuba illumination")
      ->capture_default_str();
  matches_cmd->add_option("--out", mf.out, "output sequence folder")->required();
  matches_cmd->add_option("--first", mf.first, "first frame")->capture_default_str();
  matches_cmd->add_option("--last", mf.last, "last frame (-1: the last)")->capture_default_str();
  AddFrontendFlags(matches_cmd, &mf.options);

  TwinFlags tw;
  std::string tw_configs = "msac/motion,msac/ba,msac/ba_noise,acransac/ba,msac/motion+viso2,msac/ba+viso2";
  auto* twin_cmd = app.add_subcommand(
      "twin", "the simulated twin of a real sequence: real against twin per configuration (docs/real-sequences.md)");
  twin_cmd->add_option("--kitti", tw.frontend.kitti_root, "KITTI Odometry root (the front end runs once)");
  twin_cmd->add_option("--seq", tw.frontend.seq, "sequence number, e.g. 06");
  twin_cmd->add_option("--first", tw.frontend.first, "first frame")->capture_default_str();
  twin_cmd->add_option("--last", tw.frontend.last, "last frame (-1: the last)")->capture_default_str();
  twin_cmd->add_option("--sequence", tw.sequence, "or a matches folder with poses.txt (noisevo matches or simulate)");
  twin_cmd->add_option("--out", tw.out, "output folder")->required();
  twin_cmd->add_option("--configs", tw_configs,
                       "configuration names as results write them (msac/ba: the paper's isotropic model; "
                       "msac+propagated/ba), comma-separated")
      ->capture_default_str();
  twin_cmd->add_option("--trials", tw.trials, "simulated trials of the twin per configuration")->capture_default_str();
  twin_cmd->add_option("--threads", tw.threads, "threads (0: every core)")->capture_default_str();
  twin_cmd->add_option("--seed", tw.seed, "the twin's and the estimators' seed")->capture_default_str()->check(kUint64Text);
  twin_cmd->add_option("--cut", tw.cut_px, "inlier bound on a row's two-view residual (px)")->capture_default_str();
  twin_cmd->add_option("--calibration", tw.calibration,
                       "fit: fit the border disparity error and the step scale to the real step ratios; none")
      ->capture_default_str();
  twin_cmd->add_flag("--noiseless", tw.noiseless,
                     "the geometry alone: exact rows, no outliers, the nominal calibration (the twin's self-test)");
  twin_cmd->add_option("--reference", tw.reference,
                       "a scenario (e.g. scenarios/kitti_calibrated.yaml): its prediction, and the twin with one factor "
                       "at a time from it (factors.csv)")
      ->check(CLI::ExistingFile);
  AddFrontendFlags(twin_cmd, &tw.frontend.options);

  std::string ss_left, ss_right, ss_csv;
  frontend::FrontendOptions ss_options;
  auto* stereo_stats = app.add_subcommand(
      "stereo-stats", "real feature noise: vL - vR of the A-KAZE stereo matches of a rectified pair");
  stereo_stats->add_option("--left", ss_left, "left image")->required()->check(CLI::ExistingFile);
  stereo_stats->add_option("--right", ss_right, "right image")->required()->check(CLI::ExistingFile);
  stereo_stats->add_option("--csv", ss_csv, "write every mutual match here");
  AddFrontendFlags(stereo_stats, &ss_options);

  std::string render_scenario, render_out;
  std::optional<std::uint64_t> render_seed;
  frontend::RenderOptions render_options;
  auto* render =
      app.add_subcommand("render", "render stereo images of a simulated street in the KITTI layout");
  render->add_option("scenario", render_scenario, "scenario YAML (trajectory, rig, calibration bias)")
      ->required()
      ->check(CLI::ExistingFile);
  render->add_option("--out", render_out, "KITTI Odometry root to write")->required();
  render->add_option("--seed", render_seed, "replaces the scenario's seed")->check(kUint64Text);
  render->add_option("--sensor-noise", render_options.sensor_noise, "pixel noise sigma (gray levels)")
      ->capture_default_str();
  render->add_option("--blur", render_options.blur_sigma_px, "Gaussian blur sigma (px)")
      ->capture_default_str();
  render->add_option("--exposure-jitter", render_options.exposure_jitter, "per-frame gain sd")
      ->capture_default_str();
  render->add_option("--texture", render_options.texture_path,
                     "texture image (default: KITTI 07 frame 0 if present, "
                     "else procedural)");
  render->add_option("--texture-scale", render_options.texture_px_per_m, "texture pixels per metre")
      ->capture_default_str();

  FrontendFlags fn;
  std::string fn_csv;
  auto* frontend_noise = app.add_subcommand(
      "frontend-noise", "A-KAZE localisation error on a rendered sequence against exact projections");
  frontend_noise->add_option("--kitti", fn.kitti_root, "root written by noisevo render")->required();
  frontend_noise->add_option("--seq", fn.seq, "sequence")->capture_default_str();
  frontend_noise->add_option("--first", fn.first, "first frame")->capture_default_str();
  frontend_noise->add_option("--last", fn.last, "last frame (-1: the last)")->capture_default_str();
  frontend_noise->add_option("--csv", fn_csv, "write every match's errors here");
  fn.seq = "00";
  AddFrontendFlags(frontend_noise, &fn.options);

  EurocStatsFlags es;
  auto* euroc_stats = app.add_subcommand(
      "euroc-stats",
      "real feature noise on EuRoC (ASL layout) stereo pairs, rectified from sensor.yaml, with "
      "known calibration errors injected");
  euroc_stats->add_option("--euroc", es.root, "the folder holding mav0/")
      ->required()
      ->check(CLI::ExistingDirectory);
  euroc_stats->add_option("--first", es.first, "first pair")->capture_default_str();
  euroc_stats->add_option("--last", es.last, "last pair (-1: the last)")->capture_default_str();
  euroc_stats->add_option(
      "--inject", es.inject,
      "a calibration error to rectify with, e.g. k1=0.01 or roll_deg=0.05,cx_px=0.5 "
      "(keys k1, k1_left, k1_right, pitch_deg, yaw_deg, roll_deg, baseline_rel, cx_px, cy_px); repeatable");
  euroc_stats->add_option("--csv", es.csv, "write every mutual stereo match (calibration as given) here");
  euroc_stats->add_option("--temporal-csv", es.temporal_csv, "write the temporal repeated measurements here");
  euroc_stats->add_option("--injection-csv", es.injection_csv, "write the table of injected errors here");
  euroc_stats->add_option("--vo", es.vo,
                          "run VO with this configuration, named as results name it (e.g. msac+propagated/ba; "
                          "msac/ba is the isotropic model) under each calibration; repeatable");
  euroc_stats->add_option("--vo-csv", es.vo_csv, "write the VO table here");
  euroc_stats->add_option("--cut", es.cut_px, "|dv| beyond this is a gross error (px)")
      ->capture_default_str();
  AddFrontendFlags(euroc_stats, &es.options);

  FitNoiseFlags fit;
  auto* fit_noise = app.add_subcommand(
      "fit-noise",
      "fit the simulator's noise model to measured vL - vR (and temporal) differences; writes a scenario");
  fit_noise
      ->add_option("--stereo", fit.stereo_csv,
                   "CSV with a dv column (vL - vR) and optionally ul, octave "
                   "(stereo-stats --csv, euroc-stats --csv)")
      ->required()
      ->check(CLI::ExistingFile);
  fit_noise
      ->add_option("--temporal", fit.temporal_csv, "CSV with du, dv columns (euroc-stats --temporal-csv)")
      ->check(CLI::ExistingFile);
  fit_noise->add_option("--base", fit.base, "scenario whose rig, scene and trajectory the output keeps")
      ->check(CLI::ExistingFile);
  fit_noise->add_option("--out", fit.out, "scenario YAML to write")->required();
  fit_noise->add_option("--report", fit.report,
                        "JSON with the measured statistics, their bootstrap SEs, every fit");
  fit_noise->add_option("--name", fit.name, "the scenario's name");
  fit_noise
      ->add_option("--column", fit.column,
                   "the difference of two detections to fit: dv (vL - vR; its row offset becomes a roll and "
                   "pitch), or another, e.g. e_disparity of frontend-noise --csv")
      ->capture_default_str();
  fit_noise->add_option("--note", fit.note, "a line for the scenario's header (e.g. how the CSV was made)");
  fit_noise->add_option("--cut", fit.cut_px, "|dv - median| beyond this is a gross error (px)")
      ->capture_default_str();
  for (int i = 0; i < argc; ++i) {
    const std::string arg = i ? argv[i] : "noisevo";
    fit.command_line += (i ? " " : "") + (arg.find(' ') == std::string::npos ? arg : "\"" + arg + "\"");
  }

  std::vector<std::string> ts_images;
  frontend::FrontendOptions ts_options;
  auto* temporal_stats =
      app.add_subcommand("temporal-stats", "A-KAZE left-image matches between consecutive images");
  temporal_stats->add_option("images", ts_images, "images in order")->required()->check(CLI::ExistingFile);
  AddFrontendFlags(temporal_stats, &ts_options);
  double ts_track_max_px = 60.0;
  temporal_stats
      ->add_option(
          "--track-max-px", ts_track_max_px,
          "largest image motion of a match that continues a track (px; tests/reference/opencv_tracks.py's --max-px)")
      ->capture_default_str();

  std::string gt, est, lengths = "kitti";
  auto* evaluate =
      app.add_subcommand("evaluate", "KITTI odometry metric (and ATE/RPE) of estimated poses; prints JSON");
  evaluate->add_option("--gt", gt, "ground-truth poses (KITTI format)")->required()->check(CLI::ExistingFile);
  evaluate->add_option("--est", est, "estimated poses (KITTI format), same frame count")
      ->required()
      ->check(CLI::ExistingFile);
  evaluate
      ->add_option("--lengths", lengths,
                   "segment lengths: kitti (100..800 m), paper (100, 150, ..., 800 m), "
                   "tsukuba (0.05, 0.1, 0.5, 1, ..., 4 m) or L1,L2,... in m")
      ->capture_default_str();

  std::string sweep_path, sweep_out, shard;
  int threads = 0;
  auto* sweep =
      app.add_subcommand("sweep", "run a Monte-Carlo sweep (docs/sweeps.md); resumes an interrupted one");
  sweep->add_option("sweep", sweep_path, "sweep YAML")->required()->check(CLI::ExistingFile);
  bool sweep_check = false;
  sweep->add_option("--out", sweep_out, "output folder (required unless --check)");
  sweep->add_flag(
      "--check", sweep_check,
      "only parse and check the sweep file (every cell's scenario, every configuration); nothing runs");
  sweep->add_option("--threads", threads, "worker threads (0: all cores)")->capture_default_str();
  sweep->add_option("--shard", shard,
                    "I/N: run the cells with index % N == I (0 <= I < N), e.g. on a Slurm array");

  std::vector<std::string> merge_dirs;
  std::string merge_out;
  auto* merge = app.add_subcommand(
      "merge", "join the folders of a sharded sweep; checks that no cell is missing or doubled");
  merge->add_option("dirs", merge_dirs, "shard output folders")->required()->check(CLI::ExistingDirectory);
  merge->add_option("--out", merge_out, "merged folder (default: the first folder's name + _merged)");

  // "--lo=" (an option with an empty value) is no value: CLI11 reads it as the bare flag (true for a bool).
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    if (arg.size() > 3 && arg.rfind("--", 0) == 0 && arg.back() == '=' && arg.find('=') == arg.size() - 1) {
      std::fprintf(stderr, "noisevo: %s: an empty value after '=' (give %sVALUE, or a bool flag alone)\n",
                   arg.substr(0, arg.size() - 1).c_str(), arg.c_str());
      return 2;
    }
  }
  // An unknown first word is named (CLI11 would say only that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : " ") + sub->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "noisevo: '%s' is not a subcommand (one of: %s; noisevo --help)\n", argv[1], names.c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ConversionError& e) {
    std::fprintf(stderr, "noisevo: %s\n", ConversionMessage(app, e.what()).c_str());
    return 2;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);   // --help, --help-all, --version
    std::fprintf(stderr, "noisevo: %s\n", e.what());  // one line naming the option (CONVENTIONS.md)
    return 2;
  }
  try {
    if (*simulate) return RunSimulate(scenario_path, out, seed);
    if (*demo) return RunDemo(demo_out);
    if (*estimate) {
      estimate_binding.Apply();
      return RunEstimate(calib, matches, flags);
    }
    if (*options_cmd) return RunOptions(options_format);
    if (*vo) {
      // One source, and no flag that only another source reads (it would be ignored).
      const int sources = !vo_flags.sequence.empty() + !vo_flags.kitti_root.empty() + !vo_frontend.tsukuba_root.empty();
      if (sources > 1) throw io::InputError("vo: give one of --sequence, --kitti ROOT --seq NN or --tsukuba ROOT");
      if (!vo_flags.sequence.empty())
        for (const CLI::Option* o : vo_frontend_flags)
          if (o->count() > 0)
            throw io::InputError(o->get_name() + ": applies to --kitti and --tsukuba (a sequence folder is taken whole, "
                                 "with its matches)");
      if (vo_seq_flag->count() > 0 && vo_flags.kitti_root.empty())
        throw io::InputError("--seq: applies to --kitti");
      vo_binding.Apply();
      return vo_flags.kitti_root.empty() && vo_frontend.tsukuba_root.empty()
                 ? RunVoCommand(vo_flags)
                 : RunVoKitti(vo_flags, vo_frontend);
    }
    if (*matches_cmd) return RunMatches(mf);
    if (*twin_cmd) {
      tw.configs.clear();
      for (size_t a = 0, b; a <= tw_configs.size(); a = b + 1) {
        b = std::min(tw_configs.find(',', a), tw_configs.size());
        if (b > a) tw.configs.push_back(tw_configs.substr(a, b - a));
      }
      return RunTwin(tw);
    }
    if (*stereo_stats) return RunStereoStats(ss_left, ss_right, ss_csv, ss_options);
    if (*temporal_stats) return RunTemporalStats(ts_images, ts_options, ts_track_max_px);
    if (*render) {
      if (render_options.texture_path.empty()) {
        const std::string kitti07 = std::string(NOISEVO_SHARED_DATA) + "/kitti/seq07_left/image_0/000000.png";
        if (std::filesystem::exists(kitti07)) render_options.texture_path = kitti07;
      }
      return RunRender(render_scenario, render_out, render_options, render_seed);
    }
    if (*frontend_noise) return RunFrontendNoise(fn, fn_csv);
    if (*euroc_stats) return RunEurocStats(es);
    if (*fit_noise) return RunFitNoise(fit);
    if (*evaluate) return RunEvaluate(gt, est, lengths);
    if (*sweep) {
      if (sweep_check) return RunSweepCheck(sweep_path);
      if (sweep_out.empty()) throw io::InputError("--out is required (or --check)");
      return RunSweepCommand(sweep_path, sweep_out, threads, shard);
    }
    if (*merge) {
      std::string first = merge_dirs.front();
      while (first.size() > 1 && first.back() == '/') first.pop_back();
      return RunMergeCommand(merge_dirs, merge_out.empty() ? first + "_merged" : merge_out);
    }
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "noisevo: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "noisevo: invalid scenario: %s\n", e.what());
    return 2;
  } catch (const SweepInterrupted& e) {
    std::fprintf(stderr, "noisevo: %s\n", e.what());
    return 128 + e.signal;  // the shell's convention for a process stopped by a signal: 130, 143
  } catch (const std::exception& e) {
    std::fprintf(stderr, "noisevo: internal failure: %s\n", e.what());
    return 1;
  }
  return 2;
}
