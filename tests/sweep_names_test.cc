// ParseConfigurationName against every shipped configuration: each configuration of every sweep in
// scenarios/sweeps, and the twin's default configurations. Its name parses back into options with the same
// effective value of every option the name shows, and into the same name; what the name does not show is left
// at its default (iterations, for one: names never showed it).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "estimators/options/estimator_options.h"
#include "tools/sweep.h"

namespace noisevo {
namespace {
namespace fs = std::filesystem;

// The value a run sees: residual_noise resolved (auto is propagated or isotropic by the method).
OptionValue Effective(const OptionDescriptor& d, const EstimatorOptions& o) {
  if (d.name == "residual_noise") return OptionValue(std::string(ToString(o.init.EffectiveResidualNoise())));
  return d.get(o);
}

void ExpectRoundTrip(const EstimatorOptions& options, const std::vector<std::string>& given,
                     const std::string& where) {
  const std::string name = ConfigurationName(options, given);
  EstimatorOptions parsed;
  std::vector<std::string> parsed_given;
  ASSERT_EQ(ParseConfigurationName(name, &parsed, &parsed_given), "") << where;
  EXPECT_EQ(ConfigurationName(parsed, parsed_given), name) << where;
  for (const OptionDescriptor& d : EstimatorOptionTable()) {
    if (!d.name_part) continue;
    // A part that is empty for both says the same thing (the default, or a value the name does not show,
    // like a sigma_max without MAGSAC++).
    if (d.name_part(options, true).empty() && d.name_part(parsed, true).empty()) continue;
    EXPECT_EQ(FormatOptionValue(Effective(d, parsed)), FormatOptionValue(Effective(d, options)))
        << where << ": " << name << ", option " << d.name;
  }
}

TEST(ConfigurationNames, EveryShippedSweepConfigurationParsesBack) {
  int configurations = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(NOISEVO_SOURCE_DIR) / "scenarios/sweeps")) {
    if (entry.path().extension() != ".yaml") continue;
    const cli::Sweep sweep = cli::LoadSweep(entry.path().string());
    for (const cli::SweepConfig& c : sweep.configs) {
      ExpectRoundTrip(c.flags.options, c.flags.given, entry.path().filename().string() + ": " + c.name);
      ++configurations;
    }
  }
  std::printf("%d configurations of the shipped sweeps parse back\n", configurations);
  EXPECT_GT(configurations, 100);  // 19 sweeps
}

TEST(ConfigurationNames, TheTwinsDefaultsAreTheIsotropicPaperConfigurations) {
  for (const char* name :
       {"msac/motion", "msac/ba", "msac/ba_noise", "acransac/ba", "msac/motion+viso2", "msac/ba+viso2"}) {
    EstimatorOptions o;
    std::vector<std::string> given;
    ASSERT_EQ(ParseConfigurationName(name, &o, &given), "") << name;
    EXPECT_EQ(o.init.EffectiveResidualNoise(), ResidualNoise::kIsotropic) << name;
    ExpectRoundTrip(o, given, name);
  }
}

}  // namespace
}  // namespace noisevo
