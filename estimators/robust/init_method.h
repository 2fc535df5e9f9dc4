// The robust initialisers by name: the paper's six, LIBVISO2's and MAGSAC++ (InitOptions::method, and the
// InitReport's method: typed in both, named only where JSON is written).
#pragma once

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

}  // namespace noisevo
