#include "match/lidar_fit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <limits>
#include <memory>
#include <optional>
#include <unordered_map>

#include "geometry/error.h"
#include "predict/features.h"
#include "raycast/ray_scene.h"

namespace mv {

void LidarFitOptions::validate() const {
  const auto bad = [](const char* key, const std::string& what) { throw InputError("<lidar fit>", key, what); };
  if (!(tau_m > 0 && tau_m < 10)) bad("tau_m", "must be in (0, 10) metres");
  if (!(occluded_cost >= 0 && occluded_cost <= 1)) bad("occluded_cost", "must be in [0, 1]");
  if (!(unexplained_cost >= 0 && unexplained_cost <= 1)) bad("unexplained_cost", "must be in [0, 1]");
  if (!(region_margin_m >= 0 && region_margin_m < 50)) bad("region_margin_m", "must be in [0, 50) metres");
  if (!(ground_clearance_m >= 0 && ground_clearance_m < 10)) bad("ground_clearance_m", "must be in [0, 10) metres");
  if (!(camera_weight >= 0 && camera_weight <= 100)) bad("camera_weight", "must be in [0, 100]");
  for (int i = 0; i < 6; ++i)
    if (!(floor_steps[i] > 0 && initial_steps[i] >= floor_steps[i] && initial_steps[i] < 100))
      bad("initial_steps", "each step must be positive, at least its floor and below 100");
  if (max_evaluations < 1 || max_evaluations > 10'000'000) bad("max_evaluations", "must be 1 to 10000000");
  for (double h : heading_restarts)
    if (!std::isfinite(h)) bad("heading_restarts", "must be finite");
  for (double t : tau_schedule_m)
    if (!(t > 0 && t < 10)) bad("tau_schedule_m", "each tau must be in (0, 10) metres");
  for (double h : rival_headings)
    if (!std::isfinite(h)) bad("rival_headings", "must be finite");
  for (double p : probe_steps)
    if (!(p > 0 && p < 10)) bad("probe_steps", "each probe step must be in (0, 10)");
  if (min_points < 0) bad("min_points", "must be >= 0");
  if (!(max_error > 0 && max_error <= 1)) bad("max_error", "must be in (0, 1]");
  if (!(max_centre_sigma_m > 0)) bad("max_centre_sigma_m", "must be positive");
  if (!(free_space_margin_m > 0 && free_space_margin_m <= 5)) bad("free_space_margin_m", "must be in (0, 5] m");
  if (!(max_heading_sigma_deg > 0)) bad("max_heading_sigma_deg", "must be positive");
}

namespace {

// Samples of the model's surface (model frame) in grids of cells, for the distance from
// a point to the surface (to the nearest sample; kFar when none within). Grids of cells
// 0.125, 0.25 and 0.5 m, for speed with the same answer: a point's nearest sample
// within a grid's cell size lies in the 27 cells around it, so a point near the surface
// searches a few samples of the finest grid, and only one farther than 0.25 m the
// hundred a coarse cell holds (an APC's fit to 3,358 points, with its confidence: 8.3 s
// with the 0.5 m grid alone, 1.8 s with the three, the same result to the last digit).
// Each grid is dense over the samples' bounding box (cells in one array, their samples
// contiguous): a cell is an index, not a hash lookup (docs/lidar-fit.md, "Speed").
class SurfaceSamples {
 public:
  static constexpr double kSpacing = 0.05, kFar = 0.5, kMaxCells = 4e6;
  explicit SurfaceSamples(const Model& m) {
    std::vector<Eigen::Vector3f> samples;
    for (const Face& f : m.faces)
      for (const auto& t : f.triangles) {
        const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
        const double area = 0.5 * (b - a).cross(c - a).norm();
        const int n = std::clamp(static_cast<int>(std::ceil(std::sqrt(2 * area) / kSpacing)), 1, 400);
        for (int i = 0; i <= n; ++i)
          for (int j = 0; i + j <= n; ++j)
            samples.push_back((a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n)).cast<float>());
      }
    // A grid of any cell size gives the same answer within its cell (its 27 cells hold
    // every sample that near), so a model too large for kMaxCells fine cells gets coarser
    // ones: memory stays bounded (4 bytes a cell) whatever the model.
    Eigen::Vector3f lo = Eigen::Vector3f::Zero(), hi = Eigen::Vector3f::Zero();
    if (!samples.empty()) lo = hi = samples.front();
    for (const Eigen::Vector3f& q : samples) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    const Eigen::Vector3d extent = (hi - lo).cast<double>();
    const auto cell_for = [&](double cell) {
      const double n = ((extent / cell).array() + 2).prod();  // cells over the box, at most
      return n > kMaxCells ? cell * std::cbrt(n / kMaxCells) : cell;
    };
    grids_ = {Grid(std::min(cell_for(0.125), kFar), samples), Grid(std::min(cell_for(0.25), kFar), samples),
              Grid(cell_for(kFar), samples)};
  }
  double distance(const Eigen::Vector3d& p) const {
    for (const Grid& g : grids_) {
      const double r = std::min(g.cell(), kFar), cap = r * r, d2 = g.nearest_squared(p, cap);
      if (d2 < cap || &g == &grids_.back()) return std::sqrt(d2);
    }
    return kFar;
  }

 private:
  class Grid {
   public:
    Grid() = default;
    Grid(double cell, const std::vector<Eigen::Vector3f>& samples) : cell_(cell) {
      if (samples.empty()) return;
      Eigen::Vector3i lo = cell_of(samples.front().cast<double>()), hi = lo;
      for (const Eigen::Vector3f& p : samples) {
        const Eigen::Vector3i c = cell_of(p.cast<double>());
        lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
      }
      lo_ = lo;
      dims_ = hi - lo + Eigen::Vector3i::Ones();
      // Counting sort of the samples by cell: start_[i] .. start_[i + 1] are cell i's.
      start_.assign(static_cast<std::size_t>(dims_.prod()) + 1, 0);
      std::vector<std::uint32_t> index(samples.size());
      for (std::size_t k = 0; k < samples.size(); ++k) ++start_[(index[k] = linear(cell_of(samples[k].cast<double>()))) + 1];
      for (std::size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
      samples_.resize(samples.size());
      std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
      for (std::size_t k = 0; k < samples.size(); ++k) samples_[fill[index[k]]++] = samples[k];
    }
    double cell() const { return cell_; }
    // The squared distance to the nearest sample in the 27 cells around p, at most `cap`.
    double nearest_squared(const Eigen::Vector3d& p, double cap) const {
      const Eigen::Vector3i c = cell_of(p) - lo_;
      double best = cap;
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = c.x() + dx;
        if (x < 0 || x >= dims_.x()) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int y = c.y() + dy;
          if (y < 0 || y >= dims_.y()) continue;
          for (int dz = -1; dz <= 1; ++dz) {
            const int z = c.z() + dz;
            if (z < 0 || z >= dims_.z()) continue;
            const std::size_t i = (static_cast<std::size_t>(x) * dims_.y() + y) * dims_.z() + z;
            for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k) best = std::min(best, (samples_[k].cast<double>() - p).squaredNorm());
          }
        }
      }
      return best;
    }

   private:
    Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
      // Clamped far outside any model (a cell index beyond 2^30 is no cell of the grid).
      return (p / cell_).array().floor().max(-1e9).min(1e9).cast<int>();
    }
    std::uint32_t linear(const Eigen::Vector3i& c) const {
      const Eigen::Vector3i d = c - lo_;
      return static_cast<std::uint32_t>((static_cast<std::size_t>(d.x()) * dims_.y() + d.y()) * dims_.z() + d.z());
    }
    double cell_ = 1;
    Eigen::Vector3i lo_ = Eigen::Vector3i::Zero(), dims_ = Eigen::Vector3i::Zero();
    std::vector<std::uint32_t> start_;
    std::vector<Eigen::Vector3f> samples_;
  };
  std::array<Grid, 3> grids_;  // finest first; the last one's cell is kFar
};

}  // namespace

// The model's ray scene and surface samples in its own frame, built once per model;
// points and rays are brought into it.
struct LidarFitModel::ModelRays {
  const Model& model;
  RayScene scene;
  SurfaceSamples surface;
  explicit ModelRays(const Model& m) : model(m), scene({mesh_from_model(m, Rigid3(), 0)}), surface(m) {}

  // The rays from the lidar through `points` (world frame), cast at the model at
  // `world_from_model`: each point in the model frame, its range, and where its ray
  // meets the model.
  struct Cast {
    std::vector<Eigen::Vector3d> in_model;
    std::vector<double> range;
    std::vector<std::optional<Hit>> hits;
  };
  Cast cast(const Rigid3& world_from_model, const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& lidar) const {
    const Rigid3 model_from_world = world_from_model.inverse();
    const Eigen::Vector3d origin = model_from_world * lidar;
    Cast c;
    c.in_model.resize(points.size());
    c.range.resize(points.size());
    std::vector<Ray> rays(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      c.in_model[i] = model_from_world * points[i];
      c.range[i] = (c.in_model[i] - origin).norm();
      rays[i].origin = origin;
      rays[i].direction = (c.in_model[i] - origin).normalized();
    }
    c.hits = scene.intersect(rays);
    return c;
  }

  double error(const Rigid3& world_from_model, const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& lidar,
               const LidarFitOptions& o, int* counted) const {
    const Cast rays = cast(world_from_model, points, lidar);
    const auto& hits = rays.hits;
    const double tau2 = o.tau_m * o.tau_m;
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double s = surface.distance(rays.in_model[i]);
      const double c = s * s / (s * s + tau2);
      if (!hits[i]) {
        sum += std::min(c, o.unexplained_cost);
        continue;
      }
      const bool in_front = rays.range[i] < hits[i]->t;
      sum += in_front ? std::min(c, o.occluded_cost) : c;
      ++n;
    }
    if (counted) *counted = n;
    return points.empty() ? 1.0 : sum / static_cast<double>(points.size());
  }
};


namespace {

Rigid3 moved(const Rigid3& start, const std::array<double, 6>& p) {
  const Eigen::Quaterniond turn = Eigen::AngleAxisd(p[3], Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(p[4], Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(p[5], Eigen::Vector3d::UnitX());
  return Rigid3(turn * start.rotation, start.translation + Eigen::Vector3d(p[0], p[1], p[2]));
}

}  // namespace

std::vector<Eigen::Vector3d> lidar_region(const Model& model, const Rigid3& start, const std::vector<Eigen::Vector3f>& cloud,
                                          const LidarFitOptions& o) {
  const Rigid3 model_from_world = start.inverse();
  const Eigen::Vector3d lo = model.bbox_min(), hi = model.bbox_max();
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3f& p : cloud) {
    const Eigen::Vector3d w = p.cast<double>(), m = model_from_world * w;
    if (m.x() < lo.x() - o.region_margin_m || m.x() > hi.x() + o.region_margin_m) continue;
    if (m.z() < lo.z() - o.region_margin_m || m.z() > hi.z() + o.region_margin_m) continue;
    if (m.y() < lo.y() + o.ground_clearance_m || m.y() > hi.y() + o.region_margin_m) continue;
    out.push_back(w);
  }
  return out;
}

double camera_silhouette_term(const FeaturePredictor& predictor, const FitCamera& c, const Rigid3& world_from_model) {
  const PredictedEdges edges = predictor.predict_edges(c.camera, c.camera_from_world, world_from_model);
  double sum = 0;
  int n = 0;
  for (const PredictedEdge& e : edges.edges) {
    if (e.kind != EdgeKind::silhouette) continue;
    const Eigen::Vector2d d = e.b_pixel - e.a_pixel;
    const double len = d.norm();
    if (!(len > 1e-6)) continue;
    const Eigen::Vector2d normal(-d.y() / len, d.x() / len);
    const int samples = std::max(1, static_cast<int>(len / 2));
    for (int k = 0; k < samples; ++k) {
      const Eigen::Vector2d p = e.a_pixel + d * ((k + 0.5) / samples);
      if (!c.camera.contains(p)) continue;
      sum += std::tanh(std::abs(sample_gradient(c.gradient, p).dot(normal)) / c.gradient.saturation);
      ++n;
    }
  }
  return n ? 1 - sum / n : std::numeric_limits<double>::quiet_NaN();
}

LidarFitModel::LidarFitModel(const Model& model) : rays_(std::make_unique<ModelRays>(model)) {}
LidarFitModel::~LidarFitModel() = default;
const Model& LidarFitModel::model() const { return rays_->model; }
double LidarFitModel::error(const Rigid3& world_from_model, const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& lidar,
                            const LidarFitOptions& options, int* counted) const {
  return rays_->error(world_from_model, points, lidar, options, counted);
}

LidarFitModel::SeeThrough LidarFitModel::see_through(const Rigid3& world_from_model, const std::vector<Eigen::Vector3d>& points,
                                                     const Eigen::Vector3d& lidar, double margin_m) const {
  const ModelRays::Cast rays = rays_->cast(world_from_model, points, lidar);
  const auto& hits = rays.hits;
  const auto& range = rays.range;
  SeeThrough out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!hits[i]) continue;
    if (range[i] > hits[i]->t + margin_m) ++out.beyond;
    else if (range[i] >= hits[i]->t - margin_m) ++out.on_surface;
  }
  return out;
}

double lidar_fit_error(const Model& model, const Rigid3& world_from_model, const std::vector<Eigen::Vector3d>& points,
                       const Eigen::Vector3d& lidar, const LidarFitOptions& options, int* counted) {
  options.validate();
  return LidarFitModel(model).error(world_from_model, points, lidar, options, counted);
}

LidarFitResult fit_model_to_lidar(const Model& model, const Rigid3& start, const std::vector<Eigen::Vector3f>& cloud,
                                  const Eigen::Vector3d& lidar, const LidarFitOptions& o, const std::vector<FitCamera>& cameras) {
  o.validate();
  return fit_model_to_points(LidarFitModel(model), start, lidar_region(model, start, cloud, o), lidar, o, cameras);
}

LidarFitResult fit_model_to_points(const LidarFitModel& rays, const Rigid3& start, const std::vector<Eigen::Vector3d>& points,
                                   const Eigen::Vector3d& lidar, const LidarFitOptions& o, const std::vector<FitCamera>& cameras,
                                   const std::vector<Eigen::Vector3d>& free_space) {
  o.validate();
  const Model& model = rays.model();
  std::unique_ptr<FeaturePredictor> predictor;
  if (o.camera_weight > 0 && !cameras.empty()) predictor = std::make_unique<FeaturePredictor>(model);
  // The lidar term, and the cameras' silhouette terms when asked for (see the header).
  const auto total = [&](const Rigid3& pose, const LidarFitOptions& stage, int* counted) {
    double lidar_term = rays.error(pose, points, lidar, stage, counted);
    // Free-space returns the model hides add the omission penalty each (header).
    if (!free_space.empty() && !points.empty())
      lidar_term += rays.see_through(pose, free_space, lidar, o.free_space_margin_m).beyond / static_cast<double>(points.size());
    if (!predictor) return lidar_term;
    double sum = lidar_term, weight = 1;
    for (const FitCamera& c : cameras) {
      const double e = camera_silhouette_term(*predictor, c, pose);
      if (std::isnan(e)) continue;
      sum += o.camera_weight * e;
      weight += o.camera_weight;
    }
    return sum / weight;
  };
  LidarFitResult best;
  best.points = static_cast<int>(points.size());
  best.world_from_model = start;
  best.start_error = best.error = total(start, o, &best.counted);
  int evaluations = 1;
  std::vector<double> headings = {0.0};
  headings.insert(headings.end(), o.heading_restarts.begin(), o.heading_restarts.end());
  std::vector<double> taus = o.tau_schedule_m;
  taus.push_back(o.tau_m);
  // A local search from p through the taus (see the header); e receives its error at
  // the last tau.
  const auto descend = [&](std::array<double, 6> p, const std::vector<double>& tau_list, double& e) {
    e = 1;
    for (const double tau : tau_list) {
      LidarFitOptions stage = o;
      stage.tau_m = tau;
      std::array<double, 6> step = o.initial_steps;
      e = total(moved(start, p), stage, nullptr);
      ++evaluations;
      while (evaluations < o.max_evaluations) {
        double best_e = e;
        int best_i = -1, best_sign = 0;
        for (int i = 0; i < 6; ++i) {
          if (!o.free[i]) continue;
          for (const int sign : {+1, -1}) {
            std::array<double, 6> q = p;
            q[i] += sign * step[i];
            const double eq = total(moved(start, q), stage, nullptr);
            ++evaluations;
            if (eq < best_e - 1e-9) best_e = eq, best_i = i, best_sign = sign;
          }
        }
        if (best_i >= 0) {
          p[best_i] += best_sign * step[best_i];
          e = best_e;
          continue;
        }
        bool at_floor = true;
        for (int i = 0; i < 6; ++i)
          if (o.free[i] && step[i] > o.floor_steps[i]) step[i] = std::max(o.floor_steps[i], step[i] / 2), at_floor = false;
        if (at_floor) break;
      }
    }
    return p;
  };
  std::array<double, 6> best_p{};
  for (const double h : headings) {
    std::array<double, 6> p{};
    p[3] = h;
    double e = 1;
    p = descend(p, taus, e);
    if (e < best.error) {
      best.error = e;
      best.world_from_model = moved(start, p);
      best_p = p;
    }
  }
  // Rival basins for the confidence: the search again from the result turned by each
  // rival heading, on the same points (a box's front and back, its sides, look alike).
  std::vector<LidarFitRival> rivals;
  if (o.free[3])
    for (const double h : o.rival_headings) {
      std::array<double, 6> p = best_p;
      p[3] += h;
      double e = 1;
      p = descend(p, taus, e);
      rivals.push_back({moved(start, p), e});
    }
  // A rival that fits better only makes the heading ambiguous, it does not replace the
  // fit: a class mesh turned 180 degrees often fits a real vehicle's points better
  // (docs/lidar-fit.md, "Confidence").
  total(best.world_from_model, o, &best.counted);
  best.confidence = lidar_fit_confidence(best, static_cast<int>(points.size()), o, [&](const std::array<double, 6>& q) {
    ++evaluations;
    return total(moved(best.world_from_model, q), o, nullptr);
  }, rivals);
  best.evaluations = evaluations;
  return best;
}

GroundPoseError ground_pose_error(const Rigid3& estimate, const Rigid3& truth) {
  const auto heading_of = [](const Rigid3& p) {
    const Eigen::Vector3d nose = p.rotation * Eigen::Vector3d::UnitX();
    return std::atan2(-nose.z(), nose.x());
  };
  const Eigen::Vector3d d = estimate.translation - truth.translation;
  return {std::hypot(d.x(), d.z()), std::abs(std::remainder(heading_of(estimate) - heading_of(truth), 2 * M_PI)) * 180 / M_PI};
}

LidarFitConfidence lidar_fit_confidence(const LidarFitResult& fit, int region_points, const LidarFitOptions& o,
                                        const std::function<double(const std::array<double, 6>&)>& error_at,
                                        const std::vector<LidarFitRival>& rivals) {
  LidarFitConfidence c;
  static const char* const kNames[6] = {"x", "y", "z", "heading", "pitch", "roll"};
  const double e = fit.error;
  for (int i = 0; i < 6; ++i) {
    if (!o.free[static_cast<std::size_t>(i)]) continue;
    const double h = o.probe_steps[static_cast<std::size_t>(i)];
    std::array<double, 6> q{};
    q[static_cast<std::size_t>(i)] = h;
    const double up = error_at(q);
    q[static_cast<std::size_t>(i)] = -h;
    const double down = error_at(q);
    const double curvature = (up + down - 2 * e) / (h * h);
    double sigma = curvature > 0 && region_points > 0 ? std::sqrt(2 * e / (region_points * curvature))
                                                      : std::numeric_limits<double>::infinity();
    if (i >= 3) sigma *= 180 / M_PI;
    c.sigma[static_cast<std::size_t>(i)] = sigma;
  }
  if (fit.counted < o.min_points) {
    c.verdict = MatchVerdict::no_match;
    c.reason = std::to_string(fit.counted) + " lidar points meet the model (at least " + std::to_string(o.min_points) + " needed)";
    return c;
  }
  if (e > o.max_error) {
    c.verdict = MatchVerdict::no_match;
    c.reason = "the fit's error " + std::to_string(e) + " is above " + std::to_string(o.max_error);
    return c;
  }
  for (int i : {0, 2})
    if (o.free[static_cast<std::size_t>(i)] && !(c.sigma[static_cast<std::size_t>(i)] <= o.max_centre_sigma_m))
      c.ambiguous_in.push_back(kNames[i]);
  if (o.free[3] && !(c.sigma[3] <= o.max_heading_sigma_deg)) c.ambiguous_in.push_back(kNames[3]);
  if (!c.ambiguous_in.empty()) {
    c.reason = "too little constrained:";
    for (const std::string& n : c.ambiguous_in) c.reason += " " + n;
  }
  // Another basin (a rival's result away from this one by more than the benchmark's
  // rule, 0.3 m or 5 degrees) whose error lies within the error's own noise,
  // E sqrt(2 / N) (the standard error of a mean of N chi-square-like costs).
  const double noise = region_points > 0 ? e * std::sqrt(2.0 / region_points) : 1.0;
  for (const LidarFitRival& r : rivals) {
    const GroundPoseError apart = ground_pose_error(r.world_from_model, fit.world_from_model);
    const double turn_deg = apart.heading_deg;
    if (apart.centre_m <= 0.3 && turn_deg <= 5) continue;  // back in this basin
    if (r.error > e + noise) continue;
    if (std::find(c.ambiguous_in.begin(), c.ambiguous_in.end(), "heading") == c.ambiguous_in.end()) c.ambiguous_in.push_back("heading");
    c.reason += std::string(c.reason.empty() ? "" : "; ") + "a pose turned " + std::to_string(static_cast<int>(std::lround(turn_deg))) +
                " deg fits as well or better (error " + std::to_string(r.error) + " against " + std::to_string(e) + ")";
    break;
  }
  c.verdict = c.ambiguous_in.empty() ? MatchVerdict::matched : MatchVerdict::ambiguous;
  return c;
}

}  // namespace mv
