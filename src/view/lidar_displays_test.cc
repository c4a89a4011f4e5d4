// Recorded-data displays: thermal counts through a palette, and a sweep's dots over an
// image, checked pixel by pixel against values worked out by hand.
#include "view/lidar_displays.h"

#include <gtest/gtest.h>

#include "view/displays.h"

namespace mv {
namespace {

TEST(ThermalPicture, CountsMapThroughThePaletteOverTheWindow) {
  cv::Mat t(1, 4, CV_16UC1);
  t.at<std::uint16_t>(0, 0) = 3000, t.at<std::uint16_t>(0, 1) = 4500, t.at<std::uint16_t>(0, 2) = 6000,
  t.at<std::uint16_t>(0, 3) = 9000;
  const cv::Mat white = thermal_picture(t, builtin_palette("white-hot"), {3000, 6000});
  EXPECT_EQ(white.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));        // the cold end: black
  EXPECT_NEAR(white.at<cv::Vec3b>(0, 1)[0], 128, 1);                // half way: mid grey
  EXPECT_EQ(white.at<cv::Vec3b>(0, 2), cv::Vec3b(255, 255, 255));  // the hot end: white
  EXPECT_EQ(white.at<cv::Vec3b>(0, 3), cv::Vec3b(255, 255, 255));  // past it: clamped
  const cv::Mat black = thermal_picture(t, builtin_palette("black-hot"), {3000, 6000});
  EXPECT_EQ(black.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(black.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 0));
  // The default window: the 1st to 99th percentile of the counts.
  cv::Mat ramp(1, 101, CV_16UC1);
  for (int i = 0; i <= 100; ++i) ramp.at<std::uint16_t>(0, i) = static_cast<std::uint16_t>(1000 + 10 * i);
  const ThermalWindow w = thermal_window(ramp, {}, {});
  EXPECT_EQ(w.min_counts, 1010);
  EXPECT_EQ(w.max_counts, 1990);
  EXPECT_EQ(thermal_window(ramp, 5.0, 7.0).max_counts, 7.0);
}

TEST(PointsOverImage, ADotAtItsPixelNearerOverFarther) {
  const cv::Mat image(50, 60, CV_8UC3, cv::Scalar(10, 20, 30));
  Pinhole k;
  k.su = k.sv = 50, k.tu = 29.5, k.tv = 24.5, k.width = 60, k.height = 50;
  // Camera = lidar frame here, points straight ahead: (0, 0, 10) lands on (29.5, 24.5).
  const std::vector<Eigen::Vector3f> points = {{0, 0, 20}, {0, 0, 10}, {1, 0, 10}};
  const Palette p = builtin_palette("gray");  // near (0 m) white to far (20 m) dark
  const cv::Mat out = points_over_image(image, points, k, Rigid3(), p, 0, 20);
  // 29.5 rounds to 30, 24.5 to 25 (std::lround): the nearer (10 m) dot wins that pixel.
  EXPECT_EQ(out.at<cv::Vec3b>(25, 30), to_rgb8(p.at(0.5)));
  // (1, 0, 10): u = 50 * 0.1 + 29.5 = 34.5 -> 35, its 3 x 3 dot from u 34 to 36.
  EXPECT_EQ(out.at<cv::Vec3b>(25, 36), to_rgb8(p.at(std::sqrt(101.0) / 20)));
  EXPECT_EQ(out.at<cv::Vec3b>(25, 38), cv::Vec3b(10, 20, 30));  // untouched beyond the dot
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
}

TEST(CameraColors, EachPointTakesThePixelItProjectsTo) {
  cv::Mat image(50, 60, CV_8UC3, cv::Scalar(10, 20, 30));
  image.at<cv::Vec3b>(25, 30) = cv::Vec3b(200, 100, 50);
  image.at<cv::Vec3b>(25, 35) = cv::Vec3b(0, 255, 0);
  Pinhole k;
  k.su = k.sv = 50, k.tu = 29.5, k.tv = 24.5, k.width = 60, k.height = 50;
  // (0, 0, 10) -> (29.5, 24.5) rounds to (30, 25); (1, 0, 10) -> (34.5, 24.5) -> (35, 25);
  // behind the camera and far off the image: no colour.
  const std::vector<Eigen::Vector3f> points = {{0, 0, 10}, {1, 0, 10}, {0, 0, -5}, {50, 0, 10}};
  const std::vector<Rgba> c = camera_colors(points, k, Rigid3(), image);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(to_rgb8(c[0]), cv::Vec3b(200, 100, 50));
  EXPECT_EQ(to_rgb8(c[1]), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(c[2].a, 0);
  EXPECT_EQ(c[3].a, 0);
  // Range colours: the palette's ends at the window's ends.
  const Palette p = builtin_palette("gray");
  const std::vector<Rgba> r = range_colors({{0, 0, 0}, {0, 3, 4}, {0, 0, 20}}, p, 0, 10);
  EXPECT_EQ(r[0], p.at(0));
  EXPECT_EQ(r[1], p.at(0.5));
  EXPECT_EQ(r[2], p.at(1));
}

}  // namespace
}  // namespace mv
