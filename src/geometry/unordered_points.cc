#include "geometry/unordered_points.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "geometry/error.h"

namespace mv {

void UnorderedPoints::validate() const {
  constexpr double kDeg = std::numbers::pi / 180;
  if (!(resolution_rad >= 0.005 * kDeg && resolution_rad <= 10 * kDeg))
    throw InputError("<points>", "resolution_deg", "must be within [0.005, 10] degrees, got " + std::to_string(resolution_rad / kDeg));
  if (!(max_range_m > 0 && max_range_m <= 1e5))
    throw InputError("<points>", "max_range_m", "must be within (0, 100000] metres, got " + std::to_string(max_range_m));
}

int UnorderedPoints::cols() const { return static_cast<int>(std::ceil(2 * std::numbers::pi / resolution_rad - 1e-9)); }
int UnorderedPoints::rows() const { return static_cast<int>(std::ceil(std::numbers::pi / resolution_rad - 1e-9)) + 1; }

std::optional<Eigen::Vector2d> UnorderedPoints::project(const Eigen::Vector3d& p) const {
  const double range = p.norm();
  if (!std::isfinite(range) || range < 1e-9 || range > max_range_m) return std::nullopt;
  const double azimuth = std::atan2(p.y(), p.x()), elevation = std::asin(std::clamp(p.z() / range, -1.0, 1.0));
  const double u = (std::numbers::pi - azimuth) / resolution_rad;  // [0, 2 pi / res]
  return Eigen::Vector2d(u, (std::numbers::pi / 2 - elevation) / resolution_rad);
}

Eigen::Vector3d UnorderedPoints::ray(const Eigen::Vector2d& pixel) const {
  const double azimuth = std::numbers::pi - pixel.x() * resolution_rad;
  const double elevation = std::numbers::pi / 2 - pixel.y() * resolution_rad;
  return Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
}

SpinningLidar spherical_grid(const UnorderedPoints& u) {
  std::vector<double> beams(static_cast<std::size_t>(u.rows()));
  // Row 0 looks straight up and the last row may look straight down: a beam table
  // stays within (-90, 90) degrees, so the poles move in by a nanoradian.
  constexpr double kPole = std::numbers::pi / 2 - 1e-9;
  for (int r = 0; r < u.rows(); ++r)
    beams[static_cast<std::size_t>(r)] = std::clamp(std::numbers::pi / 2 - r * u.resolution_rad, -kPole, kPole);
  SpinningLidar l = SpinningLidar::full_turn(std::move(beams), u.cols(), u.max_range_m);
  l.azimuth_step_rad = u.resolution_rad;  // the last column may run past the turn by a fraction
  return l;
}

}  // namespace mv
