// The option table (estimators/options/estimator_options.h): every row reads and writes its field, the text
// round-trips, bad text is refused naming the option, and the configuration names are the ones the sweeps have
// always written.
#include <gtest/gtest.h>

#include <set>

#include "estimators/options/estimator_options.h"

namespace noisevo {
namespace {

// A valid value other than the default (the same rules as tests/python/test_option_table.py).
OptionValue OtherValue(const OptionDescriptor& d) {
  const OptionValue v = d.get(EstimatorOptions{});
  if (d.name == "confidence") return 0.99;
  if (d.name == "acransac_max_threshold") return 10.0;
  if (const bool* b = std::get_if<bool>(&v)) return !*b;
  if (const long long* i = std::get_if<long long>(&v)) return *i * 2;
  if (const double* x = std::get_if<double>(&v)) return *x * 2;
  for (const std::string& name : d.values)
    if (name != std::get<std::string>(v)) return name;
  return v;
}

TEST(OptionTable, NamesAndFlagsAreUniqueAndEveryChoiceListsItsDefault) {
  std::set<std::string> names, flags;
  for (const OptionDescriptor& d : EstimatorOptionTable()) {
    EXPECT_TRUE(names.insert(d.name).second) << d.name;
    EXPECT_TRUE(flags.insert(d.Flag()).second) << d.Flag();
    EXPECT_FALSE(d.help.empty()) << d.name;
    EXPECT_EQ(FindOption(d.name), &d);
    if (d.type == OptionType::kChoice) {
      const std::string def = std::get<std::string>(d.get(EstimatorOptions{}));
      EXPECT_NE(std::find(d.values.begin(), d.values.end(), def), d.values.end()) << d.name;
    }
  }
  EXPECT_EQ(FindOption("nope"), nullptr);
  // The enum-backed choices list the enum's own names, in declaration order.
  EXPECT_EQ(FindOption("init")->values, EnumNameList<InitMethod>());
  EXPECT_EQ(FindOption("refine")->values, EnumNameList<RefineStrategy>());
  EXPECT_EQ(FindOption("residual_noise")->values, EnumNameList<ResidualNoise>());
}

TEST(OptionTable, EveryRowSetsItsFieldAloneAndTheTextRoundTrips) {
  const EstimatorOptions defaults;
  for (const OptionDescriptor& d : EstimatorOptionTable()) {
    const OptionValue other = OtherValue(d);
    ASSERT_NE(other, d.get(defaults)) << d.name;
    EstimatorOptions o;
    ASSERT_EQ(SetOption(d.name, FormatOptionValue(other), &o), "") << d.name;
    EXPECT_EQ(d.get(o), other) << d.name;
    OptionValue back;
    ASSERT_EQ(ParseOptionText(d, FormatOptionValue(other), &back), "") << d.name;
    EXPECT_EQ(back, other) << d.name;
    // Every other row still reads its default: a row writes its own field (weights and residual_noise write
    // the initialiser's and the refinement's copy together, which no other row reads).
    for (const OptionDescriptor& e : EstimatorOptionTable()) {
      if (&e != &d) {
        EXPECT_EQ(e.get(o), e.get(defaults)) << d.name << " changed " << e.name;
      }
    }
  }
  EstimatorOptions o;
  ASSERT_EQ(SetOption("weights", "viso2", &o), "");
  EXPECT_TRUE(o.init.viso2_weights && o.refine.viso2_weights);
  ASSERT_EQ(SetOption("residual_noise", "propagated", &o), "");
  EXPECT_TRUE(o.init.residual_noise == ResidualNoise::kPropagated && o.refine.residual_noise == ResidualNoise::kPropagated);
  ASSERT_EQ(SetOption("noise_em", "plain", &o), "");
  EXPECT_FALSE(o.refine.accelerate_noise);
}

TEST(OptionTable, BadTextIsRefusedNamingTheOption) {
  EstimatorOptions o;
  EXPECT_EQ(SetOption("threshold", "abc", &o), "threshold: 'abc' is not a number");
  EXPECT_EQ(SetOption("threshold", "nan", &o), "threshold: 'nan' is not a number");
  EXPECT_EQ(SetOption("threshold", " 2", &o), "threshold: ' 2' is not a number");
  EXPECT_EQ(SetOption("iterations", "1e3", &o), "iterations: '1e3' is not a whole number, in digits");
  EXPECT_EQ(SetOption("iterations", "2147483648", &o), "iterations: '2147483648' is not a whole number, in digits");
  EXPECT_EQ(SetOption("lo", "yes", &o), "lo: 'yes' is not true or false");
  EXPECT_EQ(SetOption("init", "lmeds", &o), "init: 'lmeds' is not one of ransac, msac, mlesac, amlesac, acransac, erode, viso2, magsacpp");
  EXPECT_EQ(SetOption("thresold", "2", &o).rfind("thresold: unknown option (the options: init, ", 0), 0u);
  // Nothing was set by a refused value.
  EXPECT_EQ(FormatOptionValue(FindOption("threshold")->get(o)), "2");
  EXPECT_EQ(FormatOptionValue(FindOption("iterations")->get(o)), "1000");
  // Ranges are the one validator's, Check().
  ASSERT_EQ(SetOption("threshold", "-3", &o), "");
  EXPECT_EQ(o.Check(), "threshold: must be in (0, 100] px");
  EstimatorOptions a;
  ASSERT_EQ(SetOption("autodiff", "true", &a), "");
  EXPECT_EQ(a.Check(), "backend: automatic differentiation needs the ceres back end");
  ASSERT_EQ(SetOption("backend", "ceres", &a), "");
  EXPECT_EQ(a.Check(), "");
}

TEST(OptionTable, TheDefaultsAreTheLibrarysAndTheEffectiveValuesAreEchoed) {
  EXPECT_EQ(FormatOptionValue(FindOption("refine")->get(EstimatorOptions{})), "motion");
  EXPECT_EQ(FormatOptionValue(FindOption("acransac_max_threshold")->get(EstimatorOptions{})), "inf");
  EstimatorOptions o;
  ASSERT_EQ(SetOption("init", "viso2", &o), "");
  EXPECT_EQ(FormatOptionValue(FindOption("iterations")->get(o)), "200");  // LIBVISO2's, when unset
  ASSERT_EQ(SetOption("iterations", "50", &o), "");
  EXPECT_EQ(FormatOptionValue(FindOption("iterations")->get(o)), "50");
  EXPECT_EQ(FormatOptionValue(2.79), "2.79");
  EXPECT_EQ(FormatOptionValue(1e-12), "1e-12");
}

// The names the sweeps wrote before the table (tools/sweep_file.cc's DefaultName), character for character,
// under the isotropic residual model they all ran (the default was isotropic then; it is auto now, below).
TEST(OptionTable, ConfigurationNamesAreTheSweepsNames) {
  const auto name = [](std::vector<std::pair<std::string, std::string>> set) {
    EstimatorOptions o;
    o.init.residual_noise = o.refine.residual_noise = ResidualNoise::kIsotropic;
    std::vector<std::string> given;
    for (const auto& [k, v] : set) {
      EXPECT_EQ(SetOption(k, v, &o), "") << k;
      given.push_back(k);
    }
    return ConfigurationName(o, given);
  };
  EXPECT_EQ(name({}), "msac/motion");
  EXPECT_EQ(name({{"init", "ransac"}, {"refine", "none"}, {"classification", "paper"}}), "ransac/none:paper");
  EXPECT_EQ(name({{"threshold", "2"}}), "msac(T=2)/motion");  // a threshold given is named, even the default
  EXPECT_EQ(name({{"init", "magsacpp"}, {"sigma_max", "8"}}), "magsacpp/motion");
  EXPECT_EQ(name({{"init", "magsacpp"}, {"sigma_max", "3"}}), "magsacpp(sigma_max=3)/motion");
  EXPECT_EQ(name({{"sigma_max", "3"}}), "msac/motion");  // only MAGSAC++ has one
  EXPECT_EQ(name({{"lo", "true"}, {"threshold", "2.79"}, {"sampling", "prosac"}, {"sprt", "true"},
                  {"residual_noise", "propagated"}, {"adaptive", "true"}, {"stopping", "exact"},
                  {"solver", "lambdatwist"}, {"refine", "ba"}, {"refine_cost", "squared"}, {"weights", "viso2"},
                  {"classification", "paper"}, {"backend", "ceres"}, {"noise_dof", "0"}, {"noise_em", "plain"}}),
            "lo-msac(T=2.79)+prosac+sprt+propagated~exact[lambdatwist]/ba(squared)+viso2:paper@ceres(nu=fit)(em=plain)");
  EXPECT_EQ(name({{"adaptive", "true"}, {"noise_dof", "4"}}), "msac~adaptive/motion(nu=4)");
  // The options that had no name part keep none; the ones the table added are named when not the default.
  EXPECT_EQ(name({{"iterations", "200"}, {"sigma", "2"}, {"orsa", "true"}, {"erode_b", "0.5"}}), "msac/motion");
  EXPECT_EQ(name({{"magsac_irls_iterations", "3"}, {"refine_iterations", "7"}}),
            "msac(magsac_irls_iterations=3)/motion(refine_iterations=7)");
}

// residual_noise defaults to auto: propagated for the hypothesise-and-test scorers, isotropic for ERODE and
// LIBVISO2. A name says which model ran: "+propagated" whenever it did, given or by auto, and nothing for
// isotropic, so every name above keeps its meaning.
TEST(OptionTable, AutoResidualNoiseIsPropagatedWhereItAppliesAndNamedSo) {
  const auto configured = [](std::vector<std::pair<std::string, std::string>> set) {
    EstimatorOptions o;
    std::vector<std::string> given;
    for (const auto& [k, v] : set) {
      EXPECT_EQ(SetOption(k, v, &o), "") << k;
      given.push_back(k);
    }
    EXPECT_EQ(o.Check(), "");
    return std::make_pair(ConfigurationName(o, given), o);
  };
  EXPECT_EQ(EstimatorOptions{}.init.residual_noise, ResidualNoise::kAuto);
  EXPECT_EQ(FindOption("residual_noise")->DefaultText(), "auto");
  const auto [msac, msac_options] = configured({});
  EXPECT_EQ(msac, "msac+propagated/motion");
  EXPECT_EQ(msac_options.init.EffectiveResidualNoise(), ResidualNoise::kPropagated);
  EXPECT_EQ(configured({{"residual_noise", "propagated"}}).first, "msac+propagated/motion");
  EXPECT_EQ(configured({{"residual_noise", "isotropic"}}).first, "msac/motion");
  EXPECT_EQ(configured({{"residual_noise", "auto"}, {"init", "acransac"}, {"refine", "ba"}}).first,
            "acransac+propagated/ba");
  for (const char* method : {"erode", "viso2"}) {
    const auto [n, o] = configured({{"init", method}});
    EXPECT_EQ(o.init.EffectiveResidualNoise(), ResidualNoise::kIsotropic) << method;
    EXPECT_EQ(n, std::string(method) + "/motion");
  }
  // Given explicitly, propagated is still refused where it does not apply.
  EstimatorOptions erode;
  ASSERT_EQ(SetOption("init", "erode", &erode), "");
  ASSERT_EQ(SetOption("residual_noise", "propagated", &erode), "");
  EXPECT_NE(erode.Check().find("residual_noise"), std::string::npos);
}

// ParseConfigurationName is ConfigurationName's inverse: every named option comes back with its effective value,
// and the name it gives is the name read. (Every shipped sweep's configurations: sweep_names_test.)
TEST(OptionTable, ConfigurationNamesParseBackToTheirOptions) {
  const auto round_trip = [](const std::string& name) {
    EstimatorOptions o;
    std::vector<std::string> given;
    EXPECT_EQ(ParseConfigurationName(name, &o, &given), "") << name;
    return std::make_pair(ConfigurationName(o, given), o);
  };
  for (const char* name :
       {"msac/motion", "msac+propagated/motion", "ransac/none:paper", "msac(T=2)/motion", "magsacpp/motion",
        "magsacpp(sigma_max=3)/motion", "msac~adaptive/motion(nu=4)", "erode/ba", "viso2/motion+viso2",
        "lo-msac(T=2.79)+prosac+sprt+propagated~exact[lambdatwist]/ba(squared)+viso2:paper@ceres(nu=fit)(em=plain)",
        "msac(magsac_irls_iterations=3)/motion(refine_iterations=7)", "acransac(acransac_max_threshold=5)/ba",
        "msac+propagated~adaptive(confidence=0.99)/window(window=8)", "mlesac/ba_noise(nu=2.5)"})
    EXPECT_EQ(round_trip(name).first, name);
  // The absence of +propagated is the isotropic model where auto would propagate; ERODE and LIBVISO2 keep auto
  // (isotropic there).
  EXPECT_EQ(round_trip("msac/ba").second.init.residual_noise, ResidualNoise::kIsotropic);
  EXPECT_EQ(round_trip("msac+propagated/ba").second.init.EffectiveResidualNoise(), ResidualNoise::kPropagated);
  EXPECT_EQ(round_trip("erode/ba").second.init.residual_noise, ResidualNoise::kAuto);
  const auto full = round_trip("lo-msac(T=2.5)+sprt~exact/ba+viso2@ceres").second;
  EXPECT_TRUE(full.init.local_optimisation && full.init.sprt && full.init.adaptive && full.init.viso2_weights);
  EXPECT_EQ(full.init.stopping, StoppingRule::kExact);
  EXPECT_EQ(full.init.threshold_px, 2.5);
  EXPECT_EQ(full.refine.strategy, RefineStrategy::kBundle);
  EXPECT_EQ(full.refine.backend, SolverBackend::kCeres);
  // What is not a name, or not the name of what it reads (parts out of order, a default written out), or not a
  // usable configuration, is refused, saying so.
  for (const char* bad : {"", "msac", "bogus/ba", "msac/bogus", "msac/ba+viso2+viso2", "msac/motion(T=2)",
                          "msac+uniform/motion", "msac/ba@ceres:paper", "msac(T=abc)/motion", "msac(T=-1)/motion",
                          "erode+propagated/motion", "msac/motion ", "msac(confidence=0.5)/motion", "msac~adaptive(confidence=0.999)/motion"}) {
    EstimatorOptions o;
    std::vector<std::string> given;
    const std::string why = ParseConfigurationName(bad, &o, &given);
    EXPECT_NE(why, "") << bad;
    EXPECT_EQ(why.rfind("'" + std::string(bad) + "'", 0), 0u) << why;
  }
}

// A named protocol sets each option it fixes that the user did not set, before or after it; an unknown one is
// refused naming the protocols.
TEST(OptionTable, AProtocolSetsWhatItFixesButNotWhatTheUserSet) {
  EstimatorOptions paper;
  ASSERT_EQ(ApplyProtocol("paper", {}, &paper), "");
  EXPECT_EQ(paper.init.residual_noise, ResidualNoise::kIsotropic);
  EXPECT_EQ(paper.refine.residual_noise, ResidualNoise::kIsotropic);
  EXPECT_EQ(paper.refine.classification, Classification::kPaper);
  EXPECT_FALSE(paper.init.adaptive);
  EXPECT_EQ(paper.Check(), "");
  EXPECT_EQ(ConfigurationName(paper, {}), "msac/motion:paper");
  EstimatorOptions noise;
  ASSERT_EQ(ApplyProtocol("paper_noise", {}, &noise), "");
  EXPECT_EQ(noise.init.residual_noise, ResidualNoise::kIsotropic);
  EXPECT_EQ(noise.refine.classification, RefineOptions{}.classification);
  // Given before it: kept.
  EstimatorOptions o;
  ASSERT_EQ(SetOption("residual_noise", "propagated", &o), "");
  ASSERT_EQ(ApplyProtocol("paper", {"residual_noise"}, &o), "");
  EXPECT_EQ(o.init.residual_noise, ResidualNoise::kPropagated);
  EXPECT_EQ(o.refine.classification, Classification::kPaper);
  // Every protocol's settings are options of the table, with values they accept, for every method.
  for (const Protocol& p : Protocols())
    for (const InitMethod m : EnumValues<InitMethod>()) {
      EstimatorOptions e;
      e.init.method = m;
      EXPECT_EQ(ApplyProtocol(p.name, {}, &e), "") << p.name;
      EXPECT_EQ(e.Check(), "") << p.name << " " << ToString(m);
    }
  EstimatorOptions bad;
  EXPECT_EQ(ApplyProtocol("bogus", {}, &bad), "protocol: 'bogus' is not one of paper, paper_noise");
}

// The table's ranges are the ones Check() tests: every number has one, and under options where it applies
// (its method, adaptive on, its refinement) Check() accepts each end that is closed and the middle, and refuses
// each end that is open and a step past each end, with the range's own message.
TEST(OptionTable, EveryNumberHasTheRangeItsCheckTests) {
  for (const OptionDescriptor& d : EstimatorOptionTable()) {
    if (d.type != OptionType::kInt && d.type != OptionType::kNumber) continue;
    ASSERT_NE(d.range, nullptr) << d.name << " has no range";
    const ValueRange& r = *d.range;
    EstimatorOptions base;  // where the option applies
    const std::string applies = d.applies_to;
    const auto set = [&base](const char* name, const char* value) { ASSERT_EQ(SetOption(name, value, &base), ""); };
    for (const char* method : {"magsacpp", "mlesac", "amlesac", "acransac", "erode"}) {
      if (applies.find(method) != std::string::npos && applies.find("msac") == std::string::npos &&
          applies.find("hypothesise-and-test") == std::string::npos)
        set("init", method);
    }
    if (applies.find("adaptive") != std::string::npos) set("adaptive", "true");
    if (applies.find("ba_noise") != std::string::npos) set("refine", "ba_noise");
    if (d.name == "window") set("refine", "window");
    ASSERT_EQ(base.Check(), "") << d.name;
    const double step = d.type == OptionType::kInt ? 1.0 : std::max(1e-9, 1e-6 * std::abs(r.hi - r.lo));
    const double hi = std::isinf(r.hi) ? 1e300 : r.hi;
    std::vector<std::pair<double, bool>> cases = {{r.lo, !r.lo_open}, {hi, !r.hi_open || std::isinf(r.hi)},
                                                  {r.lo - step, false}, {(r.lo + hi) / 2, true}};
    if (!std::isinf(r.hi)) cases.push_back({hi + step, false});
    if (d.type == OptionType::kInt) cases.back().first = std::min(cases.back().first, 2e9);
    for (const auto& [value, accepted] : cases) {
      if (d.type == OptionType::kInt && (value != std::floor(value) || std::abs(value) > 2e9)) continue;
      EstimatorOptions o = base;
      const std::string text = d.type == OptionType::kInt ? std::to_string(static_cast<long long>(value))
                                                          : FormatOptionValue(OptionValue(value));
      ASSERT_EQ(SetOption(d.name, text, &o), "") << d.name << " " << text;
      const std::string why = o.Check();
      if (accepted)
        EXPECT_EQ(why, "") << d.name << " = " << text;
      else
        EXPECT_EQ(why.rfind(d.name + ": must be in " + r.Text(), 0) == 0 ||
                      why.rfind("iterations: with erode", 0) == 0,
                  true)
            << d.name << " = " << text << ": " << why;
    }
  }
}

}  // namespace
}  // namespace noisevo
