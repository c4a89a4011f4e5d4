// The displays as they come out of the GPU (headless EGL): pixels checked against the
// paper's equations computed independently.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "geometry/error.h"
#include "geometry/range_projection.h"
#include "gl/renderer.h"
#include "sim/frame_directory.h"
#include "sim/simulate.h"
#include "view/scene_views.h"
#include "io/kitti_scene.h"
#include "io/ms2_scene.h"
#include "geometry/file_io.h"
#include "view/displays.h"
#include <opencv2/imgproc.hpp>

namespace mv {
namespace {
namespace fs = std::filesystem;

// A simulated Fort Carson frame (apc, 100 m) on disk, loaded as a scene.
struct Frame {
  fs::path dir = fs::temp_directory_path() / ("mv_rendered_views_" + std::to_string(::getpid()));
  std::unique_ptr<SceneViews> views;
  Frame() {
    SimOptions o;
    o.range_m = 60;  // close enough that the model spans many pixels
    write_frame_directory(simulate_frame(o), dir.string());
    views = std::make_unique<SceneViews>(load_scene((dir / "scene.yaml").string()));
  }
  ~Frame() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

std::unique_ptr<HeadlessRenderer> renderer_or_skip(int samples) {
  try {
    return std::make_unique<HeadlessRenderer>(samples);
  } catch (const InputError& e) {
    return nullptr;
  }
}

TEST(RenderedViews, OverlayDrawsModelVerticesWhereEquation8PutsThem) {
  auto renderer = renderer_or_skip(1);
  if (!renderer) GTEST_SKIP() << "no EGL display";
  Frame f;
  const SceneViews& v = *f.views;
  Display d = v.build("color-overlay");
  d.images[0] = cv::Mat::zeros(d.images[0].size(), CV_8UC3);  // lines alone on black
  // Silhouette (red) lines only: internal (green) ones share vertices and would paint over them.
  Lines2D red;
  for (std::size_t i = 0; i < d.overlay.lines.size(); ++i)
    if (d.overlay.lines.colors[i] == Rgba{1, 0, 0, 1})
      red.add(d.overlay.lines.endpoints[2 * i], d.overlay.lines.endpoints[2 * i + 1], Rgba{1, 0, 0, 1}, d.overlay.lines.widths[i]);
  d.overlay.lines = red;
  const cv::Mat out = renderer->render(d, d.width, d.height);
  const Rig& rig = v.rig();
  const std::size_t c = *rig.find_kind(SensorKind::color);
  const Model& model = v.data().models.front();
  const Rigid3 world_from_model = v.scene().models.front().world_from_model;
  int checked = 0;
  for (const PredictedEdge& e : v.edges(SensorKind::color)->edges) {
    if (e.kind != EdgeKind::silhouette || e.s0 != 0.0) continue;  // runs that start at the edge's vertex v0
    // Eq 8, p = O_C M_{W,C} P_W, from the model vertex itself.
    const Eigen::Vector3d p_model = model.vertices[model.edges[e.edge].v0];
    const auto p = project(rig.sensor(c).pinhole(), rig.sensor_from_world(c) * (world_from_model * p_model));
    ASSERT_TRUE(p);
    const int u = static_cast<int>(std::lround(p->x())), vv = static_cast<int>(std::lround(p->y()));
    if (u < 2 || vv < 2 || u >= out.cols - 2 || vv >= out.rows - 2) continue;
    // The pixel holding the projected vertex (within 0.5 px of it) is red.
    const cv::Vec3b px = out.at<cv::Vec3b>(vv, u);
    EXPECT_GT(px[0], 120) << "vertex at (" << p->x() << ", " << p->y() << ")";
    EXPECT_LT(px[1], 100);
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

TEST(RenderedViews, RangeRectangleCoversTheAreaItsCornersProjectTo) {
  auto renderer = renderer_or_skip(1);
  if (!renderer) GTEST_SKIP() << "no EGL display";
  const Pinhole k{440, 400, 59.5, 11.5, 120, 24, {}};  // the LADAR of Table 1
  RangeImage r = RangeImage::no_returns(k.width, k.height);
  r.range_m[10 * k.width + 70] = 20.0f;
  OrbitCamera cam;
  cam.point_of_interest = back_project_range(k, 70, 10, 20.0);
  cam.azimuth = 0.4;  // seen obliquely, so the rectangle projects to a general quadrilateral
  cam.elevation = 0.3;
  cam.distance = 0.25;
  RangeDisplayOptions o;
  o.color_data_by_depth = false;
  o.show_model = false;
  const Display d = model_and_range("one", r, k, Rigid3(), nullptr, Rigid3(), nullptr, o, cam, 400, 300);
  const cv::Mat out = renderer->render(d, 400, 300);
  int lit = 0;
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) lit += out.at<cv::Vec3b>(y, x)[2] > 128;  // blue data
  // The four eq 16 corners through the orbit camera's pinhole: shoelace area and perimeter.
  const Pinhole view = cam.pinhole(400, 300);
  const auto corners = range_pixel_corners(k, 70, 10, 20.0);
  std::array<Eigen::Vector2d, 4> q;
  for (int i = 0; i < 4; ++i) q[i] = *project(view, cam.camera_from_world() * corners[i]);
  double area = 0, perimeter = 0;
  for (int i = 0; i < 4; ++i) {
    const auto& a = q[i];
    const auto& b = q[(i + 1) % 4];
    area += a.x() * b.y() - b.x() * a.y();
    perimeter += (b - a).norm();
  }
  area = std::abs(area) / 2;
  ASSERT_GT(area, 2000);  // big enough to mean something
  EXPECT_NEAR(lit, area, 0.5 * perimeter + 4);
}

TEST(RenderedViews, EveryDisplayOfASimulatedFrameDrawsSomething) {
  auto renderer = renderer_or_skip(4);
  if (!renderer) GTEST_SKIP() << "no EGL display";
  Frame f;
  ViewOptions o;
  o.width = 320;
  o.height = 200;
  for (const DisplayInfo& info : SceneViews::catalog()) {
    const std::string& name = info.name;
    if (info.needs.find("lidar") != std::string::npos) {  // a simulated frame has none: the KITTI test below
      EXPECT_EQ(f.views->unavailable_reason(name), "needs a lidar's points");
      continue;
    }
    ASSERT_EQ(f.views->unavailable_reason(name), "") << name;
    const Display d = f.views->build(name, o);
    const cv::Mat out = renderer->render(d, d.scene.empty() ? d.width : o.width, d.scene.empty() ? d.height : o.height);
    cv::Mat gray;
    cv::Scalar mean, stddev;
    cv::meanStdDev(out, mean, stddev);
    EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 3.0) << name << " looks empty";
  }
}

// The lidar displays on a real frame: the nearest point on the image is drawn in the
// palette's colour for its range, at the pixel the devkit's chain gives it.
TEST(RenderedViews, LidarDisplaysOfAKittiFrame) {
  const fs::path kitti = fs::path(MODELVIEW_SHARED_DIR) / "data/kitti-object-vis";
  if (!fs::exists(kitti)) GTEST_SKIP() << "shared data absent";
  const fs::path out = fs::temp_directory_path() / ("mv_lidar_views_" + std::to_string(::getpid()));
  const Scene scene = import_kitti_frame(kitti.string(), "000001", (out / "scene.yaml").string());
  const SceneViews views(load_scene((out / "scene.yaml").string()));
  ViewOptions o;
  o.range_window_set = true;
  o.range.sensor_min_m = 0;
  o.range.sensor_max_m = 80;
  const Display over = views.build("lidar-over-color", o);
  ASSERT_EQ(over.images.size(), 1u);
  const cv::Mat& picture = over.images[0];
  const KittiFrameFiles files = kitti_frame_files(kitti.string(), "000001");
  const KittiCalib calib = parse_kitti_calib(read_file(files.calib), files.calib);
  const PointCloud& sweep = views.data().clouds.at("velo");
  double nearest = 1e9;
  Eigen::Vector2d at;
  for (const Eigen::Vector3f& p : sweep.points) {
    const auto pixel = calib.project_velo(2, p.cast<double>());
    if (!pixel || pixel->x() < 2 || pixel->y() < 2 || pixel->x() > picture.cols - 3 || pixel->y() > picture.rows - 3) continue;
    if (p.norm() < nearest) nearest = p.norm(), at = *pixel;
  }
  ASSERT_LT(nearest, 80);
  const cv::Vec3b expected = to_rgb8(o.range.palette.at(nearest / 80));
  const cv::Vec3b got = picture.at<cv::Vec3b>(static_cast<int>(std::lround(at.y())), static_cast<int>(std::lround(at.x())));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expected[c], 1) << "channel " << c;
  // The spherical image: 64 beams, 2048 columns, each beam 2 pixels tall (0.43 deg
  // apart, 0.18 deg a column); most cells of a sweep hold a return.
  const Display sphere = views.build("lidar-image", o);
  EXPECT_EQ(sphere.images[0].cols, 2048);
  EXPECT_EQ(sphere.images[0].rows, 64 * 2);
  cv::Mat grey;
  cv::cvtColor(sphere.images[0], grey, cv::COLOR_RGB2GRAY);
  EXPECT_GT(cv::countNonZero(grey), 0.6 * grey.total());
  // Recordings alone (no model): the images and lidar displays, nothing that needs one.
  Scene bare = load_scene((out / "scene.yaml").string());
  bare.models.clear();
  bare.truth.reset();
  const SceneViews recordings(bare);
  EXPECT_EQ(recordings.unavailable_reason("model"), "needs a model in the scene");
  EXPECT_EQ(recordings.unavailable_reason("color-overlay"), "needs a model in the scene");
  EXPECT_EQ(recordings.unavailable_reason("lidar-over-color"), "");
  EXPECT_EQ(recordings.build("lidar-over-color", o).images[0].cols, picture.cols);
  // In 3-D: every point of the sweep (range colours), the two labelled boxes' faces
  // (12 triangles each); painted with camera 2, only the points it sees, each with the
  // colour of the pixel it projects to.
  const Display cloud_3d = views.build("lidar-3d", o);
  EXPECT_EQ(cloud_3d.scene.points.size(), sweep.size());
  EXPECT_EQ(cloud_3d.scene.triangles.size(), 24u);
  const Display painted = views.build("lidar-color", o);
  std::size_t seen = 0;
  for (const Eigen::Vector3f& p : sweep.points) {
    const auto pixel = calib.project_velo(2, p.cast<double>());
    if (pixel && pixel->x() >= -0.5 && pixel->y() >= -0.5 && pixel->x() < picture.cols - 0.5 && pixel->y() < picture.rows - 0.5) ++seen;
  }
  EXPECT_NEAR(static_cast<double>(painted.scene.points.size()), static_cast<double>(seen), 0.001 * seen);
  EXPECT_GT(seen, 10000u);
  // The sweep as unordered points: the dots over the image do not depend on the
  // model (the same picture), and the spherical image is the full sphere at their
  // resolution (0.5 deg: 720 columns, 361 rows, each as tall as a column is wide).
  Scene unordered = load_scene((out / "scene.yaml").string());
  UnorderedPoints points;
  points.resolution_rad = 0.5 * M_PI / 180;
  unordered.sensors[1].sensor.model = points;
  const SceneViews as_points(unordered);
  const cv::Mat same = as_points.build("lidar-over-color", o).images[0];
  EXPECT_EQ(cv::norm(same, picture, cv::NORM_INF), 0);
  const cv::Mat sphere_u = as_points.build("lidar-image", o).images[0];
  EXPECT_EQ(sphere_u.cols, 720);
  EXPECT_EQ(sphere_u.rows, 361);
  fs::remove_all(out);
}


// MS2's colour and 16-bit thermal, no model and no range: HSV fusion maps each colour
// pixel through eq 19 at kFusionDepthWithoutDataM and normalises F over the thermal's
// 1st-99th percentile; the value channel is eq 20 worked out here by hand.
TEST(RenderedViews, FusionOfAnMs2FrameWithoutAModel) {
  const fs::path ms2 = fs::path(MODELVIEW_SHARED_DIR) / "data/ms2-rgb-thermal";
  if (!fs::exists(ms2)) GTEST_SKIP() << "shared data absent";
  const fs::path out = fs::temp_directory_path() / ("mv_ms2_views_" + std::to_string(::getpid()));
  fs::create_directories(out);
  import_ms2_frame({ms2.string(), "000011", "left", (ms2 / "calib_ms2_one_sequence.txt").string()},
                   (out / "scene.yaml").string());
  const SceneViews views(load_scene((out / "scene.yaml").string()));
  EXPECT_EQ(views.unavailable_reason("fusion-value"), "");
  EXPECT_EQ(views.unavailable_reason("color-overlay"), "needs a model in the scene");
  EXPECT_EQ(views.fusion_depth(), kFusionDepthWithoutDataM);
  const cv::Mat fused = views.build("fusion-value").images.at(0);
  const cv::Mat& rgb = views.data().images.at("color");
  const cv::Mat& thr = views.data().images.at("thermal");
  ASSERT_EQ(fused.size(), rgb.size());
  // The window: the 1st and 99th percentile of the counts, sorted here.
  std::vector<std::uint16_t> counts(thr.begin<std::uint16_t>(), thr.end<std::uint16_t>());
  std::sort(counts.begin(), counts.end());
  const double lo = counts[static_cast<std::size_t>(0.01 * (counts.size() - 1))];
  const double hi = counts[static_cast<std::size_t>(0.99 * (counts.size() - 1))];
  const Rig& rig = views.rig();
  const Pinhole &ck = rig.sensor(0).pinhole(), &fk = rig.sensor(1).pinhole();
  const Rigid3 thermal_from_color = rig.sensor_from_world(1) * rig.sensor_from_world(0).inverse();
  int checked = 0;
  for (int v = 10; v < rgb.rows; v += 37)
    for (int u = 10; u < rgb.cols; u += 53) {
      // Eq 17-19 by hand: the pixel's point at depth D, into the thermal camera.
      const Eigen::Vector3d p_color(20 * (u - ck.tu) / ck.su, 20 * (v - ck.tv) / ck.sv, 20);
      const Eigen::Vector3d p = thermal_from_color * p_color;
      const int ut = static_cast<int>(std::lround(fk.su * p.x() / p.z() + fk.tu));
      const int vt = static_cast<int>(std::lround(fk.sv * p.y() / p.z() + fk.tv));
      if (ut < 0 || vt < 0 || ut >= thr.cols || vt >= thr.rows) continue;
      // The 8-bit F the window gives, then min-max over the image (eq 20's F[0,255]).
      const double f8 = std::clamp(std::round(255 * (thr.at<std::uint16_t>(vt, ut) - lo) / (hi - lo)), 0.0, 255.0);
      const cv::Vec3b c = rgb.at<cv::Vec3b>(v, u);
      const double value = std::max({c[0], c[1], c[2]});
      if (value < 8) continue;  // near black: no hue to keep
      const cv::Vec3b o = fused.at<cv::Vec3b>(v, u);
      EXPECT_NEAR(std::max({o[0], o[1], o[2]}), 0.4 * f8 + 0.6 * value, 2.0) << u << "," << v;
      ++checked;
    }
  EXPECT_GT(checked, 150);
  fs::remove_all(out);
}

}  // namespace
}  // namespace mv
