// The viewer in a real window under a private Xvfb: scripted like a user, then its
// screenshots checked against independently computed numbers.
#include "apps/viewer/viewer_app.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/viewer/test_frame.h"
#include "geometry/error.h"
#include "gl/renderer.h"

namespace mv::viewer {
namespace {

using testing::simulated_scene;
using testing::temp_path;

// Runs `script` in a fresh viewer window on the simulated frame.
struct ViewerRun {
  ViewerModel model;
  std::unique_ptr<ViewerApp> app;
  int status = -1;
  ViewerRun(const std::string& script, const std::string& layout = "", int width = 1800, int height = 1100) {
    if (!model.open(simulated_scene())) throw std::runtime_error(model.error());
    model.match_options.init = MatchInit::perturb;
    ViewerAppOptions o;
    o.width = width;
    o.height = height;
    o.script = parse_script(script);
    o.max_frames = 20000;  // a safety net: the script quits long before
    o.layout_file = layout;
    o.vsync = false;
    app = std::make_unique<ViewerApp>(model, o);
    status = app->run();
  }
};

const PanelInfo* panel(const std::vector<PanelInfo>& ps, const std::string& name) {
  for (const auto& p : ps)
    if (p.name == name) return &p;
  return nullptr;
}

bool reddish(const cv::Vec3b& p) { return p[0] > p[1] + 60 && p[0] > p[2] + 60; }
bool greenish(const cv::Vec3b& p) { return p[1] > p[0] + 60 && p[1] > p[2] + 60; }

// Fraction of the points that have a pixel of colour `is` within `r` pixels.
template <class Pred>
double colour_fraction(const cv::Mat& img, const std::vector<Eigen::Vector2d>& pts, Pred is, int r = 2) {
  int hits = 0, n = 0;
  for (const auto& p : pts) {
    const int x0 = static_cast<int>(std::floor(p.x())), y0 = static_cast<int>(std::floor(p.y()));
    if (x0 < r || y0 < r || x0 >= img.cols - r || y0 >= img.rows - r) continue;
    ++n;
    bool found = false;
    for (int dy = -r; dy <= r && !found; ++dy)
      for (int dx = -r; dx <= r && !found; ++dx) found = is(img.at<cv::Vec3b>(y0 + dy, x0 + dx));
    hits += found;
  }
  return n ? static_cast<double>(hits) / n : 0;
}
double red_fraction(const cv::Mat& img, const std::vector<Eigen::Vector2d>& pts) { return colour_fraction(img, pts, reddish); }
// Red, or green drawn over it: internal edges (green) are drawn after the silhouette.
double edge_fraction(const cv::Mat& img, const std::vector<Eigen::Vector2d>& pts) {
  return colour_fraction(img, pts, [](const cv::Vec3b& p) { return reddish(p) || greenish(p); });
}

// Where eq 8 puts the shown primary model's visible silhouette edges in a colour-overlay
// panel image `img` (zoom off: the whole image, letterboxed), u = su X/Z + tu,
// v = sv Y/Z + tv, sampled along each edge; and the same 25 px up, well off it.
std::pair<std::vector<Eigen::Vector2d>, std::vector<Eigen::Vector2d>> silhouette_pixels(const ViewerModel& model, const cv::Mat& img) {
  const Rig& rig = model.rig();
  const auto ci = *rig.find_kind(SensorKind::color);
  const Pinhole& k = rig.sensor(ci).pinhole();
  const Rigid3 color_from_world = rig.sensor_from_world(ci);
  const Viewport vp = fit_viewport(k.width, k.height, Viewport{0, 0, img.cols, img.rows});
  const double top = img.rows - vp.y - vp.height;
  std::vector<Eigen::Vector2d> on, off;
  for (const PredictedEdge& e : model.views().edges(SensorKind::color)->edges) {
    if (e.kind != EdgeKind::silhouette) continue;
    for (double t = 0.2; t <= 0.8; t += 0.2) {
      const Eigen::Vector3d p = color_from_world * (e.a_in_world + t * (e.b_in_world - e.a_in_world));
      const Eigen::Vector2d uv(k.su * p.x() / p.z() + k.tu, k.sv * p.y() / p.z() + k.tv);
      const Eigen::Vector2d px(vp.x + (uv.x() + 0.5) * vp.width / k.width, top + (uv.y() + 0.5) * vp.height / k.height);
      on.push_back(px);
      off.push_back(px + Eigen::Vector2d(0, -25));  // well off the silhouette
    }
  }
  return {on, off};
}

TEST(ViewerApp, ScriptedSessionRunsTheSearchAndDrawsTheSilhouetteWhereEq8PutsIt) {
  testing::Xvfb x;
  if (!x.ok()) GTEST_SKIP() << "Xvfb is not available";
  const std::string window_png = temp_path("window.png"), panel_png = temp_path("panel.png");
  // zoom off: the overlay shows the whole image, the frame eq 8's pixels are in.
  ViewerRun r("zoom off; az 30; frames 2; run; wait; matched-edges off; frames 3; screenshot " + window_png +
        "; screenshot-panel color-overlay " + panel_png + "; pick model 0.5 0.5; frames 1; quit");
  ASSERT_EQ(r.status, 0) << (r.app->script_log().empty() ? "" : r.app->script_log().back());
  EXPECT_NEAR(r.model.camera().azimuth, 30 * M_PI / 180, 1e-9);
  ASSERT_EQ(r.model.match().state(), MatchState::done) << r.model.match().error();
  EXPECT_GE(r.model.match().trace().size(), 2u);

  // Every panel of Figure 7's layout is shown and has something in it.
  const cv::Mat shot = cv::imread(window_png, cv::IMREAD_COLOR);
  ASSERT_FALSE(shot.empty());
  EXPECT_EQ(shot.cols, 1800);
  EXPECT_EQ(shot.rows, 1100);
  const auto panels = r.app->panels();
  for (const std::string& name : default_visible_panels()) {
    const PanelInfo* p = panel(panels, name);
    ASSERT_TRUE(p) << name;
    if (!r.model.unavailable_reason(name).empty()) {  // lidar-over-color: a simulated frame has no lidar
      EXPECT_FALSE(p->visible) << name;
      continue;
    }
    ASSERT_TRUE(p->visible) << name;
    EXPECT_TRUE(p->error.empty()) << name << ": " << p->error;
    ASSERT_GT(p->width, 100) << name;
    ASSERT_GT(p->height, 100) << name;
    const cv::Rect rect(p->x, p->y, std::min(p->width, shot.cols - p->x), std::min(p->height, shot.rows - p->y));
    cv::Scalar mean, stddev;
    cv::meanStdDev(shot(rect), mean, stddev);
    EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 15.0) << name << " looks empty";
    EXPECT_GE(p->renders, 1u) << name;
  }

  // The overlay after the search: silhouette (red) pixels where eq 8 projects the
  // visible silhouette edges at the refined rig, u = su X/Z + tu, v = sv Y/Z + tv.
  const cv::Mat rgb_bgr = cv::imread(panel_png, cv::IMREAD_COLOR);
  ASSERT_FALSE(rgb_bgr.empty());
  cv::Mat img;
  cv::cvtColor(rgb_bgr, img, cv::COLOR_BGR2RGB);
  const auto [on, off] = silhouette_pixels(r.model, img);
  ASSERT_GT(on.size(), 20u);
  const double f_on = red_fraction(img, on), f_off = red_fraction(img, off);
  const double e_on = edge_fraction(img, on), e_off = edge_fraction(img, off);
  std::printf("silhouette samples near red %.3f, near red or green %.3f; 25 px off: %.3f, %.3f\n", f_on, e_on, f_off, e_off);
  // At the panel's 0.64x scale the vehicle is ~60 px long and the internal edges
  // (green, drawn last) cover parts of the silhouette lines.
  EXPECT_GT(f_on, 0.75) << "silhouette samples with red nearby";
  EXPECT_GT(e_on, 0.95) << "silhouette samples with a drawn edge nearby";
  EXPECT_LT(f_off, 0.5 * f_on) << "red away from the silhouette";
  EXPECT_LT(e_off, 0.5 * e_on) << "edges away from the silhouette";

  // Clicking the centre of the model panel picks a model point near the POI's ray.
  ASSERT_TRUE(r.model.point());
  const Model& model = r.model.views().data().models.front();
  const Rigid3 world_from_model = r.model.views().scene().models.front().world_from_model;
  const Eigen::Vector3d pm = world_from_model.inverse() * r.model.point()->p_in_world;
  EXPECT_TRUE((pm.array() >= model.bbox_min().array() - 0.05).all() && (pm.array() <= model.bbox_max().array() + 0.05).all())
      << pm.transpose();
}

// Recognition from the window: the colour overlay shows the best hypothesis's outline
// where eq 8 puts it, and after `hypothesis K 2` the runner-up's instead.
TEST(ViewerApp, ScriptedRecognitionDrawsTheChosenHypothesisOutline) {
  testing::Xvfb x;
  if (!x.ok()) GTEST_SKIP() << "Xvfb is not available";
  const std::string best_png = temp_path("best.png"), second_png = temp_path("second.png");
  ViewerRun r("zoom off; models builtin:apc,builtin:truck; recognize; wait; frames 3; screenshot-panel color-overlay " + best_png + "; quit");
  ASSERT_EQ(r.status, 0) << (r.app->script_log().empty() ? "" : r.app->script_log().back());
  ASSERT_EQ(r.model.recognition().state(), MatchState::done) << r.model.recognition().error();
  const Recognition& rec = *r.model.recognition().result();
  std::size_t apc = rec.candidates.size();
  for (std::size_t k = 0; k < rec.candidates.size(); ++k)
    if (rec.candidates[k].detection.centre.norm() < 2) apc = k;
  ASSERT_LT(apc, rec.candidates.size());
  ASSERT_EQ(rec.candidates[apc].ranked.size(), 2u);
  EXPECT_EQ(rec.candidates[apc].ranked[0].name, "apc");
  // The second session switches to the runner-up by script.
  ViewerRun r2("zoom off; models builtin:apc,builtin:truck; recognize; wait; hypothesis " + std::to_string(apc) +
               " 2; frames 3; screenshot-panel color-overlay " + second_png + "; quit");
  ASSERT_EQ(r2.status, 0) << (r2.app->script_log().empty() ? "" : r2.app->script_log().back());
  EXPECT_EQ(r2.model.shown_hypotheses().at(apc), 1);

  const auto read_rgb = [](const std::string& path) {
    cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR), rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    return rgb;
  };
  const cv::Mat best = read_rgb(best_png), second = read_rgb(second_png);
  ASSERT_FALSE(best.empty());
  ASSERT_FALSE(second.empty());
  const auto runner_up = silhouette_pixels(r2.model, second).first;  // r2 shows the truck at the APC's candidate
  ASSERT_TRUE(r.model.show_hypothesis(apc, 0));
  const auto apc_outline = silhouette_pixels(r.model, best).first;
  ASSERT_GT(apc_outline.size(), 20u);
  ASSERT_GT(runner_up.size(), 20u);
  const double best_on_apc = red_fraction(best, apc_outline), second_on_truck = red_fraction(second, runner_up);
  const double best_on_truck = red_fraction(best, runner_up);
  std::printf("red near the APC's outline %.3f; near the truck's: %.3f shown, %.3f with the APC shown\n", best_on_apc, second_on_truck,
              best_on_truck);
  EXPECT_GT(best_on_apc, 0.75);
  EXPECT_GT(second_on_truck, 0.75);
  EXPECT_LT(best_on_truck, 0.8 * second_on_truck);  // the truck's outline is not drawn while the APC is shown
}

TEST(ViewerApp, BadSceneInTheWindowShowsTheErrorAndKeepsTheScene) {
  testing::Xvfb x;
  if (!x.ok()) GTEST_SKIP() << "Xvfb is not available";
  ViewerRun r("open /nonexistent/scene.yaml; frames 2; palette /nonexistent.pal; frames 2; quit", "", 1280, 800);
  EXPECT_EQ(r.status, 1);  // the script reports its failed commands
  ASSERT_GE(r.app->script_log().size(), 2u);
  EXPECT_NE(r.app->script_log()[0].find("/nonexistent/scene.yaml"), std::string::npos);
  EXPECT_TRUE(r.model.has_scene());
  EXPECT_EQ(r.model.path(), simulated_scene());
  EXPECT_FALSE(r.model.error().empty());
  const auto panels = r.app->panels();
  EXPECT_TRUE(panel(panels, "color-overlay")->error.empty());
}

TEST(ViewerApp, LayoutPersistsBetweenRuns) {
  testing::Xvfb x;
  if (!x.ok()) GTEST_SKIP() << "Xvfb is not available";
  const std::string layout = temp_path("layout.ini");
  std::filesystem::remove(layout);
  {
    ViewerRun r("hide flir-overlay; show fusion; frames 2; quit", layout, 1280, 800);
    ASSERT_EQ(r.status, 0);
  }
  ASSERT_TRUE(std::filesystem::exists(layout));
  ViewerRun again("frames 2; quit", layout, 1280, 800);
  const auto panels = again.app->panels();
  EXPECT_FALSE(panel(panels, "flir-overlay")->visible);
  EXPECT_TRUE(panel(panels, "fusion")->visible);
  EXPECT_TRUE(panel(panels, "model")->visible);
}

TEST(ViewerApp, NoDisplayIsAnInputErrorNotACrash) {
  const char* old = std::getenv("DISPLAY");
  const std::string saved = old ? old : "";
  ::setenv("DISPLAY", ":12345", 1);  // nothing listens there
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  EXPECT_THROW(ViewerApp(m, ViewerAppOptions{}), InputError);
  if (old) ::setenv("DISPLAY", saved.c_str(), 1);
  else ::unsetenv("DISPLAY");
}

}  // namespace
}  // namespace mv::viewer

namespace mv::viewer {
namespace {

// A scene of recordings alone (a camera and a lidar sweep, no model) opens, draws and
// takes picks without a model to frame or predict.
TEST(ViewerApp, RecordingsWithoutAModelOpenAndDraw) {
  testing::Xvfb x;
  if (!x.ok()) GTEST_SKIP() << "Xvfb is not available";
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("mv_viewer_lidar_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  cv::imwrite((dir / "cam.png").string(), cv::Mat(120, 160, CV_8UC3, cv::Scalar(40, 90, 140)));
  std::string sweep;
  for (int i = 0; i < 200; ++i)
    for (float v : {10.0f, -2.0f + 0.02f * i, -1.0f, 0.5f}) sweep.append(reinterpret_cast<const char*>(&v), 4);
  std::ofstream(dir / "sweep.bin", std::ios::binary) << sweep;
  std::ofstream(dir / "scene.yaml") << "modelview_scene: 2\nrig:\n  mode: full\n  platform_from_world: {translation: [0, 0, 0]}\n"
                                       "sensors:\n  - name: cam\n    kind: color\n"
                                       "    intrinsics: {su: 100, sv: 100, tu: 79.5, tv: 59.5, width: 160, height: 120}\n"
                                       "    sensor_from_platform: {rotation: {quaternion_wxyz: [0.5, -0.5, 0.5, -0.5]}}\n"
                                       "    data: cam.png\n"
                                       "  - name: velo\n    kind: range\n    lidar: {beams: {count: 16, top_deg: 5, bottom_deg: -15}, columns: 512}\n"
                                       "    data: sweep.bin\n";
  ViewerRun r("open " + (dir / "scene.yaml").string() + "; show lidar-over-color; frames 3; pick model 0.5 0.5; frames 2; quit",
              "", 1280, 800);
  EXPECT_TRUE(r.model.has_scene());
  EXPECT_EQ(r.model.path(), (dir / "scene.yaml").string()) << r.model.error();
  const auto panels = r.app->panels();
  const PanelInfo* lidar = panel(panels, "lidar-over-color");
  ASSERT_TRUE(lidar);
  EXPECT_TRUE(lidar->error.empty()) << lidar->error;
  EXPECT_GE(lidar->renders, 1u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mv::viewer
