#include "geometry/range_projection.h"

#include <cmath>

namespace mv {

Eigen::Vector3d back_project_range(const Pinhole& k, double u, double v, double range) {
  const double alpha = (u - k.tu) / k.su;
  const double beta = (v - k.tv) / k.sv;
  const double gamma = range / std::sqrt(alpha * alpha + beta * beta + 1.0);
  return {alpha * gamma, beta * gamma, gamma};
}

std::array<Eigen::Vector3d, 4> range_pixel_corners(const Pinhole& k, double u, double v, double range) {
  return {back_project_range(k, u - 0.5, v - 0.5, range), back_project_range(k, u + 0.5, v - 0.5, range),
          back_project_range(k, u + 0.5, v + 0.5, range), back_project_range(k, u - 0.5, v + 0.5, range)};
}

}  // namespace mv
