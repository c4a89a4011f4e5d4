#include "apps/viewer/viewer_model.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "apps/viewer/test_frame.h"
#include "geometry/error.h"

namespace mv::viewer {
namespace {

using testing::simulated_scene;
using testing::temp_path;

// Pixel bounding box of the predicted edges of one sensor.
Eigen::AlignedBox2d edge_box(const PredictedEdges& e) {
  Eigen::AlignedBox2d b;
  for (const auto& x : e.edges) b.extend(x.a_pixel), b.extend(x.b_pixel);
  return b;
}

TEST(ViewerModel, OpeningAMatchResultShowsItsVerdict) {
  Scene s = load_scene(simulated_scene());
  ASSERT_FALSE(s.models.empty());
  MatchRecord r;
  r.model = s.models[0].name;
  r.verdict = "ambiguous";
  r.reason = "the error is flat in: tilt";
  s.match = r;
  const std::string path = temp_path("result.yaml");
  save_scene(s, path);
  ViewerModel m;
  ASSERT_TRUE(m.open(path)) << m.error();
  EXPECT_NE(m.status().find("match of " + r.model + ": ambiguous (the error is flat in: tilt)"), std::string::npos)
      << m.status();
}

TEST(ViewerModel, OpeningABadSceneKeepsTheLastGoodOne) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene())) << m.error();
  const Rig before = m.rig();
  EXPECT_FALSE(m.open("/nonexistent/scene.yaml"));
  EXPECT_NE(m.error().find("/nonexistent/scene.yaml"), std::string::npos) << m.error();
  const std::string bad = temp_path("bad.yaml");
  std::ofstream(bad) << "modelview_scene: 1\nsensors: [ {name: color, kind: bogus} ]\n";
  EXPECT_FALSE(m.open(bad));
  EXPECT_NE(m.error().find("bad.yaml"), std::string::npos) << m.error();
  ASSERT_TRUE(m.has_scene());
  EXPECT_EQ(m.path(), simulated_scene());
  EXPECT_EQ(m.rig().platform_from_world().translation, before.platform_from_world().translation);
  EXPECT_NO_THROW(m.build("color-overlay", 100, 100));
}

TEST(ViewerModel, DepthMovesEverySensorThroughTheCoupledNetwork) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  const double z0 = m.pose_depth();
  const auto color = *m.rig().find_kind(SensorKind::color), flir = *m.rig().find_kind(SensorKind::thermal);
  const Eigen::Vector3d flir_from_color = m.rig().sensor_from_sensor(flir, color).translation;
  const double w0 = edge_box(*m.views().edges(SensorKind::color)).sizes().x();
  ASSERT_TRUE(m.set_pose_depth(z0 * 1.25));
  for (std::size_t i = 0; i < m.rig().sensors().size(); ++i)
    EXPECT_NEAR(m.rig().sensor_from_world(i).translation.z(), z0 * 1.25, 1e-9);  // common Tz (eq 4)
  EXPECT_NEAR((m.rig().sensor_from_sensor(flir, color).translation - flir_from_color).norm(), 0, 1e-12);  // eq 5-6
  // The object ~25 % farther looks ~1/1.25 as wide in the color overlay (the model is
  // a few metres deep at 100 m, so within a couple of percent).
  const double w1 = edge_box(*m.views().edges(SensorKind::color)).sizes().x();
  EXPECT_NEAR(w1 / w0, 1 / 1.25, 0.02);
  EXPECT_FALSE(m.set_pose_depth(-3));
  EXPECT_FALSE(m.error().empty());
  EXPECT_NEAR(m.pose_depth(), z0 * 1.25, 1e-12);  // the bad value changed nothing
}

TEST(ViewerModel, OverlaysZoomToTheModelByDefault) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  const Pinhole& k = m.rig().sensor(*m.rig().find_kind(SensorKind::color)).pinhole();
  const Display zoomed = m.build("color-overlay", 400, 300);
  EXPECT_LT(zoomed.width, k.width);
  EXPECT_LT(zoomed.height, k.height);
  // Every predicted edge end lies in the crop, [origin, origin + size).
  const Eigen::AlignedBox2d box = edge_box(*m.views().edges(SensorKind::color));
  const Eigen::Vector2d origin = zoomed.image_origin.cast<double>();
  EXPECT_GE(box.min().x(), origin.x());
  EXPECT_GE(box.min().y(), origin.y());
  EXPECT_LE(box.max().x(), origin.x() + zoomed.width);
  EXPECT_LE(box.max().y(), origin.y() + zoomed.height);
  // The crop is the image's pixels there.
  const cv::Mat& image = m.views().data().images.at(m.rig().sensor(*m.rig().find_kind(SensorKind::color)).name);
  ASSERT_EQ(image.cols, k.width);
  EXPECT_EQ(cv::norm(zoomed.images[0], image(cv::Rect(zoomed.image_origin.x(), zoomed.image_origin.y(), zoomed.width, zoomed.height)),
                     cv::NORM_INF),
            0);
  m.set_zoom_to_model(false);
  const Display whole = m.build("color-overlay", 400, 300);
  EXPECT_EQ(whole.width, k.width);
  EXPECT_EQ(whole.image_origin, Eigen::Vector2i::Zero());
}

TEST(ViewerModel, HeadingPitchRollRoundTripRelativeToTheOpenedPose) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  EXPECT_NEAR(m.pose_heading_pitch_roll().norm(), 0, 1e-9);
  ASSERT_TRUE(m.set_pose_heading_pitch_roll(Eigen::Vector3d(0.3, 0.02, -0.01)));
  EXPECT_NEAR((m.pose_heading_pitch_roll() - Eigen::Vector3d(0.3, 0.02, -0.01)).norm(), 0, 1e-9);
  // A heading turns the model about its own +y: the opened rotation times Ry(0.3).
  const Eigen::Quaterniond expect =
      m.opened_rig().platform_from_world().rotation * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.01, Eigen::Vector3d::UnitX());
  EXPECT_NEAR(m.rig().platform_from_world().rotation.angularDistance(expect), 0, 1e-9);
}

TEST(ViewerModel, XYOffsetMovesOnlyThatSensorsOverlay) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  const auto flir = *m.rig().find_kind(SensorKind::thermal);
  const Eigen::Vector2d c0 = edge_box(*m.views().edges(SensorKind::color)).center();
  const Eigen::Vector2d f0 = edge_box(*m.views().edges(SensorKind::thermal)).center();
  const double su = m.rig().sensor(flir).pinhole().su;
  const double z = m.views().model_depth();
  ASSERT_TRUE(m.set_xy_offset(flir, m.rig().xy_offset(flir) + Eigen::Vector2d(0.2, 0)));
  const Eigen::Vector2d f1 = edge_box(*m.views().edges(SensorKind::thermal)).center();
  // eq 19: a 0.2 m shift in X moves the image by su 0.2 / Z pixels.
  EXPECT_NEAR(f1.x() - f0.x(), su * 0.2 / z, 0.3);
  EXPECT_NEAR(f1.y() - f0.y(), 0, 0.3);
  EXPECT_NEAR((edge_box(*m.views().edges(SensorKind::color)).center() - c0).norm(), 0, 1e-9);
}

TEST(ViewerModel, CalibrationScaleGrowsTheOverlayAboutTheImageCentre) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  const auto color = *m.rig().find_kind(SensorKind::color);
  Pinhole k = m.rig().sensor(color).pinhole();
  const auto before = m.views().edges(SensorKind::color)->edges;
  k.su *= 1.02;
  k.tu += 3;
  ASSERT_TRUE(m.set_intrinsics(color, k));
  const auto& after = m.views().edges(SensorKind::color)->edges;
  const double tu0 = k.tu - 3;
  // Whole edges (visible end to end before and after; visibility bisection moves the
  // ends of partly hidden runs): u' - tu' = 1.02 (u - tu), v unchanged (eq 2).
  int compared = 0;
  for (const auto& a : after)
    for (const auto& b : before)
      if (a.edge == b.edge && a.s0 == 0 && a.s1 == 1 && b.s0 == 0 && b.s1 == 1) {
        EXPECT_NEAR(a.a_pixel.x() - k.tu, 1.02 * (b.a_pixel.x() - tu0), 1e-6);
        EXPECT_NEAR(a.a_pixel.y(), b.a_pixel.y(), 1e-6);
        ++compared;
      }
  EXPECT_GT(compared, 10);
  k.su = -1;
  EXPECT_FALSE(m.set_intrinsics(color, k));
  EXPECT_GT(m.rig().sensor(color).pinhole().su, 0);
}

TEST(ViewerModel, SaveRefusesTheInputAndWritesTheRefinedRig) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  ASSERT_TRUE(m.set_pose_depth(m.pose_depth() + 2.5));
  EXPECT_FALSE(m.save(simulated_scene(), false));
  EXPECT_NE(m.error().find("overwrite"), std::string::npos);
  const std::string out = temp_path("refined.yaml");
  ASSERT_TRUE(m.save(out, false)) << m.error();
  const Scene saved = load_scene(out);  // data paths still resolve from the new folder
  EXPECT_NEAR(saved.platform_from_world.translation.z(), m.pose_depth(), 1e-9);
  EXPECT_NE(m.default_save_path().find("scene.refined.yaml"), std::string::npos);
}

TEST(ViewerModel, PointOfInterestIsReportedInEveryFrame) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  const auto color = *m.rig().find_kind(SensorKind::color);
  const Pinhole k = m.rig().sensor(color).pinhole();
  // A point 80 m along the color camera's optical axis lands on (tu, tv) (eq 2).
  const Eigen::Vector3d p = m.rig().sensor_from_world(color).inverse() * Eigen::Vector3d(0, 0, 80);
  m.set_point_of_interest(p);
  ASSERT_TRUE(m.point());
  EXPECT_NEAR((m.camera().point_of_interest - p).norm(), 0, 1e-12);
  const auto& s = m.point()->sensors.at(color);
  ASSERT_TRUE(s.pixel);
  EXPECT_NEAR(s.pixel->x(), k.tu, 1e-6);
  EXPECT_NEAR(s.pixel->y(), k.tv, 1e-6);
  EXPECT_TRUE(s.on_image);
  EXPECT_EQ(m.point()->sensors.size(), 3u);
}

TEST(ViewerModel, SignaturesChangeOnlyForTheirInputs) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  const auto cam = m.signature(kCameraInput), fus = m.signature(kFusionInput), rng = m.signature(kRangeInput);
  m.set_gamma(0.7);
  EXPECT_EQ(m.signature(kCameraInput), cam);
  EXPECT_NE(m.signature(kFusionInput), fus);
  EXPECT_EQ(m.signature(kRangeInput), rng);
  OrbitCamera c = m.camera();
  c.azimuth += 0.1;
  m.set_camera(c);
  EXPECT_NE(m.signature(kCameraInput), cam);
  EXPECT_FALSE(inputs_of("color") & kCameraInput);
  EXPECT_TRUE(is_3d("range-vs-model"));
  EXPECT_FALSE(is_3d("fusion"));
}

TEST(ViewerModel, BadPaletteFileKeepsThePalette) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  ASSERT_TRUE(m.set_palette("hot"));
  const std::string bad = temp_path("bad.pal");
  std::ofstream(bad) << "0 0 0\nnot a color\n";
  EXPECT_FALSE(m.set_palette(bad));
  EXPECT_NE(m.error().find("line 2"), std::string::npos) << m.error();
  EXPECT_EQ(m.options().range.palette.name, "hot");
}

TEST(ViewerModel, SearchFromAPerturbedStartFollowsEveryStepToTheRefinedRig) {
  ViewerModel m;
  ASSERT_TRUE(m.open(simulated_scene()));
  m.match_options.init = MatchInit::perturb;
  ASSERT_TRUE(m.run_match());
  const auto t0 = std::chrono::steady_clock::now();
  while (m.match().active() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(900)) {
    m.update();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  m.update();
  ASSERT_EQ(m.match().state(), MatchState::done) << m.match().error();
  const auto& trace = m.match().trace();
  ASSERT_GE(trace.size(), 2u);
  EXPECT_EQ(trace.front().phase, "start");
  const auto total = m.term_series("total");
  for (std::size_t i = 1; i < total.size(); ++i)
    if (trace[i].phase == "search") {
      EXPECT_LE(total[i], total[i - 1] + 1e-9) << "step " << i << " after " << trace[i - 1].phase;
    }
  EXPECT_LT(total.back(), total.front());
  const Rig& refined = m.match().result()->rig;
  EXPECT_NEAR((m.rig().platform_from_world().translation - refined.platform_from_world().translation).norm(), 0, 1e-9);
  // The status line gives the result's verdict.
  EXPECT_NE(m.status().find(std::string("verdict: ") + to_string(m.match().result()->confidence.verdict)), std::string::npos)
      << m.status();
  // Scrubbing back to the start shows the start's rig.
  m.show_step(0);
  EXPECT_FALSE(m.follow_latest);
  EXPECT_NEAR((m.rig().platform_from_world().translation - trace[0].platform_from_world.translation).norm(), 0, 1e-9);
}

}  // namespace
}  // namespace mv::viewer
