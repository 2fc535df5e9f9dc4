// An outside estimator tested with noisevo::testing: OpenCV's solvePnPRansac (P3P, T = 2 px on the left image)
// followed by its Levenberg-Marquardt refinement on the inliers (solvePnPRefineLM), given the frame k-1 points
// triangulated from each row and the frame-k left image points. This is how a user tests their own estimator:
// known-answer cases from a scenario, a matcher on exact data, statistical checks on noisy data.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Core>  // before OpenCV's Eigen bridge
#include <algorithm>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/core/utility.hpp>

#include "sim/testing/known_answers.h"

namespace {

using noisevo::testing::KnownAnswerCase;
using noisevo::testing::TrialResult;

TrialResult OpenCvPnp(const KnownAnswerCase& c) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  std::vector<int> row;  // which case row each point came from
  for (size_t i = 0; i < c.matches.size(); ++i) {
    Eigen::Vector3d Y;
    if (!c.rig.Triangulate(c.matches[i].prev, &Y)) continue;
    object.emplace_back(Y.x(), Y.y(), Y.z());
    image.emplace_back(c.matches[i].curr.x(), c.matches[i].curr.z());
    row.push_back(static_cast<int>(i));
  }
  const cv::Matx33d K(c.rig.f, 0, c.rig.cx, 0, c.rig.f, c.rig.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  cv::setRNGSeed(static_cast<int>(c.sample_seed & 0x7fffffff));
  TrialResult r;
  if (!cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, false, 1000, 2.0f, 0.999, inliers,
                          cv::SOLVEPNP_P3P) ||
      inliers.size() < 6)
    return r;
  std::vector<cv::Point3d> in_object;
  std::vector<cv::Point2d> in_image;
  for (int i : inliers) in_object.push_back(object[i]), in_image.push_back(image[i]);
  cv::solvePnPRefineLM(in_object, in_image, K, cv::noArray(), rvec, tvec);
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  cv::cv2eigen(R, Re);
  r.success = true;
  r.curr_from_prev = noisevo::Rigid3(Re, Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
  for (int i : inliers) r.inliers.push_back(row[i]);
  std::sort(r.inliers.begin(), r.inliers.end());
  return r;
}

noisevo::sim::Scenario KittiLike(double sigma, double rate) {
  noisevo::sim::Scenario s;  // the defaults are kitti_like's
  s.trajectory.frames = 21;
  s.noise.sigma_px = sigma;
  s.outliers.rate = rate;
  return s;
}

TEST(OpenCvPnp, ExactDataGivesTheExactMotion) {
  cv::setNumThreads(1);
  for (const KnownAnswerCase& c : noisevo::testing::Cases(KittiLike(0.0, 0.3), 5)) {
    const TrialResult r = OpenCvPnp(c);
    ASSERT_TRUE(r.success);
    EXPECT_THAT(r.curr_from_prev, noisevo::testing::PoseNear(c.curr_from_prev, 1e-6, 1e-6));
  }
}

TEST(OpenCvPnp, NoisyDataItsBiasEfficiencyAndInliers) {
  cv::setNumThreads(1);
  const noisevo::testing::Statistics s =
      noisevo::testing::Evaluate(noisevo::testing::Cases(KittiLike(0.5, 0.3), 100), OpenCvPnp);
  std::printf("OpenCV solvePnPRansac + LM: %s\n", s.Describe().c_str());
  EXPECT_TRUE(noisevo::testing::SuccessRateAtLeast(s, 1.0));
  EXPECT_TRUE(noisevo::testing::F1AtLeast(s, 0.8));  // measured 0.90
  EXPECT_TRUE(noisevo::testing::BiasCiContainsZero(s));
  // PnP on the left image, with the frame k-1 points triangulated and taken as exact, uses far less of each
  // row than the stereo CRLB assumes: measured efficiency 0.10 (rotation) and 0.05 (translation), 7.5 mm mean
  // error (noisevo's MSAC + BA on the same cases: about 1.0 and 1.7 mm). Bound: half of what it measured.
  EXPECT_TRUE(noisevo::testing::EfficiencyAtLeast(s, 0.025));
}

}  // namespace
