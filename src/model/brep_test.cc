#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "geometry/error.h"
#include "model/import.h"
#include "model/test_support.h"

namespace mv {
namespace {

using test::box_soup;
using V3 = Eigen::Vector3d;

Model build(const test::Soup& s, const ImportOptions& o = {}, ImportReport* r = nullptr,
            std::vector<int> surface_of = {}, int surfaces = 1) {
  if (surface_of.empty()) surface_of.assign(s.triangles.size(), 0);
  std::vector<Surface> surf;
  for (int i = 0; i < surfaces; ++i) surf.push_back({"part" + std::to_string(i), {}});
  return build_brep("test", s.positions, s.triangles, surface_of, surf, o, r);
}

// True when consecutive boundary vertices turn counter-clockwise about `normal`.
bool loop_is_ccw(const Model& m, const Face& f) {
  V3 twice_area = V3::Zero();
  const auto& b = f.boundary_vertices;
  for (std::size_t i = 0; i < b.size(); ++i) twice_area += m.vertices[b[i]].cross(m.vertices[b[(i + 1) % b.size()]]);
  return twice_area.dot(f.normal) > 0;
}

TEST(BuildBrep, CubeFromTwelveTrianglesHasSixFacesTwelveEdges) {
  const double a = 2.0;
  ImportReport report;
  const Model m = build(box_soup(V3(0, 0, 0), V3(a, a, a)), {}, &report);
  EXPECT_EQ(m.vertices.size(), 8u);
  ASSERT_EQ(m.faces.size(), 6u);
  EXPECT_EQ(m.edges.size(), 12u);
  EXPECT_EQ(m.triangle_count(), 12u);
  EXPECT_EQ(report.source_triangles, 12u);
  EXPECT_EQ(report.merged_faces, 6u);
  EXPECT_EQ(report.edges, 12u);
  EXPECT_EQ(report.degenerate_triangles_dropped, 0u);
  std::set<std::pair<int, int>> normals;  // (axis, sign)
  for (const Face& f : m.faces) {
    EXPECT_EQ(f.triangles.size(), 2u);
    EXPECT_NEAR(f.area, a * a, 1e-12);
    EXPECT_NEAR(f.normal.norm(), 1.0, 1e-12);
    int axis = 0;
    f.normal.cwiseAbs().maxCoeff(&axis);
    EXPECT_NEAR(std::abs(f.normal[axis]), 1.0, 1e-12);
    normals.insert({axis, f.normal[axis] > 0 ? 1 : -1});
    // The +axis face lies on x_axis = a, the -axis face on x_axis = 0: n.x = offset.
    EXPECT_NEAR(f.offset, f.normal[axis] > 0 ? a : 0.0, 1e-12);
    ASSERT_EQ(f.boundary_vertices.size(), 4u);
    EXPECT_TRUE(loop_is_ccw(m, f));
  }
  EXPECT_EQ(normals.size(), 6u);  // one face per side, all outward
  for (const Edge& e : m.edges) {
    EXPECT_FALSE(e.is_boundary());
    EXPECT_NEAR((m.vertices[e.v0] - m.vertices[e.v1]).norm(), a, 1e-12);
    // A cube's creases are right angles.
    EXPECT_NEAR(m.faces[e.face_a].normal.dot(m.faces[e.face_b].normal), 0.0, 1e-12);
  }
  EXPECT_NEAR(test::signed_volume(m.vertices, test::all_triangles(m)), a * a * a, 1e-12);
  EXPECT_EQ(m.bbox_min(), V3(0, 0, 0));
  EXPECT_EQ(m.bbox_max(), V3(a, a, a));
}

TEST(BuildBrep, FlatQuadIsOneFaceWithFourBoundaryEdges) {
  test::Soup s;
  s.positions = {V3(0, 0, 0), V3(0, 0, 3), V3(2, 0, 3), V3(2, 0, 0)};  // y = 0, normal +y
  s.triangles = {{0, 1, 2}, {0, 2, 3}};
  const Model m = build(s);
  ASSERT_EQ(m.faces.size(), 1u);
  EXPECT_NEAR(m.faces[0].area, 6.0, 1e-12);
  EXPECT_NEAR(m.faces[0].normal.y(), 1.0, 1e-12);
  ASSERT_EQ(m.edges.size(), 4u);
  for (const Edge& e : m.edges) {
    EXPECT_TRUE(e.is_boundary());
    EXPECT_EQ(e.face_a, 0);
  }
  // The loop visits all four corners in order, counter-clockwise seen from +y.
  const auto& b = m.faces[0].boundary_vertices;
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(std::set<int>(b.begin(), b.end()).size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const V3 d = m.vertices[b[(i + 1) % 4]] - m.vertices[b[i]];
    EXPECT_TRUE(std::abs(d.x()) < 1e-12 || std::abs(d.z()) < 1e-12) << "diagonal step: not in order";
  }
  EXPECT_TRUE(loop_is_ccw(m, m.faces[0]));
}

TEST(BuildBrep, FaceWithHoleKeepsTheOuterLoop) {
  // A flat square frame (4 m outside, 2 m hole) in y = 0 from 8 triangles: one
  // face with 8 boundary edges; its outer loop is the 4 outside corners.
  test::Soup s;
  for (double h : {2.0, 1.0})
    for (const auto& c : {V3(-1, 0, -1), V3(1, 0, -1), V3(1, 0, 1), V3(-1, 0, 1)}) s.positions.push_back(h * c);
  for (int k = 0; k < 4; ++k) {
    const int o0 = k, o1 = (k + 1) % 4, i0 = 4 + k, i1 = 4 + (k + 1) % 4;
    for (std::array<int, 3> t : {std::array<int, 3>{o0, o1, i1}, std::array<int, 3>{o0, i1, i0}}) {
      const V3 n = (s.positions[t[1]] - s.positions[t[0]]).cross(s.positions[t[2]] - s.positions[t[0]]);
      if (n.y() < 0) std::swap(t[1], t[2]);  // face +y
      s.triangles.push_back(t);
    }
  }
  const Model m = build(s);
  ASSERT_EQ(m.faces.size(), 1u);
  EXPECT_NEAR(m.faces[0].area, 16.0 - 4.0, 1e-12);
  EXPECT_EQ(m.edges.size(), 8u);
  const auto& b = m.faces[0].boundary_vertices;
  ASSERT_EQ(b.size(), 4u);
  for (int v : b) EXPECT_NEAR(m.vertices[v].cwiseAbs().maxCoeff(), 2.0, 1e-12) << "an inner corner in the outer loop";
  EXPECT_TRUE(loop_is_ccw(m, m.faces[0]));
}

TEST(BuildBrep, WeldsVerticesSplitPerTriangleWithinTolerance) {
  // Every triangle with its own copies of its corners (as OBJ files split by
  // normal), jittered by 1e-7 m: welding at 1e-5 m restores the 8-corner cube.
  const test::Soup cube = box_soup(V3(0, 0, 0), V3(1, 1, 1));
  test::Soup split;
  int n = 0;
  for (const auto& t : cube.triangles) {
    for (int k = 0; k < 3; ++k) split.positions.push_back(cube.positions[t[k]] + V3(1e-7, -1e-7, 1e-7) * ((n % 3) - 1.0));
    split.triangles.push_back({n * 3, n * 3 + 1, n * 3 + 2});
    ++n;
  }
  const Model welded = build(split);
  EXPECT_EQ(welded.vertices.size(), 8u);
  EXPECT_EQ(welded.faces.size(), 6u);
  EXPECT_EQ(welded.edges.size(), 12u);

  ImportOptions no_weld;
  no_weld.weld_tolerance_m = 1e-9;  // below the jitter: nothing welds, every side is a boundary
  const Model apart = build(split, no_weld);
  EXPECT_GT(apart.vertices.size(), 8u);
  for (const Edge& e : apart.edges)
    if (!e.is_boundary()) ADD_FAILURE() << "unwelded triangles should share no edge";
}

TEST(BuildBrep, DropsAndCountsDegenerateTriangles) {
  test::Soup s = box_soup(V3(0, 0, 0), V3(1, 1, 1));
  s.positions.push_back(V3(0.5, 0, 0));         // on the edge from corner 0 to corner 1
  s.triangles.push_back({0, 8, 1});             // collinear: zero area
  s.triangles.push_back({2, 2, 3});             // repeated vertex
  s.positions.push_back(V3(0, 0, 0) + V3(1e-7, 0, 0));
  s.triangles.push_back({0, 9, 5});             // two corners weld into one
  ImportReport r;
  const Model m = build(s, {}, &r);
  EXPECT_EQ(r.source_triangles, 15u);
  EXPECT_EQ(r.degenerate_triangles_dropped, 3u);
  EXPECT_EQ(m.faces.size(), 6u);
  EXPECT_EQ(m.edges.size(), 12u);
  EXPECT_EQ(m.vertices.size(), 8u);  // the unused midpoint is not a model vertex
}

// Two triangles hinged on the z axis: one in y = 0 (x < 0), the other rotated up
// by `fold_deg` about z; `size` is how far their free corners lie from the hinge.
test::Soup hinge(double fold_deg, double size) {
  const double t = fold_deg * M_PI / 180.0;
  test::Soup s;
  s.positions = {V3(0, 0, 0), V3(0, 0, 1), V3(-size, 0, 0.5), V3(size * std::cos(t), size * std::sin(t), 0.5)};
  s.triangles = {{0, 2, 1}, {0, 1, 3}};  // both counter-clockwise seen from +y
  return s;
}

TEST(BuildBrep, MergesOnlyBelowTheAngleAndWithinThePlaneTolerance) {
  // 0.5 deg at 0.1 m: the far corner is 0.1 sin(0.5 deg) = 0.87 mm off the other
  // triangle's plane, inside the 1 mm tolerance -> one face, no edge on the hinge.
  const Model merged = build(hinge(0.5, 0.1));
  EXPECT_EQ(merged.faces.size(), 1u);
  EXPECT_EQ(merged.edges.size(), 4u);
  // 2 deg exceeds the 1 deg merge angle -> two faces and a crease.
  const Model folded = build(hinge(2.0, 0.1));
  EXPECT_EQ(folded.faces.size(), 2u);
  EXPECT_EQ(folded.edges.size(), 5u);
  // 0.5 deg at 1 m: 8.7 mm out of plane -> not coplanar, two faces.
  EXPECT_EQ(build(hinge(0.5, 1.0)).faces.size(), 2u);
  // A zero merge angle keeps even exactly coplanar triangles apart.
  ImportOptions strict;
  strict.merge_angle_deg = 0;
  EXPECT_EQ(build(hinge(0.0, 1.0), strict).faces.size(), 2u);
}

TEST(BuildBrep, GentleCurveDoesNotCreepIntoOneFace) {
  // A strip bending 0.4 deg per 1 cm step through 40 deg: each neighbour pair is
  // mergeable, the whole is not planar. Faces must stay planar within tolerance.
  test::Soup s;
  const int steps = 100;
  V3 p(0, 0, 0);
  for (int i = 0; i <= steps; ++i) {
    const double ang = 0.4 * M_PI / 180.0 * i;
    s.positions.push_back(p);
    s.positions.push_back(p + V3(0, 0, 1));
    p += 0.01 * V3(std::cos(ang), std::sin(ang), 0);
  }
  for (int i = 0; i < steps; ++i) {
    const int a = 2 * i, b = 2 * i + 1, c = 2 * i + 2, d = 2 * i + 3;
    s.triangles.push_back({a, b, d});
    s.triangles.push_back({a, d, c});
  }
  const ImportOptions o;
  const Model m = build(s, o);
  EXPECT_GT(m.faces.size(), 1u);
  EXPECT_LT(m.faces.size(), 2u * steps);  // but neighbours did merge
  EXPECT_LE(test::max_plane_deviation(m), o.coplanar_tolerance_m);
}

TEST(BuildBrep, TrianglesOfDifferentSurfacesStaySeparateFaces) {
  test::Soup s;
  s.positions = {V3(0, 0, 0), V3(0, 0, 3), V3(2, 0, 3), V3(2, 0, 0)};
  s.triangles = {{0, 1, 2}, {0, 2, 3}};
  const Model m = build(s, {}, nullptr, {0, 1}, 2);
  ASSERT_EQ(m.faces.size(), 2u);
  EXPECT_NE(m.faces[0].surface, m.faces[1].surface);
  EXPECT_EQ(m.edges.size(), 5u);  // 4 boundary sides + the diagonal between the parts
  int creases = 0;
  for (const Edge& e : m.edges) creases += e.is_boundary() ? 0 : 1;
  EXPECT_EQ(creases, 1);
}

TEST(BuildBrep, SolidsTouchingAlongAnEdgeKeepTheirOwnCreases) {
  // Two unit cubes sharing only the segment x = 1, y = 1 (four triangles on it).
  test::Soup s = box_soup(V3(0, 0, 0), V3(1, 1, 1));
  const test::Soup b = box_soup(V3(1, 1, 0), V3(2, 2, 1));
  for (const auto& t : b.triangles) s.triangles.push_back({t[0] + 8, t[1] + 8, t[2] + 8});
  s.positions.insert(s.positions.end(), b.positions.begin(), b.positions.end());
  std::vector<int> part(24, 0);
  std::fill(part.begin() + 12, part.end(), 1);
  auto has_side = [](const Face& f, int a, int b) {
    for (const auto& t : f.triangles)
      for (int k = 0; k < 3; ++k)
        if (t[k] == a && t[(k + 1) % 3] == b) return true;
    return false;
  };
  for (bool one_part : {false, true}) {
    SCOPED_TRACE(one_part ? "one part" : "two parts");
    const Model m = one_part ? build(s) : build(s, {}, nullptr, part, 2);
    EXPECT_EQ(m.vertices.size(), 14u);  // two corners welded
    EXPECT_EQ(m.faces.size(), 12u);
    ASSERT_EQ(m.edges.size(), 24u);
    for (const Edge& e : m.edges) {
      ASSERT_FALSE(e.is_boundary());
      EXPECT_EQ(m.faces[e.face_a].surface, m.faces[e.face_b].surface) << "paired across the two parts";
      EXPECT_NEAR(m.faces[e.face_a].normal.dot(m.faces[e.face_b].normal), 0.0, 1e-12);
      // Paired with opposite winding: v0 -> v1 around face_a, v1 -> v0 around face_b.
      EXPECT_TRUE(has_side(m.faces[e.face_a], e.v0, e.v1));
      EXPECT_TRUE(has_side(m.faces[e.face_b], e.v1, e.v0));
    }
  }
}

TEST(BuildBrep, DuplicatedTriangleDoesNotOpenTheSolid) {
  // A copy of one triangle makes three triangles on three sides. Pairing by
  // opposite winding first keeps the cube's 12 right-angle creases; the copy's
  // leftover sides become boundary edges.
  test::Soup s = box_soup(V3(0, 0, 0), V3(1, 1, 1));
  s.triangles.push_back(s.triangles[0]);
  const Model m = build(s);
  int creases = 0;
  for (const Edge& e : m.edges) {
    if (e.is_boundary()) continue;
    ++creases;
    EXPECT_NEAR(m.faces[e.face_a].normal.dot(m.faces[e.face_b].normal), 0.0, 1e-12);
  }
  EXPECT_EQ(creases, 12);
}

TEST(BuildBrep, RecentreMovesBboxCentreToOriginAndKeepsPlanes) {
  Model m = build(box_soup(V3(1, 2, 3), V3(5, 4, 4)));
  recentre(m);
  EXPECT_TRUE(m.bbox_min().isApprox(V3(-2, -1, -0.5), 1e-12));
  EXPECT_TRUE(m.bbox_max().isApprox(V3(2, 1, 0.5), 1e-12));
  EXPECT_LT(test::max_plane_deviation(m), 1e-12);
}

TEST(BuildBrep, RejectsBadInputWithInputError) {
  const test::Soup cube = box_soup(V3(0, 0, 0), V3(1, 1, 1));
  auto expect_error = [](auto&& f, const std::string& key) {
    try {
      f();
      ADD_FAILURE() << "no InputError for " << key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "test");
      EXPECT_NE(e.key().find(key), std::string::npos) << e.what();
    }
  };
  test::Soup bad_index = cube;
  bad_index.triangles[3][1] = 8;
  expect_error([&] { build(bad_index); }, "triangles[3]");
  expect_error([&] { build(cube, {}, nullptr, std::vector<int>(12, 1)); }, "triangle_surface[0]");
  expect_error([&] { build(cube, {}, nullptr, std::vector<int>(11, 0)); }, "triangle_surface");
  test::Soup nan = cube;
  nan.positions[2].y() = std::numeric_limits<double>::quiet_NaN();
  expect_error([&] { build(nan); }, "positions[2]");
  test::Soup flat;
  flat.positions = {V3(0, 0, 0), V3(1, 0, 0), V3(2, 0, 0)};
  flat.triangles = {{0, 1, 2}};
  expect_error([&] { build(flat); }, "triangles");
  ImportOptions o;
  o.weld_tolerance_m = -1;
  expect_error([&] { build(cube, o); }, "weld_tolerance_m");
  o = {};
  o.merge_angle_deg = std::numeric_limits<double>::infinity();
  expect_error([&] { build(cube, o); }, "merge_angle_deg");
}

TEST(Model, EmptyModelHasZeroSizeAndNoTriangles) {
  const Model m;
  EXPECT_EQ(m.size(), V3::Zero());
  EXPECT_EQ(m.triangle_count(), 0u);
}

}  // namespace
}  // namespace mv
