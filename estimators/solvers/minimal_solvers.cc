#include "estimators/solvers/minimal_solvers.h"

#include "estimators/geometry/enum_names.h"

namespace noisevo {

const char* ToString(MinimalSolver s) {
  switch (s) {
    case MinimalSolver::kGaoP3P:
      return "gao";
    case MinimalSolver::kLambdaTwist:
      return "lambdatwist";
    case MinimalSolver::kStereo3D:
      return "stereo3d";
  }
  return "?";
}

namespace {
constexpr MinimalSolver kAllSolvers[] = {MinimalSolver::kGaoP3P, MinimalSolver::kLambdaTwist,
                                         MinimalSolver::kStereo3D};
}  // namespace

std::string MinimalSolverNames(const char* separator) { return JoinNames(kAllSolvers, separator); }

bool ParseMinimalSolver(const std::string& text, MinimalSolver* s) {
  return ParseByName(text, kAllSolvers, s);
}

}  // namespace noisevo
