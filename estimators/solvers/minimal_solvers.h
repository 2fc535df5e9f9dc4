// The minimal solvers as the hypothesise-and-test loop uses them: a sample of row indices in, at most one
// motion out.
//
// Each is a struct with a static Solve, so the loop is a template over it (no virtual call per hypothesis).
// N_s = 4 for all: P3P solves from the first three rows' left bearings and the fourth row picks among the
// solutions (the paper's choice); the stereo solver uses all four rows' 3D points.
#pragma once

#include <string>

#include "estimators/geometry/enum_names.h"
#include "estimators/geometry/rigid3.h"
#include "estimators/kernels/prepared_matches.h"
#include "estimators/solvers/absolute_orientation.h"
#include "estimators/solvers/p3p.h"

namespace noisevo {

enum class MinimalSolver { kGaoP3P, kLambdaTwist, kStereo3D };

template <>
struct EnumNameTable<MinimalSolver> {
  static constexpr std::pair<MinimalSolver, const char*> kNames[] = {
      {MinimalSolver::kGaoP3P, "gao"}, {MinimalSolver::kLambdaTwist, "lambdatwist"}, {MinimalSolver::kStereo3D, "stereo3d"}};
};

template <int (*kP3P)(const Eigen::Vector3d*, const Eigen::Vector3d*, Rigid3*)>
struct P3PWithFourthPoint {
  static constexpr int kSampleSize = 4;
  static int Solve(const PreparedMatches& m, const int* s, Rigid3* out) {
    const Eigen::Vector3d points[3] = {m.point_prev[s[0]], m.point_prev[s[1]], m.point_prev[s[2]]};
    const Eigen::Vector3d bearings[3] = {m.bearing[s[0]], m.bearing[s[1]], m.bearing[s[2]]};
    Rigid3 candidates[4];
    const int n = kP3P(points, bearings, candidates);
    const int best = SelectByFourthPoint(candidates, n, m.point_prev[s[3]], m.bearing[s[3]]);
    if (best < 0) return 0;
    *out = candidates[best];
    return 1;
  }
};

using GaoP3PSolver = P3PWithFourthPoint<SolveP3PGao>;
using LambdaTwistSolver = P3PWithFourthPoint<SolveP3PLambdaTwist>;

struct Stereo3DSolver {
  static constexpr int kSampleSize = 4;
  static int Solve(const PreparedMatches& m, const int* s, Rigid3* out) {
    const Eigen::Vector3d prev[4] = {m.point_prev[s[0]], m.point_prev[s[1]], m.point_prev[s[2]],
                                     m.point_prev[s[3]]};
    const Eigen::Vector3d curr[4] = {m.point_curr[s[0]], m.point_curr[s[1]], m.point_curr[s[2]],
                                     m.point_curr[s[3]]};
    return SolveAbsoluteOrientation(prev, curr, 4, out);
  }
};

}  // namespace noisevo
