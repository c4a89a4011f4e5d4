// match/lidar_detect_test.cc
#include "match/lidar_detect.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/error.h"
#include "io/kitti_scene.h"
#include "match/lidar_fit.h"
#include "sim/kitti_frame.h"
#include "testing/sim_kitti_cloud.h"

namespace mv {
namespace {

constexpr double kPi = std::numbers::pi;

using Frame = SimulatedKittiCloud;

Frame simulate(const std::vector<std::pair<const char*, KittiPlacement>>& vehicles, std::uint64_t seed) {
  return simulate_kitti_cloud(vehicles, seed);
}

// The heading of a pose's nose about +y, as lidar_detect.h measures it.
double heading_of(const Rigid3& world_from_model) {
  const Eigen::Vector3d nose = world_from_model.rotation * Eigen::Vector3d::UnitX();
  return std::atan2(-nose.z(), nose.x());
}

double angle_apart(double a, double b) { return std::abs(std::remainder(a - b, 2 * kPi)); }

// Three vehicles among the simulator's trees and rocks (within the default 60 m): each
// found within 1.5 m of its true centre (the sides the lidar sees), one hypothesis
// within 5 degrees of its true heading, and nothing else found.
void expect_each_vehicle_and_nothing_else(const Frame& f) {
  const std::vector<LidarDetection> found = detect_vehicles_in_lidar(f.cloud, Eigen::Vector3d::Zero());
  // Every vehicle the lidar sees (100 returns or more) found once; nothing else.
  std::size_t seen = 0;
  for (const KittiVehicleTruth& v : f.frame.vehicles) seen += v.lidar_points >= 100;
  ASSERT_EQ(found.size(), seen);
  for (const KittiVehicleTruth& v : f.frame.vehicles) {
    if (v.lidar_points < 100) continue;
    const LidarDetection* best = nullptr;
    double nearest = 1e9;
    for (const LidarDetection& d : found) {
      const double apart = std::hypot(d.centre.x() - v.world_from_model.translation.x(), d.centre.z() - v.world_from_model.translation.z());
      if (apart < nearest) nearest = apart, best = &d;
    }
    ASSERT_NE(best, nullptr);
    EXPECT_LT(nearest, 1.5) << v.name;  // the seen sides' centre (lidar_detect.h)
    double turn = 1e9;
    for (double h : best->heading_hypotheses) turn = std::min(turn, angle_apart(h, heading_of(v.world_from_model)));
    EXPECT_LT(turn * 180 / kPi, 5.0) << v.name;
    EXPECT_GE(best->heading_hypotheses.size(), 2u);  // front and back kept apart
    EXPECT_NEAR(best->ground_y, -1.73, 0.1) << v.name;  // the simulated ground, W
  }
}

TEST(LidarDetect, FindsEachVehicleAndNothingElse) {
  expect_each_vehicle_and_nothing_else(
      simulate({{"apc", {12, 4, 0.6, ""}}, {"truck", {22, -6, 2.2, ""}}, {"tank", {30, 5, -1.0, ""}}}, 11));
}

// Written after the first: other vehicles, places, headings and seed (the tank at 47 m
// is hidden from the lidar: no return).
TEST(LidarDetect, FindsEachVehicleAndNothingElseInAnotherFrame) {
  expect_each_vehicle_and_nothing_else(simulate({{"truck", {15, -3, -2.0, ""}}, {"apc", {35, 9, 1.2, ""}}, {"tank", {45, -12, 2.8, ""}}}, 23));
}

TEST(LidarDetect, OptionsValidate) {
  LidarDetectOptions o;
  EXPECT_NO_THROW(o.validate());
  o.min_height_m = 4;
  EXPECT_THROW(o.validate(), InputError);
  o = {};
  o.min_length_m = 20;
  EXPECT_THROW(o.validate(), InputError);
  // Nothing but non-finite points: nothing found, no crash.
  const std::vector<Eigen::Vector3f> junk(100, Eigen::Vector3f(NAN, 0, INFINITY));
  EXPECT_TRUE(detect_vehicles_in_lidar(junk, Eigen::Vector3d::Zero()).empty());
}

}  // namespace
}  // namespace mv
