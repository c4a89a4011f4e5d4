#include "model/builtin.h"

#include <gtest/gtest.h>

#include <map>
#include <optional>

#include "geometry/error.h"
#include "model/test_support.h"

namespace mv {
namespace {

using V3 = Eigen::Vector3d;

std::optional<int> surface_index(const Model& m, const std::string& name) {
  for (std::size_t i = 0; i < m.surfaces.size(); ++i)
    if (m.surfaces[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

// Bounding box of the vertices of one part.
std::pair<V3, V3> part_bbox(const Model& m, int s) {
  V3 lo = V3::Constant(1e9), hi = V3::Constant(-1e9);
  for (const auto& t : test::all_triangles(m, s))
    for (int v : t) {
      lo = lo.cwiseMin(m.vertices[v]);
      hi = hi.cwiseMax(m.vertices[v]);
    }
  return {lo, hi};
}

void expect_size_near(const V3& got, const V3& want, const std::string& what) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], 0.05 * want[i]) << what << " axis " << i;
}

TEST(Builtin, NamesListsEveryModelAndUnknownNameIsInputError) {
  EXPECT_EQ(builtin_model_names(), (std::vector<std::string>{"apc", "tank", "truck"}));
  try {
    builtin_model("hovercraft");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "<builtin>");
    EXPECT_EQ(e.key(), "hovercraft");
    EXPECT_NE(std::string(e.what()).find("apc, tank, truck"), std::string::npos);
  }
}

TEST(Builtin, EveryPartIsClosedOutwardAndPlanarFaced) {
  for (const std::string& name : builtin_model_names()) {
    SCOPED_TRACE(name);
    const Model m = builtin_model(name);
    EXPECT_EQ(m.name, name);
    for (std::size_t s = 0; s < m.surfaces.size(); ++s) {
      SCOPED_TRACE(m.surfaces[s].name);
      const auto tris = test::all_triangles(m, static_cast<int>(s));
      ASSERT_FALSE(tris.empty());
      // Closed and consistently wound: each directed side appears exactly once and
      // its reverse exactly once (so every side is shared by exactly 2 triangles).
      std::map<std::pair<int, int>, int> directed;
      for (const auto& t : tris)
        for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
      for (const auto& [e, n] : directed) {
        EXPECT_EQ(n, 1);
        const auto rev = directed.find({e.second, e.first});
        EXPECT_TRUE(rev != directed.end() && rev->second == 1) << "open or mis-wound side";
      }
      EXPECT_GT(test::signed_volume(m.vertices, tris), 0.0);
    }
    EXPECT_LT(m.faces.size(), m.triangle_count());
    EXPECT_LT(test::max_plane_deviation(m), 1e-3);
    for (const Edge& e : m.edges) EXPECT_FALSE(e.is_boundary()) << "closed solids have no boundary edges";
    const V3 centre = 0.5 * (m.bbox_min() + m.bbox_max());
    EXPECT_LT(centre.norm(), 1e-9);
  }
}

TEST(Builtin, ApcMatchesM113SizeAndParts) {
  const Model m = builtin_model("apc");
  expect_size_near(m.size(), V3(4.86, 2.5, 2.69), "apc");  // x long, y high, z wide
  EXPECT_GT(m.triangle_count(), 100u);
  for (const char* part : {"hull", "engine_deck", "exhaust", "tracks", "cupola"})
    EXPECT_TRUE(surface_index(m, part)) << part;
  // The M113's engine sits front right: forward of centre (+x) and right (+z).
  const auto [lo, hi] = part_bbox(m, *surface_index(m, "engine_deck"));
  EXPECT_GT(0.5 * (lo + hi).x(), 0.0);
  EXPECT_GT(0.5 * (lo + hi).z(), 0.0);
  // The glacis slopes: the hull is longest at mid height, not at its top.
  const auto [hlo, hhi] = part_bbox(m, *surface_index(m, "hull"));
  double top_front = -1e9;
  for (const Face& f : m.faces)
    if (f.surface == *surface_index(m, "hull") && f.normal.y() > 0.99)
      for (int v : f.boundary_vertices) top_front = std::max(top_front, m.vertices[v].x());
  EXPECT_LT(top_front, hhi.x() - 0.5);
}

TEST(Builtin, TankHullTurretAndGunHaveDocumentedSizes) {
  const Model m = builtin_model("tank");
  for (const char* part : {"hull", "turret", "gun", "engine_deck", "exhaust", "tracks"})
    ASSERT_TRUE(surface_index(m, part)) << part;
  const auto [hlo, hhi] = part_bbox(m, *surface_index(m, "hull"));
  expect_size_near(hhi - hlo, V3(7.9, 1.3, 3.7), "hull");
  const auto [tlo, thi] = part_bbox(m, *surface_index(m, "turret"));
  expect_size_near(thi - tlo, V3(3.5, 0.9, 2.5), "turret");
  EXPECT_NEAR(m.size().y(), 2.4, 0.05 * 2.4);
  const auto [glo, ghi] = part_bbox(m, *surface_index(m, "gun"));
  EXPECT_NEAR(ghi.x() - glo.x(), 5.0, 0.25);
  EXPECT_GT(ghi.x() - thi.x(), 3.5) << "gun reaches forward of the turret";
  // Engine at the rear.
  const auto [elo, ehi] = part_bbox(m, *surface_index(m, "engine_deck"));
  EXPECT_LT(ehi.x(), 0.0);
  // The turret sits on the hull roof.
  EXPECT_LT(tlo.y(), hhi.y());
  EXPECT_GT(thi.y(), hhi.y());
}

TEST(Builtin, TruckMatchesM35SizeAndParts) {
  const Model m = builtin_model("truck");
  expect_size_near(m.size(), V3(6.7, 2.9, 2.4), "truck");
  for (const char* part : {"hull", "engine", "cab", "windscreen", "cargo_bed", "wheels", "exhaust"})
    ASSERT_TRUE(surface_index(m, part)) << part;
  const auto [elo, ehi] = part_bbox(m, *surface_index(m, "engine"));
  EXPECT_NEAR(ehi.x(), m.bbox_max().x(), 1e-9) << "bonnet at the front";
  // Six wheels: six separate closed solids; each round wheel is 14 sides + 2 caps.
  int wheel_faces = 0;
  for (const Face& f : m.faces) wheel_faces += f.surface == *surface_index(m, "wheels") ? 1 : 0;
  EXPECT_EQ(wheel_faces, 6 * 16);
  // Wheels touch the ground: the lowest point of the truck.
  const auto [wlo, whi] = part_bbox(m, *surface_index(m, "wheels"));
  EXPECT_NEAR(wlo.y(), m.bbox_min().y(), 1e-9);
}

TEST(Builtin, MaterialsCarryThermalRoles) {
  struct Want {
    const char* model;
    const char* part;
    ThermalRole role;
    double heat_k;
  };
  for (const Want& w : {Want{"apc", "hull", ThermalRole::passive, 0.0}, Want{"apc", "engine_deck", ThermalRole::engine, 30.0},
                        Want{"apc", "exhaust", ThermalRole::exhaust, 80.0},
                        Want{"apc", "tracks", ThermalRole::running_gear, 10.0},
                        Want{"tank", "engine_deck", ThermalRole::engine, 30.0},
                        Want{"truck", "engine", ThermalRole::engine, 30.0},
                        Want{"truck", "wheels", ThermalRole::running_gear, 10.0},
                        Want{"truck", "windscreen", ThermalRole::glass, 0.0}}) {
    const Model m = builtin_model(w.model);
    const auto s = surface_index(m, w.part);
    ASSERT_TRUE(s) << w.model << " " << w.part;
    const Material& mat = m.surfaces[*s].material;
    EXPECT_EQ(mat.thermal_role, w.role) << w.model << " " << w.part;
    EXPECT_DOUBLE_EQ(mat.internal_heat_k, w.heat_k) << w.model << " " << w.part;
    EXPECT_LT(mat.albedo.maxCoeff(), 0.35) << "dark military tones";
  }
  // Glass is dark blue: blue is its largest channel.
  const Model truck = builtin_model("truck");
  const V3 glass = truck.surfaces[*surface_index(truck, "windscreen")].material.albedo;
  EXPECT_GT(glass.z(), glass.x());
  EXPECT_GT(glass.z(), glass.y());
}

}  // namespace
}  // namespace mv
