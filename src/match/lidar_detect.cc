// match/lidar_detect.cc — see lidar_detect.h.
#include "match/lidar_detect.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <unordered_map>

#include "geometry/error.h"

namespace mv {

namespace {

using CellKey = std::int64_t;

CellKey key_of(int i, int k) { return (static_cast<std::int64_t>(i) << 32) ^ static_cast<std::uint32_t>(k); }

struct Cell {
  int i = 0, k = 0;
};

Cell cell_of(double x, double z, double size) {
  return {static_cast<int>(std::floor(x / size)), static_cast<int>(std::floor(z / size))};
}

// The ground's height per ground cell (lidar_detect.h, step 1).
class Ground {
 public:
  Ground(const std::vector<Eigen::Vector3f>& cloud, const std::vector<std::uint8_t>& used, double cell, double quantile)
      : cell_(cell), quantile_(quantile) {
    for (std::size_t n = 0; n < cloud.size(); ++n) {
      if (!used[n]) continue;
      const Cell c = cell_of(cloud[n].x(), cloud[n].z(), cell_);
      auto [it, fresh] = lowest_.try_emplace(key_of(c.i, c.k), cloud[n].y());
      if (!fresh) it->second = std::min(it->second, cloud[n].y());
    }
  }
  // The quantile_ of the lowest returns over the 5 x 5 cells around (x, z); NaN when none has returns.
  double height(double x, double z) const {
    const Cell c = cell_of(x, z, cell_);
    const auto cached = median_.find(key_of(c.i, c.k));
    if (cached != median_.end()) return cached->second;
    std::vector<float> v;
    for (int di = -2; di <= 2; ++di)
      for (int dk = -2; dk <= 2; ++dk)
        if (const auto it = lowest_.find(key_of(c.i + di, c.k + dk)); it != lowest_.end()) v.push_back(it->second);
    double h = std::nan("");
    if (!v.empty()) {
      const std::size_t at = static_cast<std::size_t>(quantile_ * static_cast<double>(v.size() - 1) + 0.5);
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(at), v.end());
      h = v[at];
    }
    median_.emplace(key_of(c.i, c.k), h);
    return h;
  }

 private:
  double cell_, quantile_;
  std::unordered_map<CellKey, float> lowest_;
  mutable std::unordered_map<CellKey, double> median_;
};

// A cluster's footprint: the smallest-area rectangle around its returns (axis
// directions tried every 0.5 deg), its centre and extents (lidar_detect.h, steps 3-4).
// Not the principal axis: a lidar sees a vehicle's one or two near sides, an L whose
// principal axis runs 10-30 deg off the vehicle's.
LidarDetection describe(const std::vector<Eigen::Vector2d>& xz, double top, double ground_y) {
  constexpr double kPi = std::numbers::pi;
  double best_area = 1e300;
  LidarDetection d;
  for (int step = 0; step < 180; ++step) {
    const double t = step * 0.5 * kPi / 180;
    const Eigen::Vector2d axis(std::cos(t), std::sin(t)), across(-axis.y(), axis.x());
    double lo_a = 1e300, hi_a = -1e300, lo_c = 1e300, hi_c = -1e300;
    for (const auto& p : xz) {
      const double a = p.dot(axis), c = p.dot(across);
      lo_a = std::min(lo_a, a), hi_a = std::max(hi_a, a), lo_c = std::min(lo_c, c), hi_c = std::max(hi_c, c);
    }
    const double area = (hi_a - lo_a) * (hi_c - lo_c);
    if (area >= best_area) continue;
    best_area = area;
    const bool long_axis = hi_a - lo_a >= hi_c - lo_c;
    const Eigen::Vector2d centre = axis * (0.5 * (lo_a + hi_a)) + across * (0.5 * (lo_c + hi_c));
    const Eigen::Vector2d along = long_axis ? axis : across;
    d.centre = Eigen::Vector3d(centre.x(), ground_y, centre.y());
    d.length_m = std::max(hi_a - lo_a, hi_c - lo_c), d.width_m = std::min(hi_a - lo_a, hi_c - lo_c);
    // The nose along +x is heading 0, along -z pi/2 (a turn about +y).
    d.heading_rad = std::fmod(std::atan2(-along.y(), along.x()) + 2 * kPi, kPi);
  }
  d.height_m = top;
  d.ground_y = ground_y;
  d.heading_hypotheses = {d.heading_rad, d.heading_rad + kPi};
  // Across too when the footprint is nearly square, or shorter than most vehicles (a
  // front or back seen with little side: its long side is the vehicle's width).
  if (d.width_m > 0.6 * d.length_m || d.length_m < 3.5) d.heading_hypotheses.insert(d.heading_hypotheses.end(), {d.heading_rad + kPi / 2, d.heading_rad + 1.5 * kPi});
  d.points = static_cast<int>(xz.size());
  return d;
}

// The extent of `points` along the principal axis of `all` (metres).
double footprint_length(const std::vector<Eigen::Vector2d>& points, const std::vector<Eigen::Vector2d>& all) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : all) mean += p;
  mean /= static_cast<double>(all.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : all) cov += (p - mean) * (p - mean).transpose();
  const Eigen::Vector2d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors().col(1);
  double lo = 1e300, hi = -1e300;
  for (const auto& p : points) lo = std::min(lo, p.dot(axis)), hi = std::max(hi, p.dot(axis));
  return hi - lo;
}

}  // namespace

void LidarDetectOptions::validate() const {
  auto bad = [](const std::string& key, const std::string& why) { throw InputError("<lidar detect>", key, why); };
  if (!(ground_cell_m >= 0.5 && ground_cell_m <= 10)) bad("ground_cell_m", "must be in [0.5, 10] metres");
  if (!(ground_quantile >= 0 && ground_quantile <= 1)) bad("ground_quantile", "must be in [0, 1]");
  if (!(cell_m >= 0.05 && cell_m <= 2)) bad("cell_m", "must be in [0.05, 2] metres");
  if (!(min_height_m >= 0 && min_height_m < max_height_m && max_height_m <= 10)) bad("min_height_m", "needs 0 <= min < max <= 10 metres");
  if (!(max_top_m >= max_height_m && max_top_m <= 20)) bad("max_top_m", "must be in [max_height_m, 20] metres");
  if (!(min_length_m > 0 && min_length_m <= max_length_m && max_length_m <= 50)) bad("min_length_m", "needs 0 < min <= max <= 50 metres");
  if (!(min_width_m > 0 && min_width_m <= max_width_m && max_width_m <= 20)) bad("min_width_m", "needs 0 < min <= max <= 20 metres");
  if (!(min_top_m >= 0 && min_top_m <= max_top_m)) bad("min_top_m", "must be in [0, max_top_m] metres");
  if (!(low_band_m > min_height_m && low_band_m <= max_height_m)) bad("low_band_m", "must be in (min_height_m, max_height_m]");
  if (!(min_low_fraction >= 0 && min_low_fraction <= 1)) bad("min_low_fraction", "must be in [0, 1]");
  if (min_points < 1 || min_points > 1000000) bad("min_points", "must be in [1, 1000000]");
  if (!(max_range_m > 0 && max_range_m <= 1000)) bad("max_range_m", "must be in (0, 1000] metres");
  if (!(angular_spacing_rad >= 0 && angular_spacing_rad <= 0.05)) bad("angular_spacing_rad", "must be in [0, 0.05] radians");
}

std::vector<LidarDetection> detect_vehicles_in_lidar(const std::vector<Eigen::Vector3f>& cloud, const Eigen::Vector3d& lidar,
                                                     const LidarDetectOptions& o, std::vector<LidarRejection>* rejected) {
  o.validate();
  std::vector<std::uint8_t> used(cloud.size(), 0);
  for (std::size_t n = 0; n < cloud.size(); ++n) {
    const Eigen::Vector3f& p = cloud[n];
    used[n] = p.allFinite() && std::hypot(p.x() - lidar.x(), p.z() - lidar.z()) <= o.max_range_m;
  }
  const Ground ground(cloud, used, o.ground_cell_m, o.ground_quantile);
  // Marked cells and, per cell, its returns (every height: the top test needs them).
  std::unordered_map<CellKey, std::vector<std::size_t>> returns;
  std::unordered_map<CellKey, Cell> marked;
  for (std::size_t n = 0; n < cloud.size(); ++n) {
    if (!used[n]) continue;
    const double g = ground.height(cloud[n].x(), cloud[n].z());
    const double above = cloud[n].y() - g;
    if (!(above >= o.min_height_m)) continue;
    const Cell c = cell_of(cloud[n].x(), cloud[n].z(), o.cell_m);
    returns[key_of(c.i, c.k)].push_back(n);
    if (above <= o.max_height_m) marked.emplace(key_of(c.i, c.k), c);
  }
  std::vector<LidarDetection> out;
  std::unordered_map<CellKey, bool> visited;
  for (const auto& [start_key, start] : marked) {
    if (visited.count(start_key)) continue;
    // 8-connected flood fill over the marked cells.
    std::vector<Cell> stack{start}, cluster;
    visited[start_key] = true;
    while (!stack.empty()) {
      const Cell c = stack.back();
      stack.pop_back();
      cluster.push_back(c);
      // How far apart the sensor's returns lie here, in cells.
      const double range = std::hypot((c.i + 0.5) * o.cell_m - lidar.x(), (c.k + 0.5) * o.cell_m - lidar.z());
      const int reach = std::clamp(static_cast<int>(std::ceil(1.5 * range * o.angular_spacing_rad / o.cell_m)), 1, 8);
      for (int di = -reach; di <= reach; ++di)
        for (int dk = -reach; dk <= reach; ++dk) {
          const CellKey k = key_of(c.i + di, c.k + dk);
          if (!marked.count(k) || visited.count(k)) continue;
          visited[k] = true;
          stack.push_back({c.i + di, c.k + dk});
        }
    }
    std::vector<Eigen::Vector2d> xz, low;
    double top = 0, ground_sum = 0;
    for (const Cell& c : cluster)
      for (const std::size_t n : returns.at(key_of(c.i, c.k))) {
        const double g = ground.height(cloud[n].x(), cloud[n].z()), above = cloud[n].y() - g;
        top = std::max(top, above);
        if (above > o.max_height_m) continue;
        xz.emplace_back(cloud[n].x(), cloud[n].z()), ground_sum += g;
        if (above <= o.low_band_m) low.push_back(xz.back());
      }
    if (xz.empty()) continue;
    const LidarDetection d = describe(xz, top, ground_sum / static_cast<double>(xz.size()));
    const auto reject = [&](const char* why) {
      if (rejected && xz.size() >= 5) rejected->push_back({d, why});
    };
    if (static_cast<int>(xz.size()) < o.min_points) {
      reject("points");
      continue;
    }
    if (top > o.max_top_m || top < o.min_top_m) {
      reject("top");
      continue;
    }
    if (d.length_m < o.min_length_m || d.length_m > o.max_length_m || d.width_m < o.min_width_m || d.width_m > o.max_width_m) {
      reject("footprint");
      continue;
    }
    // A vehicle's side reaches down to the ground along its length; a tree's low returns
    // are its trunk's.
    if (low.size() < 2 || footprint_length(low, xz) < o.min_low_fraction * d.length_m) {
      reject("low band");
      continue;
    }
    out.push_back(d);
  }
  const auto range = [&](const LidarDetection& d) { return std::hypot(d.centre.x() - lidar.x(), d.centre.z() - lidar.z()); };
  std::sort(out.begin(), out.end(), [&](const LidarDetection& a, const LidarDetection& b) { return range(a) < range(b); });
  return out;
}

}  // namespace mv
