#include "tools/command_flags.h"

#include <cctype>
#include <charconv>
#include <cstdint>

#include "tools/io/input_error.h"

namespace noisevo::cli {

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

void EstimatorFlagBinding::Apply() const {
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


namespace {

std::string FlagHelp(const OptionDescriptor& d) {
  std::string help = d.help;
  if (!d.units.empty() && !d.range) help += " (" + d.units + ")";  // a range prints its units
  if (d.type == OptionType::kChoice) help += "; one of: " + d.ValuesText(" ");
  if (d.range) help += "; in " + d.RangeText();
  if (!d.applies.IsAll()) help += "; applies to: " + d.applies.Text();
  return help;
}

}  // namespace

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

}  // namespace noisevo::cli
