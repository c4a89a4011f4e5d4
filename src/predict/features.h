// predict/features.h
// Visible model features for a pose (paper §3.3, §6.1.1): the two feature sets that
// recognition matches and that every display draws.
//   1. Edges: silhouette edges (between a face turned toward the sensor and one
//      turned away, or a boundary edge of a front face) and internal edges (creases
//      whose two faces are both front-facing and whose shading under the light
//      differs by more than a threshold), clipped to their visible parts by ray
//      casting against the model itself and any occluders (terrain, clutter).
//   2. Sampled surface points: the model ray traced with the range sensor's geometry
//      (one ray per range pixel centre), each sample keeping its 3-D point, range,
//      face and surface.
//
// Frames: the model frame M (model/model.h) is placed in the world W by
// world_from_model; a sensor's pose is sensor_from_world (sensor/rig.h). All
// positions in metres.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"
#include "model/model.h"
#include "raycast/ray_scene.h"

namespace mv {

enum class EdgeKind { silhouette, internal };

// A visible piece of a model edge.
struct PredictedEdge {
  int edge = 0;                // index into Model::edges
  // Where the run lies on the model edge: the sub-segment runs from
  // v0 + s0 (v1 - v0) to v0 + s1 (v1 - v0) (Edge::v0, v1), 0 <= s0 <= s1 <= 1.
  double s0 = 0, s1 = 1;
  EdgeKind kind = EdgeKind::silhouette;
  Eigen::Vector3d a_in_world;  // visible sub-segment end points, world frame, metres
  Eigen::Vector3d b_in_world;
  Eigen::Vector2d a_pixel;     // the same end points projected into the sensor (eq 8), pixels
  Eigen::Vector2d b_pixel;
  // Unit normal of the image segment pointing away from the model's interior side
  // (toward the background for a silhouette; toward the darker face for an internal
  // edge), pixels; for oriented gradient matching.
  //   silhouette: points away from the side of the line where the front face's
  //               interior projects (so toward the background, or toward whatever
  //               the back face was in front of);
  //   internal:   points toward the side where the darker face projects, darker =
  //               the smaller n . L (unclamped Lambertian term, L = light_in_world).
  // Computed at the run's midpoint from the linearised pinhole (lens distortion does
  // not change the side).
  Eigen::Vector2d outward_normal_pixel;
};

struct EdgePredictionOptions {
  // Light direction (world frame, unit, pointing from the surface toward the light).
  Eigen::Vector3d light_in_world = Eigen::Vector3d(0.3, 0.9, 0.3).normalized();
  // An internal crease is kept when |n_a . L - n_b . L| exceeds this (Lambertian shading difference).
  double shading_threshold = 0.15;
  // Edges are tested for visibility at this many sample points per 10 image pixels of length (at least 2).
  double visibility_samples_per_10px = 4.0;
  // A sample is hidden when something lies closer to the sensor than (its distance - this).
  double visibility_tolerance_m = 0.02;
  // Each visibility sample is moved this far (metres, >= 0) off the edge before its ray is
  // cast: outward along the visible face's normal (a silhouette's front face; the mean
  // normal of an internal edge's two faces) and toward the sensor. Why: a silhouette ray
  // grazes its own front face, and merged faces are planar only to the BREP's coplanar
  // tolerance (1 mm by default), so without the offset a face could hide its own edge.
  // 5 mm is 0.05 px for the Fort Carson colour camera at 100 m.
  double visibility_nudge_m = 0.005;
  // Where a run of visible samples meets a hidden one, the boundary is bisected until
  // the uncertain piece projects shorter than this many pixels (> 0).
  double boundary_precision_px = 0.25;
  // Cap on visibility samples per edge (an edge very close to the sensor), >= 2.
  int max_samples_per_edge = 2048;
  bool operator==(const EdgePredictionOptions&) const = default;
};

// Edges are not clipped to the image rectangle: a pixel may lie outside the image.
struct PredictedEdges {
  std::vector<PredictedEdge> edges;  // visible runs, ordered by edge index, then along the edge
  std::size_t hidden_edges = 0;  // candidate edges entirely hidden
  std::size_t behind_sensor = 0; // candidate edges with an end point behind the sensor, skipped
  std::size_t rays_cast = 0;     // visibility rays cast (batched samples + boundary bisection), per scene
};

// The pose-free half of an edge prediction: which runs of which model edges are
// visible from a sensor centre, in the model frame alone. A local search re-poses the
// model by centimetres and tenths of a degree, which moves a visibility boundary by far
// less than a pixel, so runs found from one centre may be re-projected for nearby poses
// (FeaturePredictor::visible_runs, project_runs; match/visibility_cache.h).
struct EdgeRun {
  int edge = 0;                // index into Model::edges
  double s0 = 0, s1 = 1;       // the run on the edge, as PredictedEdge::s0, s1
  EdgeKind kind = EdgeKind::silhouette;
  // The face whose interior direction fixes the outward normal (PredictedEdge::
  // outward_normal_pixel): the front face of a silhouette, the darker face of an
  // internal edge. True: Edge::face_a, false: face_b.
  bool reference_is_face_a = true;
};
struct VisibleRuns {
  std::vector<EdgeRun> runs;     // ordered by edge index, then along the edge
  std::size_t hidden_edges = 0;  // candidate edges entirely hidden
  std::size_t behind_sensor = 0; // candidate edges with an end point behind the sensor, skipped
  std::size_t rays_cast = 0;     // visibility rays cast
};

// One sampled surface point: the model hit through one range pixel centre.
struct SurfaceSample {
  int u = 0, v = 0;            // range pixel
  Eigen::Vector3d p_in_world;  // hit point, world frame, metres
  Eigen::Vector3d p_in_sensor; // the same point in the range sensor's frame
  double range_m = 0;          // distance from the range sensor's centre, metres (the D of eq 13)
  int face = 0;                // Model::faces index
  int surface = 0;             // Model::surfaces index
};

struct SurfaceSampleOptions {
  // With occluders set, a model hit is dropped when an occluder lies closer to the
  // sensor than (its range - this), metres.
  double occluder_tolerance_m = 0.02;
};

struct SampledSurface {
  int width = 0, height = 0;           // the range sensor's size
  std::vector<SurfaceSample> samples;  // only pixels whose ray hits the model, in row-major order
  std::size_t rays_cast = 0;           // pixel rays cast against the model (the bounding-box window)
};

// Reusable scratch memory for FeaturePredictor (ray and hit buffers, per-face flags,
// cached pixel directions), so that repeated predictions do not allocate once the
// buffers have grown. One workspace per thread: it is not safe to share one between
// concurrent calls. Any workspace works with any predictor.
class PredictionWorkspace {
 public:
  PredictionWorkspace();
  ~PredictionWorkspace();
  PredictionWorkspace(PredictionWorkspace&&) noexcept;
  PredictionWorkspace& operator=(PredictionWorkspace&&) noexcept;
  PredictionWorkspace(const PredictionWorkspace&) = delete;
  PredictionWorkspace& operator=(const PredictionWorkspace&) = delete;

 private:
  friend class FeaturePredictor;
  struct Buffers;
  std::unique_ptr<Buffers> buffers_;
};

// Predicts features of one model for any number of poses. Builds the model's BVH once
// (in the model frame; rays are carried into it), so a pose change costs only the
// ray casts.
//
// For a pose, with sensor_from_model = sensor_from_world * world_from_model:
//   the sensor centre in the model frame c = sensor_from_model.inverse().translation;
//   face f is front-facing when (c - x) . n_f > 0 for a point x on it
//   (n_f . c > Face::offset).
// Visibility rays start at the sensor centre: in the model frame against the model,
// and in the world frame against the occluders.
//
// Copies share the model and its BVH (and copy the occluder pointer). All queries are
// const and thread-safe (give each thread its own PredictionWorkspace); the ray
// batches use RayScene's oneTBB splitting, so they run on the caller's task arena.
class FeaturePredictor {
 public:
  // Copies `model`. Throws InputError as RayScene for a bad model mesh.
  explicit FeaturePredictor(const Model& model, RayDevice device = RayDevice());
  // Edges from `model`, range samples (sample_surface) from `surface_model`: another
  // model of the same object in the same model frame, e.g. the mesh as the user gave it
  // beside its reduction to the sensor (model/reduce.h), whose simplification can open
  // or shrink parts by more than a range pixel; a ray cast costs about the same on
  // either (Embree's BVH). The samples' face and surface ids are surface_model's.
  FeaturePredictor(const Model& model, const Model& surface_model, RayDevice device = RayDevice());
  // Optional extra occluders in the world frame (terrain, clutter), e.g. the simulator's
  // scene. Not owned; must outlive the predictor's use. nullptr = model only. The
  // occluder scene must not contain this model itself (its own faces would hide it).
  void set_occluders(const RayScene* occluders_in_world);
  bool has_occluders() const { return occluders_ != nullptr; }

  // The visible silhouette and internal edges of the model posed by world_from_model
  // in `sensor` posed by sensor_from_world (x_in_sensor = sensor_from_world * x_in_world).
  // Candidate edges with an end point at or behind the sensor's image plane are
  // skipped and counted in behind_sensor.
  PredictedEdges predict_edges(const Pinhole& sensor, const Rigid3& sensor_from_world, const Rigid3& world_from_model,
                               const EdgePredictionOptions& options = {}) const;
  // The same, writing into `out` (cleared first, capacity kept) with `workspace`'s buffers.
  void predict_edges(const Pinhole& sensor, const Rigid3& sensor_from_world, const Rigid3& world_from_model,
                     const EdgePredictionOptions& options, PredictionWorkspace& workspace, PredictedEdges& out) const;

  // The visible runs seen from a sensor centre `centre_in_model` (model frame, metres)
  // under a light `light_in_model` (model frame, unit, toward the light), with no pose
  // or image: the same facing, shading and visibility tests as predict_edges, but each
  // edge's length in pixels (which sets its visibility samples and the boundaries'
  // bisection) is taken as focal_px times the edge's length across the line of sight
  // over its midpoint's distance from the centre, the projection's length for a
  // sensor looking at it. A pure function of its arguments. Occluders need a pose:
  // throws std::logic_error when set_occluders gave some.
  void visible_runs(const Eigen::Vector3d& centre_in_model, double focal_px, const Eigen::Vector3d& light_in_model,
                    const EdgePredictionOptions& options, PredictionWorkspace& workspace, VisibleRuns& out) const;
  // Runs posed and projected into `sensor` as predict_edges does (end points, pixels
  // and outward normals at this pose). A run with an end point at or behind the image
  // plane is skipped and its edge counted in behind_sensor, besides the runs' own;
  // hidden_edges and rays_cast are the runs'.
  void project_runs(const VisibleRuns& runs, const Pinhole& sensor, const Rigid3& sensor_from_world,
                    const Rigid3& world_from_model, PredictedEdges& out) const;

  // One ray per range pixel centre (pixel_to_ray of range_sensor, range_from_world as
  // above); the pixels whose ray hits the model (and no occluder first). Pixels outside
  // the projection of the model's bounding box are not cast (they cannot hit it).
  SampledSurface sample_surface(const Pinhole& range_sensor, const Rigid3& range_from_world,
                                const Rigid3& world_from_model, const SurfaceSampleOptions& options = {}) const;
  void sample_surface(const Pinhole& range_sensor, const Rigid3& range_from_world, const Rigid3& world_from_model,
                      const SurfaceSampleOptions& options, PredictionWorkspace& workspace, SampledSurface& out) const;

  const Model& model() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
  // predict_edges' and visible_runs' shared core: facing, shading, visibility samples
  // and bisection for one sensor centre (features.cc).
  struct RunSearch;
  void find_runs(const RunSearch& how, PredictionWorkspace& workspace, VisibleRuns& out) const;
  struct Surface;
  std::shared_ptr<const Surface> surface_;  // sample_surface's model, when not impl_'s
  const RayScene* occluders_ = nullptr;  // not owned; see set_occluders
};

}  // namespace mv
