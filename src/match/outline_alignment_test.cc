// match/outline_alignment_test.cc
#include "match/outline_alignment.h"

#include <gtest/gtest.h>

#include <numbers>

#include "geometry/error.h"
#include "io/kitti_scene.h"
#include "match/lidar_fit.h"
#include "match/match_error.h"
#include "sim/kitti_frame.h"

namespace mv {
namespace {

constexpr double kPi = std::numbers::pi;

// Three built-in vehicles 12-28 m ahead of a simulated KITTI rig (camera noise and
// antialiasing as simulated; a coarser lidar than the default, for speed).
const KittiSimFrame& three_vehicle_frame() {
  static const KittiSimFrame frame = [] {
    KittiSimOptions o;
    o.sim.seed = 11;
    o.sim.time_hours = 10;
    o.lidar.azimuth_step_deg = 0.18;
    o.lidar.footprint_rays = 1;
    o.sim.vehicles.clear();
    for (const char* b : {"apc", "truck", "tank"}) {
      SimVehicle v;
      v.builtin = b;
      o.sim.vehicles.push_back(v);
    }
    o.placements = {{12, 3, 0.6, ""}, {20, -5, 2.2, ""}, {28, 4, -1.0, ""}};
    return simulate_kitti_frame(o, load_vehicle_models(o.sim));
  }();
  return frame;
}

Rigid3 true_camera_from_lidar(const KittiSimFrame& f) { return f.world.rig.sensor_from_world(f.cam2) * world_from_velo(); }

// Each vehicle fitted to the lidar alone from 0.5 m and 8 degrees off its truth, in the
// lidar frame.
std::vector<PosedVehicle> fitted_vehicles(const KittiSimFrame& f) {
  std::vector<Eigen::Vector3f> cloud;
  for (const Eigen::Vector3f& p : f.cloud.points) cloud.push_back((world_from_velo() * p.cast<double>()).cast<float>());
  LidarFitOptions lo;
  lo.rival_headings = {};
  std::vector<PosedVehicle> out;
  for (std::size_t i = 0; i < f.vehicles.size(); ++i) {
    const Rigid3& t = f.vehicles[i].world_from_model;
    const Rigid3 start(t.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(8 * kPi / 180, Eigen::Vector3d::UnitY())),
                       t.translation + Eigen::Vector3d(0.4, 0, -0.3));
    const LidarFitResult fit = fit_model_to_lidar(f.models[i], start, cloud, Eigen::Vector3d::Zero(), lo);
    EXPECT_LT(ground_pose_error(fit.world_from_model, t).centre_m, 0.1) << "vehicle " << i;
    out.push_back({&f.models[i], world_from_velo().inverse() * fit.world_from_model});
  }
  return out;
}

TEST(OutlineAlignment, TheErrorIsLeastAtTheTrueExtrinsic) {
  const KittiSimFrame& f = three_vehicle_frame();
  std::vector<PosedVehicle> exact;
  for (std::size_t i = 0; i < f.vehicles.size(); ++i)
    exact.push_back({&f.models[i], world_from_velo().inverse() * f.vehicles[i].world_from_model});
  const Rigid3 truth = true_camera_from_lidar(f);
  const Pinhole& camera = f.world.rig.sensor(f.cam2).pinhole();
  const OutlineAlignmentOptions o;
  const std::vector<OutlineSample> samples = outline_samples(exact, camera, truth, o);
  ASSERT_GT(samples.size(), 500u);
  OpticalTermOptions go;
  go.blur_px = 1;
  const GradientImage g = make_gradient_image(f.image.rgb, go);
  const double at_truth = outline_error(samples, g, camera, truth);
  EXPECT_LT(at_truth, 0.8);
  for (int axis = 0; axis < 3; ++axis)
    for (double deg : {-0.3, 0.3}) {
      const Rigid3 off = perturbed_extrinsic(truth, Eigen::Vector3d::Unit(axis), deg, Eigen::Vector3d::UnitX(), 0);
      EXPECT_GT(outline_error(samples, g, camera, off), at_truth + 0.01) << "axis " << axis << ", " << deg << " deg";
    }
}

TEST(OutlineAlignment, RecoversTheCameraRotationFromTheFittedVehicles) {
  const KittiSimFrame& f = three_vehicle_frame();
  const std::vector<PosedVehicle> fitted = fitted_vehicles(f);
  const Rigid3 truth = true_camera_from_lidar(f);
  const Pinhole& camera = f.world.rig.sensor(f.cam2).pinhole();
  for (const auto& [axis, deg] : {std::pair{Eigen::Vector3d(1, 1, 1), 1.0}, std::pair{Eigen::Vector3d(-1, 0.3, 0.2), 0.7}}) {
    // The rotation perturbed about the camera's centre (the translation then follows,
    // as the search's own rotation does).
    const Eigen::Quaterniond q(Eigen::AngleAxisd(deg * kPi / 180, axis.normalized()));
    const Rigid3 start((q * truth.rotation).normalized(), q * truth.translation);
    const OutlineAlignmentResult r = align_by_outlines(fitted, f.image.rgb, camera, start, OutlineAlignmentOptions{});
    const ExtrinsicError e = extrinsic_error(r.camera_from_lidar, truth);
    EXPECT_LT(e.rotation_deg, 0.1) << deg << " deg off";
    // The camera's centre (in the lidar frame) held where the start put it.
    EXPECT_LT((r.camera_from_lidar.inverse().translation - truth.inverse().translation).norm(), 1e-9);
    EXPECT_LT(r.error, r.start_error - 0.05);
  }
}

TEST(OutlineAlignment, BadInputIsAnInputError) {
  const KittiSimFrame& f = three_vehicle_frame();
  const std::vector<PosedVehicle> fitted = {{&f.models[0], world_from_velo().inverse() * f.vehicles[0].world_from_model}};
  const Rigid3 truth = true_camera_from_lidar(f);
  const Pinhole& camera = f.world.rig.sensor(f.cam2).pinhole();
  const OutlineAlignmentOptions o;
  EXPECT_THROW(align_by_outlines(fitted, cv::Mat(), camera, truth, o), InputError);
  EXPECT_THROW(align_by_outlines(fitted, cv::Mat(10, 10, CV_8UC3), camera, truth, o), InputError);
  // Turned 180 degrees, the camera sees none of the vehicles.
  const Rigid3 away(Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitY())) * truth.rotation, truth.translation);
  try {
    align_by_outlines(fitted, f.image.rgb, camera, away, o, "frame.yaml");
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outline samples"), std::string::npos) << e.what();
  }
  OutlineAlignmentOptions bad;
  bad.blur_px = {};
  EXPECT_THROW(bad.validate(), InputError);
  bad = {};
  bad.free = {false, false, false, false, false, false};
  EXPECT_THROW(bad.validate(), InputError);
}

}  // namespace
}  // namespace mv
