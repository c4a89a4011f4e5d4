#include "view/orbit_camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "geometry/fort_carson.h"

namespace mv {
namespace {

constexpr double kPi = std::numbers::pi;

// Pixel of a clip-space point for a width x height viewport, by the inverse of the
// mapping documented in orbit_camera.h (window pixel centres at half integers).
Eigen::Vector2d pixel_of_clip(const Eigen::Vector4d& clip, int width, int height) {
  const double xn = clip.x() / clip.w(), yn = clip.y() / clip.w();
  return {(xn + 1) * width / 2 - 0.5, (1 - yn) * height / 2 - 0.5};
}

Eigen::Vector2d project_through(const Eigen::Matrix4d& clip_from_world, const Eigen::Vector3d& p, int w, int h) {
  return pixel_of_clip(clip_from_world * p.homogeneous(), w, h);
}

TEST(OrbitCamera, EyeAtAzimuthElevationDistanceWorkedByHand) {
  OrbitCamera cam;
  cam.point_of_interest = {1, 2, 3};
  cam.azimuth = kPi / 2;        // eye swings from +z to +x
  cam.elevation = kPi / 6;      // 30 degrees up: height d/2, horizontal d cos 30
  cam.distance = 10;
  const Eigen::Vector3d eye = cam.eye();
  EXPECT_NEAR(eye.x(), 1 + 10 * std::sqrt(3.0) / 2, 1e-12);
  EXPECT_NEAR(eye.y(), 2 + 5, 1e-12);
  EXPECT_NEAR(eye.z(), 3, 1e-12);
  // camera_from_world carries the eye to the camera origin.
  EXPECT_NEAR((cam.camera_from_world() * eye).norm(), 0, 1e-12);
}

TEST(OrbitCamera, ZeroAnglesLookAlongMinusZWithWorldUpOnScreenUp) {
  OrbitCamera cam;
  cam.distance = 4;
  EXPECT_TRUE(cam.eye().isApprox(Eigen::Vector3d(0, 0, 4)));
  const Rigid3 c = cam.camera_from_world();
  // Point of interest straight ahead at depth 4.
  EXPECT_TRUE((c * Eigen::Vector3d(0, 0, 0)).isApprox(Eigen::Vector3d(0, 0, 4)));
  // World +x is camera right (+X), world +y is camera up (-Y, since +Y is down).
  EXPECT_TRUE(c.rotate(Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(c.rotate(Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitY()));
}

TEST(OrbitCamera, PointOfInterestProjectsToViewportCentre) {
  const int w = 640, h = 480;
  for (double az : {0.0, 0.7, -2.0, 3.0})
    for (double el : {0.0, 0.4, -1.2, kPi / 2}) {
      OrbitCamera cam;
      cam.point_of_interest = {5, -1, 2};
      cam.azimuth = az;
      cam.elevation = el;
      cam.distance = 7;
      const Eigen::Vector2d p = project_through(clip_from_world(cam, w, h), cam.point_of_interest, w, h);
      EXPECT_NEAR(p.x(), (w - 1) / 2.0, 1e-9) << az << " " << el;
      EXPECT_NEAR(p.y(), (h - 1) / 2.0, 1e-9) << az << " " << el;
      const Eigen::Matrix3d r = cam.camera_from_world().rotation_matrix();
      EXPECT_NEAR(r.determinant(), 1, 1e-12);
    }
}

TEST(OrbitCamera, VerticalFieldOfViewSpansTheViewportHeight) {
  // A point at the top edge of a 90-degree view: angle 45 deg above the axis, at
  // depth d it is d above the point of interest; it lands on the top border v = -0.5.
  OrbitCamera cam;
  cam.vertical_fov = kPi / 2;
  cam.distance = 3;
  const Eigen::Vector2d p = project_through(clip_from_world(cam, 200, 100), {0, 3, 0}, 200, 100);
  EXPECT_NEAR(p.y(), -0.5, 1e-9);
  EXPECT_NEAR(p.x(), 99.5, 1e-9);
}

TEST(OrbitCamera, GlMatricesAgreeWithClipFromWorld) {
  OrbitCamera cam;
  cam.point_of_interest = {1, 2, 3};
  cam.azimuth = 0.3;
  cam.elevation = 0.2;
  cam.distance = 12;
  const Eigen::Matrix4d gl = cam.gl_projection(800.0 / 600.0) * cam.gl_view();
  EXPECT_LT((gl - clip_from_world(cam, 800, 600)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(OrbitCamera, NearAndFarFollowDistanceAndMapToDepthRange) {
  OrbitCamera cam;
  cam.distance = 20;
  EXPECT_DOUBLE_EQ(cam.near_plane(), 0.2);
  EXPECT_DOUBLE_EQ(cam.far_plane(), 20000);
  const Eigen::Matrix4d m = clip_from_world(cam, 10, 10);
  const Eigen::Vector4d at_near = m * Eigen::Vector4d(0, 0, 20 - 0.2, 1);
  const Eigen::Vector4d at_far = m * Eigen::Vector4d(0, 0, 20 - 20000, 1);
  EXPECT_NEAR(at_near.z() / at_near.w(), -1, 1e-9);
  EXPECT_NEAR(at_far.z() / at_far.w(), 1, 1e-9);
}

TEST(SensorCamera, ReproducesEquation2ToAMicroPixel) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (const Pinhole& k : {fort_carson::color(), fort_carson::flir(), fort_carson::ladar()}) {
    SensorCamera cam;
    cam.intrinsics = k;
    cam.sensor_from_world = Rigid3(rotation_from_heading_pitch_roll(0.4, -0.1, 0.05), Eigen::Vector3d(0.5, -1, 100));
    const Eigen::Matrix4d m = clip_from_world(cam, k.width, k.height);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d p_in_world(10 * unit(rng), 10 * unit(rng), 10 * unit(rng));
      const auto want = project(k, cam.sensor_from_world * p_in_world);
      ASSERT_TRUE(want.has_value());
      const Eigen::Vector2d got = project_through(m, p_in_world, k.width, k.height);
      EXPECT_NEAR(got.x(), want->x(), 1e-6);
      EXPECT_NEAR(got.y(), want->y(), 1e-6);
    }
  }
}

TEST(SensorCamera, DepthIsDistanceAlongTheOpticalAxis) {
  SensorCamera cam;
  cam.intrinsics = fort_carson::ladar();
  cam.near_plane = 1;
  cam.far_plane = 1000;
  const Eigen::Matrix4d m = clip_from_world(cam, 120, 24);
  const Eigen::Vector4d a = m * Eigen::Vector4d(0.3, 0.2, 1, 1);
  const Eigen::Vector4d b = m * Eigen::Vector4d(-5, 4, 1000, 1);
  EXPECT_NEAR(a.w(), 1, 1e-12);
  EXPECT_NEAR(a.z() / a.w(), -1, 1e-12);
  EXPECT_NEAR(b.z() / b.w(), 1, 1e-12);
}

TEST(ClipFromImage, ImageRectangleFillsTheViewport) {
  const Eigen::Matrix4d m = clip_from_image(200, 100);
  const Eigen::Vector4d tl = m * Eigen::Vector4d(-0.5, -0.5, 0, 1);
  const Eigen::Vector4d br = m * Eigen::Vector4d(199.5, 99.5, 0, 1);
  EXPECT_TRUE(tl.head<2>().isApprox(Eigen::Vector2d(-1, 1)));
  EXPECT_TRUE(br.head<2>().isApprox(Eigen::Vector2d(1, -1)));
  // Pixel centre (10, 20) is at window x 10.5 and, counted from the bottom, y 100 - 20.5.
  const Eigen::Vector4d c = m * Eigen::Vector4d(10, 20, 0, 1);
  EXPECT_NEAR((c.x() + 1) * 100, 10.5, 1e-12);
  EXPECT_NEAR((c.y() + 1) * 50, 79.5, 1e-12);
}

TEST(RayThroughPixel, CentreRayOfOrbitHitsPointOfInterest) {
  OrbitCamera cam;
  cam.point_of_interest = {2, 1, -3};
  cam.azimuth = 1.1;
  cam.elevation = 0.3;
  cam.distance = 9;
  const PickRay ray = ray_through_pixel(cam, {319.5, 239.5}, 640, 480);
  EXPECT_TRUE(ray.origin.isApprox(cam.eye()));
  EXPECT_TRUE((ray.origin + 9 * ray.direction).isApprox(cam.point_of_interest, 1e-12));
}

TEST(RayThroughPixel, SensorRayPassesThroughTheProjectedPoint) {
  SensorCamera cam;
  cam.intrinsics = fort_carson::color();
  cam.sensor_from_world = Rigid3(rotation_from_heading_pitch_roll(0.2, 0.1, 0), Eigen::Vector3d(1, 2, 50));
  const Eigen::Vector3d p(1.5, -0.7, 2);
  const Eigen::Vector2d pixel = *project(cam.intrinsics, cam.sensor_from_world * p);
  // Viewport twice the image size: the pixel there is 2 (u + 0.5) - 0.5.
  const PickRay ray = ray_through_pixel(cam, 2 * (pixel.array() + 0.5) - 0.5, 1440, 960);
  const Eigen::Vector3d to_p = p - ray.origin;
  EXPECT_NEAR(to_p.normalized().dot(ray.direction), 1, 1e-12);
}

}  // namespace
}  // namespace mv
