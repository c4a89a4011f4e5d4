#include "raycast/ray_scene.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "geometry/error.h"

namespace mv {

struct RayDevice::Impl {
  RTCDevice device = nullptr;
  Impl() {
    device = rtcNewDevice(nullptr);
    if (!device) throw std::runtime_error("Embree: cannot create a device (error " +
                                          std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  }
  ~Impl() { rtcReleaseDevice(device); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

RayDevice::RayDevice() : impl_(std::make_shared<Impl>()) {}

TriangleMesh mesh_from_model(const Model& model, const Rigid3& world_from_model, int object_id) {
  TriangleMesh mesh;
  mesh.object_id = object_id;
  mesh.vertices.reserve(model.vertices.size());
  for (const auto& v : model.vertices) mesh.vertices.push_back((world_from_model * v).cast<float>());
  for (std::size_t f = 0; f < model.faces.size(); ++f) {
    for (const auto& tri : model.faces[f].triangles) {
      mesh.triangles.push_back(tri);
      mesh.face_ids.push_back(static_cast<int>(f));
      mesh.surface_ids.push_back(model.faces[f].surface);
    }
  }
  return mesh;
}

namespace {

// Per-mesh data a hit needs that Embree does not keep: ids and unit normals.
struct MeshData {
  TriangleMesh mesh;
  std::vector<Eigen::Vector3f> normals;  // unit, per triangle
};

void validate_mesh(const TriangleMesh& m, std::size_t index) {
  const std::string key = "meshes[" + std::to_string(index) + "]";
  const auto n_tri = m.triangles.size();
  if (!m.face_ids.empty() && m.face_ids.size() != n_tri)
    throw InputError("<ray scene>", key + ".face_ids",
                     "has " + std::to_string(m.face_ids.size()) + " ids for " + std::to_string(n_tri) + " triangles");
  if (!m.surface_ids.empty() && m.surface_ids.size() != n_tri)
    throw InputError("<ray scene>", key + ".surface_ids",
                     "has " + std::to_string(m.surface_ids.size()) + " ids for " + std::to_string(n_tri) +
                         " triangles");
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (!m.vertices[i].allFinite())
      throw InputError("<ray scene>", key + ".vertices[" + std::to_string(i) + "]", "is not finite");
  const auto n_vert = static_cast<long long>(m.vertices.size());
  for (std::size_t t = 0; t < n_tri; ++t)
    for (int c = 0; c < 3; ++c)
      if (m.triangles[t][c] < 0 || m.triangles[t][c] >= n_vert)
        throw InputError("<ray scene>", key + ".triangles[" + std::to_string(t) + "]",
                         "vertex index " + std::to_string(m.triangles[t][c]) + " out of range [0, " +
                             std::to_string(n_vert) + ")");
}

RTCRay to_rtc(const Ray& r, const Eigen::Vector3d& d) {
  RTCRay out;
  out.org_x = static_cast<float>(r.origin.x());
  out.org_y = static_cast<float>(r.origin.y());
  out.org_z = static_cast<float>(r.origin.z());
  out.dir_x = static_cast<float>(d.x());
  out.dir_y = static_cast<float>(d.y());
  out.dir_z = static_cast<float>(d.z());
  out.tnear = static_cast<float>(r.t_near);
  out.tfar = std::isinf(r.t_far) ? std::numeric_limits<float>::infinity() : static_cast<float>(r.t_far);
  out.time = 0;
  out.mask = 0xFFFFFFFFu;
  out.id = 0;
  out.flags = 0;
  return out;
}
RTCRay to_rtc(const Ray& r) { return to_rtc(r, r.direction.normalized()); }

// Loads ray r (unit direction d) into lane j of a 16-packet.
void load_lane(RTCRay16& p, int j, const Ray& r, const Eigen::Vector3d& d) {
  p.org_x[j] = static_cast<float>(r.origin.x());
  p.org_y[j] = static_cast<float>(r.origin.y());
  p.org_z[j] = static_cast<float>(r.origin.z());
  p.dir_x[j] = static_cast<float>(d.x());
  p.dir_y[j] = static_cast<float>(d.y());
  p.dir_z[j] = static_cast<float>(d.z());
  p.tnear[j] = static_cast<float>(r.t_near);
  p.tfar[j] = std::isinf(r.t_far) ? std::numeric_limits<float>::infinity() : static_cast<float>(r.t_far);
  p.time[j] = 0;
  p.mask[j] = 0xFFFFFFFFu;
  p.id[j] = 0;
  p.flags[j] = 0;
}

// Fills lane j of a 16-packet that carries no ray. The valid mask alone is not enough:
// on a CPU without AVX-512, Embree 3 casts a 16-packet as a ray stream that ignores the
// mask and takes every lane whose tnear <= tfar (rtcore.cpp -> RayStreamFilter), so an
// uninitialised lane is traced (and trips Embree's asserts). tfar = -inf < tnear = 0
// makes the lane invalid under both rules.
void idle_lane(RTCRay16& p, int j) {
  p.org_x[j] = p.org_y[j] = p.org_z[j] = 0;
  p.dir_x[j] = p.dir_y[j] = 0;
  p.dir_z[j] = 1;
  p.tnear[j] = 0;
  p.tfar[j] = -std::numeric_limits<float>::infinity();
  p.time[j] = 0;
  p.mask[j] = 0xFFFFFFFFu;
  p.id[j] = 0;
  p.flags[j] = 0;
}

// 16-ray packets per parallel task: enough to amortise scheduling, few enough to balance.
constexpr std::size_t kGrainPackets = 32;

}  // namespace

struct RayScene::Impl {
  RayDevice device;
  RTCScene scene = nullptr;
  std::vector<MeshData> meshes;
  std::size_t triangles = 0;

  explicit Impl(RayDevice d) : device(std::move(d)) {}
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }

  Hit make_hit(const Ray& r, const Eigen::Vector3d& unit_dir, float tfar, unsigned geom, unsigned prim) const {
    const MeshData& md = meshes[geom];
    Hit h;
    h.t = tfar;
    h.point = r.origin + h.t * unit_dir;
    h.normal = md.normals[prim].cast<double>();
    h.object_id = md.mesh.object_id;
    h.face_id = md.mesh.face_ids.empty() ? 0 : md.mesh.face_ids[prim];
    h.surface_id = md.mesh.surface_ids.empty() ? 0 : md.mesh.surface_ids[prim];
    h.mesh = static_cast<int>(geom);
    h.triangle = static_cast<int>(prim);
    return h;
  }

  std::optional<Hit> intersect1(const Ray& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    const Eigen::Vector3d d = r.direction.normalized();
    rh.ray = to_rtc(r, d);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    return make_hit(r, d, rh.ray.tfar, rh.hit.geomID, rh.hit.primID);
  }

  bool occluded1(const Ray& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray = to_rtc(r);
    rtcOccluded1(scene, &ctx, &ray);
    // Embree marks an occluded ray by setting tfar to -inf.
    return ray.tfar < 0;
  }

  void record(HitRecord& out, float tfar, unsigned geom, unsigned prim) const {
    const MeshData& md = meshes[geom];
    out.t = tfar;
    out.mesh = static_cast<int>(geom);
    out.triangle = static_cast<int>(prim);
    out.object_id = md.mesh.object_id;
    out.surface_id = md.mesh.surface_ids.empty() ? 0 : md.mesh.surface_ids[prim];
    out.normal = md.normals[prim];
  }

  // Casts up to 16 rays as one packet; then emit(j, unit direction, tfar, geomID, primID)
  // for every lane j < n (geomID RTC_INVALID_GEOMETRY_ID for a miss).
  template <class Emit>
  void cast16(const Ray* rays, std::size_t n, const Emit& emit) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    std::array<Eigen::Vector3d, 16> dirs;
    for (int j = 0; j < 16; ++j) {
      const bool on = static_cast<std::size_t>(j) < n;
      valid[j] = on ? -1 : 0;
      if (on) {
        dirs[j] = rays[j].direction.normalized();
        load_lane(rh.ray, j, rays[j], dirs[j]);
      } else {
        idle_lane(rh.ray, static_cast<int>(j));
      }
      rh.hit.geomID[j] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID[j] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][j] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, scene, &ctx, &rh);
    for (std::size_t j = 0; j < n; ++j) emit(j, dirs[j], rh.ray.tfar[j], rh.hit.geomID[j], rh.hit.primID[j]);
  }

  void intersect16(const Ray* rays, std::size_t n, std::optional<Hit>* out) const {
    cast16(rays, n, [&](std::size_t j, const Eigen::Vector3d& d, float tfar, unsigned geom, unsigned prim) {
      if (geom == RTC_INVALID_GEOMETRY_ID)
        out[j].reset();
      else
        out[j] = make_hit(rays[j], d, tfar, geom, prim);
    });
  }

  void records16(const Ray* rays, std::size_t n, HitRecord* out) const {
    cast16(rays, n, [&](std::size_t j, const Eigen::Vector3d&, float tfar, unsigned geom, unsigned prim) {
      if (geom == RTC_INVALID_GEOMETRY_ID)
        out[j].mesh = -1;
      else
        record(out[j], tfar, geom, prim);
    });
  }

  // Loads the first n lanes of a float packet (the rest invalid).
  static void load(const RayPacket16& in, std::size_t n, RTCRay16& p, int* valid) {
    std::memcpy(p.org_x, in.org_x, sizeof p.org_x);
    std::memcpy(p.org_y, in.org_y, sizeof p.org_y);
    std::memcpy(p.org_z, in.org_z, sizeof p.org_z);
    std::memcpy(p.dir_x, in.dir_x, sizeof p.dir_x);
    std::memcpy(p.dir_y, in.dir_y, sizeof p.dir_y);
    std::memcpy(p.dir_z, in.dir_z, sizeof p.dir_z);
    std::memcpy(p.tnear, in.t_near, sizeof p.tnear);
    std::memcpy(p.tfar, in.t_far, sizeof p.tfar);
    for (std::size_t j = 0; j < 16; ++j) {
      valid[j] = j < n ? -1 : 0;
      p.time[j] = 0;
      p.mask[j] = 0xFFFFFFFFu;
      p.id[j] = 0;
      p.flags[j] = 0;
      if (j >= n) idle_lane(p, static_cast<int>(j));
    }
  }

  void records16(const RayPacket16& rays, std::size_t n, HitRecord* out, bool coherent) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    load(rays, n, rh.ray, valid);
    for (int j = 0; j < 16; ++j) {
      rh.hit.geomID[j] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID[j] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][j] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, scene, &ctx, &rh);
    for (std::size_t j = 0; j < n; ++j) {
      if (rh.hit.geomID[j] == RTC_INVALID_GEOMETRY_ID)
        out[j].mesh = -1;
      else
        record(out[j], rh.ray.tfar[j], rh.hit.geomID[j], rh.hit.primID[j]);
    }
  }

  void occluded16(const RayPacket16& rays, std::size_t n, std::uint8_t* out, bool coherent) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    alignas(64) RTCRay16 p;
    alignas(64) int valid[16];
    load(rays, n, p, valid);
    rtcOccluded16(valid, scene, &ctx, &p);
    for (std::size_t j = 0; j < n; ++j) out[j] = p.tfar[j] < 0 ? 1 : 0;
  }

  void occluded16(const Ray* rays, std::size_t n, std::uint8_t* out) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    RTCRay16 p;
    alignas(64) int valid[16];
    for (int j = 0; j < 16; ++j) {
      const bool on = static_cast<std::size_t>(j) < n;
      valid[j] = on ? -1 : 0;
      if (on)
        load_lane(p, j, rays[j], rays[j].direction.normalized());
      else
        idle_lane(p, j);
    }
    rtcOccluded16(valid, scene, &ctx, &p);
    for (std::size_t j = 0; j < n; ++j) out[j] = p.tfar[j] < 0 ? 1 : 0;
  }
};

RayScene::RayScene(std::vector<TriangleMesh> meshes, RayDevice device) : impl_(std::make_unique<Impl>(std::move(device))) {
  for (std::size_t i = 0; i < meshes.size(); ++i) validate_mesh(meshes[i], i);
  RTCDevice dev = impl_->device.impl()->device;
  impl_->scene = rtcNewScene(dev);
  if (!impl_->scene) throw std::runtime_error("Embree: cannot create a scene");
  impl_->meshes.reserve(meshes.size());
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    MeshData md;
    md.mesh = std::move(meshes[i]);
    const TriangleMesh& m = md.mesh;
    md.normals.resize(m.triangles.size());
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const auto& tri = m.triangles[t];
      const Eigen::Vector3f n = (m.vertices[tri[1]] - m.vertices[tri[0]]).cross(m.vertices[tri[2]] - m.vertices[tri[0]]);
      const float len = n.norm();
      md.normals[t] = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitY();
    }
    impl_->triangles += m.triangles.size();
    if (m.triangles.empty()) {
      impl_->meshes.push_back(std::move(md));
      continue;  // nothing to hit; attaching by id keeps geometry id == mesh index for the rest
    }
    RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    {
      auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                             3 * sizeof(float), m.vertices.size()));
      auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                3 * sizeof(unsigned), m.triangles.size()));
      if (!vb || !ib) {
        rtcReleaseGeometry(geom);
        throw std::runtime_error("Embree: cannot allocate geometry buffers");
      }
      for (std::size_t v = 0; v < m.vertices.size(); ++v)
        for (int c = 0; c < 3; ++c) vb[3 * v + c] = m.vertices[v][c];
      for (std::size_t t = 0; t < m.triangles.size(); ++t)
        for (int c = 0; c < 3; ++c) ib[3 * t + c] = static_cast<unsigned>(m.triangles[t][c]);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(impl_->scene, geom, static_cast<unsigned>(i));
    rtcReleaseGeometry(geom);
    impl_->meshes.push_back(std::move(md));
  }
  rtcCommitScene(impl_->scene);
  const RTCError err = rtcGetDeviceError(dev);
  if (err != RTC_ERROR_NONE) throw std::runtime_error("Embree: scene build failed (error " + std::to_string(err) + ")");
}

RayScene::~RayScene() = default;
RayScene::RayScene(RayScene&&) noexcept = default;
RayScene& RayScene::operator=(RayScene&&) noexcept = default;

std::optional<Hit> RayScene::intersect(const Ray& ray) const { return impl_->intersect1(ray); }
bool RayScene::occluded(const Ray& ray) const { return impl_->occluded1(ray); }

void RayScene::intersect(std::span<const Ray> rays, std::span<std::optional<Hit>> hits, CastMode mode) const {
  if (rays.size() != hits.size()) throw std::invalid_argument("RayScene::intersect: rays and hits differ in size");
  // Tasks cover whole packets of 16 consecutive rays so packets never straddle tasks.
  const std::size_t packets = (rays.size() + 15) / 16;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, packets, kGrainPackets), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t p = r.begin(); p < r.end(); ++p) {
      const std::size_t i = 16 * p, n = std::min<std::size_t>(16, rays.size() - i);
      if (mode == CastMode::single) {
        for (std::size_t j = i; j < i + n; ++j) hits[j] = impl_->intersect1(rays[j]);
      } else {
        impl_->intersect16(rays.data() + i, n, hits.data() + i);
      }
    }
  });
}

std::vector<std::optional<Hit>> RayScene::intersect(std::span<const Ray> rays, CastMode mode) const {
  std::vector<std::optional<Hit>> hits(rays.size());
  intersect(rays, hits, mode);
  return hits;
}

void RayScene::occluded(std::span<const Ray> rays, std::span<std::uint8_t> blocked, CastMode mode) const {
  if (rays.size() != blocked.size()) throw std::invalid_argument("RayScene::occluded: rays and flags differ in size");
  const std::size_t packets = (rays.size() + 15) / 16;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, packets, kGrainPackets), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t p = r.begin(); p < r.end(); ++p) {
      const std::size_t i = 16 * p, n = std::min<std::size_t>(16, rays.size() - i);
      if (mode == CastMode::single) {
        for (std::size_t j = i; j < i + n; ++j) blocked[j] = impl_->occluded1(rays[j]) ? 1 : 0;
      } else {
        impl_->occluded16(rays.data() + i, n, blocked.data() + i);
      }
    }
  });
}

void RayScene::intersect_packet(std::span<const Ray> rays, std::span<std::optional<Hit>> hits) const {
  if (rays.size() > 16 || rays.size() != hits.size())
    throw std::invalid_argument("RayScene::intersect_packet: at most 16 rays, one hit slot each");
  if (!rays.empty()) impl_->intersect16(rays.data(), rays.size(), hits.data());
}

void RayScene::occluded_packet(std::span<const Ray> rays, std::span<std::uint8_t> blocked) const {
  if (rays.size() > 16 || rays.size() != blocked.size())
    throw std::invalid_argument("RayScene::occluded_packet: at most 16 rays, one flag each");
  if (!rays.empty()) impl_->occluded16(rays.data(), rays.size(), blocked.data());
}

void RayScene::intersect_packet_records(std::span<const Ray> rays, std::span<HitRecord> hits) const {
  if (rays.size() > 16 || rays.size() != hits.size())
    throw std::invalid_argument("RayScene::intersect_packet_records: at most 16 rays, one record each");
  if (!rays.empty()) impl_->records16(rays.data(), rays.size(), hits.data());
}

void RayScene::intersect_packet_records(const RayPacket16& rays, std::size_t n, std::span<HitRecord> hits,
                                        bool coherent) const {
  if (n > 16 || hits.size() < n)
    throw std::invalid_argument("RayScene::intersect_packet_records: at most 16 rays, one record each");
  if (n > 0) impl_->records16(rays, n, hits.data(), coherent);
}

void RayScene::occluded_packet(const RayPacket16& rays, std::size_t n, std::span<std::uint8_t> blocked,
                               bool coherent) const {
  if (n > 16 || blocked.size() < n) throw std::invalid_argument("RayScene::occluded_packet: at most 16 rays, one flag each");
  if (n > 0) impl_->occluded16(rays, n, blocked.data(), coherent);
}

void RayScene::intersect_records(std::span<const Ray> rays, std::span<HitRecord> hits) const {
  if (rays.size() != hits.size()) throw std::invalid_argument("RayScene::intersect_records: rays and hits differ in size");
  const std::size_t packets = (rays.size() + 15) / 16;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, packets, kGrainPackets), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t p = r.begin(); p < r.end(); ++p) {
      const std::size_t i = 16 * p, n = std::min<std::size_t>(16, rays.size() - i);
      impl_->records16(rays.data() + i, n, hits.data() + i);
    }
  });
}

std::size_t RayScene::mesh_count() const { return impl_->meshes.size(); }
const TriangleMesh& RayScene::mesh(std::size_t i) const { return impl_->meshes.at(i).mesh; }
std::size_t RayScene::triangle_count() const { return impl_->triangles; }

}  // namespace mv
