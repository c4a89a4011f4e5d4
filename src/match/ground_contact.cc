#include "match/ground_contact.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "geometry/range_projection.h"

namespace mv {

Eigen::Vector3d GroundPlane::normal_in_model() const { return Eigen::Vector3d(-slope_x, 1.0, -slope_z).normalized(); }

namespace {

// Distance in the model's x-z plane from (x, z) to the footprint rectangle (0 inside).
double distance_outside_footprint(double x, double z, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const double dx = std::max({lo.x() - x, 0.0, x - hi.x()});
  const double dz = std::max({lo.z() - z, 0.0, z - hi.z()});
  return std::hypot(dx, dz);
}

double tukey_weight(double r, double c) {
  if (std::abs(r) >= c) return 0.0;
  const double t = 1.0 - (r / c) * (r / c);
  return t * t;
}

// One plane fit over the returns out to `annulus_m` beyond the footprint.
std::optional<GroundPlane> fit_ground(const Hypothesis& h, const MatchParams& p, const RangeImage& range,
                                      const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max,
                                      const GroundContactOptions& o, double annulus_m) {
  const Rig rig = h.rig_at(p);
  const Pinhole& k = rig.sensor(*h.range).pinhole();
  const Rigid3 model_from_sensor = (rig.sensor_from_world(*h.range) * h.world_from_model).inverse();
  // Ground candidates in the model frame (x, height above the lowest point, z) and
  // each one's height uncertainty: the first return may come from anywhere in the
  // footprint's vertical extent.
  struct Candidate {
    Eigen::Vector3d q;
    double sigma;
  };
  std::vector<Candidate> pts;
  for (int v = 0; v < range.height; ++v)
    for (int u = 0; u < range.width; ++u) {
      const float d = range.range_m[static_cast<std::size_t>(v) * range.width + u];
      if (!std::isfinite(d) || d <= 0) continue;
      const Eigen::Vector3d x = model_from_sensor * back_project_range(k, u, v, d);
      const double out = distance_outside_footprint(x.x(), x.z(), model_min, model_max);
      const double height = x.y() - model_min.y();
      if (out < std::max(o.clearance_m, o.clearance_px * d / k.su) || out > annulus_m || std::abs(height) > o.height_window_m) continue;
      pts.push_back({{x.x(), height, x.z()}, std::max(0.02, d / k.sv / std::sqrt(12.0))});
    }
  if (static_cast<int>(pts.size()) < o.min_points) return std::nullopt;
  // IRLS: height = a x + c z + d, weights Tukey / sigma^2, started level at the median height.
  std::vector<double> hs;
  for (const Candidate& c : pts) hs.push_back(c.q.y());
  std::nth_element(hs.begin(), hs.begin() + hs.size() / 2, hs.end());
  Eigen::Vector3d beta(0, 0, hs[hs.size() / 2]);
  Eigen::Matrix3d normal_matrix = Eigen::Matrix3d::Identity();
  int inliers = 0;
  double chi2 = 0, wsum = 0, wr2 = 0;
  for (int iter = 0; iter < 30; ++iter) {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    inliers = 0, chi2 = 0, wsum = 0, wr2 = 0;
    for (const Candidate& c : pts) {
      const Eigen::Vector3d a(c.q.x(), c.q.z(), 1.0);
      const double r = c.q.y() - a.dot(beta);
      const double t = tukey_weight(r / c.sigma, o.robust_cutoff_sigmas);
      if (t <= 0) continue;
      ++inliers;
      const double w = t / (c.sigma * c.sigma);
      ata += w * a * a.transpose();
      atb += w * a * c.q.y();
      chi2 += w * r * r, wsum += t, wr2 += t * r * r;
    }
    if (inliers < o.min_points) return std::nullopt;
    const Eigen::Vector3d next = ata.ldlt().solve(atb);
    if (!next.allFinite()) return std::nullopt;
    normal_matrix = ata;
    const bool converged = (next - beta).cwiseAbs().maxCoeff() < 1e-7;
    beta = next;
    if (converged) break;
  }
  // Covariance of (a, c, d), scaled up by the reduced chi-square when the heights
  // scatter more than their footprints explain (terrain that is not one plane).
  const double reduced_chi2 = inliers > 3 ? chi2 / (inliers - 3) : 1.0;
  const Eigen::Matrix3d cov = std::max(1.0, reduced_chi2) * normal_matrix.inverse();
  if (!cov.allFinite()) return std::nullopt;
  GroundPlane g;
  g.slope_x = beta(0), g.slope_z = beta(1), g.offset_m = beta(2);
  const Eigen::Vector3d sensor = model_from_sensor.translation;
  const Eigen::Vector2d centre(0.5 * (model_min.x() + model_max.x()), 0.5 * (model_min.z() + model_max.z()));
  Eigen::Vector2d t = Eigen::Vector2d(sensor.x(), sensor.z()) - centre;
  g.toward_sensor = t.norm() > 1e-9 ? Eigen::Vector2d(t / t.norm()) : Eigen::Vector2d(1, 0);
  const Eigen::Vector2d across(-g.toward_sensor.y(), g.toward_sensor.x());
  const Eigen::Matrix2d c2 = cov.topLeftCorner<2, 2>();
  constexpr double kDeg = 180.0 / std::numbers::pi;
  g.sigma_along_deg = std::sqrt(std::max(0.0, g.toward_sensor.dot(c2 * g.toward_sensor))) * kDeg;
  g.sigma_across_deg = std::sqrt(std::max(0.0, across.dot(c2 * across))) * kDeg;
  g.rms_m = std::sqrt(wr2 / std::max(wsum, 1e-12));
  g.points = inliers;
  g.annulus_along_m = g.annulus_across_m = annulus_m;
  return g;
}

}  // namespace

std::optional<GroundPlane> estimate_ground(const Hypothesis& h, const MatchParams& p, const RangeImage& range,
                                           const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max,
                                           const GroundContactOptions& o) {
  if (!h.range || range.width <= 0 || !h.rig.sensor(*h.range).is_pinhole()) return std::nullopt;
  std::optional<GroundPlane> along, across, widest;
  const double step = std::max(0.1, std::min(o.annulus_step_m, o.annulus_m));
  for (double a = step;; a = std::min(o.annulus_m, a + step)) {
    const std::optional<GroundPlane> g = fit_ground(h, p, range, model_min, model_max, o, a);
    if (g) {
      widest = g;
      if (!along && g->sigma_along_deg <= o.max_sigma_deg) along = g;
      if (!across && g->sigma_across_deg <= o.max_sigma_deg) across = g;
    }
    if ((along && across) || a >= o.annulus_m) break;
  }
  if (!widest) return std::nullopt;
  if (!along) along = widest;
  if (!across) across = widest;
  // The slope vector from each component's own fit: along t from `along`, across n from `across`.
  GroundPlane g = *widest;
  const Eigen::Vector2d t = g.toward_sensor, n(-t.y(), t.x());
  const Eigen::Vector2d sa(along->slope_x, along->slope_z), sc(across->slope_x, across->slope_z);
  const Eigen::Vector2d s = sa.dot(t) * t + sc.dot(n) * n;
  g.slope_x = s.x(), g.slope_z = s.y();
  g.sigma_along_deg = along->sigma_along_deg, g.annulus_along_m = along->annulus_along_m;
  g.sigma_across_deg = across->sigma_across_deg, g.annulus_across_m = across->annulus_across_m;
  g.offset_m = across->offset_m;
  return g;
}

MatchParams rest_on_ground(const Hypothesis& h, const MatchParams& p, const GroundPlane& ground,
                           const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max, double max_sigma_deg,
                           std::array<bool, 2>* changed) {
  // The target up in the model frame of p: the ground's slope in the measured
  // components, p's own (slope 0) in the others.
  const Eigen::Vector2d slope(ground.slope_x, ground.slope_z);
  const Eigen::Vector2d& t = ground.toward_sensor;
  const Eigen::Vector2d n(-t.y(), t.x());
  const bool along = ground.sigma_along_deg <= max_sigma_deg, across = ground.sigma_across_deg <= max_sigma_deg;
  if (changed) *changed = {along, across};
  const Eigen::Vector2d s = (along ? slope.dot(t) : 0.0) * t + (across ? slope.dot(n) : 0.0) * n;
  const Eigen::Vector3d up = Eigen::Vector3d(-s.x(), 1.0, -s.y()).normalized();
  const Rigid3 pm = h.platform_from_model(p);
  // The smallest rotation (in the model frame) taking the model's up to the target.
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitY(), up);
  const Eigen::Quaterniond r_new = pm.rotation * q;
  const Eigen::Quaterniond rel = h.platform_from_model0().rotation.conjugate() * r_new;
  const Eigen::Vector3d hpr = heading_pitch_roll_from_rotation(rel);
  MatchParams out = p;
  out[kDheading] = hpr(0), out[kDpitch] = hpr(1), out[kDroll] = hpr(2);
  // Keep the bottom centre where it is: t_new = x_b - R_new b.
  const Eigen::Vector3d b(0.5 * (model_min.x() + model_max.x()), model_min.y(), 0.5 * (model_min.z() + model_max.z()));
  const Eigen::Vector3d t_new = pm * b - (r_new * b);
  const Eigen::Vector3d dt = t_new - h.platform_from_model0().translation;
  out[kDx] = dt.x(), out[kDy] = dt.y(), out[kDz] = dt.z();
  return out;
}

}  // namespace mv
