#include "match/flir_from_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/range_projection.h"
#include "match/image_alignment.h"
#include "match/scene_window.h"

namespace mv {

namespace {

// Nearest and farthest LADAR depth (metres along the colour axis) over each pixel of
// `window`: every return back-projected into the colour camera and splatted over its
// pixel's footprint there. +inf / -inf where no return falls.
void depth_bounds(const RangeImage& range, const Pinhole& kl, const Pinhole& kc, const Rigid3& colour_from_ladar,
                  const cv::Rect& window, cv::Mat& zmin, cv::Mat& zmax) {
  zmin = cv::Mat(window.size(), CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  zmax = cv::Mat(window.size(), CV_32F, cv::Scalar(-std::numeric_limits<float>::infinity()));
  const int r = std::max(1, static_cast<int>(std::ceil(0.5 * std::max(kc.su / kl.su, kc.sv / kl.sv))));
  for (int v = 0; v < range.height; ++v)
    for (int u = 0; u < range.width; ++u) {
      const float d = range.range_m[static_cast<std::size_t>(v) * range.width + u];
      if (!std::isfinite(d) || d <= 0) continue;
      const Eigen::Vector3d x = colour_from_ladar * back_project_range(kl, u, v, d);
      const std::optional<Eigen::Vector2d> px = project(kc, x);
      if (!px) continue;
      const int cu = static_cast<int>(std::lround(px->x())) - window.x, cv_ = static_cast<int>(std::lround(px->y())) - window.y;
      if (cu < -r || cv_ < -r || cu >= window.width + r || cv_ >= window.height + r) continue;
      const float z = static_cast<float>(x.z());
      for (int b = std::max(0, cv_ - r); b <= std::min(window.height - 1, cv_ + r); ++b)
        for (int a = std::max(0, cu - r); a <= std::min(window.width - 1, cu + r); ++a) {
          float& lo = zmin.at<float>(b, a);
          float& hi = zmax.at<float>(b, a);
          lo = std::min(lo, z), hi = std::max(hi, z);
        }
    }
}

}  // namespace

std::vector<FlirScenePoint> flir_scene_points(const Hypothesis& h, const MatchParams& p, const MatchData& data,
                                              const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max,
                                              const FlirSceneOptions& o) {
  if (!h.color || !h.thermal || !h.range || !data.range || data.color.empty() || data.thermal.empty()) return {};
  const Rig rig = h.rig_at(p);
  const Pinhole &kc = rig.sensor(*h.color).pinhole(), &kl = rig.sensor(*h.range).pinhole();
  if (data.range->width != kl.width || data.range->height != kl.height || data.color.cols != kc.width || data.color.rows != kc.height)
    return {};
  const Rigid3 colour_from_world = rig.sensor_from_world(*h.color);
  const cv::Rect window = object_box_window(kc, colour_from_world * h.world_from_model, model_min, model_max, o.window_boxes);
  if (window.width < 8 || window.height < 8) return {};
  cv::Mat zmin, zmax;
  depth_bounds(*data.range, kl, kc, colour_from_world * rig.sensor_from_world(*h.range).inverse(), window, zmin, zmax);
  OpticalTermOptions go;
  go.gradient_upsample = 1;
  go.blur_px = o.blur_px;
  const GradientImage g = make_gradient_image(data.color(window).clone(), go);
  std::vector<FlirScenePoint> pts;
  for (const EdgeFeature& e : edge_features(g, o.feature_quantile, 0, cv::Rect(0, 0, window.width, window.height))) {
    const int a = static_cast<int>(std::lround(e.p.x())), b = static_cast<int>(std::lround(e.p.y()));
    if (a < 0 || b < 0 || a >= window.width || b >= window.height) continue;
    const float lo = zmin.at<float>(b, a), hi = zmax.at<float>(b, a);
    if (!std::isfinite(lo) || hi > lo * (1.0 + o.max_depth_spread)) continue;
    const Eigen::Vector2d xy = pixel_to_normalized(kc, e.p + Eigen::Vector2d(window.x, window.y));
    pts.push_back({static_cast<double>(lo) * Eigen::Vector3d(xy.x(), xy.y(), 1.0), e.n});
  }
  thin_evenly(pts, o.max_features);
  if (static_cast<int>(pts.size()) < std::max(1, o.min_features)) return {};
  return pts;
}

double flir_scene_error(const std::vector<FlirScenePoint>& pts, const GradientImage& g, const Pinhole& kf,
                        const Rigid3& flir_from_colour, double* standard_error) {
  return edge_points_error(pts, &FlirScenePoint::in_colour, g, kf, flir_from_colour, standard_error);
}

std::optional<FlirSceneEstimate> estimate_flir_offset_from_scene(const Hypothesis& h, const MatchParams& p, const MatchData& data,
                                                                 const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max,
                                                                 const Eigen::Vector2d& flir_limits_m, const FlirSceneOptions& o,
                                                                 double coarse_blur_px, double fine_blur_px) {
  const std::vector<FlirScenePoint> pts = flir_scene_points(h, p, data, model_min, model_max, o);
  if (pts.empty()) return std::nullopt;
  const Pinhole& kf = h.rig.sensor(*h.thermal).pinhole();
  OpticalTermOptions fo;
  fo.gradient_upsample = 1;
  fo.blur_px = coarse_blur_px;
  const GradientImage coarse = make_gradient_image(data.thermal, fo);
  fo.blur_px = fine_blur_px;
  const GradientImage fine = make_gradient_image(data.thermal, fo);
  const Rigid3 colour_from_world = h.rig_at(p).sensor_from_world(*h.color);
  const double z_object = (colour_from_world * (h.world_from_model * (0.5 * (model_min + model_max)))).z();
  const double px_x = z_object / kf.su, px_y = z_object / kf.sv;  // metres of offset per FLIR pixel at the object
  // E_scene at absolute offsets (flir_dx, flir_dy) = pixels (a, b) x (px_x, px_y).
  const auto error_at = [&](const GradientImage& g, const Eigen::Vector2d& ab, double* se = nullptr) {
    MatchParams q = p;
    q[kFlirDx] = ab.x() * px_x, q[kFlirDy] = ab.y() * px_y;
    const Rig r = h.rig_at(q);
    return flir_scene_error(pts, g, kf, r.sensor_from_world(*h.thermal) * r.sensor_from_world(*h.color).inverse(), se);
  };
  FlirSceneEstimate r;
  r.features = static_cast<int>(pts.size());
  const int nx = static_cast<int>(std::floor(flir_limits_m.x() / px_x)), ny = static_cast<int>(std::floor(flir_limits_m.y() / px_y));
  std::vector<double> grid;
  Eigen::Vector2d at(0, 0);
  double best = 2;
  for (int b = -ny; b <= ny; ++b)
    for (int a = -nx; a <= nx; ++a) {
      const double e = error_at(coarse, Eigen::Vector2d(a, b));
      grid.push_back(e);
      if (e < best) best = e, at = Eigen::Vector2d(a, b);
    }
  std::nth_element(grid.begin(), grid.begin() + static_cast<std::ptrdiff_t>(grid.size() / 2), grid.end());
  r.grid_median = grid[grid.size() / 2];
  double e = error_at(fine, at);
  for (double step = 0.5; step >= 0.05 - 1e-12;) {
    Eigen::Vector2d cand = at;
    double ce = e;
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(step, 0), Eigen::Vector2d(-step, 0), Eigen::Vector2d(0, step), Eigen::Vector2d(0, -step)}) {
      const Eigen::Vector2d q = at + d;
      if (std::abs(q.x()) > nx || std::abs(q.y()) > ny) continue;
      const double x = error_at(fine, q);
      if (x < ce) ce = x, cand = q;
    }
    if (ce < e - 1e-12)
      e = ce, at = cand;
    else
      step *= 0.5;
  }
  double se = 0;
  r.error = error_at(fine, at, &se);
  r.error_at_p = error_at(fine, Eigen::Vector2d(p[kFlirDx] / px_x, p[kFlirDy] / px_y));
  r.flir_dx = at.x() * px_x, r.flir_dy = at.y() * px_y;
  r.shift_px = Eigen::Vector2d((r.flir_dx - p[kFlirDx]) / px_x, (r.flir_dy - p[kFlirDy]) / px_y);
  const double hstep = 0.5;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d d = k == 0 ? Eigen::Vector2d(hstep, 0) : Eigen::Vector2d(0, hstep);
    const double c = (error_at(fine, at + d) + error_at(fine, at - d) - 2 * r.error) / (hstep * hstep);
    r.sigma_px(k) = c > 0 ? std::sqrt(2 * se / c) : std::numeric_limits<double>::infinity();
  }
  return r;
}

}  // namespace mv
