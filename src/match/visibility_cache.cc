#include "match/visibility_cache.h"

#include <bit>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>
#include <numbers>

#include "geometry/error.h"

namespace mv {
namespace {

constexpr double kRadiusBin = 0.02;  // relative width of a radius bin

}  // namespace

ViewCell view_cell(const Eigen::Vector3d& centre_in_model, const Eigen::Vector3d& box_centre, double diagonal_m,
                   double focal_px, double cell_px) {
  if (!centre_in_model.allFinite() || !box_centre.allFinite() || !(diagonal_m > 0) || !(focal_px > 0) ||
      !(cell_px > 0) || !std::isfinite(diagonal_m * focal_px * cell_px))
    throw InputError("<match>", "view_cell", "centre finite; diagonal, focal length and cell size finite and positive");
  const Eigen::Vector3d v = centre_in_model - box_centre;
  const double radius = std::max(v.norm(), 1e-6);
  const double log_step = std::log1p(kRadiusBin);
  const double ir = std::floor(std::log(radius) / log_step);
  const double radius_q = std::exp((ir + 0.5) * log_step);
  // Whole numbers of bins over elevation's pi and azimuth's 2 pi, so that every bin's
  // middle lies inside the range (a fixed point of view_cell).
  const double pi = std::numbers::pi;
  const double wanted = std::min(cell_px * radius_q / (focal_px * diagonal_m), 0.1);
  const double delta = pi / std::ceil(pi / wanted);
  const double elevation = std::asin(std::clamp(v.y() / radius, -1.0, 1.0));
  const double azimuth = std::atan2(v.x(), v.z());
  const double ie = std::floor((elevation + pi / 2) / delta);
  const double elevation_q = (ie + 0.5) * delta - pi / 2;
  const double delta_az = 2 * pi / std::ceil(2 * pi * std::cos(elevation_q) / delta);
  const double ia = std::floor((azimuth + pi) / delta_az);
  const double azimuth_q = (ia + 0.5) * delta_az - pi;
  ViewCell cell;
  cell.index = {static_cast<std::int64_t>(ir), static_cast<std::int64_t>(ie), static_cast<std::int64_t>(ia)};
  cell.centre_in_model = box_centre + radius_q * Eigen::Vector3d(std::cos(elevation_q) * std::sin(azimuth_q),
                                                                 std::sin(elevation_q),
                                                                 std::cos(elevation_q) * std::cos(azimuth_q));
  return cell;
}

struct VisibilityCache::Store {
  using Key = std::array<std::int64_t, 5>;  // sensor, focal length's bits, then the cell's bins
  std::mutex mutex;
  std::map<Key, std::shared_ptr<const VisibleRuns>> cells;
  std::deque<Key> order;  // first in, first out
  std::size_t capacity;
};

VisibilityCache::VisibilityCache(const FeaturePredictor& predictor, const EdgePredictionOptions& edges,
                                 const Eigen::Vector3d& light_in_model, double cell_px, std::size_t capacity)
    : predictor_(&predictor), edges_(edges), light_in_model_(light_in_model.normalized()), cell_px_(cell_px),
      box_centre_(predictor.model().bbox_min() + 0.5 * predictor.model().size()),
      diagonal_m_(std::max(predictor.model().size().norm(), 1e-3)), store_(std::make_unique<Store>()) {
  if (!(cell_px > 0) || !std::isfinite(cell_px) || !light_in_model.allFinite() || capacity < 1)
    throw InputError("<match>", "visibility cache", "cell size finite and positive, light finite, capacity >= 1");
  store_->capacity = capacity;
}

VisibilityCache::~VisibilityCache() = default;

bool VisibilityCache::serves(const FeaturePredictor& predictor, const EdgePredictionOptions& edges,
                             const Eigen::Vector3d& light_in_model, double cell_px) const {
  return &predictor == predictor_ && edges == edges_ && light_in_model.normalized() == light_in_model_ &&
         cell_px == cell_px_;
}

std::shared_ptr<const VisibleRuns> VisibilityCache::runs(int sensor_key, const Eigen::Vector3d& centre_in_model,
                                                         double focal_px, PredictionWorkspace& workspace) const {
  const ViewCell cell = view_cell(centre_in_model, box_centre_, diagonal_m_, focal_px, cell_px_);
  const Store::Key key = {sensor_key, std::bit_cast<std::int64_t>(focal_px), cell.index[0], cell.index[1], cell.index[2]};
  Store& s = *store_;
  {
    const std::lock_guard<std::mutex> lock(s.mutex);
    const auto it = s.cells.find(key);
    if (it != s.cells.end()) {
      ++hits_;
      return it->second;
    }
  }
  ++misses_;
  auto made = std::make_shared<VisibleRuns>();
  predictor_->visible_runs(cell.centre_in_model, focal_px, light_in_model_, edges_, workspace, *made);
  const std::lock_guard<std::mutex> lock(s.mutex);
  const auto [it, inserted] = s.cells.emplace(key, std::move(made));
  if (inserted) {
    s.order.push_back(key);
    if (s.order.size() > s.capacity) {
      s.cells.erase(s.order.front());
      s.order.pop_front();
    }
  }
  return it->second;
}

}  // namespace mv
