#include "tools/frontend/renderer.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"

namespace noisevo::frontend {

std::string RenderOptions::Check() const {
  if (!(sensor_noise >= 0 && sensor_noise <= 255)) return "--sensor-noise: must be in [0, 255] gray levels";
  if (!(blur_sigma_px >= 0 && blur_sigma_px <= 100)) return "--blur: must be in [0, 100] px";
  if (!(exposure_jitter >= 0 && exposure_jitter < 0.5)) return "--exposure-jitter: must be in [0, 0.5)";
  if (!(texture_px_per_m > 0 && texture_px_per_m <= 100000)) return "--texture-scale: must be in (0, 100000] px per m";
  if (!(facade_spacing_m > 0 && facade_spacing_m <= 10000)) return "facade spacing: must be in (0, 10000] m";
  return "";
}

StreetRenderer::StreetRenderer(const sim::Scenario& scenario, std::vector<Rigid3> world_from_cam,
                               const RenderOptions& options)
    : s_(scenario), world_from_cam_(std::move(world_from_cam)), o_(options) {
  const std::string why = o_.Check();
  if (!why.empty()) throw std::invalid_argument(why);
  true_rig_ = s_.rig;
  true_rig_.f += s_.bias.focal_px;
  true_rig_.cx += s_.bias.cx_px;
  true_rig_.cy += s_.bias.cy_px;
  true_rig_.baseline += s_.bias.baseline_m;
  right_from_left_ = ExpSO3(s_.bias.right_rotation_deg * (M_PI / 180.0));
  if (!o_.texture_path.empty()) {
    const cv::Mat t = cv::imread(o_.texture_path, cv::IMREAD_GRAYSCALE);
    if (t.empty()) throw std::invalid_argument(o_.texture_path + ": not a readable texture image");
    texture_.emplace_back();
    t.convertTo(texture_[0], CV_32F);
  } else {
    // Procedural texture: four octaves of value noise, deterministic.
    texture_.emplace_back(512, 512, CV_32F, cv::Scalar(0));
    Rng rng(0xC0FFEE);
    for (int octave = 0, size = 8; octave < 4; ++octave, size *= 2) {
      cv::Mat grid(size, size, CV_32F);
      for (int i = 0; i < size * size; ++i) grid.at<float>(i) = static_cast<float>(rng.Uniform(0, 255));
      cv::Mat up;
      cv::resize(grid, up, texture_[0].size(), 0, 0, cv::INTER_CUBIC);
      texture_[0] += up / 4.0;
    }
  }
  while (texture_.back().cols > 16 && texture_.back().rows > 16) {
    cv::Mat down;
    cv::pyrDown(texture_.back(), down);
    texture_.push_back(down);
  }
  // Facade quads along the path: every facade_spacing_m, the heading from the next control point.
  std::vector<Eigen::Vector3d> control = {world_from_cam_.front().translation};
  double since = 0;
  for (size_t k = 1; k < world_from_cam_.size(); ++k) {
    since += (world_from_cam_[k].translation - world_from_cam_[k - 1].translation).norm();
    if (since >= o_.facade_spacing_m) {
      control.push_back(world_from_cam_[k].translation);
      since = 0;
    }
  }
  // Extend the path ahead of the last frame (and behind the first) so that the street is seen to max_depth.
  const Eigen::Vector3d forward_end = world_from_cam_.back().rotation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d forward_start = world_from_cam_.front().rotation * Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector3d> path;
  for (double d = 2 * s_.scene.max_depth_m; d > 0; d -= o_.facade_spacing_m)
    path.push_back(control.front() - d * forward_start);
  path.insert(path.end(), control.begin(), control.end());
  for (double d = o_.facade_spacing_m; d <= 2 * s_.scene.max_depth_m; d += o_.facade_spacing_m)
    path.push_back(control.back() + d * forward_end);
  const double h = s_.scene.camera_height_m;
  double along = 0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    Eigen::Vector3d dir = path[i + 1] - path[i];
    dir.y() = 0;
    const double len = dir.norm();
    if (len < 1e-6) continue;
    dir /= len;
    const Eigen::Vector3d right(dir.z(), 0, -dir.x());  // y down: right of the heading in the road plane
    for (double side : {-s_.scene.left_facade_m, s_.scene.right_facade_m}) {
      const double sign = side < 0 ? -1.0 : 1.0;
      Eigen::Vector3d a = path[i] + sign * std::abs(side) * right,
                      b = path[i + 1] + sign * std::abs(side) * right;
      a.y() = b.y() = h;
      quads_.push_back({a, b, along});
    }
    along += len;
  }
}

double StreetRenderer::Texture(double s, double t, double footprint_px) const {
  // Clamped as a double before the cast (an infinite or NaN footprint must not reach static_cast<int>).
  const double top = static_cast<double>(texture_.size()) - 1;
  const double wanted = std::log2(std::max(footprint_px, 1.0));
  const int level = static_cast<int>(std::clamp(std::isnan(wanted) ? top : wanted, 0.0, top));
  if (!std::isfinite(s) || !std::isfinite(t)) return 0.0;
  const cv::Mat& tex = texture_[level];
  const double scale = o_.texture_px_per_m / (1 << level);
  // Mirror-repeat so that tiles join without seams; bilinear.
  const double x = s * scale, y = t * scale;
  const int W = tex.cols, H = tex.rows;
  auto mirror = [](double v, int n) {
    const double period = 2.0 * (n - 1);
    double m = std::fmod(std::abs(v), period);
    return m > n - 1 ? period - m : m;
  };
  const double mx = mirror(x, W), my = mirror(y, H);
  const int x0 = std::min(static_cast<int>(mx), W - 2), y0 = std::min(static_cast<int>(my), H - 2);
  const double fx = mx - x0, fy = my - y0;
  const float* r0 = tex.ptr<float>(y0);
  const float* r1 = tex.ptr<float>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

bool StreetRenderer::Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double* gray,
                          double* t) const {
  double best = s_.scene.max_depth_m * 3;
  bool hit = false;
  const double h = s_.scene.camera_height_m;
  const double dir_norm = dir.norm();
  // Texture pixels under one image pixel at ray parameter tt on a surface whose normal makes cos_incidence
  // with the ray.
  auto footprint = [&](double tt, double cos_incidence) {
    return tt * dir_norm / true_rig_.f / std::max(cos_incidence, 0.05) * o_.texture_px_per_m;
  };
  if (dir.y() > 1e-9) {  // the road
    const double tt = (h - origin.y()) / dir.y();
    if (tt > 0 && tt < best) {
      best = tt;
      const Eigen::Vector3d p = origin + tt * dir;
      *gray = Texture(p.x(), p.z(), footprint(tt, std::abs(dir.y()) / dir_norm));
      hit = true;
    }
  }
  for (const Quad& q : quads_) {
    // Vertical plane through a and b: normal n in the road plane.
    const Eigen::Vector3d ab = q.b - q.a;
    const Eigen::Vector3d n(ab.z(), 0, -ab.x());
    const double denom = n.dot(dir);
    if (std::abs(denom) < 1e-12) continue;
    const double tt = n.dot(q.a - origin) / denom;
    if (!(tt > 0 && tt < best)) continue;
    const Eigen::Vector3d p = origin + tt * dir;
    const double len2 = ab.x() * ab.x() + ab.z() * ab.z();
    const double w = ((p.x() - q.a.x()) * ab.x() + (p.z() - q.a.z()) * ab.z()) / len2;
    if (w < 0 || w > 1) continue;
    const double height = h - p.y();
    if (height < 0 || height > s_.scene.facade_height_m) continue;
    best = tt;
    const double cos_incidence = std::abs(denom) / (n.norm() * dir_norm);
    // The offset of 37 m makes walls and road show different parts of the texture.
    *gray = Texture(q.along0 + w * std::sqrt(len2), height + 37.0, footprint(tt, cos_incidence));
    hit = true;
  }
  *t = best;
  return hit;
}

Eigen::Vector3d StreetRenderer::PixelRay(double u, double v, bool right) const {
  const StereoRig& r = true_rig_;
  const double xd = (u - r.cx) / r.f, yd = (v - r.cy) / r.f;
  double x = xd, y = yd;
  for (int it = 0; it < 8; ++it) {  // undistort: x_d = x (1 + k1 r^2 + k2 r^4)
    const double r2 = x * x + y * y;
    const double g = 1.0 + r2 * (s_.bias.k1 + s_.bias.k2 * r2);
    x = xd / g;
    y = yd / g;
  }
  (void)right;
  return Eigen::Vector3d(x, y, 1.0);
}

RenderedFrame StreetRenderer::Render(int k) const {
  const Rigid3& T = world_from_cam_[k];
  const Eigen::Matrix3d R = T.R();
  RenderedFrame out;
  const int W = s_.rig.width, H = s_.rig.height;
  cv::Mat images[2] = {cv::Mat(H, W, CV_32F), cv::Mat(H, W, CV_32F)};
  out.depth_left = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  const Eigen::Vector3d right_origin_cam(true_rig_.baseline, 0, 0);
  for (int cam = 0; cam < 2; ++cam) {
    const Eigen::Vector3d origin = cam == 0 ? T.translation : T * right_origin_cam;
    for (int v = 0; v < H; ++v) {
      float* row = images[cam].ptr<float>(v);
      for (int u = 0; u < W; ++u) {
        Eigen::Vector3d ray = PixelRay(u + 0.5, v + 0.5, cam == 1);
        if (cam == 1) ray = right_from_left_.transpose() * ray;  // right camera axes -> left camera axes
        const Eigen::Vector3d dir = R * ray;
        double gray = 0, t = 0;
        if (Cast(origin, dir, &gray, &t)) {
          row[u] = static_cast<float>(gray);
          if (cam == 0) out.depth_left.at<float>(v, u) = static_cast<float>(t * ray.z());
        } else {
          row[u] = static_cast<float>(190.0 - 40.0 * v / H);  // sky: smooth, featureless
        }
      }
    }
  }
  Rng rng = Rng::For(s_.seed, static_cast<std::uint64_t>(k), 0, RngPurpose::kInlierNoise);
  const double gain = 1.0 + o_.exposure_jitter * rng.Normal();
  for (cv::Mat& image : images) {
    if (o_.blur_sigma_px > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), o_.blur_sigma_px);
    for (int v = 0; v < H; ++v) {
      float* row = image.ptr<float>(v);
      for (int u = 0; u < W; ++u) row[u] = static_cast<float>(gain * row[u] + o_.sensor_noise * rng.Normal());
    }
  }
  images[0].convertTo(out.left, CV_8U);
  images[1].convertTo(out.right, CV_8U);
  return out;
}

}  // namespace noisevo::frontend
