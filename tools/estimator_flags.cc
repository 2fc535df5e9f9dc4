#include "tools/estimator_flags.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "tools/io/input_error.h"

namespace noisevo::cli {

void ApplyImageSize(const std::string& text, StereoRig* rig) {
  if (text.empty()) return;
  // Digits only, each side parsed into a 64-bit integer and range-checked: sscanf's %d wraps 4294967297 to 1.
  const auto x = text.find_first_of("xX");
  const auto side = [&](std::string_view digits, int* value) {
    long long v = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (digits.empty() || digits.front() == '-' || ec != std::errc() ||
        end != digits.data() + digits.size() || v < 1 || v > kMaxImageSidePx)
      return false;
    *value = static_cast<int>(v);
    return true;
  };
  int w = 0, h = 0;
  if (x == std::string::npos || !side(std::string_view(text).substr(0, x), &w) ||
      !side(std::string_view(text).substr(x + 1), &h))
    throw io::InputError("--image-size: expected WIDTHxHEIGHT, each a whole number of px in [1, " +
                         std::to_string(kMaxImageSidePx) + "], e.g. 1241x376, got '" + text + "'");
  rig->width = w;
  rig->height = h;
}

std::string FlagMessage(const std::string& why) {
  const auto colon = why.find(':');
  if (colon == std::string::npos) return why;
  std::string flag = "--" + why.substr(0, colon);
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag + why.substr(colon);
}


void EstimatorFlags::Set(const std::string& name, const std::string& text) {
  if (name == "protocol") {
    if (!protocol.empty()) throw io::InputError("protocol: given twice (each option is set once)");
    if (const std::string why = ApplyProtocol(text, given, &options); !why.empty()) throw io::InputError(why);
    protocol = text;
    return;
  }
  if (std::find(given.begin(), given.end(), name) != given.end())
    throw io::InputError(name + ": given twice (each option is set once)");
  const std::string why = SetOption(name, text, &options);
  if (!why.empty()) throw io::InputError(why);
  given.push_back(name);
}

void EstimatorFlags::SetConfigurationName(const std::string& flag, const std::string& name) {
  const std::string why = ParseConfigurationName(name, &options, &given);
  if (!why.empty()) throw io::InputError(flag + ": " + why);
}

// The one validator: the table's applicability of the user's options, then the library's Check, its key said
// as the flag.
VoConfig ToVoConfig(const EstimatorFlags& f) {
  std::string why = CheckApplicability(f.options, f.given);
  if (why.empty()) why = f.options.Check();
  if (!why.empty()) throw io::InputError(FlagMessage(why));
  VoConfig config;
  config.init = f.options.init;
  config.init.seed = config.seed = f.seed;
  config.refine = f.options.refine;
  return config;
}

VoConfig ToPairConfig(const EstimatorFlags& f) {
  VoConfig config = ToVoConfig(f);
  if (IsWindow(config.refine.strategy))
    throw io::InputError(FlagMessage(std::string("refine: ") + ToString(config.refine.strategy) +
                                     " refines a sliding window over a sequence: use `noisevo vo` or a sweep "
                                     "with `unit: sequence` (a single pair is two-view BA: refine ba or "
                                     "ba_noise)"));
  return config;
}

nlohmann::json OptionValueJson(const OptionValue& value) {
  return std::visit(
      [](const auto& x) {
        if constexpr (std::is_same_v<std::decay_t<decltype(x)>, double>)
          return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
        else
          return nlohmann::json(x);
      },
      value);
}

nlohmann::json OptionsJson(const EstimatorOptions& options) {
  nlohmann::json j = nlohmann::json::object();
  for (const OptionDescriptor& d : EstimatorOptionTable()) j[d.name] = OptionValueJson(d.get(options));
  return j;
}

nlohmann::json Matrix3Json(const Eigen::Matrix3d& M) {
  return {{M(0, 0), M(0, 1), M(0, 2)}, {M(1, 0), M(1, 1), M(1, 2)}, {M(2, 0), M(2, 1), M(2, 2)}};
}

}  // namespace noisevo::cli
