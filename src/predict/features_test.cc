#include "predict/features.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <set>

#include "geometry/error.h"
#include "geometry/fort_carson.h"
#include "model/builtin.h"
#include "model/import.h"
#include "model/test_support.h"
#include "raycast/pinhole_rays.h"
#include "sensor/rig.h"
#include "testing/look_at.h"

namespace mv {
namespace {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

// A test camera: 640 x 480, su = sv = 500, optical centre at the image centre.
Pinhole camera() {
  Pinhole k;
  k.su = 500;
  k.sv = 500;
  k.tu = 319.5;
  k.tv = 239.5;
  k.width = 640;
  k.height = 480;
  return k;
}

using testing_poses::look_at;

Model boxes(const std::vector<std::pair<V3, V3>>& solids) {
  std::vector<V3> positions;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> surface;
  std::vector<Surface> surfaces;
  for (std::size_t s = 0; s < solids.size(); ++s) {
    const test::Soup soup = test::box_soup(solids[s].first, solids[s].second);
    const int base = static_cast<int>(positions.size());
    positions.insert(positions.end(), soup.positions.begin(), soup.positions.end());
    for (const auto& t : soup.triangles) {
      triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
      surface.push_back(static_cast<int>(s));
    }
    surfaces.push_back({"box" + std::to_string(s), Material{}});
  }
  return build_brep("boxes", positions, triangles, surface, surfaces);
}

Model unit_cube() { return boxes({{V3(-1, -1, -1), V3(1, 1, 1)}}); }

int face_with_normal(const Model& m, const V3& n) {
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    if (m.faces[f].normal.isApprox(n, 1e-9)) return static_cast<int>(f);
  return -1;
}

// Eq 2 by hand for the undistorted test camera.
V2 eq2(const Pinhole& k, const V3& p_in_sensor) {
  return {k.su * p_in_sensor.x() / p_in_sensor.z() + k.tu, k.sv * p_in_sensor.y() / p_in_sensor.z() + k.tv};
}

// The model edge whose end points are a and b (either order), or -1.
int edge_between(const Model& m, const V3& a, const V3& b) {
  for (std::size_t e = 0; e < m.edges.size(); ++e) {
    const V3& p = m.vertices[m.edges[e].v0];
    const V3& q = m.vertices[m.edges[e].v1];
    if ((p.isApprox(a, 1e-9) && q.isApprox(b, 1e-9)) || (p.isApprox(b, 1e-9) && q.isApprox(a, 1e-9)))
      return static_cast<int>(e);
  }
  return -1;
}

// A big quad (two triangles) in the plane z = z0 of the world, facing -z.
TriangleMesh wall(double z0, double half = 50) {
  TriangleMesh m;
  m.vertices = {Eigen::Vector3f(-half, -half, z0), Eigen::Vector3f(half, -half, z0), Eigen::Vector3f(half, half, z0),
                Eigen::Vector3f(-half, half, z0)};
  m.triangles = {{0, 2, 1}, {0, 3, 2}};
  m.object_id = 0;
  return m;
}

TEST(FeaturePredictor, FaceOnCubeHasExactlyItsFourOutlineEdgesAsSilhouettes) {
  const Model cube = unit_cube();
  const FeaturePredictor predictor(cube);
  const Pinhole k = camera();
  // Sensor 10 m in front of the z = -1 face, looking along +z: X_s = -x, Y_s = -y, Z_s = z + 10.
  const Rigid3 sensor_from_world = look_at(V3(0, 0, -10), V3(0, 0, 0));
  ASSERT_TRUE((sensor_from_world * V3(1, 2, 3)).isApprox(V3(-1, -2, 13), 1e-12));

  const PredictedEdges out = predictor.predict_edges(k, sensor_from_world, Rigid3::identity());
  ASSERT_EQ(out.edges.size(), 4u);
  EXPECT_EQ(out.hidden_edges, 0u);
  EXPECT_EQ(out.behind_sensor, 0u);

  // Corners of the front face at depth 9: u = 319.5 -+ 500/9, v = 239.5 -+ 500/9.
  const double d = 500.0 / 9.0;
  std::set<int> seen;
  for (const PredictedEdge& e : out.edges) {
    EXPECT_EQ(e.kind, EdgeKind::silhouette);
    EXPECT_DOUBLE_EQ(e.s0, 0.0);
    EXPECT_DOUBLE_EQ(e.s1, 1.0);
    EXPECT_NEAR(e.a_in_world.z(), -1.0, 1e-12);  // on the front face
    EXPECT_NEAR(e.b_in_world.z(), -1.0, 1e-12);
    for (const V2& p : {e.a_pixel, e.b_pixel}) {
      EXPECT_NEAR(std::abs(p.x() - 319.5), d, 1e-9);
      EXPECT_NEAR(std::abs(p.y() - 239.5), d, 1e-9);
    }
    EXPECT_NEAR((e.b_pixel - e.a_pixel).norm(), 2 * d, 1e-9);  // a side, not a diagonal
    // Outward normal: unit, perpendicular to the side, away from the square's centre.
    const V2 mid = 0.5 * (e.a_pixel + e.b_pixel);
    EXPECT_NEAR(e.outward_normal_pixel.norm(), 1.0, 1e-12);
    EXPECT_NEAR(e.outward_normal_pixel.dot(e.b_pixel - e.a_pixel), 0.0, 1e-9);
    EXPECT_NEAR(e.outward_normal_pixel.dot(mid - V2(319.5, 239.5)), d, 1e-9);
    seen.insert(e.edge);
  }
  EXPECT_EQ(seen.size(), 4u);
  // Each side is 1000/9 = 111.1 px long: ceil(111.1 * 4 / 10) = 45 samples, no cuts to bisect.
  EXPECT_EQ(out.rays_cast, 4u * 45u);
  // No light direction makes internal edges: only one face is front-facing.
  EdgePredictionOptions o;
  o.shading_threshold = 0.0;
  o.light_in_world = V3(1, 0, 0);
  EXPECT_EQ(predictor.predict_edges(k, sensor_from_world, Rigid3::identity(), o).edges.size(), 4u);
}

TEST(FeaturePredictor, CornerOnCubeHasSixSilhouettesAndInternalEdgesOnlyWhereShadingDiffers) {
  const Model cube = unit_cube();
  const FeaturePredictor predictor(cube);
  const Pinhole k = camera();
  const V3 eye = V3(1, 1, 1).normalized() * 15.0;
  const Rigid3 sensor_from_world = look_at(eye, V3::Zero());

  const auto count = [](const PredictedEdges& p, EdgeKind kind) {
    return std::count_if(p.edges.begin(), p.edges.end(), [&](const PredictedEdge& e) { return e.kind == kind; });
  };
  // Light along the view diagonal: the three visible faces are equally lit.
  EdgePredictionOptions even;
  even.light_in_world = V3(1, 1, 1).normalized();
  const PredictedEdges evenly = predictor.predict_edges(k, sensor_from_world, Rigid3::identity(), even);
  EXPECT_EQ(count(evenly, EdgeKind::silhouette), 6);
  EXPECT_EQ(count(evenly, EdgeKind::internal), 0);
  EXPECT_EQ(evenly.hidden_edges, 0u);

  // Light mostly along +x: n.L = 0.9, 0.3, 0.3 (over |L|) for the +x, +y, +z faces, so
  // the creases +x|+y and +x|+z differ by 0.60 > 0.15 and +y|+z by 0.
  EdgePredictionOptions side;
  side.light_in_world = V3(0.9, 0.3, 0.3).normalized();
  const PredictedEdges lit = predictor.predict_edges(k, sensor_from_world, Rigid3::identity(), side);
  EXPECT_EQ(count(lit, EdgeKind::silhouette), 6);
  ASSERT_EQ(count(lit, EdgeKind::internal), 2);
  const int xy = edge_between(cube, V3(1, 1, -1), V3(1, 1, 1));  // between +x and +y
  const int xz = edge_between(cube, V3(1, -1, 1), V3(1, 1, 1));  // between +x and +z
  ASSERT_GE(xy, 0);
  ASSERT_GE(xz, 0);

  const V2 centre_px = eq2(k, sensor_from_world * V3::Zero());
  for (const PredictedEdge& e : lit.edges) {
    EXPECT_DOUBLE_EQ(e.s0, 0.0);
    EXPECT_DOUBLE_EQ(e.s1, 1.0);
    const V2 mid = 0.5 * (e.a_pixel + e.b_pixel);
    EXPECT_NEAR(e.outward_normal_pixel.norm(), 1.0, 1e-12);
    if (e.kind == EdgeKind::silhouette) {
      // The projected cube is convex: its outline normals point away from its centre.
      EXPECT_GT(e.outward_normal_pixel.dot(mid - centre_px), 0.0);
      // The six silhouette edges are the ones touching neither the near corner (1,1,1)
      // nor the far corner (-1,-1,-1).
      const V3& p = cube.vertices[cube.edges[e.edge].v0];
      const V3& q = cube.vertices[cube.edges[e.edge].v1];
      for (const V3& c : {V3(1, 1, 1), V3(-1, -1, -1)}) {
        EXPECT_FALSE(p.isApprox(c));
        EXPECT_FALSE(q.isApprox(c));
      }
    } else {
      EXPECT_TRUE(e.edge == xy || e.edge == xz);
      // Toward the darker face: the +y face for xy, the +z face for xz.
      const V3 dark_centre = e.edge == xy ? V3(0, 1, 0) : V3(0, 0, 1);
      const V2 dark_px = eq2(k, sensor_from_world * dark_centre);
      EXPECT_GT(e.outward_normal_pixel.dot(dark_px - mid), 0.0);
      // The pixels are eq 2 of the 3-D end points.
      EXPECT_LT((e.a_pixel - eq2(k, sensor_from_world * e.a_in_world)).norm(), 1e-9);
    }
  }
}

TEST(FeaturePredictor, EdgesBehindASecondBoxEndWhereTheOccludersProjectionSays) {
  // Back box: the unit cube; in front of it, a box over its upper left (x < 0.3,
  // 0.5 < y < 1.5, -3 < z < -2). Sensor at (0, 0, -10) looking along +z.
  const Model model = boxes({{V3(-1, -1, -1), V3(1, 1, 1)}, {V3(-2, 0.5, -3), V3(0.3, 1.5, -2)}});
  const FeaturePredictor predictor(model);
  const Pinhole k = camera();
  const Rigid3 sensor_from_world = look_at(V3(0, 0, -10), V3::Zero());
  // Sparse samples (one per 20 px) too: bisection, not sample spacing, places the cut.
  for (double density : {4.0, 0.5}) {
  SCOPED_TRACE(density);
  EdgePredictionOptions options;
  options.visibility_samples_per_10px = density;
  const PredictedEdges out = predictor.predict_edges(k, sensor_from_world, Rigid3::identity(), options);

  // The cube's top front edge (y = 1, z = -1) is hidden left of where the front box's
  // right front edge (x = 0.3, z = -3, depth 7) projects: u = 319.5 - 500 (0.3 / 7).
  const int top = edge_between(model, V3(-1, 1, -1), V3(1, 1, -1));
  // Its left front edge (x = -1, z = -1) is hidden above where the front box's lower
  // back edge (y = 0.5, z = -2, depth 8) projects: v = 239.5 - 500 (0.5 / 8).
  const int left = edge_between(model, V3(-1, -1, -1), V3(-1, 1, -1));
  // Its right front edge is in the clear.
  const int right = edge_between(model, V3(1, -1, -1), V3(1, 1, -1));
  ASSERT_GE(top, 0);
  ASSERT_GE(left, 0);
  ASSERT_GE(right, 0);
  const double u_cut = 319.5 - 500.0 * 0.3 / 7.0;
  const double v_cut = 239.5 - 500.0 * 0.5 / 8.0;

  int top_runs = 0, left_runs = 0, right_runs = 0;
  for (const PredictedEdge& e : out.edges) {
    if (e.edge == top) {
      ++top_runs;
      EXPECT_EQ(e.kind, EdgeKind::silhouette);
      // Visible from the cut to the right end (x = 1, u = 319.5 - 500/9).
      // boundary_precision_px = 0.25 bounds the error by 0.125 px (+ the 5 mm nudge).
      const double u_cut_end = std::max(e.a_pixel.x(), e.b_pixel.x());
      const double u_far_end = std::min(e.a_pixel.x(), e.b_pixel.x());
      EXPECT_NEAR(u_cut_end, u_cut, 0.2);
      EXPECT_NEAR(u_far_end, 319.5 - 500.0 / 9.0, 1e-9);
      // In 3-D the cut is at x = 0.3 (9 / 7) on the edge; 0.2 px is 3.6 mm there.
      const double x_cut = std::min(e.a_in_world.x(), e.b_in_world.x());
      EXPECT_NEAR(x_cut, 0.3 * 9.0 / 7.0, 0.004);
    } else if (e.edge == left) {
      ++left_runs;
      const double v_top = std::min(e.a_pixel.y(), e.b_pixel.y()), v_bottom = std::max(e.a_pixel.y(), e.b_pixel.y());
      EXPECT_NEAR(v_top, v_cut, 0.2);
      EXPECT_NEAR(v_bottom, 239.5 + 500.0 / 9.0, 1e-9);
    } else if (e.edge == right) {
      ++right_runs;
      EXPECT_DOUBLE_EQ(e.s0, 0.0);
      EXPECT_DOUBLE_EQ(e.s1, 1.0);
    }
    // Nothing predicted may lie inside the front box's projection (u > u_cut is its
    // right side, v < v_cut its bottom at the back, above is clear of the cube anyway)
    // unless it belongs to the front box itself (z <= -2).
    if (e.a_in_world.z() > -1.5) {
      for (double t = 0.05; t < 1.0; t += 0.1) {
        const V2 p = (1 - t) * e.a_pixel + t * e.b_pixel;
        const bool inside_front_box = p.x() > u_cut + 0.5 && p.y() < v_cut - 0.5;
        EXPECT_FALSE(inside_front_box) << "edge " << e.edge << " leaks at " << p.transpose();
      }
    }
  }
  EXPECT_EQ(top_runs, 1);
  EXPECT_EQ(left_runs, 1);
  EXPECT_EQ(right_runs, 1);
  }
}

TEST(FeaturePredictor, NudgeKeepsAGrazedSilhouetteFromBeingHiddenByItsOwnMergedFace) {
  // A box [-1, 1]^3 whose top is two quads meeting in a ridge along x at z = 0 raised
  // 0.4 mm: within build_brep's 1 mm coplanar tolerance (the far half is 0.8 mm off the
  // near half's plane), so the top is one face (plane y ~ 1.0002) and the ridge is no
  // model edge.
  std::vector<V3> pos;
  for (int i = 0; i < 8; ++i) pos.emplace_back(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  pos.emplace_back(-1, 1.0004, 0);  // 8
  pos.emplace_back(1, 1.0004, 0);   // 9
  std::vector<std::array<int, 3>> tris = {
      {0, 1, 5}, {0, 5, 4},                          // bottom y = -1
      {0, 2, 3}, {0, 3, 1},                          // z = -1
      {4, 5, 7}, {4, 7, 6},                          // z = +1
      {2, 8, 9}, {2, 9, 3}, {8, 6, 7}, {8, 7, 9},    // top, near and far halves
      {0, 4, 6}, {0, 6, 8}, {0, 8, 2},               // x = -1 (pentagon)
      {1, 3, 9}, {1, 9, 7}, {1, 7, 5}};              // x = +1 (pentagon)
  // Wind every triangle outward (away from the centre): the solid is nearly a box.
  for (auto& t : tris)
    if ((pos[t[1]] - pos[t[0]]).cross(pos[t[2]] - pos[t[0]]).dot(pos[t[0]] + pos[t[1]] + pos[t[2]]) < 0)
      std::swap(t[1], t[2]);
  const Model model = build_brep("ridge", pos, tris, std::vector<int>(tris.size(), 0), {{"box", Material{}}});
  ASSERT_EQ(model.faces.size(), 6u);
  const int far_top = edge_between(model, V3(-1, 1, 1), V3(1, 1, 1));
  ASSERT_GE(far_top, 0);

  // Level sensor 5 mm above the top plane, 30 m away: the ray to the far top edge
  // crosses z = 0 at 1 + 0.005 / 31 = 1.00016 m, under the 1.0004 m ridge.
  const FeaturePredictor predictor(model);
  const Rigid3 pose = look_at(V3(0, 1.005, -30), V3(0, 1.005, 0));
  const auto runs_of = [&](double nudge) {
    EdgePredictionOptions o;
    o.visibility_nudge_m = nudge;
    std::vector<PredictedEdge> runs;
    for (const PredictedEdge& e : predictor.predict_edges(camera(), pose, {}, o).edges)
      if (e.edge == far_top) runs.push_back(e);
    return runs;
  };
  // With the default 5 mm offset the ray runs level at 1.005 m, over the ridge.
  const auto nudged = runs_of(0.005);
  ASSERT_EQ(nudged.size(), 1u);
  EXPECT_EQ(nudged[0].kind, EdgeKind::silhouette);
  EXPECT_DOUBLE_EQ(nudged[0].s0, 0.0);
  EXPECT_DOUBLE_EQ(nudged[0].s1, 1.0);
  EXPECT_TRUE(runs_of(0.0).empty());  // the face's own ridge hides it
}

TEST(FeaturePredictor, AWallOfOccludersInTheWorldHidesEverythingAndOneBehindHidesNothing) {
  const Model cube = unit_cube();
  // The model is moved and turned in the world; the sensor keeps the face-on view of
  // the first test relative to it, so the answers are the same pixels.
  const Rigid3 world_from_model(Eigen::AngleAxisd(0.7, V3(0, 1, 0)).toRotationMatrix(), V3(5, 0, 20));
  const Rigid3 sensor_from_model = look_at(V3(0, 0, -10), V3::Zero());
  const Rigid3 sensor_from_world = sensor_from_model * world_from_model.inverse();
  const V3 eye_in_world = world_from_model * V3(0, 0, -10);
  const Pinhole k = camera();

  FeaturePredictor predictor(cube);
  const PredictedEdges clear = predictor.predict_edges(k, sensor_from_world, world_from_model);
  ASSERT_EQ(clear.edges.size(), 4u);
  for (const PredictedEdge& e : clear.edges) {
    EXPECT_NEAR(std::abs(e.a_pixel.x() - 319.5), 500.0 / 9.0, 1e-9);
    EXPECT_NEAR(std::abs(e.a_pixel.y() - 239.5), 500.0 / 9.0, 1e-9);
    EXPECT_LT((sensor_from_world * e.a_in_world - sensor_from_model * (world_from_model.inverse() * e.a_in_world)).norm(),
              1e-9);
  }

  // A world-frame wall across the line of sight, halfway between sensor and model
  // (the walls are at world z; the sensor looks along world_from_model's rotated +z,
  // so build the wall in the sensor frame and carry it into the world).
  const auto wall_in_world = [&](double depth) {
    TriangleMesh m = wall(depth);
    const Rigid3 world_from_sensor = sensor_from_world.inverse();
    for (auto& v : m.vertices) v = (world_from_sensor * v.cast<double>()).cast<float>();
    return m;
  };
  const RayScene between(std::vector<TriangleMesh>{wall_in_world(5.0)});
  predictor.set_occluders(&between);
  const PredictedEdges blocked = predictor.predict_edges(k, sensor_from_world, world_from_model);
  EXPECT_TRUE(blocked.edges.empty());
  EXPECT_EQ(blocked.hidden_edges, 4u);
  // The surface samples are hidden too.
  EXPECT_TRUE(predictor.sample_surface(k, sensor_from_world, world_from_model).samples.empty());

  const RayScene behind(std::vector<TriangleMesh>{wall_in_world(12.0)});
  predictor.set_occluders(&behind);
  EXPECT_EQ(predictor.predict_edges(k, sensor_from_world, world_from_model).edges.size(), 4u);
  EXPECT_FALSE(predictor.sample_surface(k, sensor_from_world, world_from_model).samples.empty());
  (void)eye_in_world;
}

TEST(FeaturePredictor, ModelBehindTheSensorYieldsNothingAndIsCounted) {
  const Model cube = unit_cube();
  const FeaturePredictor predictor(cube);
  const Pinhole k = camera();
  // At (0, 0, -10) looking away from the cube: the z = -1 face still faces the sensor
  // centre, so its 4 edges are silhouette candidates, all behind the image plane.
  const PredictedEdges away = predictor.predict_edges(k, look_at(V3(0, 0, -10), V3(0, 0, -20)), Rigid3::identity());
  EXPECT_TRUE(away.edges.empty());
  EXPECT_EQ(away.behind_sensor, 4u);
  EXPECT_TRUE(predictor.sample_surface(k, look_at(V3(0, 0, -10), V3(0, 0, -20)), Rigid3::identity()).samples.empty());

  // At (0, 3, 0) looking along +z, the sensor's image plane Z = 0 cuts the cube at
  // z = 0. Candidates are the 4 edges of the top face (the only front face): the one
  // at z = +1 is in front, the one at z = -1 behind and the two along z straddle.
  const Rigid3 straddle = look_at(V3(0, 3, 0), V3(0, 3, 1));
  const PredictedEdges half = predictor.predict_edges(k, straddle, Rigid3::identity());
  EXPECT_EQ(half.behind_sensor, 3u);
  ASSERT_EQ(half.edges.size(), 1u);
  EXPECT_EQ(half.edges[0].edge, edge_between(cube, V3(-1, 1, 1), V3(1, 1, 1)));
  // Depth 1, 2 m above: v = 239.5 + 500 * 2 / 1, below the image (edges are not clipped).
  EXPECT_NEAR(half.edges[0].a_pixel.y(), 239.5 + 1000.0, 1e-9);
}

TEST(FeaturePredictor, FaceOnSamplesHaveRayPlaneRangesAndCoverTheProjectedSquare) {
  const Model cube = unit_cube();
  const FeaturePredictor predictor(cube);
  const Pinhole k = fort_carson::ladar();  // 120 x 24, su 440, sv 400, tu 59.5, tv 11.5
  const double depth = 40.0;               // to the z = -1 face
  const Rigid3 range_from_world = look_at(V3(0, 0, -1 - depth), V3::Zero());
  const SampledSurface s = predictor.sample_surface(k, range_from_world, Rigid3::identity());
  EXPECT_EQ(s.width, 120);
  EXPECT_EQ(s.height, 24);

  // Brute force: pixel centres whose normalised coordinates fall inside the square's
  // projection |X/Z| < 1/depth, |Y/Z| < 1/depth (no centre lies on the border here).
  int expected = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      if (std::abs((u - k.tu) / k.su) < 1 / depth && std::abs((v - k.tv) / k.sv) < 1 / depth) ++expected;
  EXPECT_EQ(expected, 22 * 20);
  ASSERT_EQ(static_cast<int>(s.samples.size()), expected);
  // Only the window around the projected bounding box is cast: the near face spans
  // u 48.5..70.5, v 1.5..21.5, so with a pixel of margin u 47..72 and v 0..23.
  EXPECT_EQ(s.rays_cast, 26u * 24u);

  const int front = face_with_normal(cube, V3(0, 0, -1));
  ASSERT_GE(front, 0);
  int previous = -1;
  for (const SurfaceSample& p : s.samples) {
    EXPECT_GT(p.v * k.width + p.u, previous);  // row-major
    previous = p.v * k.width + p.u;
    const double x = (p.u - k.tu) / k.su, y = (p.v - k.tv) / k.sv;
    EXPECT_LT(std::abs(x), 1 / depth);
    EXPECT_LT(std::abs(y), 1 / depth);
    // Ray-plane distance: the ray (x, y, 1)/|.| meets Z = depth at depth |(x, y, 1)|.
    EXPECT_NEAR(p.range_m, depth * std::sqrt(x * x + y * y + 1), 1e-4);
    EXPECT_NEAR(p.p_in_sensor.z(), depth, 1e-4);
    EXPECT_NEAR(p.p_in_sensor.x(), depth * x, 1e-4);
    EXPECT_NEAR(p.p_in_world.z(), -1.0, 1e-4);
    EXPECT_NEAR(p.p_in_world.x(), -depth * x, 1e-4);  // X_s = -x
    EXPECT_EQ(p.face, front);
    EXPECT_EQ(p.surface, 0);
  }
}

// Edges from one model, range samples from another (the reduced and the given mesh):
// a cube's edges with a box twice as wide in x behind its samples. The samples cover
// the wide box's projection, counted by hand as above; the edges stay the cube's.
TEST(FeaturePredictor, RangeSamplesComeFromTheSurfaceModel) {
  const Model cube = unit_cube(), wide = boxes({{V3(-2, -1, -1), V3(2, 1, 1)}});
  const FeaturePredictor both(cube, wide), cube_only(cube);
  const Pinhole k = fort_carson::ladar();
  const double depth = 40.0;
  const Rigid3 range_from_world = look_at(V3(0, 0, -1 - depth), V3::Zero());
  int expected = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      if (std::abs((u - k.tu) / k.su) < 2 / depth && std::abs((v - k.tv) / k.sv) < 1 / depth) ++expected;
  EXPECT_EQ(static_cast<int>(both.sample_surface(k, range_from_world, Rigid3::identity()).samples.size()), expected);
  EXPECT_EQ(cube_only.sample_surface(k, range_from_world, Rigid3::identity()).samples.size(), 22u * 20u);
  EXPECT_GT(expected, 22 * 20 * 3 / 2);
  const Pinhole c = camera();
  const PredictedEdges a = both.predict_edges(c, range_from_world, Rigid3::identity());
  const PredictedEdges b = cube_only.predict_edges(c, range_from_world, Rigid3::identity());
  ASSERT_EQ(a.edges.size(), b.edges.size());
  for (std::size_t i = 0; i < a.edges.size(); ++i) EXPECT_TRUE(a.edges[i].a_pixel.isApprox(b.edges[i].a_pixel));
  EXPECT_EQ(both.model().faces.size(), cube.faces.size());
}

TEST(FeaturePredictor, SurfaceIdsNameTheBoxHit) {
  // Two boxes side by side, surfaces 0 (left, x < 0) and 1 (right, x > 0.5).
  const Model model = boxes({{V3(-2, -1, -1), V3(0, 1, 1)}, {V3(0.5, -1, -1), V3(2.5, 1, 1)}});
  const FeaturePredictor predictor(model);
  const Rigid3 range_from_world = look_at(V3(0, 0, -31), V3(0, 0, 0));  // X_s = -x
  const SampledSurface s = predictor.sample_surface(fort_carson::ladar(), range_from_world, Rigid3::identity());
  ASSERT_FALSE(s.samples.empty());
  int left = 0, right = 0;
  for (const SurfaceSample& p : s.samples) {
    const int expect = p.p_in_world.x() < 0.25 ? 0 : 1;
    EXPECT_EQ(p.surface, expect);
    EXPECT_EQ(model.faces[p.face].surface, expect);
    EXPECT_TRUE(model.faces[p.face].normal.isApprox(V3(0, 0, -1)));
    (expect == 0 ? left : right)++;
  }
  // Left box: x in (-2, 0) -> u - 59.5 in (0, 440 * 2 / 30); right: x in (0.5, 2.5).
  int want_left = 0, want_right = 0;
  const Pinhole k = fort_carson::ladar();
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double x = -(u - k.tu) / k.su * 30, y = (v - k.tv) / k.sv * 30;
      if (std::abs(y) >= 1) continue;
      if (x > -2 && x < 0) ++want_left;
      if (x > 0.5 && x < 2.5) ++want_right;
    }
  EXPECT_EQ(left, want_left);
  EXPECT_EQ(right, want_right);
}

// The Fort Carson rig looking at the built-in APC from 100 m.
struct ApcScene {
  Model apc = builtin_model("apc");
  Rig rig = fort_carson_rig();
  ApcScene() { rig.set_platform_from_world(standoff_platform_from_world(100.0, 0.5, 0.05)); }
};

TEST(FeaturePredictor, ApcAt100mSilhouetteSurroundsItsCentreAndSamplesMatchAWorldFrameCast) {
  const ApcScene sc;
  const FeaturePredictor predictor(sc.apc);
  const Rigid3 color_from_world = sc.rig.sensor_from_world(0);
  const Rigid3 ladar_from_world = sc.rig.sensor_from_world(2);
  const Pinhole& color = sc.rig.sensor(0).pinhole();
  const Pinhole& ladar = sc.rig.sensor(2).pinhole();

  const PredictedEdges edges = predictor.predict_edges(color, color_from_world, Rigid3::identity());
  std::vector<cv::Point2f> outline;
  int internal = 0;
  for (const PredictedEdge& e : edges.edges) {
    if (e.kind == EdgeKind::internal) ++internal;
    if (e.kind != EdgeKind::silhouette) continue;
    outline.emplace_back(static_cast<float>(e.a_pixel.x()), static_cast<float>(e.a_pixel.y()));
    outline.emplace_back(static_cast<float>(e.b_pixel.x()), static_cast<float>(e.b_pixel.y()));
  }
  ASSERT_GE(outline.size(), 12u);
  EXPECT_GT(internal, 0);
  EXPECT_GT(edges.hidden_edges, 0u);  // e.g. the far track's outline behind the hull
  std::vector<cv::Point2f> hull;
  cv::convexHull(outline, hull);
  const V2 centre = eq2(color, color_from_world * V3::Zero());
  EXPECT_GT(cv::pointPolygonTest(hull, cv::Point2f(static_cast<float>(centre.x()), static_cast<float>(centre.y())), true),
            3.0);
  // The outline spans about the APC's projected size: 978 px/m-at-1 m over 100 m.
  // The outline's extent is that of all projected vertices (the extreme ones are on
  // the outline and nothing can hide them).
  V2 lo = V2::Constant(1e9), hi = V2::Constant(-1e9), olo = lo, ohi = hi;
  for (const V3& v : sc.apc.vertices) {
    const V2 p = eq2(color, color_from_world * v);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (const cv::Point2f& p : outline) {
    olo = olo.cwiseMin(V2(p.x, p.y));
    ohi = ohi.cwiseMax(V2(p.x, p.y));
  }
  EXPECT_LT((olo - lo).norm(), 0.01);
  EXPECT_LT((ohi - hi).norm(), 0.01);
  EXPECT_NEAR(hi.y() - lo.y(), 947.0 / 100.0 * 2.5, 3.0);  // about 2.5 m tall at 100 m

  // Samples against an independent cast: the APC's own mesh in the world frame.
  const SampledSurface s = predictor.sample_surface(ladar, ladar_from_world, Rigid3::identity());
  const RayScene world(std::vector<TriangleMesh>{mesh_from_model(sc.apc, Rigid3::identity(), 1)});
  const auto hits = cast_pixel_centres(world, ladar, ladar_from_world);
  const auto n_hits = std::count_if(hits.begin(), hits.end(), [](const auto& h) { return h.has_value(); });
  EXPECT_EQ(static_cast<long>(s.samples.size()), n_hits);
  EXPECT_GT(s.samples.size(), 100u);
  EXPECT_LT(s.samples.size(), 600u);
  for (const SurfaceSample& p : s.samples) {
    const auto& h = hits[static_cast<std::size_t>(p.v) * ladar.width + p.u];
    ASSERT_TRUE(h.has_value());
    EXPECT_NEAR(p.range_m, h->t, 1e-3);
    EXPECT_NEAR(p.range_m, (ladar_from_world * p.p_in_world).norm(), 1e-3);
    EXPECT_EQ(p.face, h->face_id);
    EXPECT_EQ(p.surface, h->surface_id);
  }
}

TEST(FeaturePredictor, WorkspaceReuseGivesTheSameAnswersAsFreshCalls) {
  const ApcScene sc;
  const FeaturePredictor predictor(sc.apc);
  const Pinhole& color = sc.rig.sensor(0).pinhole();
  PredictionWorkspace ws;
  PredictedEdges out;
  SampledSurface samples;
  for (double heading : {0.5, 2.0, 0.5}) {
    Rig rig = sc.rig;
    rig.set_platform_from_world(standoff_platform_from_world(60.0, heading, 0.1));
    const PredictedEdges fresh = predictor.predict_edges(color, rig.sensor_from_world(0), Rigid3::identity());
    predictor.predict_edges(color, rig.sensor_from_world(0), Rigid3::identity(), {}, ws, out);
    ASSERT_EQ(out.edges.size(), fresh.edges.size());
    for (std::size_t i = 0; i < out.edges.size(); ++i) {
      EXPECT_EQ(out.edges[i].edge, fresh.edges[i].edge);
      EXPECT_EQ(out.edges[i].a_pixel, fresh.edges[i].a_pixel);
    }
    const SampledSurface sf = predictor.sample_surface(sc.rig.sensor(2).pinhole(), rig.sensor_from_world(2), {});
    predictor.sample_surface(sc.rig.sensor(2).pinhole(), rig.sensor_from_world(2), {}, {}, ws, samples);
    ASSERT_EQ(samples.samples.size(), sf.samples.size());
    for (std::size_t i = 0; i < sf.samples.size(); ++i) EXPECT_EQ(samples.samples[i].range_m, sf.samples[i].range_m);
  }
}

TEST(FeaturePredictor, RejectsBadOptionsAndIntrinsics) {
  const FeaturePredictor predictor(unit_cube());
  const Rigid3 pose = look_at(V3(0, 0, -10), V3::Zero());
  EdgePredictionOptions o;
  o.visibility_samples_per_10px = 0;
  EXPECT_THROW(predictor.predict_edges(camera(), pose, {}, o), InputError);
  o = {};
  o.max_samples_per_edge = 1;
  EXPECT_THROW(predictor.predict_edges(camera(), pose, {}, o), InputError);
  Pinhole bad = camera();
  bad.su = -1;
  EXPECT_THROW(predictor.predict_edges(bad, pose, {}), InputError);
  EXPECT_THROW(predictor.sample_surface(bad, pose, {}), InputError);
  EXPECT_EQ(predictor.model().faces.size(), 6u);
}

}  // namespace
}  // namespace mv
