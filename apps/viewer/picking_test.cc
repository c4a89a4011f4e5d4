#include "apps/viewer/picking.h"

#include <gtest/gtest.h>

#include "apps/viewer/lod.h"

namespace mv::viewer {
namespace {

Quads square_at(float z, float half, const Rgba& c) {
  Quads q;
  q.add({-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}, c);
  return q;
}

TEST(Picking, RayTriangleDistance) {
  const PickRay ray{Eigen::Vector3d(0.2, 0.1, 5), Eigen::Vector3d(0, 0, -1)};
  const auto s = ray_triangle(ray, {0, 0, 1}, {1, 0, 1}, {0, 1, 1});
  ASSERT_TRUE(s);
  EXPECT_NEAR(*s, 4.0, 1e-12);
  EXPECT_FALSE(ray_triangle(ray, {1, 1, 1}, {2, 1, 1}, {1, 2, 1}));  // misses
  EXPECT_FALSE(ray_triangle(PickRay{ray.origin, Eigen::Vector3d(0, 0, 1)}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}));  // behind
}

TEST(Picking, NearestOfTwoRangeRectangles) {
  Layer3D layer;
  layer.quads.push_back(square_at(-2, 1, {0, 0, 1, 1}));
  layer.quads.push_back(square_at(1, 1, {1, 0, 0, 1}));
  // Looking down -z from z = 10 through (0.5, -0.5): the z = 1 square is first, 9 m away.
  const auto hit = pick(layer, PickRay{Eigen::Vector3d(0.5, -0.5, 10), Eigen::Vector3d(0, 0, -1)});
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->distance, 9.0, 1e-9);
  EXPECT_NEAR(hit->point_in_world.z(), 1.0, 1e-6);
  EXPECT_NEAR(hit->point_in_world.x(), 0.5, 1e-6);
  EXPECT_EQ(hit->what, "rectangle");
  EXPECT_FALSE(pick(layer, PickRay{Eigen::Vector3d(3, 0, 10), Eigen::Vector3d(0, 0, -1)}));
}

TEST(Picking, ModelTrianglesThroughAnOrbitCamera) {
  Layer3D layer;
  layer.triangles.add({-1, -1, 0}, {1, -1, 0}, {0, 1, 0}, {0.5f, 0.5f, 0.5f, 1});
  OrbitCamera cam;  // azimuth 0: the eye on +z, 10 m from the origin
  // The centre pixel of a 101 x 101 viewport looks at the point of interest.
  const auto hit = pick(layer, ray_through_pixel(Camera(cam), Eigen::Vector2d(50, 50), 101, 101));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->distance, 10.0, 1e-6);
  EXPECT_EQ(hit->what, "model face");
}

TEST(Lod, DecimationKeepsEveryKthQuadGrownToTheSameArea) {
  Display d;
  d.width = d.height = 10;
  Quads q;
  for (int i = 0; i < 1000; ++i) {
    const float x = static_cast<float>(i % 40), y = static_cast<float>(i / 40);
    q.add({x, y, 0}, {x + 1, y, 0}, {x + 1, y + 1, 0}, {x, y + 1, 0}, {1, 0, 0, 1});
  }
  d.scene.quads.push_back(q);
  const Display small = decimate_quads(d, 250);
  ASSERT_EQ(quad_count(small), 250u);  // k = 4
  // Quad 1 of the result is quad 4 of the input, 2x as wide about its centre (4.5, 0.5).
  const auto& c = small.scene.quads[0].corners;
  EXPECT_NEAR(c[4].x(), 3.5f, 1e-5);
  EXPECT_NEAR(c[5].x(), 5.5f, 1e-5);
  EXPECT_NEAR(c[6].y(), 1.5f, 1e-5);
  EXPECT_EQ(quad_count(decimate_quads(d, 5000)), 1000u);  // under the limit: unchanged
}

}  // namespace
}  // namespace mv::viewer
