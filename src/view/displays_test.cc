#include "view/displays.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "geometry/error.h"
#include "geometry/fort_carson.h"
#include "geometry/range_projection.h"
#include "model/import.h"

namespace mv {
namespace {

// A 2 m cube centred on the model origin, one surface.
Model cube() {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 8; ++i) p.emplace_back(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  const std::vector<std::array<int, 3>> t = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                                             {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return build_brep("cube", p, t, std::vector<int>(t.size(), 0), {Surface{"hull", {}}});
}

// The color camera 20 m in front of the cube's +z face, looking at it along -z
// (sensor +Z = world -z, sensor +Y = world -y, so +X = world +x).
Rigid3 color_from_world() {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return Rigid3(r, Eigen::Vector3d(0, 0, 20));
}

TEST(Displays, ModelOverImageColorsEdgesByKindAndSensor) {
  PredictedEdges edges;
  PredictedEdge e;
  e.a_in_world = e.b_in_world = Eigen::Vector3d::Zero();
  e.outward_normal_pixel = Eigen::Vector2d::UnitX();
  e.a_pixel = {10, 20};
  e.b_pixel = {30, 40};
  e.kind = EdgeKind::silhouette;
  edges.edges.push_back(e);
  e.kind = EdgeKind::internal;
  edges.edges.push_back(e);
  const cv::Mat img(48, 64, CV_8UC3, cv::Scalar(1, 2, 3));
  const Display color = model_over_image("c", img, edges, SensorKind::color);
  ASSERT_EQ(color.overlay.lines.size(), 2u);
  EXPECT_EQ(color.overlay.lines.colors[0], (Rgba{1, 0, 0, 1}));
  EXPECT_EQ(color.overlay.lines.colors[1], (Rgba{0, 1, 0, 1}));
  EXPECT_EQ(color.overlay.lines.endpoints[1], Eigen::Vector2f(30, 40));
  EXPECT_EQ(color.width, 64);
  const Display flir = model_over_image("f", img, edges, SensorKind::thermal);
  EXPECT_EQ(flir.overlay.lines.colors[0], (Rgba{0, 0, 0, 1}));
  EXPECT_EQ(flir.overlay.lines.colors[1], (Rgba{0, 0, 0, 1}));
  EXPECT_NO_THROW(validate(color));
}

TEST(Displays, ImageOverModelPutsEachPixelOnTheFaceItSees) {
  const Model m = cube();
  const Pinhole k = fort_carson::color();
  cv::Mat img(k.height, k.width, CV_8UC3);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) img.at<cv::Vec3b>(v, u) = cv::Vec3b(u % 256, v % 256, 77);
  DisplayStats st;
  const Display d = image_over_model("iom", m, Rigid3(), k, color_from_world(), img,
                                     orbit_camera_for(m, Rigid3(), color_from_world()), 320, 240, &st);
  ASSERT_EQ(d.scene.quads.size(), 1u);
  const Quads& q = d.scene.quads[0];
  // The +z face (2 x 2 m at 19 m) spans 978 * 2 / 19 = 102.9 px by 947 * 2 / 19 = 99.7 px.
  const double expected = (978.0 * 2 / 19) * (947.0 * 2 / 19);
  EXPECT_NEAR(static_cast<double>(q.size()), expected, 2 * (102.9 + 99.7) + 4);
  EXPECT_EQ(st.drawn, q.size());
  EXPECT_EQ(st.degenerate_faces, 0u);
  // Every texel lies on the face (z = 1, lifted 5 mm) and its corners project back onto
  // the pixel corners (eq 12 then eq 2), and carries that pixel's color.
  for (std::size_t i = 0; i < q.size(); i += 97) {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d p = q.corners[4 * i + c].cast<double>();
      EXPECT_NEAR(p.z(), 1.005, 1e-5);
      centre += *project(k, color_from_world() * p) / 4;
    }
    const int u = static_cast<int>(std::lround(centre.x())), v = static_cast<int>(std::lround(centre.y()));
    EXPECT_NEAR(q.colors[i].r * 255, u % 256, 1e-3);
    EXPECT_NEAR(q.colors[i].g * 255, v % 256, 1e-3);
    const Eigen::Vector2d c0 = *project(k, color_from_world() * q.corners[4 * i].cast<double>());
    // Exact up to the 5 mm lift: at most (offset from the optical axis) x 0.005 / 19 px, < 0.03 px here.
    EXPECT_NEAR(c0.x(), u - 0.5, 0.03);
    EXPECT_NEAR(c0.y(), v - 0.5, 0.03);
  }
}

TEST(Displays, ModelAndRangeDeclutterAndCountsSkippedPixels) {
  const Pinhole k = fort_carson::ladar();
  RangeImage r = RangeImage::no_returns(k.width, k.height);
  for (int u = 0; u < 10; ++u) r.range_m[u] = 50.0f;        // inside the window
  for (int u = 10; u < 15; ++u) r.range_m[u] = 300.0f;      // outside it
  RangeDisplayOptions o;
  o.sensor_min_m = 40;
  o.sensor_max_m = 60;
  o.show_model = false;
  o.matched_pixels = {3};
  DisplayStats st;
  const Display d = model_and_range("r", r, k, Rigid3(), nullptr, Rigid3(), nullptr, o, OrbitCamera{}, 64, 64, &st);
  ASSERT_EQ(d.scene.quads.size(), 1u);
  EXPECT_EQ(d.scene.quads[0].size(), 10u);
  EXPECT_EQ(st.outside_depth, 5u);
  EXPECT_EQ(st.no_return, static_cast<std::size_t>(k.width * k.height - 15));
  EXPECT_EQ(d.scene.quads[0].colors[3], (Rgba{0, 1, 1, 1}));  // matched data pixel: cyan
  // Corners are eq 16's D(u +- 1/2, v +- 1/2, D) (range frame = world here).
  const auto c = range_pixel_corners(k, 2, 0, 50.0);
  EXPECT_LT((d.scene.quads[0].corners[8].cast<double>() - c[0]).norm(), 1e-4);
}

TEST(Displays, PaletteInterpolatesAndLoadsFromFile) {
  const Palette gray = builtin_palette("gray");
  EXPECT_EQ(gray.at(0), gray.entries.front());
  EXPECT_EQ(gray.at(1), gray.entries.back());
  EXPECT_NEAR(gray.at(0.5).r, 0.55f, 1e-6);
  EXPECT_THROW(builtin_palette("rainbow"), InputError);

  const auto dir = std::filesystem::temp_directory_path() / ("mv_palette_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "good.txt").string(), bad = (dir / "bad.txt").string();
  std::ofstream(good) << "# near to far\n255 0 0\n\n0 0 255  # blue\n";
  std::ofstream(bad) << "255 0 0\n0 0 nope\n";
  const Palette p = load_palette(good);
  ASSERT_EQ(p.entries.size(), 2u);
  EXPECT_EQ(p.at(0.5), (Rgba{0.5f, 0, 0.5f, 1}));
  try {
    load_palette(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), bad);
    EXPECT_EQ(e.key(), "line 2");
  }
  EXPECT_THROW(load_palette((dir / "missing.txt").string()), InputError);
  std::filesystem::remove_all(dir);
}

TEST(Displays, RangePictureMapsDepthThroughThePalette) {
  RangeImage r = RangeImage::no_returns(3, 1);
  r.range_m = {10.0f, 20.0f, std::nanf("")};
  const cv::Mat pic = range_picture(r, builtin_palette("gray"), 10, 20);
  EXPECT_EQ(pic.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(pic.at<cv::Vec3b>(0, 1), cv::Vec3b(26, 26, 26));
  EXPECT_EQ(pic.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 0));
}

}  // namespace
}  // namespace mv

namespace mv {
namespace {

// A sliver face (three collinear vertices) cannot carry a texture (§6.1.2): skipped and
// counted; a model behind the sensor draws no texels and counts its vertices.
TEST(Displays, ImageOverModelSkipsDegenerateFacesAndPointsBehindTheSensor) {
  Model m = cube();
  // Make face 0 degenerate: its outer loop collapses onto a line.
  const int f = 0;
  m.faces[f].boundary_vertices = {m.faces[f].boundary_vertices[0], m.faces[f].boundary_vertices[0], m.faces[f].boundary_vertices[0]};
  const Pinhole k = fort_carson::color();
  const cv::Mat img(k.height, k.width, CV_8UC3, cv::Scalar(9, 9, 9));
  DisplayStats st;
  // Look at the cube so that face 0 is visible: try each of the six axis views.
  std::size_t degenerate_seen = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) {
      Eigen::Vector3d eye = Eigen::Vector3d::Zero();
      eye[axis] = 20 * sign;
      const Eigen::Vector3d fwd = -eye.normalized();
      const Eigen::Vector3d up = axis == 1 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
      Eigen::Matrix3d r;
      r.row(2) = fwd;
      r.row(0) = fwd.cross(-up).normalized();  // sensor +X right
      r.row(1) = r.row(2).cross(r.row(0));     // sensor +Y down
      const Rigid3 sensor_from_world(r, -(r * eye));
      image_over_model("iom", m, Rigid3(), k, sensor_from_world, img, OrbitCamera{}, 64, 64, &st);
      degenerate_seen += st.degenerate_faces;
    }
  EXPECT_EQ(degenerate_seen, 1u);  // face 0 faces exactly one of the six views

  const Rigid3 behind = Rigid3::from_translation({0, 0, -30});
  const Display d = image_over_model("iom", m, Rigid3(), k, behind, img, OrbitCamera{}, 64, 64, &st);
  EXPECT_EQ(st.behind_sensor, m.vertices.size());
  EXPECT_EQ(st.drawn, 0u);
  EXPECT_NO_THROW(validate(d));
}

}  // namespace
}  // namespace mv
