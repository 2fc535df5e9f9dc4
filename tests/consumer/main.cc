// Uses the installed library: recovers a known motion from three exact stereo points. Exit 0 only if it is exact.
#include <cstdio>

#include "estimators/geometry/stereo_rig.h"
#include "estimators/solvers/absolute_orientation.h"

int main() {
  const noisevo::StereoRig rig = noisevo::KittiRig();
  const noisevo::Rigid3 truth(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                              Eigen::Vector3d(0.1, 0.0, 1.0));
  const Eigen::Vector3d prev[3] = {{-2, 1, 10}, {3, -1, 20}, {0.5, 0.2, 7}};
  Eigen::Vector3d curr[3];
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d z = rig.Project(truth * prev[i]);
    if (!rig.Triangulate(z, &curr[i])) return 1;
  }
  noisevo::Rigid3 estimate;
  if (noisevo::SolveAbsoluteOrientation(prev, curr, 3, &estimate) != 1) return 1;
  const double error = noisevo::TranslationDistance(estimate, truth) + noisevo::RotationDistance(estimate, truth);
  std::printf("consumer: motion error %.3g\n", error);
  return error < 1e-9 ? 0 : 1;
}
