#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry/error.h"
#include "gl/context.h"
#include "gl/png_export.h"
#include "gl/renderer.h"

namespace mv {
namespace {

const Rgba kRed{1, 0, 0, 1};
const Rgba kGreen{0, 1, 0, 1};
const Rgba kWhite{1, 1, 1, 1};

// Renders with a headless context of `samples` MSAA samples, or skips the test with
// the reason when this machine cannot make one.
class Headless : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    try {
      renderer_ = std::make_unique<HeadlessRenderer>(GetParam());
    } catch (const InputError& e) {
      GTEST_SKIP() << "no headless OpenGL here: " << e.what();
    }
  }
  std::unique_ptr<HeadlessRenderer> renderer_;
};

Display blank(int w, int h) {
  Display d;
  d.title = "test";
  d.width = w;
  d.height = h;
  return d;
}

bool is(const cv::Vec3b& px, int r, int g, int b) { return px[0] == r && px[1] == g && px[2] == b; }

TEST_P(Headless, TwoDLineFromPixelCentreToPixelCentreCoversExactlyRow20) {
  Display d = blank(200, 100);
  d.overlay.lines.add({10, 20}, {100, 20}, kWhite, 1);
  const cv::Mat img = renderer_->render(d, 200, 100);
  ASSERT_EQ(img.type(), CV_8UC3);
  ASSERT_EQ(img.size(), cv::Size(200, 100));
  int lit = 0;
  for (int v = 0; v < 100; ++v)
    for (int u = 0; u < 200; ++u) {
      const cv::Vec3b px = img.at<cv::Vec3b>(v, u);
      const bool on_line = v == 20 && u >= 10 && u <= 100;
      if (on_line) {
        EXPECT_TRUE(is(px, 255, 255, 255)) << u << "," << v;
      } else {
        EXPECT_TRUE(is(px, 0, 0, 0)) << u << "," << v;
      }
      lit += px[0] > 0;
    }
  EXPECT_EQ(lit, 91);
}

TEST_P(Headless, TwoDPointOfSizeOneLightsOnePixel) {
  Display d = blank(40, 30);
  d.overlay.points.pixel_size = 1;
  d.overlay.points.add({5, 7}, kGreen);
  const cv::Mat img = renderer_->render(d, 40, 30);
  EXPECT_TRUE(is(img.at<cv::Vec3b>(7, 5), 0, 255, 0));
  EXPECT_EQ(cv::countNonZero(img.reshape(1)), 1);
}

TEST_P(Headless, BackgroundImageIsReproducedPixelForPixelAtOneToOne) {
  // Odd sizes and a non-contiguous ROI exercise row alignment and row length.
  cv::Mat big(70, 120, CV_8UC3);
  cv::randu(big, cv::Scalar::all(0), cv::Scalar::all(256));
  const cv::Mat rgb = big(cv::Rect(5, 4, 97, 61));
  ASSERT_FALSE(rgb.isContinuous());
  Display d = blank(97, 61);
  d.images.push_back(rgb);
  d.overlay.background_image = 0;
  const cv::Mat out = renderer_->render(d, 97, 61);
  EXPECT_EQ(cv::norm(out, rgb, cv::NORM_INF), 0);

  cv::Mat gray(33, 17, CV_8UC1);
  cv::randu(gray, cv::Scalar::all(0), cv::Scalar::all(256));
  Display g = blank(17, 33);
  g.images.push_back(gray);
  g.overlay.background_image = 0;
  const cv::Mat out_gray = renderer_->render(g, 17, 33);
  std::vector<cv::Mat> channels;
  cv::split(out_gray, channels);
  for (const cv::Mat& c : channels) EXPECT_EQ(cv::norm(c, gray, cv::NORM_INF), 0);
}

// Identity pose, 100x100 pinhole with su = sv = 100, tu = tv = 49.5: X = (u - 49.5)/100
// at Z = 1, so a square with corners on pixel centres 30 and 70.
Display square_outline(float width) {
  SensorCamera cam;
  cam.intrinsics = {100, 100, 49.5, 49.5, 100, 100, {}};
  Display d = blank(100, 100);
  d.camera = cam;
  const float lo = (30 - 49.5f) / 100, hi = (70 - 49.5f) / 100;
  Quads& q = d.scene.quads.emplace_back();
  q.style = QuadStyle::outline;
  q.outline_width = width;
  q.add({lo, lo, 1}, {hi, lo, 1}, {hi, hi, 1}, {lo, hi, 1}, kRed);
  return d;
}

TEST_P(Headless, WideQuadOutlineCoversExactlyItsFourEdgeBands) {
  // Width 3 centred on pixel centres 30 and 70: columns/rows 29..31 and 69..71.
  const cv::Mat img = renderer_->render(square_outline(3), 100, 100);
  int lit = 0;
  for (int v = 0; v < 100; ++v)
    for (int u = 0; u < 100; ++u) {
      const bool in_outer = u >= 29 && u <= 71 && v >= 29 && v <= 71;
      const bool in_inner = u >= 32 && u <= 68 && v >= 32 && v <= 68;
      const cv::Vec3b px = img.at<cv::Vec3b>(v, u);
      EXPECT_TRUE(in_outer && !in_inner ? is(px, 255, 0, 0) : is(px, 0, 0, 0)) << u << "," << v;
      lit += px[0] > 0;
    }
  EXPECT_EQ(lit, 43 * 43 - 37 * 37);
}

TEST_P(Headless, HairlineQuadOutlineFollowsItsEdges) {
  // Width 1 takes GL's line rules (a corner pixel may be left to the adjacent edge's
  // diamond-exit rule; MSAA antialiases), so: the edges are lit, nothing else is.
  const cv::Mat img = renderer_->render(square_outline(1), 100, 100);
  int lit = 0;
  for (int v = 0; v < 100; ++v)
    for (int u = 0; u < 100; ++u) {
      const bool on_edge =
          ((u == 30 || u == 70) && v >= 30 && v <= 70) || ((v == 30 || v == 70) && u >= 30 && u <= 70);
      const bool corner = (u == 30 || u == 70) && (v == 30 || v == 70);
      const cv::Vec3b px = img.at<cv::Vec3b>(v, u);
      if (on_edge && !corner) {
        EXPECT_GE(px[0], 128) << u << "," << v;
      } else if (!on_edge) {
        EXPECT_EQ(px[0], 0) << u << "," << v;
      }
      EXPECT_EQ(px[1], 0);
      lit += px[0] >= 128;
    }
  EXPECT_GE(lit, 4 * 41 - 8);
}

// Signed distance (pixels) of p from the boundary of the convex polygon `poly` (counter-
// clockwise or clockwise); positive inside.
double inside_distance(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double area2 = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  const double orient = area2 > 0 ? 1 : -1;
  double d = 1e300;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d e = (b - a).normalized();
    d = std::min(d, orient * (e.x() * (p.y() - a.y()) - e.y() * (p.x() - a.x())));
  }
  return d;
}

TEST_P(Headless, FilledQuadSeenBySensorCoversThePolygonItsCornersProjectTo) {
  SensorCamera cam;
  cam.intrinsics = {310, 290, 101.3, 72.6, 200, 150, {}};
  cam.sensor_from_world = Rigid3(rotation_from_heading_pitch_roll(0.3, -0.2, 0.15), Eigen::Vector3d(0.2, -0.1, 6));
  Display d = blank(200, 150);
  d.camera = cam;
  // A 2 m x 1.4 m rectangle, tilted, around the world origin.
  const Eigen::Matrix3d r = rotation_from_heading_pitch_roll(-0.5, 0.4, 0.1).toRotationMatrix();
  std::vector<Eigen::Vector3d> corners;
  for (const auto& c : {Eigen::Vector3d(-1, -0.7, 0), Eigen::Vector3d(1, -0.7, 0), Eigen::Vector3d(1, 0.7, 0),
                        Eigen::Vector3d(-1, 0.7, 0)})
    corners.push_back(r * c);
  d.scene.quads.emplace_back().add(corners[0].cast<float>(), corners[1].cast<float>(), corners[2].cast<float>(),
                                   corners[3].cast<float>(), kRed);

  // The screen polygon by eq 2, and its area and perimeter by the shoelace formula.
  std::vector<Eigen::Vector2d> poly;
  for (const auto& c : corners) poly.push_back(*project(cam.intrinsics, cam.sensor_from_world * c));
  double area2 = 0, perimeter = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % 4];
    area2 += a.x() * b.y() - b.x() * a.y();
    perimeter += (b - a).norm();
  }
  const double area = std::abs(area2) / 2;
  ASSERT_GT(area, 2000);  // a real test: the quad covers a good part of the image

  const cv::Mat img = renderer_->render(d, 200, 150);
  int red = 0;
  for (int v = 0; v < 150; ++v)
    for (int u = 0; u < 200; ++u) {
      const cv::Vec3b px = img.at<cv::Vec3b>(v, u);
      const double inside = inside_distance(poly, {u, v});
      if (inside > 1) {
        EXPECT_TRUE(is(px, 255, 0, 0)) << u << "," << v;
      } else if (inside < -1) {
        EXPECT_TRUE(is(px, 0, 0, 0)) << u << "," << v;
      }
      red += px[0] >= 128;
    }
  EXPECT_NEAR(red, area, perimeter);  // within a pixel along every edge
}

TEST_P(Headless, TexturedTrianglesSampleTheTexelsTheirCoordinatesName) {
  // A 4x4 texture with a distinct color per texel; two triangles at Z = 1 cover the whole
  // 64x64 view of a pinhole whose image spans X, Y in [-0.5, 0.5], texels spanning the
  // whole texture, so output pixel (u, v) shows texel (u / 16, v / 16).
  cv::Mat tex(4, 4, CV_8UC3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) tex.at<cv::Vec3b>(y, x) = cv::Vec3b(40 + 60 * x, 40 + 60 * y, 200 - 10 * (x + 4 * y));
  SensorCamera cam;
  cam.intrinsics = {64, 64, 31.5, 31.5, 64, 64, {}};
  Display d = blank(64, 64);
  d.camera = cam;
  d.images.push_back(tex);
  TexturedTriangles& t = d.scene.textured.emplace_back();
  t.image = 0;
  const Eigen::Vector3f p00(-0.5f, -0.5f, 1), p10(0.5f, -0.5f, 1), p11(0.5f, 0.5f, 1), p01(-0.5f, 0.5f, 1);
  const Eigen::Vector2f t00(-0.5f, -0.5f), t10(3.5f, -0.5f), t11(3.5f, 3.5f), t01(-0.5f, 3.5f);
  t.add(p00, p10, p11, t00, t10, t11);
  t.add(p00, p11, p01, t00, t11, t01);
  const cv::Mat img = renderer_->render(d, 64, 64);
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 64; ++u)
      ASSERT_EQ(img.at<cv::Vec3b>(v, u), tex.at<cv::Vec3b>(v / 16, u / 16)) << u << "," << v;
}

TEST_P(Headless, NearerSurfaceHidesFartherWhateverTheDrawingOrder) {
  SensorCamera cam;
  cam.intrinsics = {50, 50, 24.5, 24.5, 50, 50, {}};
  Display d = blank(50, 50);
  d.camera = cam;
  // Green at Z = 5 first, red at Z = 10 after; both cover the centre.
  d.scene.quads.emplace_back().add({-1, -1, 5}, {1, -1, 5}, {1, 1, 5}, {-1, 1, 5}, kGreen);
  d.scene.quads.emplace_back().add({-5, -5, 10}, {5, -5, 10}, {5, 5, 10}, {-5, 5, 10}, kRed);
  const cv::Mat img = renderer_->render(d, 50, 50);
  EXPECT_TRUE(is(img.at<cv::Vec3b>(24, 24), 0, 255, 0));
  EXPECT_TRUE(is(img.at<cv::Vec3b>(2, 2), 255, 0, 0));
}

TEST_P(Headless, SegmentCrossingBehindTheCameraDrawsOnlyItsVisiblePart) {
  // From (-1, 0, 2) to (1, 0, -2) in the sensor frame: in front of the near plane
  // (Z = 0.5) only up to X = -0.25, i.e. u from tu - su/2 to tu - su/2 (both -0.5 X/Z).
  SensorCamera cam;
  cam.intrinsics = {40, 40, 49.5, 24.5, 100, 50, {}};
  cam.near_plane = 0.5;
  Display d = blank(100, 50);
  d.camera = cam;
  d.scene.lines.add({-1, 0, 2}, {1, 0, -2}, kWhite, 1);
  const cv::Mat img = renderer_->render(d, 100, 50);
  const int u_end = static_cast<int>(std::lround(49.5 + 40 * (-0.25 / 0.5)));  // 29.5 -> the visible end
  int lit = 0;
  for (int v = 0; v < 50; ++v)
    for (int u = 0; u < 100; ++u)
      if (img.at<cv::Vec3b>(v, u)[0] > 0) {
        ++lit;
        EXPECT_LE(u, u_end + 1) << u << "," << v;
        EXPECT_NEAR(v, 24.5, 1) << u << "," << v;
      }
  EXPECT_GT(lit, 0);
}

TEST_P(Headless, OrbitCameraShowsThePointOfInterestAtTheCentre) {
  Display d = blank(64, 48);
  OrbitCamera orbit;
  orbit.point_of_interest = {3, 1, -2};
  orbit.azimuth = 0.8;
  orbit.elevation = 0.5;
  orbit.distance = 5;
  d.camera = orbit;
  d.scene.points.pixel_size = 2;
  d.scene.points.add(orbit.point_of_interest.cast<float>(), kGreen);
  const cv::Mat img = renderer_->render(d, 64, 48);
  // A 2-px square centred on (31.5, 23.5) covers pixels 31..32 x 23..24.
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      const bool want = (u == 31 || u == 32) && (v == 23 || v == 24);
      EXPECT_EQ(img.at<cv::Vec3b>(v, u)[1] > 0, want) << u << "," << v;
    }
}

TEST_P(Headless, DisplayIsLetterboxedIntoAnOutputOfAnotherAspect) {
  Display d = blank(100, 50);
  d.clear_color = {0, 0, 1, 1};
  d.images.push_back(cv::Mat(50, 100, CV_8UC3, cv::Scalar(255, 255, 0)));
  d.overlay.background_image = 0;
  const cv::Mat img = renderer_->render(d, 100, 100);
  EXPECT_TRUE(is(img.at<cv::Vec3b>(10, 50), 0, 0, 255));
  EXPECT_TRUE(is(img.at<cv::Vec3b>(25, 50), 255, 255, 0));
  EXPECT_TRUE(is(img.at<cv::Vec3b>(74, 50), 255, 255, 0));
  EXPECT_TRUE(is(img.at<cv::Vec3b>(75, 50), 0, 0, 255));
}

TEST_P(Headless, BadDisplayThrowsInputErrorAndTheRendererCarriesOn) {
  Display d = blank(10, 10);
  d.scene.textured.emplace_back().image = 2;
  EXPECT_THROW(renderer_->render(d, 10, 10), InputError);
  EXPECT_THROW(renderer_->render(blank(10, 10), 0, 10), InputError);
  Display ok = blank(10, 10);
  ok.clear_color = kGreen;
  const cv::Mat img = renderer_->render(ok, 10, 10);
  EXPECT_TRUE(is(img.at<cv::Vec3b>(5, 5), 0, 255, 0));
}

TEST_P(Headless, PngExportWritesWhatWasRendered) {
  Display d = blank(120, 80);
  d.clear_color = {0.1f, 0.1f, 0.1f, 1};
  d.overlay.lines.add({10, 10}, {110, 70}, kRed, 3);
  d.overlay.lines.add({10, 70}, {110, 10}, kGreen, 1);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("mv_gl_test_" + std::to_string(GetParam()) + ".png")).string();
  const cv::Mat rgb = export_png(*renderer_, d, 120, 80, path);
  cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  cv::cvtColor(back, back, cv::COLOR_BGR2RGB);
  EXPECT_EQ(cv::norm(back, rgb, cv::NORM_INF), 0);
  EXPECT_TRUE(is(rgb.at<cv::Vec3b>(10, 10), 255, 0, 0));
  std::filesystem::remove(path);
  EXPECT_THROW(export_png(*renderer_, d, 120, 80, "/nonexistent-dir/x.png"), InputError);
}

TEST_P(Headless, TwoHeadlessRenderersCoexist) {
  HeadlessRenderer other(1);
  Display a = blank(8, 8), b = blank(8, 8);
  a.clear_color = kRed;
  b.clear_color = kGreen;
  EXPECT_TRUE(is(other.render(b, 8, 8).at<cv::Vec3b>(1, 1), 0, 255, 0));
  EXPECT_TRUE(is(renderer_->render(a, 8, 8).at<cv::Vec3b>(1, 1), 255, 0, 0));
  EXPECT_TRUE(is(other.render(b, 8, 8).at<cv::Vec3b>(1, 1), 0, 255, 0));
}

INSTANTIATE_TEST_SUITE_P(Samples, Headless, ::testing::Values(1, 4),
                         [](const auto& info) { return "msaa" + std::to_string(info.param); });

TEST(FitViewport, KeepsTheAspectAndCentres) {
  EXPECT_EQ(fit_viewport(100, 50, {0, 0, 100, 100}), (Viewport{0, 25, 100, 50}));
  EXPECT_EQ(fit_viewport(50, 100, {10, 0, 100, 100}), (Viewport{35, 0, 50, 100}));
  EXPECT_EQ(fit_viewport(720, 480, {0, 0, 1440, 960}), (Viewport{0, 0, 1440, 960}));
}

TEST(WindowContext, DrawsIntoTheDefaultFramebufferWhenADisplayExists) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no DISPLAY (run under Xvfb for the window test)";
  std::unique_ptr<WindowContext> window;
  try {
    window = std::make_unique<WindowContext>(64, 48, "gl_test", false);
  } catch (const InputError& e) {
    GTEST_SKIP() << e.what();
  }
  const Eigen::Vector2i fb = window->framebuffer_size();
  {
    Renderer renderer;
    Display d = blank(fb.x(), fb.y());
    d.overlay.lines.add({0, 5}, {float(fb.x() - 1), 5}, kGreen, 1);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    renderer.draw(d, {0, 0, fb.x(), fb.y()});
    std::array<unsigned char, 3> px{};
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(3, fb.y() - 1 - 5, 1, 1, GL_RGB, GL_UNSIGNED_BYTE, px.data());  // GL rows count from the bottom
    EXPECT_EQ(px[1], 255);
    EXPECT_EQ(px[0], 0);
    glReadPixels(3, fb.y() - 1 - 7, 1, 1, GL_RGB, GL_UNSIGNED_BYTE, px.data());
    EXPECT_EQ(px[1], 0);
  }
  window->swap_buffers();
}

}  // namespace
}  // namespace mv
