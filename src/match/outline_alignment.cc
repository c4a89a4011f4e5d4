// match/outline_alignment.cc — see outline_alignment.h.
#include "match/outline_alignment.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <functional>
#include <limits>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include "geometry/error.h"
#include "match/match_error.h"
#include "predict/features.h"
#include "raycast/ray_scene.h"

namespace mv {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The start moved by x: p -> exp(w) (p - pivot) + pivot + t in the camera frame. About
// the vehicles' centroid, because a rotation about the camera's centre and a translation
// across the view shift every vehicle alike in the image: their combination that keeps
// the vehicles in place is a long narrow valley an axis-wise search crawls along; about
// the pivot, that valley is the rotation's axis itself.
using Vec6 = Eigen::Matrix<double, 6, 1>;

Rigid3 moved(const Rigid3& start, const Eigen::Vector3d& pivot, const Vec6& x) {
  const Eigen::Vector3d w = x.head<3>();
  const double angle = w.norm();
  const Eigen::Quaterniond q = angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)) : Eigen::Quaterniond::Identity();
  return Rigid3((q * start.rotation).normalized(), q * (start.translation - pivot) + pivot + x.tail<3>());
}

// The samples' bounding box in the image grown by margin pixels, clipped to the image.
cv::Rect samples_window(const std::vector<OutlineSample>& samples, const Pinhole& k, const Rigid3& x, int margin) {
  double lo_u = k.width, lo_v = k.height, hi_u = 0, hi_v = 0;
  for (const OutlineSample& s : samples) {
    const std::optional<Eigen::Vector2d> c = project(k, x * s.point);
    if (!c || !k.contains(*c)) continue;  // (off the image: no gradient to window, and no int overflow)
    lo_u = std::min(lo_u, c->x()), lo_v = std::min(lo_v, c->y());
    hi_u = std::max(hi_u, c->x()), hi_v = std::max(hi_v, c->y());
  }
  const cv::Rect r(static_cast<int>(lo_u) - margin, static_cast<int>(lo_v) - margin,
                   static_cast<int>(hi_u - lo_u) + 2 * margin + 1, static_cast<int>(hi_v - lo_v) + 2 * margin + 1);
  return r & cv::Rect(0, 0, k.width, k.height);
}

// The error counted against a budget of evaluations.
struct Budgeted {
  std::function<double(const Vec6&)> f;
  int* evaluations;
  int max_evaluations;
  double operator()(const Vec6& x) const {
    ++*evaluations;
    return f(x);
  }
  bool spent() const { return *evaluations >= max_evaluations; }
};

// A pattern search along +-each of `steps` (their first lengths), the best improvement
// taken each round, all steps halved when none improves, until every step's largest
// component is below that parameter's floor. fx: f(x) in, f(result) out.
Vec6 pattern_search(const Budgeted& f, Vec6 x, double& fx, const std::vector<Vec6>& steps, const Vec6& floor) {
  double scale = 1;
  while (!f.spent()) {
    Vec6 best_x = x;
    double best = fx;
    for (const Vec6& d : steps)
      for (double sign : {1.0, -1.0}) {
        const Vec6 y = x + sign * scale * d;
        const double e = f(y);
        if (e < best) best = e, best_x = y;
      }
    if (best < fx) {
      x = best_x, fx = best;
      continue;
    }
    scale *= 0.5;
    bool above_floor = false;
    for (const Vec6& d : steps) above_floor |= ((scale * d).cwiseAbs().array() > floor.array()).any();
    if (!above_floor) break;
  }
  return x;
}

// Steps along the principal axes of f's Hessian at x (central differences of one unit
// in each free parameter): along eigenvector v with eigenvalue l > 0 (in units), the
// length that raises f by about 0.01 on the quadratic, sqrt(0.02 / l), at most 4 units;
// 4 units along a flat or downhill axis.
std::vector<Vec6> principal_steps(const Budgeted& f, const Vec6& x, double fx, const std::array<bool, 6>& free, const Vec6& unit) {
  std::vector<int> idx;
  for (int i = 0; i < 6; ++i)
    if (free[static_cast<std::size_t>(i)]) idx.push_back(i);
  const int n = static_cast<int>(idx.size());
  Eigen::MatrixXd h(n, n);
  auto at = [&](int a, double sa, int b, double sb) {
    Vec6 y = x;
    y[idx[static_cast<std::size_t>(a)]] += sa * unit[idx[static_cast<std::size_t>(a)]];
    y[idx[static_cast<std::size_t>(b)]] += sb * unit[idx[static_cast<std::size_t>(b)]];
    return f(y);
  };
  for (int a = 0; a < n; ++a) {
    h(a, a) = at(a, 1, a, 0) - 2 * fx + at(a, -1, a, 0);
    for (int b = 0; b < a; ++b) h(a, b) = h(b, a) = (at(a, 1, b, 1) - at(a, 1, b, -1) - at(a, -1, b, 1) + at(a, -1, b, -1)) / 4;
  }
  if (!h.allFinite()) {  // at the search's bounds: the axes themselves
    std::vector<Vec6> axes;
    for (int i : idx) axes.push_back(Vec6::Unit(i) * unit[i]);
    return axes;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(h);
  std::vector<Vec6> steps;
  for (int k = 0; k < n; ++k) {
    const double l = eig.eigenvalues()[k];
    const double len = l > 0 ? std::min(4.0, std::sqrt(0.02 / l)) : 4.0;
    Vec6 d = Vec6::Zero();
    for (int a = 0; a < n; ++a) d[idx[static_cast<std::size_t>(a)]] = eig.eigenvectors()(a, k) * len * unit[idx[static_cast<std::size_t>(a)]];
    steps.push_back(d);
  }
  return steps;
}

}  // namespace

void OutlineAlignmentOptions::validate() const {
  auto bad = [](const std::string& key, const std::string& why) { throw InputError("<outline alignment>", key, why); };
  if (blur_px.empty()) bad("blur_px", "needs at least one level");
  for (double b : blur_px)
    if (!(b >= 0.3 && b <= 20)) bad("blur_px", "each level must be in [0.3, 20] pixels");
  if (!(sample_spacing_px >= 0.25 && sample_spacing_px <= 50)) bad("sample_spacing_px", "must be in [0.25, 50]");
  if (!(min_range_m >= 0 && min_range_m <= 100)) bad("min_range_m", "must be in [0, 100]");
  if (!(tangential_weight >= 0 && tangential_weight <= 10)) bad("tangential_weight", "must be in [0, 10]");
  if (gradient_upsample < 1 || gradient_upsample > 8) bad("gradient_upsample", "must be in [1, 8]");
  if (!(initial_rotation_deg > 0 && initial_rotation_deg <= 10)) bad("initial_rotation_deg", "must be in (0, 10]");
  if (!(initial_translation_m > 0 && initial_translation_m <= 1)) bad("initial_translation_m", "must be in (0, 1]");
  if (!(fine_rotation_deg > 0 && fine_rotation_deg <= 10)) bad("fine_rotation_deg", "must be in (0, 10]");
  if (!(floor_rotation_deg > 0 && floor_rotation_deg <= std::min(initial_rotation_deg, fine_rotation_deg)))
    bad("floor_rotation_deg", "must be in (0, min(initial_rotation_deg, fine_rotation_deg)]");
  if (!(floor_translation_m > 0 && floor_translation_m <= initial_translation_m))
    bad("floor_translation_m", "must be in (0, initial_translation_m]");
  if (std::none_of(free.begin(), free.end(), [](bool f) { return f; })) bad("free", "at least one parameter must be free");
  if (max_evaluations < 1 || max_evaluations > 10000000) bad("max_evaluations", "must be in [1, 10000000]");
  if (!(max_rotation_deg > 0 && max_rotation_deg <= 30)) bad("max_rotation_deg", "must be in (0, 30]");
  if (!(max_translation_m > 0 && max_translation_m <= 2)) bad("max_translation_m", "must be in (0, 2]");
  if (min_vehicles < 1 || min_vehicles > 100) bad("min_vehicles", "must be in [1, 100]");
}

std::vector<OutlineSample> outline_samples(const std::vector<PosedVehicle>& vehicles, const Pinhole& camera,
                                           const Rigid3& camera_from_lidar, const OutlineAlignmentOptions& o) {
  o.validate();
  const Eigen::Vector3d camera_in_lidar = camera_from_lidar.inverse().translation;
  std::vector<OutlineSample> out;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const PosedVehicle& v = vehicles[i];
    if (v.model == nullptr) throw InputError("<outline alignment>", "vehicles[" + std::to_string(i) + "]", "no model");
    if ((v.lidar_from_model.translation - camera_in_lidar).norm() < o.min_range_m) continue;
    // The other vehicles hide parts of this one's outline.
    std::vector<TriangleMesh> others;
    for (std::size_t j = 0; j < vehicles.size(); ++j)
      if (j != i) others.push_back(mesh_from_model(*vehicles[j].model, vehicles[j].lidar_from_model, static_cast<int>(j) + 1));
    std::unique_ptr<RayScene> occluders = others.empty() ? nullptr : std::make_unique<RayScene>(std::move(others));
    FeaturePredictor predictor(*v.model);
    predictor.set_occluders(occluders.get());
    const PredictedEdges edges = predictor.predict_edges(camera, camera_from_lidar, v.lidar_from_model);
    for (const PredictedEdge& e : edges.edges) {
      if (e.kind != EdgeKind::silhouette) continue;
      const double len_px = (e.b_pixel - e.a_pixel).norm();
      const Eigen::Vector3d d = e.b_in_world - e.a_in_world;
      if (!(len_px > 1e-6) || !(d.norm() > 1e-9)) continue;
      const int n = std::max(1, static_cast<int>(len_px / o.sample_spacing_px));
      for (int k = 0; k < n; ++k) out.push_back({e.a_in_world + d * ((k + 0.5) / n), d.normalized(), static_cast<int>(i)});
    }
  }
  return out;
}

double outline_error(const std::vector<OutlineSample>& samples, const GradientImage& g, const Pinhole& k, const Rigid3& x,
                     double tangential_weight) {
  if (samples.empty()) return 1;
  const Eigen::Matrix3d r = x.rotation_matrix();
  const double inv = 1.0 / std::max(1e-9, g.saturation);
  double sum = 0;
  for (const OutlineSample& s : samples) {
    const Eigen::Vector3d p = r * s.point + x.translation;
    const std::optional<Eigen::Vector2d> c = project(k, p);
    const std::optional<Eigen::Vector2d> c2 = project(k, p + 0.01 * (r * s.along));
    if (!c || !c2 || c->x() < 1 || c->y() < 1 || c->x() > k.width - 2 || c->y() > k.height - 2) continue;
    const Eigen::Vector2d t = *c2 - *c;
    const double len = t.norm();
    if (!(len > 1e-12)) continue;
    const Eigen::Vector2d along = t / len, normal(-along.y(), along.x());
    const Eigen::Vector2d grad = sample_gradient(g, *c);
    sum += std::tanh(std::max(0.0, std::abs(grad.dot(normal)) - tangential_weight * std::abs(grad.dot(along))) * inv);
  }
  return 1.0 - sum / static_cast<double>(samples.size());
}

OutlineAlignmentResult align_by_outlines(const std::vector<PosedVehicle>& vehicles, const cv::Mat& image, const Pinhole& camera,
                                         const Rigid3& start, const OutlineAlignmentOptions& o, const std::string& source) {
  o.validate();
  if (image.empty()) throw InputError(source, "image", "the camera has no image");
  if (image.cols != camera.width || image.rows != camera.height)
    throw InputError(source, "image", "the image is " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                                          " but the camera's pinhole is " + std::to_string(camera.width) + " x " +
                                          std::to_string(camera.height));
  const std::vector<OutlineSample> samples = outline_samples(vehicles, camera, start, o);
  std::size_t in_image = 0;
  std::vector<int> per_vehicle(vehicles.size(), 0);
  for (const OutlineSample& s : samples)
    if (const auto c = project(camera, start * s.point); c && camera.contains(*c)) ++in_image, ++per_vehicle[static_cast<std::size_t>(s.vehicle)];
  if (in_image < 50)
    throw InputError(source, "vehicles", "only " + std::to_string(in_image) +
                                             " outline samples of the fitted vehicles fall in the camera's image (at least 50 needed)");
  const int seen = static_cast<int>(std::count_if(per_vehicle.begin(), per_vehicle.end(), [](int n) { return n >= 20; }));
  if (seen < o.min_vehicles)
    throw InputError(source, "vehicles", std::to_string(seen) + " fitted vehicle(s) outlined in the camera's image (at least " +
                                             std::to_string(o.min_vehicles) + " needed: one leaves the roll about its line of sight free)");
  OutlineAlignmentResult r;
  r.samples = samples.size();
  // With the translation held, rotations turn about the camera's centre.
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  if (o.free[3] || o.free[4] || o.free[5]) {
    for (const OutlineSample& s : samples) pivot += start * s.point;
    pivot /= static_cast<double>(samples.size());
  }
  Vec6 x = Vec6::Zero();
  // Units of the search's coordinates: a parameter moved by one unit shifts the image
  // by about a pixel (0.1 deg) or a near vehicle's by one (1 cm).
  const Vec6 unit = (Vec6() << 0.1 * kDeg, 0.1 * kDeg, 0.1 * kDeg, 0.01, 0.01, 0.01).finished();
  const Vec6 floor = (Vec6() << o.floor_rotation_deg * kDeg, o.floor_rotation_deg * kDeg, o.floor_rotation_deg * kDeg,
                      o.floor_translation_m, o.floor_translation_m, o.floor_translation_m).finished();
  // The finest level's gradient on a grid gradient_upsample times finer around the
  // vehicles (sub-pixel location of axis-aligned edges, as the optical term's).
  const cv::Rect window = samples_window(samples, camera, start, 24);
  for (std::size_t level = 0; level < o.blur_px.size(); ++level) {
    const bool finest = level + 1 == o.blur_px.size();
    OpticalTermOptions go;
    go.blur_px = o.blur_px[level];
    go.gradient_upsample = finest ? o.gradient_upsample : 1;
    const GradientImage g = make_gradient_image(image, go, finest ? window : cv::Rect());
    // Outside the bounds (the camera turned or its centre moved too far from the start's)
    // nothing is better.
    const Eigen::Vector3d start_centre = start.inverse().translation;
    const Budgeted error{[&](const Vec6& p) {
                           const Rigid3 x = moved(start, pivot, p);
                           if (extrinsic_error(x, start).rotation_deg > o.max_rotation_deg ||
                               (x.inverse().translation - start_centre).norm() > o.max_translation_m)
                             return std::numeric_limits<double>::infinity();
                           return outline_error(samples, g, camera, x, o.tangential_weight);
                         },
                         &r.evaluations, o.max_evaluations};
    if (finest) r.start_error = outline_error(samples, g, camera, start, o.tangential_weight);
    const double first_rotation = (finest ? o.fine_rotation_deg : o.initial_rotation_deg) * kDeg;
    std::vector<Vec6> axes;
    for (int i = 0; i < 6; ++i) {
      if (!o.free[static_cast<std::size_t>(i)]) continue;
      axes.push_back(Vec6::Unit(i) * (i < 3 ? first_rotation : o.initial_translation_m));
    }
    double fx = error(x);
    x = pattern_search(error, x, fx, axes, floor);
    // Then along the error's principal axes there, which follow the valleys where a
    // rotation and a translation trade against each other (twice: the valley bends).
    for (int round = 0; round < 2; ++round) x = pattern_search(error, x, fx, principal_steps(error, x, fx, o.free, unit), floor);
    if (finest) r.error = fx;
  }
  r.camera_from_lidar = moved(start, pivot, x);
  return r;
}

ExtrinsicError extrinsic_error(const Rigid3& estimate, const Rigid3& reference) {
  const Eigen::Quaterniond d = estimate.rotation * reference.rotation.inverse();
  return {Eigen::AngleAxisd(d.normalized()).angle() / kDeg, (estimate.translation - reference.translation).norm()};
}

Rigid3 perturbed_extrinsic(const Rigid3& reference, const Eigen::Vector3d& axis, double angle_deg, const Eigen::Vector3d& direction,
                           double distance_m) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(angle_deg * kDeg, axis.normalized()));
  return Rigid3((q * reference.rotation).normalized(), reference.translation + distance_m * direction.normalized());
}

}  // namespace mv
