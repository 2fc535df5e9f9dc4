// The option layer every estimating command shares (estimate, vo, sweep, twin, euroc-stats, Python): the
// library's option table (estimators/options/estimator_options.h) set from text, with the run's inputs beside
// it, the JSON echo of the options, and the one check that turns them into an estimator configuration.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "estimators/geometry/stereo_rig.h"
#include "estimators/options/estimator_options.h"
#include "estimators/vo/stereo_vo.h"

namespace noisevo::cli {

// The estimator options every estimating command shares (estimate, vo, sweep, Python): the library's option
// table (estimators/options/estimator_options.h) and the run's inputs beside it.
struct EstimatorFlags {
  EstimatorOptions options;        // InitOptions{} and RefineOptions{} until set
  std::vector<std::string> given;  // the option names the user set (configuration names use them)
  std::string protocol;            // a named protocol (estimator_options.h), "" for none
  std::uint64_t seed =
      InitOptions{}.seed;  // the minimal-sample sequence's seed (a run's input, not an option)
  std::string image_size;  // "WxH"; calib.txt has none
  // One option by name from text (a flag, a sweep key, a Python keyword); InputError naming it when the
  // name is unknown, the text is not of its type, or it was given before.
  // "protocol" sets a named protocol's options, but not those given before or after it.
  void Set(const std::string& name, const std::string& text);
  // The options a configuration name shows (ParseConfigurationName, the option table's one parser); InputError
  // "FLAG: 'NAME': ..." when it is not one. The seed stays as it is.
  void SetConfigurationName(const std::string& flag, const std::string& name);
};

// A message "option_name: what" as the command line says it: "--option-name: what".
std::string FlagMessage(const std::string& why);

// The JSON "options" echo: every option of the table with its effective value (a number that is infinite is
// null: no limit).
nlohmann::json OptionsJson(const EstimatorOptions& options);
// One value as JSON (an infinite number as null, as every infinite number noisevo writes).
nlohmann::json OptionValueJson(const OptionValue& value);
// A 3x3 matrix as rows of numbers.
nlohmann::json Matrix3Json(const Eigen::Matrix3d& M);

// Check the flags once (the library's Check) and turn them into the estimator's configuration (init, refine
// and the seed); throw InputError naming the option.
VoConfig ToVoConfig(const EstimatorFlags& flags);
// The same for a command that refines single pairs (estimate, sweeps, euroc-stats): the window strategies
// need a sequence, and are refused naming `vo`.
VoConfig ToPairConfig(const EstimatorFlags& flags);
// "WxH" into the rig's image size (nothing when empty); each side a whole number in [1, kMaxImageSidePx].
constexpr int kMaxImageSidePx = 100000;
void ApplyImageSize(const std::string& text, StereoRig* rig);

}  // namespace noisevo::cli
