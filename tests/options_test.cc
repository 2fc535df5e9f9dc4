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
  EXPECT_EQ(o.init.residual_noise, ResidualNoise::kPropagated);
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
  EXPECT_EQ(CheckApplicability(a, {"autodiff"}),
            "autodiff: applies to refine other than none, with backend=ceres; not with backend=gauss_newton");
  ASSERT_EQ(SetOption("backend", "ceres", &a), "");
  EXPECT_EQ(CheckApplicability(a, {"autodiff", "backend"}), "");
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
// under the isotropic residual model and the fixed hypotheses they all ran (the defaults were those then; they
// are auto and the adaptive stop now, below).
TEST(OptionTable, ConfigurationNamesAreTheSweepsNames) {
  const auto name = [](std::vector<std::pair<std::string, std::string>> set) {
    EstimatorOptions o;
    o.init.residual_noise = ResidualNoise::kIsotropic;
    o.init.adaptive = false;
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
  EXPECT_EQ(msac, "msac+propagated~adaptive/motion");
  EXPECT_EQ(msac_options.init.EffectiveResidualNoise(), ResidualNoise::kPropagated);
  EXPECT_EQ(configured({{"residual_noise", "propagated"}}).first, "msac+propagated~adaptive/motion");
  EXPECT_EQ(configured({{"residual_noise", "isotropic"}}).first, "msac~adaptive/motion");
  EXPECT_EQ(configured({{"residual_noise", "auto"}, {"init", "acransac"}, {"refine", "ba"}}).first,
            "acransac+propagated~adaptive/ba");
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

// adaptive defaults to true (the stop at confidence 0.999; docs/performance.md#the-defaults-adaptive-stop). A name
// marks it ("~adaptive", "~exact") for the hypothesise-and-test scorers, and a sampling name without it is the
// paper's fixed hypotheses, so every shipped result keeps its name and its meaning. ERODE and LIBVISO2 draw no
// adaptive samples: their names never carry it, the library ignores it there, and a user's adaptive=false given
// with them is refused as an option without effect (the default given back is accepted).
TEST(OptionTable, AdaptiveIsTheDefaultAndANameWithoutItIsFixed) {
  EXPECT_TRUE(EstimatorOptions{}.init.adaptive);
  EXPECT_EQ(FindOption("adaptive")->DefaultText(), "true");
  EXPECT_EQ(ConfigurationName(EstimatorOptions{}, {}), "msac+propagated~adaptive/motion");
  const auto parsed = [](const std::string& name) {
    EstimatorOptions o;
    std::vector<std::string> given;
    EXPECT_EQ(ParseConfigurationName(name, &o, &given), "") << name;
    return o;
  };
  EXPECT_FALSE(parsed("msac/ba").init.adaptive);
  EXPECT_FALSE(parsed("acransac+propagated/motion").init.adaptive);
  EXPECT_TRUE(parsed("msac~adaptive/ba").init.adaptive);
  EXPECT_EQ(parsed("msac~exact/ba").init.stopping, StoppingRule::kExact);
  EXPECT_TRUE(parsed("erode/ba").init.adaptive);  // untouched: it has no effect there
  // The library ignores it where nothing is sampled, either way.
  for (const InitMethod method : {InitMethod::kErode, InitMethod::kViso2})
    for (const bool adaptive : {true, false}) {
      InitOptions o;
      o.method = method;
      o.adaptive = adaptive;
      EXPECT_EQ(o.Check(), "") << ToString(method) << " " << adaptive;
    }
  // The front ends: the default given back is accepted anywhere, its opposite only where it has an effect.
  for (const char* method : {"erode", "viso2"}) {
    EstimatorOptions o;
    ASSERT_EQ(SetOption("init", method, &o), "");
    EXPECT_EQ(CheckApplicability(o, {"init", "adaptive"}), "") << method;
    ASSERT_EQ(SetOption("adaptive", "false", &o), "");
    EXPECT_NE(CheckApplicability(o, {"init", "adaptive"}).find("adaptive"), std::string::npos) << method;
  }
  EstimatorOptions fixed;
  ASSERT_EQ(SetOption("adaptive", "false", &fixed), "");
  EXPECT_EQ(CheckApplicability(fixed, {"adaptive"}), "");
  EXPECT_EQ(ConfigurationName(fixed, {"adaptive"}), "msac+propagated/motion");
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
  // usable configuration, is refused, saying so. A part of an option without effect (a protocol's ":paper"
  // under refine none) is read: a name says what was set; the front ends refuse such an option when given.
  for (const char* bad : {"", "msac", "bogus/ba", "msac/bogus", "msac/ba+viso2+viso2", "msac/motion(T=2)",
                          "msac+uniform/motion", "msac/ba@ceres:paper", "msac(T=abc)/motion", "msac(T=-1)/motion",
                          "erode+propagated/motion", "msac/motion ", "msac(confidence=0.5)~adaptive/motion",
                          "msac~adaptive(confidence=0.999)/motion"}) {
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

// Options under which `d` has an effect, from its Applicability: the first of its methods and strategies, and
// the values it needs.
EstimatorOptions WhereItApplies(const OptionDescriptor& d) {
  EstimatorOptions o;
  if (!d.applies.methods.empty()) o.init.method = d.applies.methods.front();
  if (!d.applies.strategies.empty()) o.refine.strategy = d.applies.strategies.front();
  for (const auto& [option, value] : d.applies.needs) EXPECT_EQ(SetOption(option, value, &o), "") << d.name;
  return o;
}

// A value of the option other than its default, set into `o`.
void SetNonDefault(const OptionDescriptor& d, EstimatorOptions* o) {
  const OptionValue def = d.stored(EstimatorOptions{});
  std::string text;
  if (d.type == OptionType::kBool) {
    text = std::get<bool>(def) ? "false" : "true";
  } else if (d.type == OptionType::kChoice) {
    text = d.values.front() == std::get<std::string>(def) ? d.values.back() : d.values.front();
  } else {
    const double v = d.type == OptionType::kInt ? static_cast<double>(std::get<long long>(def)) : std::get<double>(def);
    const double step = d.type == OptionType::kInt ? 1.0 : std::isfinite(v) ? 0.5 * std::abs(v) : 1.0;
    const double x = !std::isfinite(v) ? d.range->lo + 1 : d.range->Contains(v + step) ? v + step : v - step;
    ASSERT_TRUE(d.range->Contains(x)) << d.name;
    text = d.type == OptionType::kInt ? std::to_string(static_cast<long long>(x)) : FormatOptionValue(OptionValue(x));
  }
  ASSERT_EQ(SetOption(d.name, text, o), "") << d.name;
  ASSERT_NE(d.stored(*o), def) << d.name;
}

// Applicability as typed sets: every option given where it has an effect is accepted, and a value other than
// its default given under an initialiser, a strategy or a setting outside its sets is refused by the front
// ends' check, naming it (the default given back is not: it changes nothing); each or_when setting makes it
// count outside its sets. The help text is derived from the sets.
TEST(OptionTable, AnOptionGivenWhereItHasNoEffectIsRefusedNamingIt) {
  int refusals = 0;
  for (const OptionDescriptor& d : EstimatorOptionTable()) {
    EstimatorOptions where = WhereItApplies(d);
    EXPECT_EQ(CheckApplicability(where, {d.name}), "") << d.name << " at its default";
    if (d.name != "init" && d.name != "refine") SetNonDefault(d, &where);
    EXPECT_EQ(WhyNotApplicable(d, where), "") << d.name;
    EXPECT_EQ(CheckApplicability(where, {d.name}), "") << d.name;
    if (d.applies.IsAll()) {
      EXPECT_EQ(d.applies.Text(), "all");
      continue;
    }
    EXPECT_NE(d.applies.Text(), "all") << d.name;
    const auto refused = [&](const EstimatorOptions& o, const std::string& context) {
      EXPECT_EQ(CheckApplicability(EstimatorOptions{}, {d.name}), "") << d.name << ": the default is accepted";
      const std::string why = CheckApplicability(o, {d.name});
      EXPECT_EQ(why.rfind(d.name + ": applies to " + d.applies.Text() + "; not ", 0), 0u)
          << d.name << " " << context << ": " << why;
      ++refusals;
    };
    for (const InitMethod m : EnumValues<InitMethod>()) {
      if (d.applies.methods.empty() ||
          std::find(d.applies.methods.begin(), d.applies.methods.end(), m) != d.applies.methods.end())
        continue;
      EstimatorOptions o = where;
      o.init.method = m;
      refused(o, ToString(m));
      for (const auto& [option, value] : d.applies.or_when) {  // and counted when the setting holds
        ASSERT_EQ(SetOption(option, value, &o), "");
        EXPECT_EQ(CheckApplicability(o, {d.name}), "") << d.name << " with " << option << "=" << value;
      }
    }
    for (const RefineStrategy r : EnumValues<RefineStrategy>()) {
      if (d.applies.strategies.empty() ||
          std::find(d.applies.strategies.begin(), d.applies.strategies.end(), r) != d.applies.strategies.end())
        continue;
      EstimatorOptions o = where;
      o.refine.strategy = r;
      refused(o, ToString(r));
    }
    for (const auto& [option, value] : d.applies.needs) {
      const OptionDescriptor* needed = FindOption(option);
      ASSERT_NE(needed, nullptr) << d.name << " needs " << option;
      const std::string other = needed->type == OptionType::kBool ? (value == "true" ? "false" : "true")
                                                                  : needed->values.front() == value
                                                                        ? needed->values.back()
                                                                        : needed->values.front();
      EstimatorOptions o = where;
      ASSERT_EQ(SetOption(option, other, &o), "");
      refused(o, option + "=" + other);
    }
  }
  EXPECT_GT(refusals, 60);
  // The user's options only: a protocol's settings are not refused where they have no effect.
  EstimatorOptions none;
  ASSERT_EQ(SetOption("refine", "none", &none), "");
  ASSERT_EQ(ApplyProtocol("paper", {"refine"}, &none), "");
  EXPECT_EQ(CheckApplicability(none, {"refine"}), "");
  EXPECT_EQ(CheckApplicability(none, {"refine", "classification"}).rfind("classification: applies to refine", 0), 0u);
  EstimatorOptions mlesac;  // threshold at its default, given with every initialiser: accepted
  ASSERT_EQ(SetOption("init", "mlesac", &mlesac), "");
  ASSERT_EQ(SetOption("threshold", "2", &mlesac), "");
  EXPECT_EQ(CheckApplicability(mlesac, {"init", "threshold"}), "");
  ASSERT_EQ(SetOption("threshold", "2.79", &mlesac), "");
  EXPECT_EQ(CheckApplicability(mlesac, {"init", "threshold"}),
            "threshold: applies to init ransac msac erode viso2, or with sprt=true; not to init mlesac");
  EXPECT_EQ(FindOption("threshold")->applies.Text(), "init ransac msac erode viso2, or with sprt=true");
  EXPECT_EQ(FindOption("confidence")->applies.Text(), "init hypothesise-and-test, with adaptive=true");
}

// The table's ranges are the ones Check() tests: every number has one, and under options where it applies
// (its method, adaptive on, its refinement) Check() accepts each end that is closed and the middle, and refuses
// each end that is open and a step past each end, with the range's own message.
TEST(OptionTable, EveryNumberHasTheRangeItsCheckTests) {
  for (const OptionDescriptor& d : EstimatorOptionTable()) {
    if (d.type != OptionType::kInt && d.type != OptionType::kNumber) continue;
    ASSERT_NE(d.range, nullptr) << d.name << " has no range";
    const ValueRange& r = *d.range;
    const EstimatorOptions base = WhereItApplies(d);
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
