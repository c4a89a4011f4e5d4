#include "match/ladar_from_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/range_projection.h"
#include "match/image_alignment.h"
#include "match/scene_window.h"

namespace mv {

std::vector<LadarScenePoint> ladar_scene_points(const Hypothesis& h, const MatchParams& p, const MatchData& data,
                                                const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max,
                                                const LadarSceneOptions& o, int footprint_samples) {
  if (!h.color || !h.range || !data.range || data.color.empty()) return {};
  const Rig rig = h.rig_at(p);
  const Pinhole &kc = rig.sensor(*h.color).pinhole(), &kl = rig.sensor(*h.range).pinhole();
  const RangeImage& range = *data.range;
  if (range.width != kl.width || range.height != kl.height || data.color.cols != kc.width || data.color.rows != kc.height) return {};
  const Rigid3 ladar_from_world = rig.sensor_from_world(*h.range);
  const cv::Rect window = object_box_window(kl, ladar_from_world * h.world_from_model, model_min, model_max, o.window_boxes);
  if (window.width < 2 || window.height < 2) return {};
  const Rigid3 colour_from_ladar = rig.sensor_from_world(*h.color) * ladar_from_world.inverse();
  const auto at = [&](int u, int v) {
    if (u < 0 || v < 0 || u >= range.width || v >= range.height) return std::numeric_limits<double>::quiet_NaN();
    const float d = range.range_m[static_cast<std::size_t>(v) * range.width + u];
    return std::isfinite(d) && d > 0 ? static_cast<double>(d) : std::numeric_limits<double>::quiet_NaN();
  };
  // Where the edge lies on average from N's centre toward F, pixels (the header's 1/(2n)).
  const double edge_at = 0.5 / std::max(1, footprint_samples);
  std::vector<LadarScenePoint> pts;
  for (int v = window.y; v < window.y + window.height; ++v)
    for (int u = window.x; u < window.x + window.width; ++u)
      for (const auto& [du, dv] : {std::pair{1, 0}, std::pair{0, 1}}) {
        if (u + du >= window.x + window.width || v + dv >= window.y + window.height) continue;
        const double ra = at(u, v), rb = at(u + du, v + dv);
        if (!std::isfinite(ra) || !std::isfinite(rb)) continue;
        // N the nearer of the pair, F the farther; s = +1 when F is (u + du, v + dv).
        const bool a_near = ra < rb;
        const int nu = a_near ? u : u + du, nv = a_near ? v : v + dv, s = a_near ? 1 : -1;
        const double rn = std::min(ra, rb), jump = std::abs(rb - ra);
        const double behind = at(nu - s * du, nv - s * dv);  // N's neighbour on its other side
        if (!std::isfinite(behind)) continue;
        if (jump < o.min_jump_m || jump < o.min_jump_fraction * rn || jump < o.jump_ratio * std::abs(rn - behind)) continue;
        const double eu = nu + s * du * edge_at, ev = nv + s * dv * edge_at;
        const Eigen::Vector3d x = back_project_range(kl, eu, ev, rn);
        const std::optional<Eigen::Vector2d> c0 = project(kc, colour_from_ladar * x);
        const std::optional<Eigen::Vector2d> c1 = project(kc, colour_from_ladar * back_project_range(kl, eu + s * du * 0.5, ev + s * dv * 0.5, rn));
        if (!c0 || !c1 || (*c1 - *c0).norm() < 1e-9) continue;
        pts.push_back({x, (*c1 - *c0).normalized()});
      }
  thin_evenly(pts, o.max_features);
  if (static_cast<int>(pts.size()) < std::max(1, o.min_features)) return {};
  return pts;
}

double ladar_scene_error(const std::vector<LadarScenePoint>& pts, const GradientImage& g, const Pinhole& kc,
                         const Rigid3& colour_from_ladar, double* standard_error) {
  return edge_points_error(pts, &LadarScenePoint::in_ladar, g, kc, colour_from_ladar, standard_error);
}

}  // namespace mv
