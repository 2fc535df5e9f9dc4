// The estimator's options, declared once. EstimatorOptions is the initialiser's and the refinement's options
// together; EstimatorOptionTable() describes every field a user can set: its name, type, help, default,
// allowed values, the methods it applies to, its part of a configuration name, and how it reads and writes
// the field. Every front end is derived from the table (tools/: the flags of `estimate` and `vo`, the sweep
// configuration keys, the Python keywords, the JSON "options" echo, the option columns of results.csv,
// `noisevo options`), so an option is added by one field, one table row and the algorithm.
//
//   EstimatorOptions o;                       // InitOptions{} and RefineOptions{}: the only defaults
//   std::string why = SetOption("threshold", "2.79", &o);   // "" or "threshold: ..." naming the option
//   why = o.Check();                          // the one validator
//
// Fields that are not in the table are internal (set by code, not by a user): InitOptions::seed (a run's
// input: `--seed`, a sweep's top-level seed, Python's seed=), motion_prior (VO passes its previous motion),
// mlesac_covariance (a matrix, for library users) and RefineOptions::restricted_noise (a test's switch).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "estimators/refine/refine.h"
#include "estimators/robust/initialise.h"

namespace noisevo {

struct EstimatorOptions {
  InitOptions init;
  RefineOptions refine;
  // Empty when usable, else "name: what is wrong", name being the table's.
  std::string Check() const;
};

enum class OptionType { kBool, kInt, kNumber, kChoice };
template <>
struct EnumNameTable<OptionType> {
  static constexpr std::pair<OptionType, const char*> kNames[] = {{OptionType::kBool, "bool"},
                                                                  {OptionType::kInt, "int"},
                                                                  {OptionType::kNumber, "number"},
                                                                  {OptionType::kChoice, "choice"}};
};

// A value of an option, by its type: kBool bool, kInt long long, kNumber double, kChoice std::string.
using OptionValue = std::variant<bool, long long, double, std::string>;

// Where an option has an effect, as typed sets: the initialisers and the refinement strategies it changes
// (empty: every one), the values of other options it needs (confidence needs adaptive=true), and values of
// other options that make it count whatever the sets say (threshold with sprt=true). The front ends refuse a
// value other than the default that a user gives where the option has no effect (CheckApplicability); the help text, `noisevo options` and the
// tests' choice of a configuration to read an option under are derived from it.
struct Applicability {
  std::vector<InitMethod> methods;
  std::vector<RefineStrategy> strategies;
  std::vector<std::pair<std::string, std::string>> needs;    // (option, value text): each must hold
  std::vector<std::pair<std::string, std::string>> or_when;  // (option, value text): any one is enough

  bool IsAll() const { return methods.empty() && strategies.empty() && needs.empty() && or_when.empty(); }
  // "all", or e.g. "init ransac msac erode viso2, or with sprt=true"; "hypothesise-and-test" names the six
  // sampling initialisers.
  std::string Text() const;
};

struct OptionDescriptor {
  std::string name;  // snake_case; the flag is "--" + name with '-' for '_'
  OptionType type = OptionType::kBool;
  std::string units;       // "px", "m" or empty (a ranged row's are its range's)
  // kInt and kNumber: the values Check() accepts, the constant it tests (robust/initialise.h, refine/refine.h).
  const ValueRange* range = nullptr;
  Applicability applies;
  std::string help;
  std::vector<std::string> values;  // kChoice: every allowed value
  std::string default_note;         // beside the default when it depends on another option
  // `get`: the effective value (residual_noise's auto resolved by InitOptions::EffectiveResidualNoise, the one
  // place: what ran), for the JSON echoes and the names. `stored`: the value as set (auto unresolved), what a
  // user gives back: the defaults `options` prints, results.csv's option columns, the applicability check.
  std::function<OptionValue(const EstimatorOptions&)> get, stored;
  std::function<void(const OptionValue&, EstimatorOptions*)> set;
  // This option's part of a configuration name ("" for none), given the options and whether the user gave
  // it; prefix parts go before the method's name ("lo-msac"), the others after it, in table order.
  std::function<std::string(const EstimatorOptions&, bool given)> name_part;
  bool name_prefix = false;
  // The inverse of name_part, declared beside it: reads this option's part at the start of `text` into
  // `options` (setting `given` when the part names a value) and returns the characters it read; 0 when its
  // part is not there (the option keeps what the part's absence means).
  std::function<std::size_t(std::string_view text, EstimatorOptions* options, bool* given)> name_read;

  std::string Flag() const;                             // --name-with-dashes
  std::string ValuesText(const char* separator) const;  // kChoice: the values, joined
  std::string DefaultText() const;                      // stored, of EstimatorOptions{}
  std::string RangeText() const;                        // "(0, 100] px (note)", "" without a range
};

const std::vector<OptionDescriptor>& EstimatorOptionTable();
const OptionDescriptor* FindOption(std::string_view name);

// Whether the option has an effect under `options` (its Applicability), and if not, why:
// "confidence: applies with adaptive=true, not adaptive=false"; "" when it does.
std::string WhyNotApplicable(const OptionDescriptor& d, const EstimatorOptions& options);
// The front ends' applicability check: the first option of `given` (the user's) set to a value other than its
// default where it has no effect, "" when there is none. The default given back is accepted anywhere (it
// changes nothing, and `options --json` prints it); an option set by a protocol is not the user's.
std::string CheckApplicability(const EstimatorOptions& options, const std::vector<std::string>& given);

// Text into a value of the option's type: "" when it is one, else "name: 'text' is not ..." (whole numbers
// in digits; numbers as strtod reads them, inf allowed, nan refused; bools true/false; choices by name).
std::string ParseOptionText(const OptionDescriptor& d, std::string_view text, OptionValue* value);
// Shortest text that reads back to the same value ("2.79", "1000", "true", "inf").
std::string FormatOptionValue(const OptionValue& value);
// ParseOptionText and set; "" or the message. Unknown names are refused, naming every known one.
std::string SetOption(std::string_view name, std::string_view text, EstimatorOptions* options);

// Named protocols: presets of the options a study fixes, so that a sweep, a script or a call names the
// protocol instead of pinning its options one by one, and a change of a library default does not change what
// it runs. A protocol sets each of its options that the user does not set (an explicit option wins, in any
// order); the sweep key, flag and Python keyword are `protocol`, and manifest.json records what it set.
struct Protocol {
  std::string name, help;
  std::vector<std::pair<std::string, std::string>> settings;  // option name, value text
};
const std::vector<Protocol>& Protocols();
const Protocol* FindProtocol(std::string_view name);
// What a protocol sets when the options named in `given` are the user's: its settings less those.
std::vector<std::pair<std::string, std::string>> ProtocolSettings(const Protocol& p,
                                                                  const std::vector<std::string>& given);
// ProtocolSettings into `options`; "" or "protocol: 'x' is not one of ...".
std::string ApplyProtocol(std::string_view name, const std::vector<std::string>& given, EstimatorOptions* options);

// The configuration name of a sweep row or a study: every option's name part, e.g.
// "lo-msac(T=2.79)+propagated ~adaptive/motion". `given` are the names the user set (some parts appear only
// then).
std::string ConfigurationName(const EstimatorOptions& options, const std::vector<std::string>& given);

// Its inverse, the one parser of configuration names (the twin's --configs, euroc-stats' --vo, Python's
// parse_configuration): every option the name shows, read by the table's name_read, the rest at their
// defaults. A name without "+propagated" is the isotropic model where the method would propagate (that is
// what the name says ran). "" when `name` is exactly ConfigurationName of what was read, and the options
// pass Check(); else what is wrong ("'NAME': ..."). ParseConfigurationName(ConfigurationName(c)) shows every
// named option of c with its effective value (tests/options_test.cc, over every shipped configuration).
std::string ParseConfigurationName(std::string_view name, EstimatorOptions* options,
                                   std::vector<std::string>* given);

}  // namespace noisevo
