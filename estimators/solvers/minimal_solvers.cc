#include "estimators/solvers/minimal_solvers.h"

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

std::string MinimalSolverNames(const char* separator) {
  std::string s;
  for (MinimalSolver c : kAllSolvers) s += (s.empty() ? "" : separator) + std::string(ToString(c));
  return s;
}

bool ParseMinimalSolver(const std::string& text, MinimalSolver* s) {
  for (MinimalSolver c : kAllSolvers) {
    if (text == ToString(c)) {
      *s = c;
      return true;
    }
  }
  return false;
}

}  // namespace noisevo
