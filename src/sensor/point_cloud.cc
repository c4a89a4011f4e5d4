#include "sensor/point_cloud.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>

#include "geometry/error.h"

namespace mv {

void PointCloud::check_fields(const std::string& name) const {
  const auto check = [&](std::size_t n, const char* field) {
    if (n != 0 && n != points.size())
      throw InputError(name, field, std::to_string(n) + " values for " + std::to_string(points.size()) + " points");
  };
  check(intensity.size(), "intensity");
  check(ring.size(), "ring");
  check(time_s.size(), "time");
}

namespace {

// ring value -> row: the rings ranked by mean elevation, highest first.
std::map<int, int> rows_of_rings(const PointCloud& cloud) {
  std::map<int, std::pair<double, std::size_t>> sum;  // ring -> (elevation sum, count)
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    const double flat = std::hypot(p.x(), p.y());
    if (!(flat > 0 || p.z() != 0)) continue;
    auto& [s, n] = sum[cloud.ring[i]];
    s += std::atan2(p.z(), flat);
    ++n;
  }
  std::vector<std::pair<double, int>> order;  // (mean elevation, ring)
  for (const auto& [ring, sn] : sum) order.push_back({sn.first / static_cast<double>(sn.second), ring});
  std::sort(order.begin(), order.end(), std::greater<>());
  std::map<int, int> out;
  for (std::size_t i = 0; i < order.size(); ++i) out[order[i].second] = static_cast<int>(i);
  return out;
}

}  // namespace

bool recover_rings_from_scan_order(PointCloud& cloud, int rings) {
  if (!cloud.ring.empty() || cloud.size() < static_cast<std::size_t>(rings) || rings < 1) return false;
  constexpr double kTurn = 2 * std::numbers::pi, kSlack = 2 * std::numbers::pi / 180;
  std::vector<int> ring(cloud.size());
  double unwrapped = 0, previous = std::atan2(cloud.points[0].y(), cloud.points[0].x());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double azimuth = std::atan2(cloud.points[i].y(), cloud.points[i].x());
    double step = azimuth - previous;
    if (step > std::numbers::pi) step -= kTurn;
    if (step < -std::numbers::pi) step += kTurn;
    unwrapped += i == 0 ? 0 : step;
    previous = azimuth;
    const double turns = std::floor((unwrapped + kSlack) / kTurn);
    if (!(turns >= 0 && turns < rings)) return false;
    ring[i] = static_cast<int>(turns);
  }
  if (ring.back() != rings - 1) return false;
  // Each ring's median elevation must fall from one to the next.
  std::vector<std::vector<float>> elevations(static_cast<std::size_t>(rings));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    elevations[static_cast<std::size_t>(ring[i])].push_back(std::atan2(p.z(), std::hypot(p.x(), p.y())));
  }
  float last = std::numeric_limits<float>::infinity();
  for (std::vector<float>& e : elevations) {
    if (e.empty()) return false;
    std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
    const float median = e[e.size() / 2];
    if (!(median < last)) return false;
    last = median;
  }
  cloud.ring = std::move(ring);
  return true;
}

SphericalRangeImage to_spherical_image(const PointCloud& cloud, const SpinningLidar& lidar, bool use_ring,
                                       SphericalProjectionReport* report) {
  lidar.validate();
  cloud.check_fields("<cloud>");
  SphericalRangeImage image;
  image.lidar = lidar;
  const std::size_t cells = static_cast<std::size_t>(lidar.rows()) * lidar.cols();
  image.range_m.assign(cells, 0.0f);
  image.point.assign(cells, -1);
  SphericalProjectionReport local;
  SphericalProjectionReport& r = report ? *report : local;
  r = {};
  const bool by_ring = use_ring && !cloud.ring.empty();
  const std::map<int, int> ring_rows = by_ring ? rows_of_rings(cloud) : std::map<int, int>{};
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    std::optional<SpinningLidar::Cell> cell;
    if (by_ring) {  // the row from the ring, whatever the elevation
      const std::optional<int> col = lidar.col_of_azimuth(std::atan2(p.y(), p.x()));
      const int row = ring_rows.count(cloud.ring[i]) ? ring_rows.at(cloud.ring[i]) : -1;
      if (col && row < lidar.rows() && row >= 0 && p.norm() > 0) cell = SpinningLidar::Cell{row, *col, p.norm()};
    } else {
      cell = lidar.cell_of(p);
    }
    if (!cell || cell->range_m > lidar.max_range_m) {
      ++r.outside;
      continue;
    }
    const std::size_t k = static_cast<std::size_t>(cell->row) * lidar.cols() + cell->col;
    const auto range = static_cast<float>(cell->range_m);
    if (image.point[k] >= 0) {
      ++r.occluded;
      if (!(range < image.range_m[k])) continue;
    } else {
      ++r.placed;
    }
    image.range_m[k] = range;
    image.point[k] = static_cast<std::int32_t>(i);
  }
  return image;
}

PointCloud from_spherical_image(const SphericalRangeImage& image, const PointCloud* source) {
  PointCloud out;
  const SpinningLidar& l = image.lidar;
  const bool intensity = source && !source->intensity.empty();
  for (int row = 0; row < l.rows(); ++row)
    for (int col = 0; col < l.cols(); ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * l.cols() + col;
      if (!(image.range_m[k] > 0)) continue;
      out.points.push_back((image.range_m[k] * l.ray(row, col)).cast<float>());
      if (intensity) {
        const std::int32_t p = image.point[k];
        out.intensity.push_back(p >= 0 && static_cast<std::size_t>(p) < source->intensity.size()
                                    ? source->intensity[static_cast<std::size_t>(p)]
                                    : 0.0f);
      }
    }
  return out;
}

}  // namespace mv
