// The robust initialisers by name: the paper's six, LIBVISO2's and MAGSAC++ (InitOptions::method, and the
// InitReport's method: typed in both, named only where JSON is written).
#pragma once

#include <algorithm>
#include <array>
#include <span>
#include <string>

#include "estimators/geometry/enum_names.h"

namespace noisevo {

enum class InitMethod { kRansac, kMsac, kMlesac, kAmlesac, kAcRansac, kErode, kViso2, kMagsacPlusPlus };

template <>
struct EnumNameTable<InitMethod> {
  static constexpr std::pair<InitMethod, const char*> kNames[] = {
      {InitMethod::kRansac, "ransac"},     {InitMethod::kMsac, "msac"},   {InitMethod::kMlesac, "mlesac"},
      {InitMethod::kAmlesac, "amlesac"},   {InitMethod::kAcRansac, "acransac"}, {InitMethod::kErode, "erode"},
      {InitMethod::kViso2, "viso2"},       {InitMethod::kMagsacPlusPlus, "magsacpp"}};
};

// Which initialisers an option changes, declared once: the option table's applicability
// (options/estimator_options.cc) is built from these sets, and InitOptions::Check refuses, with the same
// words, the combinations the library would otherwise run undefined (LO around MLESAC, SPRT inside ERODE).
// The hypothesise-and-test scorers: they draw minimal samples (adaptive, solver, sprt, sampling).
inline constexpr std::array kSamplingMethods = {InitMethod::kRansac,  InitMethod::kMsac,     InitMethod::kMlesac,
                                                InitMethod::kAmlesac, InitMethod::kAcRansac, InitMethod::kMagsacPlusPlus};
// The threshold scorers local optimisation runs around.
inline constexpr std::array kLocalOptimisationMethods = {InitMethod::kRansac, InitMethod::kMsac, InitMethod::kAcRansac};

inline bool IsOneOf(InitMethod m, std::span<const InitMethod> set) {
  return std::find(set.begin(), set.end(), m) != set.end();
}
// "init ransac msac acransac", or "init hypothesise-and-test" for kSamplingMethods.
inline std::string InitSetText(std::span<const InitMethod> set) {
  if (std::equal(set.begin(), set.end(), kSamplingMethods.begin(), kSamplingMethods.end()))
    return "init hypothesise-and-test";
  std::string s = "init";
  for (InitMethod m : set) s += std::string(" ") + ToString(m);
  return s;
}
// The refusal of an option given to a method outside its set: "lo: applies to init ransac msac acransac; not to
// init mlesac" (the table's words).
inline std::string NotForMethod(const char* option, std::span<const InitMethod> set, InitMethod m) {
  return std::string(option) + ": applies to " + InitSetText(set) + "; not to init " + ToString(m);
}

}  // namespace noisevo
