// raycast/ray_scene.h
// A ray-tracing scene: an Embree 3 BVH over triangle meshes that all live in one
// frame (the world frame W of the caller: metres, model/world +y up). Several
// independent scenes may exist at once (e.g. "model only" for feature prediction
// and "model + terrain + clutter" for simulation); they may share one RayDevice.
//
// A ray is x(t) = origin + t direction with a unit direction, so t is metres.
// Queries are const and thread-safe; the batch queries split the work over oneTBB
// and cast 16-ray packets (rtcIntersect16 / rtcOccluded16) over consecutive rays,
// so callers should put rays that are close in direction next to each other (for
// pixel rays: neighbouring pixels of a row).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "geometry/rigid3.h"
#include "model/model.h"

namespace mv {

struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();        // scene frame, metres
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();    // scene frame; normalised on use
  double t_near = 0;                                       // metres: hits closer are ignored
  double t_far = std::numeric_limits<double>::infinity();  // metres: hits farther are ignored
};

struct Hit {
  double t = 0;                                     // metres along the unit ray
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // origin + t direction, scene frame, metres
  // Unit geometric normal of the triangle hit, scene frame, from its winding
  // (counter-clockwise seen from outside = outward). Not flipped toward the ray:
  // normal.dot(direction) > 0 means the back of the triangle was hit.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  int object_id = 0;   // the TriangleMesh's object_id
  int face_id = 0;     // the triangle's face id (a BREP face index for models)
  int surface_id = 0;  // the triangle's surface id (a Model::surfaces index for models)
  int mesh = 0;        // which mesh of the scene (index into the constructor's vector)
  int triangle = 0;    // triangle index within that mesh
};

// A compact closest hit for hot loops (the simulator's per-pixel casting): what Hit
// holds minus the derived point (origin + t unit direction, which the caller can form
// from its own ray) and the face id. mesh < 0 = the ray missed (nothing else is set).
// t and normal are exactly Hit::t and Hit::normal in single precision.
struct HitRecord {
  float t = 0;                                       // metres along the unit ray
  int mesh = -1;                                     // Hit::mesh, or -1 for a miss
  int triangle = 0;                                  // Hit::triangle
  int object_id = 0;                                 // Hit::object_id
  int surface_id = 0;                                // Hit::surface_id
  Eigen::Vector3f normal = Eigen::Vector3f::UnitY(); // Hit::normal (unit, geometric, scene frame)
  bool hit() const { return mesh >= 0; }
};

// 16 rays in single precision, structure of arrays (what Embree's packet queries
// take), for callers that generate rays in bulk and want no per-ray conversion:
// lane j is x(t) = org[j] + t dir[j], scene frame, metres. Directions must be unit
// (they are not normalised here), so t is metres.
struct alignas(64) RayPacket16 {
  float org_x[16], org_y[16], org_z[16];  // scene frame, metres
  float dir_x[16], dir_y[16], dir_z[16];  // scene frame, unit
  float t_near[16], t_far[16];            // metres; t_far may be +infinity
  void set(int j, const Eigen::Vector3f& origin, const Eigen::Vector3f& unit_direction, float near = 0,
           float far = std::numeric_limits<float>::infinity()) {
    org_x[j] = origin.x(), org_y[j] = origin.y(), org_z[j] = origin.z();
    dir_x[j] = unit_direction.x(), dir_y[j] = unit_direction.y(), dir_z[j] = unit_direction.z();
    t_near[j] = near, t_far[j] = far;
  }
};

// A triangle mesh in the scene frame with ids that hits report.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;      // scene frame, metres
  std::vector<std::array<int, 3>> triangles;  // vertex indices, counter-clockwise from outside
  std::vector<int> face_ids;                  // one per triangle, or empty (all 0)
  std::vector<int> surface_ids;               // one per triangle, or empty (all 0)
  int object_id = 0;                          // 0 = background by ModelView's convention, 1.. = objects
};

// Every triangle of every face of `model`, moved into the scene frame:
//   vertex_in_world = world_from_model * vertex_in_model       (metres)
// face_ids = the BREP face index, surface_ids = Face::surface.
TriangleMesh mesh_from_model(const Model& model, const Rigid3& world_from_model, int object_id);

// A shared handle to one Embree device (threads, memory). Copies share the device.
class RayDevice {
 public:
  // Throws std::runtime_error when Embree cannot create a device.
  RayDevice();
  struct Impl;
  const std::shared_ptr<Impl>& impl() const { return impl_; }

 private:
  std::shared_ptr<Impl> impl_;
};

// How the batch queries cast: 16-ray packets (the default) or one ray at a time
// (the baseline the benchmark compares against). Both give identical results.
enum class CastMode { packet16, single };

class RayScene {
 public:
  // Builds the BVH over `meshes` (mesh i reports Hit::mesh == i). Throws
  // InputError("<ray scene>", "meshes[i]....", problem) for a vertex index out of
  // range, a non-finite vertex, or face_ids / surface_ids whose size is neither 0
  // nor the triangle count. Empty meshes are allowed (nothing to hit).
  explicit RayScene(std::vector<TriangleMesh> meshes, RayDevice device = RayDevice());
  ~RayScene();
  RayScene(RayScene&&) noexcept;
  RayScene& operator=(RayScene&&) noexcept;
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // The closest hit within [t_near, t_far], or empty.
  std::optional<Hit> intersect(const Ray& ray) const;
  // True when anything lies within [t_near, t_far] (shadow rays).
  bool occluded(const Ray& ray) const;

  // hits[i] = intersect(rays[i]); sizes must match (std::invalid_argument otherwise).
  void intersect(std::span<const Ray> rays, std::span<std::optional<Hit>> hits,
                 CastMode mode = CastMode::packet16) const;
  std::vector<std::optional<Hit>> intersect(std::span<const Ray> rays, CastMode mode = CastMode::packet16) const;
  // blocked[i] = occluded(rays[i]) ? 1 : 0; sizes must match.
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> blocked, CastMode mode = CastMode::packet16) const;

  // At most 16 rays cast as ONE packet in the calling thread, for callers that split
  // the work themselves (e.g. per image tile inside their own parallel loop). Throws
  // std::invalid_argument for more than 16 rays or mismatched sizes.
  void intersect_packet(std::span<const Ray> rays, std::span<std::optional<Hit>> hits) const;
  void occluded_packet(std::span<const Ray> rays, std::span<std::uint8_t> blocked) const;
  // As intersect_packet, into compact records (no std::optional<Hit> per ray): the
  // same hits, for callers that cast millions of rays a frame.
  void intersect_packet_records(std::span<const Ray> rays, std::span<HitRecord> hits) const;
  // The first n <= 16 lanes of `rays` as ONE packet in the calling thread, into
  // hits[0..n) / blocked[0..n). `coherent`: the rays are close in origin and direction
  // (pixel rays of a small image tile, shadow rays toward the sun from them), an
  // Embree traversal hint only. Throws std::invalid_argument for n > 16 or outputs
  // shorter than n.
  void intersect_packet_records(const RayPacket16& rays, std::size_t n, std::span<HitRecord> hits,
                                bool coherent = true) const;
  void occluded_packet(const RayPacket16& rays, std::size_t n, std::span<std::uint8_t> blocked,
                       bool coherent = true) const;
  // As the batch intersect (16-ray packets over oneTBB), into compact records.
  void intersect_records(std::span<const Ray> rays, std::span<HitRecord> hits) const;

  std::size_t mesh_count() const;
  const TriangleMesh& mesh(std::size_t i) const;
  std::size_t triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mv
