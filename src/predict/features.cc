#include "predict/features.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "geometry/error.h"

namespace mv {
namespace {

// What the predictor keeps per model edge, all in the model frame.
struct EdgeInfo {
  int v0 = 0, v1 = 0;
  int face_a = -1, face_b = -1;
  // Unit directions lying in each face, perpendicular to the edge and pointing into
  // that face's interior (zero for a missing face_b). Taken from a triangle of the
  // face that has the edge as a side, so they are right for non-convex faces too.
  Eigen::Vector3d into_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d into_b = Eigen::Vector3d::Zero();
};

std::uint64_t pair_key(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b)), hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

// One visibility candidate: an edge that passed the facing / shading test and has
// both end points in front of the sensor.
struct Candidate {
  int edge = 0;
  EdgeKind kind = EdgeKind::silhouette;
  int first_sample = 0;  // index of its first sample in the ray buffers
  int samples = 0;
  double length_px = 0;              // projected length of the whole edge, pixels
  Eigen::Vector3d nudge_in_model;    // offset added to every sample point (metres)
  bool reference_is_face_a = true;   // the front face (silhouette) or the darker face (internal) is face_a
};

// d(u, v) for a small 3-D displacement w at p (both sensor frame) under eq 2 without
// distortion: the Jacobian of (su X/Z + tu, sv Y/Z + tv).
Eigen::Vector2d image_displacement(const Pinhole& k, const Eigen::Vector3d& p, const Eigen::Vector3d& w) {
  const double iz = 1.0 / p.z();
  return {k.su * iz * (w.x() - p.x() * iz * w.z()), k.sv * iz * (w.y() - p.y() * iz * w.z())};
}

}  // namespace

struct PredictionWorkspace::Buffers {
  std::vector<std::uint8_t> front;  // per face
  std::vector<Candidate> candidates;
  std::vector<Ray> rays_model, rays_world;
  std::vector<std::uint8_t> blocked_model, blocked_world;
  // Surface sampling.
  Pinhole directions_for;                   // the intrinsics `directions` were made for
  std::vector<Eigen::Vector3d> directions;  // unit pixel-centre rays in the sensor frame, row-major
  std::vector<int> pixel_of_ray;            // v * width + u of each cast ray
  std::vector<std::optional<Hit>> hits;
  std::vector<int> hit_rays;                // rays that hit the model, when occluders are checked
  VisibleRuns runs;                         // predict_edges' runs before projection
};

PredictionWorkspace::PredictionWorkspace() : buffers_(std::make_unique<Buffers>()) {}
PredictionWorkspace::~PredictionWorkspace() = default;
PredictionWorkspace::PredictionWorkspace(PredictionWorkspace&&) noexcept = default;
PredictionWorkspace& PredictionWorkspace::operator=(PredictionWorkspace&&) noexcept = default;

struct FeaturePredictor::Impl {
  Model model;
  std::vector<EdgeInfo> edges;
  RayScene scene;  // the model alone, model frame

  Impl(const Model& m, RayDevice device)
      : model(m), scene(std::vector<TriangleMesh>{mesh_from_model(m, Rigid3::identity(), 1)}, std::move(device)) {
    // Third vertex of every (face, triangle side), to find which way each face lies.
    struct Side {
      int face, third;
    };
    std::unordered_map<std::uint64_t, std::vector<Side>> sides;
    for (std::size_t f = 0; f < model.faces.size(); ++f)
      for (const auto& t : model.faces[f].triangles)
        for (int c = 0; c < 3; ++c)
          sides[pair_key(t[c], t[(c + 1) % 3])].push_back({static_cast<int>(f), t[(c + 2) % 3]});
    edges.reserve(model.edges.size());
    for (const Edge& e : model.edges) {
      EdgeInfo info;
      info.v0 = e.v0;
      info.v1 = e.v1;
      info.face_a = e.face_a;
      info.face_b = e.face_b;
      const Eigen::Vector3d p0 = model.vertices[e.v0];
      const Eigen::Vector3d dir = (model.vertices[e.v1] - p0).normalized();
      const auto into = [&](int face) -> Eigen::Vector3d {
        if (face < 0) return Eigen::Vector3d::Zero();
        const auto it = sides.find(pair_key(e.v0, e.v1));
        if (it != sides.end())
          for (const Side& s : it->second)
            if (s.face == face) {
              const Eigen::Vector3d w = model.vertices[s.third] - p0;
              const Eigen::Vector3d perp = w - w.dot(dir) * dir;
              if (perp.norm() > 0) return perp.normalized();
            }
        // No triangle of the face has this side (a hand-built model): the face lies to
        // the left of v0 -> v1 seen from outside when the edge runs counter-clockwise
        // around it, which build_brep guarantees for face_a.
        const Eigen::Vector3d n = model.faces[face].normal;
        return face == e.face_a ? n.cross(dir) : Eigen::Vector3d(dir.cross(n));
      };
      info.into_a = into(e.face_a);
      info.into_b = into(e.face_b);
      edges.push_back(info);
    }
  }
};

// The model range samples are cast against: its bounding box (model frame) and its BVH.
struct FeaturePredictor::Surface {
  Eigen::Vector3d lo, hi;
  bool empty;
  RayScene scene;
  Surface(const Model& m, RayDevice device)
      : lo(m.bbox_min()), hi(m.bbox_max()), empty(m.vertices.empty()),
        scene(std::vector<TriangleMesh>{mesh_from_model(m, Rigid3::identity(), 1)}, std::move(device)) {}
};

FeaturePredictor::FeaturePredictor(const Model& model, RayDevice device)
    : impl_(std::make_shared<const Impl>(model, device)) {}

FeaturePredictor::FeaturePredictor(const Model& model, const Model& surface_model, RayDevice device)
    : impl_(std::make_shared<const Impl>(model, device)), surface_(std::make_shared<const Surface>(surface_model, device)) {}

void FeaturePredictor::set_occluders(const RayScene* occluders_in_world) { occluders_ = occluders_in_world; }

const Model& FeaturePredictor::model() const { return impl_->model; }

PredictedEdges FeaturePredictor::predict_edges(const Pinhole& sensor, const Rigid3& sensor_from_world,
                                               const Rigid3& world_from_model,
                                               const EdgePredictionOptions& options) const {
  PredictionWorkspace ws;
  PredictedEdges out;
  predict_edges(sensor, sensor_from_world, world_from_model, options, ws, out);
  return out;
}

// How find_runs tests one sensor centre: the pose-dependent parts as values and a
// callback, so that predict_edges (an exact pose) and visible_runs (a centre alone)
// share the facing, shading, sampling and bisection.
struct FeaturePredictor::RunSearch {
  Eigen::Vector3d centre_in_model;
  Eigen::Vector3d light_in_model;  // unit
  // Projected length of the model segment p0 -> p1 (model frame), pixels; nullopt when
  // an end point is at or behind the image plane.
  std::function<std::optional<double>(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1)> length_px;
  // With occluders: the centre in the world frame and the model's rotation into it.
  bool with_occluders = false;
  Eigen::Vector3d centre_in_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d world_from_model_r = Eigen::Matrix3d::Identity();
  const EdgePredictionOptions* options = nullptr;
};

namespace {

void validate_edge_options(const EdgePredictionOptions& options) {
  if (!(options.visibility_samples_per_10px > 0) || !std::isfinite(options.visibility_samples_per_10px))
    throw InputError("<predict>", "visibility_samples_per_10px", "must be finite and positive");
  if (!(options.visibility_tolerance_m >= 0) || !(options.visibility_nudge_m >= 0) ||
      !(options.boundary_precision_px > 0) || options.max_samples_per_edge < 2 || !options.light_in_world.allFinite())
    throw InputError("<predict>", "edge options",
                     "tolerance and nudge must be >= 0, boundary precision > 0, max samples >= 2, light finite");
}

}  // namespace

void FeaturePredictor::find_runs(const RunSearch& how, PredictionWorkspace& workspace, VisibleRuns& out) const {
  const Impl& im = *impl_;
  const Model& model = im.model;
  const EdgePredictionOptions& options = *how.options;
  PredictionWorkspace::Buffers& ws = *workspace.buffers_;
  const Eigen::Vector3d& centre_in_model = how.centre_in_model;
  const Eigen::Vector3d& light_in_model = how.light_in_model;
  out.runs.clear();
  out.hidden_edges = 0;
  out.behind_sensor = 0;
  out.rays_cast = 0;

  ws.front.resize(model.faces.size());
  for (std::size_t f = 0; f < model.faces.size(); ++f)
    ws.front[f] = model.faces[f].normal.dot(centre_in_model) > model.faces[f].offset ? 1 : 0;

  // 1. Candidates by facing and shading (cheap, no rays), and their sample rays.
  ws.candidates.clear();
  ws.rays_model.clear();
  ws.rays_world.clear();
  const bool with_occluders = how.with_occluders;
  const double nudge = options.visibility_nudge_m;
  for (std::size_t ei = 0; ei < im.edges.size(); ++ei) {
    const EdgeInfo& e = im.edges[ei];
    const bool fa = ws.front[e.face_a] != 0;
    const bool fb = e.face_b >= 0 && ws.front[e.face_b] != 0;
    Candidate c;
    c.edge = static_cast<int>(ei);
    if (fa != fb) {
      c.kind = EdgeKind::silhouette;
      const int front_face = fa ? e.face_a : e.face_b;
      c.nudge_in_model = nudge * model.faces[front_face].normal;
      c.reference_is_face_a = fa;
    } else if (fa && fb) {
      const Eigen::Vector3d& na = model.faces[e.face_a].normal;
      const Eigen::Vector3d& nb = model.faces[e.face_b].normal;
      const double la = na.dot(light_in_model), lb = nb.dot(light_in_model);
      if (!(std::abs(la - lb) > options.shading_threshold)) continue;
      c.kind = EdgeKind::internal;
      const Eigen::Vector3d mean = na + nb;
      c.nudge_in_model = mean.norm() > 1e-9 ? Eigen::Vector3d(nudge * mean.normalized()) : Eigen::Vector3d(nudge * na);
      c.reference_is_face_a = la < lb;
    } else {
      continue;  // both faces turned away (or a boundary of a back face): not visible
    }
    const Eigen::Vector3d& p0 = model.vertices[e.v0];
    const Eigen::Vector3d& p1 = model.vertices[e.v1];
    const std::optional<double> length_px = how.length_px(p0, p1);
    if (!length_px) {
      ++out.behind_sensor;
      continue;
    }
    c.length_px = *length_px;
    const double wanted = std::ceil(c.length_px * options.visibility_samples_per_10px / 10.0);
    c.samples = static_cast<int>(std::clamp(wanted, 2.0, static_cast<double>(options.max_samples_per_edge)));
    c.first_sample = static_cast<int>(ws.rays_model.size());
    // The toward-sensor part of the nudge is the same as shortening the ray, so it is
    // folded into t_far below.
    const Eigen::Vector3d edge_vec = p1 - p0;
    for (int i = 0; i < c.samples; ++i) {
      const double s = (i + 0.5) / c.samples;
      const Eigen::Vector3d target = p0 + s * edge_vec + c.nudge_in_model;
      Eigen::Vector3d d = target - centre_in_model;
      const double dist = d.norm();
      d /= dist;
      Ray r;
      r.origin = centre_in_model;
      r.direction = d;
      r.t_near = 0;
      r.t_far = std::max(0.0, dist - options.visibility_tolerance_m - nudge);
      ws.rays_model.push_back(r);
      if (with_occluders) {
        r.origin = how.centre_in_world;
        r.direction = how.world_from_model_r * d;
        ws.rays_world.push_back(r);
      }
    }
    ws.candidates.push_back(c);
  }

  // 2. Cast all samples at once: 16-ray packets of neighbouring samples of one edge.
  ws.blocked_model.resize(ws.rays_model.size());
  out.rays_cast += ws.rays_model.size();
  im.scene.occluded(ws.rays_model, ws.blocked_model, CastMode::packet16);
  if (with_occluders) {
    ws.blocked_world.resize(ws.rays_world.size());
    occluders_->occluded(ws.rays_world, ws.blocked_world, CastMode::packet16);
  }

  // 3. Runs of visible samples, with their ends bisected to the precision asked for.
  for (const Candidate& c : ws.candidates) {
    const EdgeInfo& e = im.edges[c.edge];
    const Eigen::Vector3d& p0 = model.vertices[e.v0];
    const Eigen::Vector3d edge_vec = model.vertices[e.v1] - p0;
    const auto visible_sample = [&](int i) {
      const std::size_t k = static_cast<std::size_t>(c.first_sample + i);
      return ws.blocked_model[k] == 0 && (!with_occluders || ws.blocked_world[k] == 0);
    };
    const auto visible_at = [&](double s) {
      const Eigen::Vector3d target = p0 + s * edge_vec + c.nudge_in_model;
      Eigen::Vector3d d = target - centre_in_model;
      const double dist = d.norm();
      d /= dist;
      Ray r;
      r.origin = centre_in_model;
      r.direction = d;
      r.t_far = std::max(0.0, dist - options.visibility_tolerance_m - nudge);
      ++out.rays_cast;
      if (im.scene.occluded(r)) return false;
      if (!with_occluders) return true;
      r.origin = how.centre_in_world;
      r.direction = how.world_from_model_r * d;
      return !occluders_->occluded(r);
    };
    // Parameter of the visible/hidden boundary between a visible s_vis and a hidden s_hid.
    const auto boundary = [&](double s_vis, double s_hid) {
      for (int it = 0; it < 30 && std::abs(s_hid - s_vis) * c.length_px > options.boundary_precision_px; ++it) {
        const double mid = 0.5 * (s_vis + s_hid);
        (visible_at(mid) ? s_vis : s_hid) = mid;
      }
      return 0.5 * (s_vis + s_hid);
    };
    const auto param = [&](int i) { return (i + 0.5) / c.samples; };

    bool any = false;
    for (int i = 0; i < c.samples;) {
      if (!visible_sample(i)) {
        ++i;
        continue;
      }
      int j = i;
      while (j + 1 < c.samples && visible_sample(j + 1)) ++j;
      // The end samples stand for the pieces of edge beyond them (half a spacing).
      const double s0 = i == 0 ? 0.0 : boundary(param(i), param(i - 1));
      const double s1 = j == c.samples - 1 ? 1.0 : boundary(param(j), param(j + 1));
      any = true;
      out.runs.push_back({c.edge, s0, s1, c.kind, c.reference_is_face_a});
      i = j + 1;
    }
    if (!any) ++out.hidden_edges;
  }
}

void FeaturePredictor::project_runs(const VisibleRuns& runs, const Pinhole& sensor, const Rigid3& sensor_from_world,
                                    const Rigid3& world_from_model, PredictedEdges& out) const {
  validate(sensor, "<predict>", "sensor");
  const Impl& im = *impl_;
  const Model& model = im.model;
  out.edges.clear();
  out.hidden_edges = runs.hidden_edges;
  out.behind_sensor = runs.behind_sensor;
  out.rays_cast = runs.rays_cast;
  // Rotation matrices rather than quaternions: a model of thousands of runs transforms
  // each end point twice.
  const Rigid3 sensor_from_model = sensor_from_world * world_from_model;
  const Eigen::Matrix3d sensor_from_model_r = sensor_from_model.rotation_matrix();
  const Eigen::Matrix3d world_from_model_r = world_from_model.rotation_matrix();
  const Eigen::Vector3d& sensor_from_model_t = sensor_from_model.translation;
  const Eigen::Vector3d& world_from_model_t = world_from_model.translation;
  out.edges.reserve(runs.runs.size());
  int last_behind = -1;
  for (const EdgeRun& run : runs.runs) {
    const EdgeInfo& e = im.edges[run.edge];
    const Eigen::Vector3d& p0 = model.vertices[e.v0];
    const Eigen::Vector3d edge_vec = model.vertices[e.v1] - p0;
    const Eigen::Vector3d a_in_model = p0 + run.s0 * edge_vec, b_in_model = p0 + run.s1 * edge_vec;
    const Eigen::Vector3d a_in_sensor = sensor_from_model_r * a_in_model + sensor_from_model_t;
    const Eigen::Vector3d b_in_sensor = sensor_from_model_r * b_in_model + sensor_from_model_t;
    // Eq 8.
    const auto a_px = project(sensor, a_in_sensor);
    const auto b_px = project(sensor, b_in_sensor);
    if (!a_px || !b_px) {
      if (run.edge != last_behind) ++out.behind_sensor;
      last_behind = run.edge;
      continue;
    }
    PredictedEdge pe;
    pe.edge = run.edge;
    pe.kind = run.kind;
    pe.s0 = run.s0;
    pe.s1 = run.s1;
    pe.a_in_world = world_from_model_r * a_in_model + world_from_model_t;
    pe.b_in_world = world_from_model_r * b_in_model + world_from_model_t;
    pe.a_pixel = *a_px;
    pe.b_pixel = *b_px;

    const Eigen::Vector3d mid_in_sensor = 0.5 * (a_in_sensor + b_in_sensor);
    Eigen::Vector2d along = image_displacement(sensor, mid_in_sensor, sensor_from_model_r * edge_vec);
    if (along.norm() < 1e-12) along = pe.b_pixel - pe.a_pixel;
    const Eigen::Vector3d& reference_into = run.reference_is_face_a ? e.into_a : e.into_b;
    const Eigen::Vector2d into = image_displacement(sensor, mid_in_sensor, sensor_from_model_r * reference_into);
    Eigen::Vector2d perp(-along.y(), along.x());
    if (perp.norm() > 1e-12) {
      perp.normalize();
      // Silhouette: away from the front face; internal: toward the darker face.
      const bool toward_reference = perp.dot(into) > 0;
      if (toward_reference != (run.kind == EdgeKind::internal)) perp = -perp;
    } else {
      // The edge is seen end-on (projects to a point): only the face side is known.
      perp = into.norm() > 0 ? Eigen::Vector2d((run.kind == EdgeKind::internal ? 1.0 : -1.0) * into.normalized())
                             : Eigen::Vector2d(1, 0);
    }
    pe.outward_normal_pixel = perp;
    out.edges.push_back(pe);
  }
}

void FeaturePredictor::predict_edges(const Pinhole& sensor, const Rigid3& sensor_from_world,
                                     const Rigid3& world_from_model, const EdgePredictionOptions& options,
                                     PredictionWorkspace& workspace, PredictedEdges& out) const {
  validate(sensor, "<predict>", "sensor");
  validate_edge_options(options);
  const Rigid3 sensor_from_model = sensor_from_world * world_from_model;
  RunSearch how;
  how.centre_in_model = sensor_from_model.inverse().translation;
  how.light_in_model = world_from_model.rotation.conjugate() * options.light_in_world.normalized();
  how.length_px = [&](const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) -> std::optional<double> {
    const auto a_px = project(sensor, sensor_from_model * p0);
    const auto b_px = project(sensor, sensor_from_model * p1);
    if (!a_px || !b_px) return std::nullopt;
    return (*b_px - *a_px).norm();
  };
  how.with_occluders = occluders_ != nullptr;
  how.centre_in_world = sensor_from_world.inverse().translation;
  how.world_from_model_r = world_from_model.rotation_matrix();
  how.options = &options;
  VisibleRuns& runs = workspace.buffers_->runs;
  find_runs(how, workspace, runs);
  project_runs(runs, sensor, sensor_from_world, world_from_model, out);
}

void FeaturePredictor::visible_runs(const Eigen::Vector3d& centre_in_model, double focal_px,
                                    const Eigen::Vector3d& light_in_model, const EdgePredictionOptions& options,
                                    PredictionWorkspace& workspace, VisibleRuns& out) const {
  validate_edge_options(options);
  if (has_occluders())
    throw std::logic_error("FeaturePredictor::visible_runs: occluders need a pose (use predict_edges)");
  if (!centre_in_model.allFinite() || !(focal_px > 0) || !std::isfinite(focal_px) || !light_in_model.allFinite())
    throw InputError("<predict>", "visible_runs", "centre and light must be finite, focal_px finite and positive");
  RunSearch how;
  how.centre_in_model = centre_in_model;
  how.light_in_model = light_in_model.normalized();
  how.length_px = [&](const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) -> std::optional<double> {
    const Eigen::Vector3d ray = 0.5 * (p0 + p1) - centre_in_model;
    const double dist = ray.norm();
    if (!(dist > 0)) return std::nullopt;
    const Eigen::Vector3d e = p1 - p0;
    const Eigen::Vector3d r = ray / dist;
    return focal_px * (e - e.dot(r) * r).norm() / dist;
  };
  how.options = &options;
  find_runs(how, workspace, out);
}

SampledSurface FeaturePredictor::sample_surface(const Pinhole& range_sensor, const Rigid3& range_from_world,
                                                const Rigid3& world_from_model,
                                                const SurfaceSampleOptions& options) const {
  PredictionWorkspace ws;
  SampledSurface out;
  sample_surface(range_sensor, range_from_world, world_from_model, options, ws, out);
  return out;
}

void FeaturePredictor::sample_surface(const Pinhole& range_sensor, const Rigid3& range_from_world,
                                      const Rigid3& world_from_model, const SurfaceSampleOptions& options,
                                      PredictionWorkspace& workspace, SampledSurface& out) const {
  validate(range_sensor, "<predict>", "range_sensor");
  if (!(options.occluder_tolerance_m >= 0))
    throw InputError("<predict>", "occluder_tolerance_m", "must be >= 0");
  const Impl& im = *impl_;
  const RayScene& scene = surface_ ? surface_->scene : im.scene;
  PredictionWorkspace::Buffers& ws = *workspace.buffers_;
  const int w = range_sensor.width, h = range_sensor.height;
  out.width = w;
  out.height = h;
  out.samples.clear();
  out.rays_cast = 0;

  if (ws.directions_for != range_sensor || ws.directions.size() != static_cast<std::size_t>(w) * h) {
    ws.directions.resize(static_cast<std::size_t>(w) * h);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        ws.directions[static_cast<std::size_t>(v) * w + u] = pixel_to_ray(range_sensor, Eigen::Vector2d(u, v));
    ws.directions_for = range_sensor;
  }

  const Rigid3 sensor_from_model = range_from_world * world_from_model;
  const Rigid3 model_from_sensor = sensor_from_model.inverse();
  const Eigen::Vector3d centre_in_model = model_from_sensor.translation;
  const Eigen::Matrix3d model_from_sensor_r = model_from_sensor.rotation_matrix();

  // Only pixels inside the projected bounding box can hit the model: without lens
  // distortion, a point inside the box projects inside the convex hull of the
  // projected corners. Most of a LADAR frame is background, so this saves most rays.
  int u0 = 0, u1 = w - 1, v0 = 0, v1 = h - 1;
  if (surface_ ? surface_->empty : im.model.vertices.empty()) return;
  if (range_sensor.distortion.is_zero()) {
    const Eigen::Vector3d lo = surface_ ? surface_->lo : im.model.bbox_min(), hi = surface_ ? surface_->hi : im.model.bbox_max();
    double umin = std::numeric_limits<double>::infinity(), vmin = umin, umax = -umin, vmax = -umin;
    bool all_in_front = true;
    for (int i = 0; i < 8 && all_in_front; ++i) {
      const Eigen::Vector3d corner(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
      const auto px = project(range_sensor, sensor_from_model * corner);
      if (!px) {
        all_in_front = false;
        break;
      }
      umin = std::min(umin, px->x());
      umax = std::max(umax, px->x());
      vmin = std::min(vmin, px->y());
      vmax = std::max(vmax, px->y());
    }
    if (all_in_front) {
      // One pixel of margin against rounding (float BVH, the corner projections).
      // Compared in double and cast only once inside the image: a pose far off
      // axis projects its corners to 1e20 px.
      const double du0 = std::max(0.0, std::floor(umin) - 1), dv0 = std::max(0.0, std::floor(vmin) - 1);
      const double du1 = std::min<double>(w - 1, std::ceil(umax) + 1), dv1 = std::min<double>(h - 1, std::ceil(vmax) + 1);
      if (!(du0 <= du1 && dv0 <= dv1)) return;  // the model is off the image
      u0 = static_cast<int>(du0);
      v0 = static_cast<int>(dv0);
      u1 = static_cast<int>(du1);
      v1 = static_cast<int>(dv1);
    }
  }

  ws.rays_model.clear();
  ws.pixel_of_ray.clear();
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const int pixel = v * w + u;
      Ray r;
      r.origin = centre_in_model;
      r.direction = model_from_sensor_r * ws.directions[static_cast<std::size_t>(pixel)];
      ws.rays_model.push_back(r);
      ws.pixel_of_ray.push_back(pixel);
    }
  ws.hits.resize(ws.rays_model.size());
  out.rays_cast = ws.rays_model.size();
  scene.intersect(ws.rays_model, ws.hits, CastMode::packet16);

  if (occluders_) {
    // World-frame rays from the sensor centre to just short of each model hit.
    const Eigen::Vector3d centre_in_world = range_from_world.inverse().translation;
    const Eigen::Matrix3d world_from_model_r = world_from_model.rotation_matrix();
    ws.rays_world.clear();
    ws.hit_rays.clear();
    for (std::size_t i = 0; i < ws.hits.size(); ++i) {
      if (!ws.hits[i]) continue;
      Ray r;
      r.origin = centre_in_world;
      r.direction = world_from_model_r * ws.rays_model[i].direction;
      r.t_far = std::max(0.0, ws.hits[i]->t - options.occluder_tolerance_m);
      ws.rays_world.push_back(r);
      ws.hit_rays.push_back(static_cast<int>(i));
    }
    ws.blocked_world.resize(ws.rays_world.size());
    occluders_->occluded(ws.rays_world, ws.blocked_world, CastMode::packet16);
    for (std::size_t k = 0; k < ws.hit_rays.size(); ++k)
      if (ws.blocked_world[k]) ws.hits[static_cast<std::size_t>(ws.hit_rays[k])].reset();
  }

  for (std::size_t i = 0; i < ws.hits.size(); ++i) {
    const auto& hit = ws.hits[i];
    if (!hit) continue;
    SurfaceSample s;
    s.u = ws.pixel_of_ray[i] % w;
    s.v = ws.pixel_of_ray[i] / w;
    // The ray starts at the sensor centre with a unit direction, so t is the range D.
    s.range_m = hit->t;
    s.p_in_world = world_from_model * hit->point;
    s.p_in_sensor = sensor_from_model * hit->point;
    s.face = hit->face_id;
    s.surface = hit->surface_id;
    out.samples.push_back(s);
  }
}

}  // namespace mv
