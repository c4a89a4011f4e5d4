#include "sim/sun.h"

#include <algorithm>
#include <cmath>

namespace mv {

Sun sun_position(double hours, int day_of_year, double latitude_rad) {
  const double deg = M_PI / 180.0;
  const double decl = -23.44 * deg * std::cos(2 * M_PI * (day_of_year + 10) / 365.0);
  const double h = 15.0 * deg * (hours - 12.0);
  const double east = -std::cos(decl) * std::sin(h);
  const double north = std::cos(latitude_rad) * std::sin(decl) - std::sin(latitude_rad) * std::cos(decl) * std::cos(h);
  const double up = std::sin(latitude_rad) * std::sin(decl) + std::cos(latitude_rad) * std::cos(decl) * std::cos(h);
  Sun s;
  s.direction_in_site = Eigen::Vector3d(east, up, -north).normalized();
  s.elevation_rad = std::asin(std::clamp(s.direction_in_site.y(), -1.0, 1.0));
  s.azimuth_rad = std::atan2(east, north);
  if (s.azimuth_rad < 0) s.azimuth_rad += 2 * M_PI;
  return s;
}

}  // namespace mv
