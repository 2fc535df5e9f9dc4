#include "estimators/kernels/prepared_matches.h"

namespace noisevo {

PreparedMatches PrepareMatches(const std::vector<StereoMatch>& matches, const StereoRig& rig,
                               bool viso2_weights) {
  PreparedMatches p;
  PrepareMatchesInto(matches, rig, viso2_weights, &p);
  return p;
}

void PrepareMatchesInto(const std::vector<StereoMatch>& matches, const StereoRig& rig, bool viso2_weights,
                        PreparedMatches* out) {
  PreparedMatches& p = *out;
  p.rig = rig;
  p.weighted = viso2_weights;
  p.rows_rejected = 0;
  p.whitened = false;
  for (auto* v : {&p.X, &p.Y, &p.Z, &p.ul, &p.ur, &p.v, &p.weight, &p.distance, &p.w00, &p.w01, &p.w02, &p.w11,
                  &p.w12, &p.w22})
    v->clear();
  p.row.clear();
  for (auto* v : {&p.bearing, &p.point_prev, &p.point_curr}) v->clear();
  const size_t n = matches.size();
  for (auto* v : {&p.X, &p.Y, &p.Z, &p.ul, &p.ur, &p.v, &p.weight}) v->reserve(n);
  p.row.reserve(n);
  for (auto* v : {&p.bearing, &p.point_prev, &p.point_curr}) v->reserve(n);
  p.distance.reserve(n);
  double weight_sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const StereoMatch& m = matches[i];
    Eigen::Vector3d prev, curr;
    // A coordinate beyond 1e7 px is no measurement of any camera; found by fuzzing: 1e308 passed as finite
    // and made the refinement's residuals, and so its covariance, infinite.
    const bool in_range =
        m.prev.cwiseAbs().maxCoeff() <= kMaxCoordinatePx && m.curr.cwiseAbs().maxCoeff() <= kMaxCoordinatePx;
    if (!in_range || !rig.Triangulate(m.prev, &prev) || !rig.Triangulate(m.curr, &curr)) {
      ++p.rows_rejected;
      continue;
    }
    p.row.push_back(static_cast<int>(i));
    p.X.push_back(prev.x());
    p.Y.push_back(prev.y());
    p.Z.push_back(prev.z());
    p.ul.push_back(m.curr.x());
    p.ur.push_back(m.curr.y());
    p.v.push_back(m.curr.z());
    p.bearing.emplace_back((m.curr.x() - rig.cx) / rig.f, (m.curr.z() - rig.cy) / rig.f, 1.0);
    p.point_prev.push_back(prev);
    p.point_curr.push_back(curr);
    p.distance.push_back(m.distance);
    const double w = viso2_weights ? Viso2Weight(m.curr.x(), rig.cx) : 1.0;
    p.weight.push_back(w);
    weight_sum += w;
  }
  if (viso2_weights && weight_sum > 0) {
    const double scale = p.size() / weight_sum;
    for (double& w : p.weight) w *= scale;
  }
}

}  // namespace noisevo
