#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/error.h"
#include "geometry/fort_carson.h"
#include "raycast/pinhole_rays.h"
#include "raycast/ray_scene.h"

namespace mv {
namespace {

// An axis-aligned box as 12 outward-facing (counter-clockwise from outside)
// triangles; triangle 2f and 2f+1 form side f, which gets face id f and surface f % 2.
TriangleMesh box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int object_id) {
  TriangleMesh m;
  m.object_id = object_id;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  // Sides: -x, +x, -y, +y, -z, +z as quads (a, b, c, d) counter-clockwise from outside.
  const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (int f = 0; f < 6; ++f) {
    const auto& q = quads[f];
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
    for (int k = 0; k < 2; ++k) {
      m.face_ids.push_back(f);
      m.surface_ids.push_back(f % 2);
    }
  }
  return m;
}

Ray ray(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  Ray r;
  r.origin = o;
  r.direction = d;
  return r;
}

TEST(RayScene, HitsUnitCubeAtHandComputedDistanceAndNormal) {
  std::vector<TriangleMesh> meshes;
  meshes.push_back(box({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}, 7));
  const RayScene scene(std::move(meshes));
  // From z = -5 toward +z through (0.1, 0.2): the -z side at z = -0.5 is 4.5 m away.
  const auto hit = scene.intersect(ray({0.1, 0.2, -5}, {0, 0, 1}));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 4.5, 1e-5);
  EXPECT_NEAR((hit->point - Eigen::Vector3d(0.1, 0.2, -0.5)).norm(), 0, 1e-5);
  EXPECT_NEAR((hit->normal - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-6);
  EXPECT_EQ(hit->object_id, 7);
  EXPECT_EQ(hit->face_id, 4);
  EXPECT_EQ(hit->surface_id, 0);
  EXPECT_EQ(hit->mesh, 0);
  // A non-unit direction still reports metres: from x = +3 along -x (length 2) hits +x at 2.5 m.
  const auto side = scene.intersect(ray({3, 0, 0.1}, {-2, 0, 0}));
  ASSERT_TRUE(side);
  EXPECT_NEAR(side->t, 2.5, 1e-5);
  EXPECT_EQ(side->face_id, 1);
  EXPECT_EQ(side->surface_id, 1);
  EXPECT_NEAR(side->normal.x(), 1.0, 1e-6);
}

TEST(RayScene, MissesAndRespectsRayInterval) {
  std::vector<TriangleMesh> meshes;
  meshes.push_back(box({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}, 1));
  const RayScene scene(std::move(meshes));
  EXPECT_FALSE(scene.intersect(ray({2, 0, -5}, {0, 0, 1})));  // passes beside the cube
  Ray short_ray = ray({0, 0, -5}, {0, 0, 1});
  short_ray.t_far = 4.0;  // stops 0.5 m short of the cube
  EXPECT_FALSE(scene.intersect(short_ray));
  EXPECT_FALSE(scene.occluded(short_ray));
  // Starting inside the cube past its near side: the far side (+z) at z = 0.5 is hit.
  Ray inside = ray({0, 0, -5}, {0, 0, 1});
  inside.t_near = 4.6;
  const auto far = scene.intersect(inside);
  ASSERT_TRUE(far);
  EXPECT_NEAR(far->t, 5.5, 1e-5);
  EXPECT_GT(far->normal.dot(inside.direction), 0);  // the back of the +z side
}

TEST(RayScene, OcclusionFindsBlockersBetweenPointAndSun) {
  std::vector<TriangleMesh> meshes;
  meshes.push_back(box({-10, -1, -10}, {10, 0, 10}, 0));  // ground slab, top at y = 0
  meshes.push_back(box({-1, 0, -1}, {1, 2, 1}, 1));       // a 2 m block on it
  const RayScene scene(std::move(meshes));
  const Eigen::Vector3d sun = Eigen::Vector3d(1, 1, 0).normalized();
  // A ground point at x = -2 looks toward the sun over... the block top is at y = 2, and the
  // ray from (-2, 0.001, 0) rises 1 m per metre in x: at x = -1 it is at y = 1 < 2 -> shadowed.
  Ray shadowed = ray({-2, 1e-3, 0}, sun);
  shadowed.t_near = 1e-3;
  EXPECT_TRUE(scene.occluded(shadowed));
  // From x = -4 it reaches x = -1 at y = 3 > 2 -> lit.
  Ray lit = ray({-4, 1e-3, 0}, sun);
  lit.t_near = 1e-3;
  EXPECT_FALSE(scene.occluded(lit));
  // The batch form agrees with the single form in both modes.
  const std::vector<Ray> rays{shadowed, lit};
  for (CastMode mode : {CastMode::packet16, CastMode::single}) {
    std::vector<std::uint8_t> blocked(2, 9);
    scene.occluded(rays, blocked, mode);
    EXPECT_EQ(blocked[0], 1);
    EXPECT_EQ(blocked[1], 0);
  }
}

TEST(RayScene, PacketAndSingleRayCastingAgreeExactly) {
  std::vector<TriangleMesh> meshes;
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> pos(-20, 20), size(1.0f, 6.0f);
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3f lo(pos(rng), pos(rng), pos(rng));
    meshes.push_back(box(lo, lo + Eigen::Vector3f(size(rng), size(rng), size(rng)), i + 1));
  }
  const RayScene scene(std::move(meshes));
  EXPECT_EQ(scene.triangle_count(), 40u * 12u);
  std::uniform_real_distribution<double> dir(-1, 1);
  std::vector<Ray> rays;
  for (int i = 0; i < 1000; ++i)  // 1000 is not a multiple of 16: the last packet is partial
    rays.push_back(ray({0, 0, -40}, Eigen::Vector3d(dir(rng) * 0.5, dir(rng) * 0.5, 1)));
  const auto packet = scene.intersect(rays, CastMode::packet16);
  const auto single = scene.intersect(rays, CastMode::single);
  int hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(packet[i].has_value(), single[i].has_value()) << i;
    ASSERT_EQ(packet[i].has_value(), scene.intersect(rays[i]).has_value()) << i;
    if (!packet[i]) continue;
    ++hits;
    EXPECT_NEAR(packet[i]->t, single[i]->t, 1e-4);
    EXPECT_EQ(packet[i]->object_id, single[i]->object_id);
    EXPECT_EQ(packet[i]->triangle, single[i]->triangle);
  }
  EXPECT_GT(hits, 100);  // the comparison must have covered real hits
  EXPECT_LT(hits, 1000);
}

// 40 boxes of 1-6 m sides scattered over a 40 m cube, object ids 1..40; rng goes on
// to draw the test's rays.
RayScene random_boxes(std::mt19937& rng) {
  std::vector<TriangleMesh> meshes;
  std::uniform_real_distribution<float> pos(-20, 20), size(1.0f, 6.0f);
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3f lo(pos(rng), pos(rng), pos(rng));
    meshes.push_back(box(lo, lo + Eigen::Vector3f(size(rng), size(rng), size(rng)), i + 1));
  }
  return RayScene(std::move(meshes));
}

TEST(RayScene, HitRecordsAreThePacketHitsExactly) {
  std::mt19937 rng(7);
  const RayScene scene = random_boxes(rng);
  std::uniform_real_distribution<double> dir(-1, 1);
  std::vector<Ray> rays;
  for (int i = 0; i < 1000; ++i)  // not a multiple of 16: the last packet is partial
    rays.push_back(ray({0, 0, -40}, Eigen::Vector3d(dir(rng) * 0.5, dir(rng) * 0.5, 1)));
  const auto hits = scene.intersect(rays);
  std::vector<HitRecord> records(rays.size());
  scene.intersect_records(rays, records);
  std::vector<HitRecord> one_packet(5);
  scene.intersect_packet_records({rays.data(), 5}, one_packet);
  int n_hit = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(records[i].hit(), hits[i].has_value()) << i;
    if (i < 5) {
      EXPECT_EQ(one_packet[i].mesh, records[i].mesh) << i;
    }
    if (!hits[i]) continue;
    ++n_hit;
    EXPECT_EQ(static_cast<double>(records[i].t), hits[i]->t) << i;  // bit for bit
    EXPECT_EQ(records[i].mesh, hits[i]->mesh);
    EXPECT_EQ(records[i].triangle, hits[i]->triangle);
    EXPECT_EQ(records[i].object_id, hits[i]->object_id);
    EXPECT_EQ(records[i].surface_id, hits[i]->surface_id);
    EXPECT_EQ(records[i].normal.cast<double>(), hits[i]->normal);
  }
  EXPECT_GT(n_hit, 100);
  std::vector<HitRecord> too_many(17);
  EXPECT_THROW(scene.intersect_packet_records({rays.data(), 17}, too_many), std::invalid_argument);
  EXPECT_THROW(scene.intersect_records(rays, one_packet), std::invalid_argument);
}

TEST(RayScene, FloatPacketsGiveTheRayHitsAndOcclusion) {
  std::mt19937 rng(11);
  const RayScene scene = random_boxes(rng);
  std::uniform_real_distribution<double> dir(-1, 1);
  int n_hit = 0, n_blocked = 0;
  for (int p = 0; p < 60; ++p) {
    const std::size_t n = 1 + p % 16;  // partial packets too
    std::vector<Ray> rays;
    RayPacket16 packet;
    // Lanes past n hold what Embree must never trace (a negative tnear trips its
    // asserts; without AVX-512 it casts a 16-packet as a stream that ignores the mask).
    for (int j = 0; j < 16; ++j) packet.set(j, Eigen::Vector3f(0, 0, -40), Eigen::Vector3f(0, 0, 1), -1, 100);
    for (std::size_t j = 0; j < n; ++j) {
      Ray r = ray({0, 0, -40}, Eigen::Vector3d(dir(rng) * 0.5, dir(rng) * 0.5, 1).normalized());
      r.t_far = 30 + 30 * (j % 2);  // some rays end before what they would hit
      rays.push_back(r);
      packet.set(static_cast<int>(j), r.origin.cast<float>(), r.direction.cast<float>(), 0, static_cast<float>(r.t_far));
    }
    std::vector<HitRecord> records(n);
    scene.intersect_packet_records(packet, n, records, p % 2 == 0);
    std::vector<std::uint8_t> blocked(n);
    scene.occluded_packet(packet, n, blocked, p % 3 == 0);
    for (std::size_t j = 0; j < n; ++j) {
      const auto h = scene.intersect(rays[j]);
      ASSERT_EQ(records[j].hit(), h.has_value()) << p << " " << j;
      EXPECT_EQ(blocked[j] != 0, scene.occluded(rays[j])) << p << " " << j;
      n_blocked += blocked[j];
      if (!h) continue;
      ++n_hit;
      EXPECT_EQ(static_cast<double>(records[j].t), h->t);
      EXPECT_EQ(records[j].mesh, h->mesh);
      EXPECT_EQ(records[j].triangle, h->triangle);
    }
  }
  EXPECT_GT(n_hit, 50);
  EXPECT_EQ(n_blocked, n_hit);
  std::vector<HitRecord> short_out(3);
  EXPECT_THROW(scene.intersect_packet_records(RayPacket16{}, 17, short_out), std::invalid_argument);
  EXPECT_THROW(scene.intersect_packet_records(RayPacket16{}, 4, short_out), std::invalid_argument);
}

TEST(RayScene, RejectsBadMeshes) {
  TriangleMesh bad_index = box({0, 0, 0}, {1, 1, 1}, 1);
  bad_index.triangles[3][1] = 8;
  std::vector<TriangleMesh> a;
  a.push_back(bad_index);
  try {
    RayScene scene(std::move(a));
    FAIL() << "accepted an out-of-range vertex index";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "meshes[0].triangles[3]");
  }
  TriangleMesh bad_ids = box({0, 0, 0}, {1, 1, 1}, 1);
  bad_ids.surface_ids.pop_back();
  std::vector<TriangleMesh> b;
  b.push_back(TriangleMesh{});
  b.push_back(bad_ids);
  EXPECT_THROW(RayScene(std::move(b)), InputError);
  TriangleMesh nan_vertex = box({0, 0, 0}, {1, 1, 1}, 1);
  nan_vertex.vertices[2].x() = std::nanf("");
  std::vector<TriangleMesh> c;
  c.push_back(nan_vertex);
  EXPECT_THROW(RayScene(std::move(c)), InputError);
}

TEST(RayScene, EmptyMeshKeepsMeshIndicesAndScenesShareADevice) {
  const RayDevice device;
  std::vector<TriangleMesh> world;
  world.push_back(TriangleMesh{});  // empty: never hit
  world.push_back(box({-1, -1, 4}, {1, 1, 5}, 3));
  std::vector<TriangleMesh> other;
  other.push_back(box({-1, -1, 9}, {1, 1, 10}, 4));
  const RayScene a(std::move(world), device);
  const RayScene b(std::move(other), device);
  const auto ha = a.intersect(ray({0, 0, 0}, {0, 0, 1}));
  const auto hb = b.intersect(ray({0, 0, 0}, {0, 0, 1}));
  ASSERT_TRUE(ha && hb);
  EXPECT_EQ(ha->mesh, 1);
  EXPECT_EQ(ha->object_id, 3);
  EXPECT_NEAR(ha->t, 4, 1e-5);
  EXPECT_EQ(hb->object_id, 4);
  EXPECT_NEAR(hb->t, 9, 1e-5);
}

TEST(MeshFromModel, MovesVerticesAndKeepsFaceAndSurfaceIds) {
  Model m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  Face f0, f1;
  f0.triangles = {{0, 2, 1}};
  f0.surface = 1;
  f1.triangles = {{0, 1, 3}, {1, 2, 3}};
  f1.surface = 0;
  m.faces = {f0, f1};
  const Rigid3 world_from_model(rotation_from_heading_pitch_roll(M_PI / 2, 0, 0), Eigen::Vector3d(5, 0, 0));
  const TriangleMesh mesh = mesh_from_model(m, world_from_model, 2);
  ASSERT_EQ(mesh.triangles.size(), 3u);
  EXPECT_EQ(mesh.face_ids, (std::vector<int>{0, 1, 1}));
  EXPECT_EQ(mesh.surface_ids, (std::vector<int>{1, 0, 0}));
  EXPECT_EQ(mesh.object_id, 2);
  // Ry(90°) takes +x to -z: model (1, 0, 0) -> world (5, 0, -1).
  EXPECT_NEAR((mesh.vertices[1].cast<double>() - Eigen::Vector3d(5, 0, -1)).norm(), 0, 1e-6);
}

TEST(PinholeRays, PixelRaysHitWherePinholeProjectsTheHit) {
  // A wall 50 m ahead of a sensor whose pose is a general rigid motion.
  const Pinhole k = fort_carson::ladar();
  const Rigid3 sensor_from_world(rotation_from_heading_pitch_roll(0.3, -0.05, 0.02), Eigen::Vector3d(1, -2, 3));
  const Rigid3 world_from_sensor = sensor_from_world.inverse();
  TriangleMesh wall;
  for (double x : {-40.0, 40.0})
    for (double y : {-40.0, 40.0}) wall.vertices.push_back((world_from_sensor * Eigen::Vector3d(x, y, 50)).cast<float>());
  wall.triangles = {{0, 1, 3}, {0, 3, 2}};
  std::vector<TriangleMesh> meshes;
  meshes.push_back(wall);
  const RayScene scene(std::move(meshes));
  const PinholeRays rays(k, sensor_from_world);
  EXPECT_NEAR((rays.origin_in_world() - world_from_sensor.translation).norm(), 0, 1e-12);
  const auto hits = cast_pixel_centres(scene, k, sensor_from_world);
  ASSERT_EQ(hits.size(), static_cast<std::size_t>(k.width * k.height));
  for (int v = 0; v < k.height; v += 5)
    for (int u = 0; u < k.width; u += 7) {
      const auto& h = hits[static_cast<std::size_t>(v) * k.width + u];
      ASSERT_TRUE(h);
      const auto pix = project(k, sensor_from_world * h->point);
      ASSERT_TRUE(pix);
      EXPECT_NEAR(pix->x(), u, 2e-3);
      EXPECT_NEAR(pix->y(), v, 2e-3);
      // Range along a ray to the plane Z = 50: 50 / cos(angle to the axis) (eq 14-15's |P|).
      const double a = (u - k.tu) / k.su, b = (v - k.tv) / k.sv;
      EXPECT_NEAR(h->t, 50 * std::sqrt(a * a + b * b + 1), 1e-3);
    }
}

}  // namespace
}  // namespace mv
