// Tests of match/ground_contact.h: the ground fitted around a model from range
// returns, against planes written out by hand and against the simulator's level
// ground.
#include "match/ground_contact.h"

#include "match/confidence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/range_projection.h"
#include "sensor/rig.h"
#include "sim/simulate.h"
#include "testing/sim_match_inputs.h"

namespace mv {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

// A range image of the plane y = slope_x x + slope_z z (model frame; no object on it),
// cast pixel by pixel through the LADAR of `h`: ray-plane intersections written out.
RangeImage plane_image(const Hypothesis& h, double slope_x, double slope_z) {
  const Pinhole& k = h.rig.sensor(*h.range).pinhole();
  const Rigid3 model_from_sensor = (h.rig.sensor_from_world(*h.range) * h.world_from_model).inverse();
  RangeImage img = RangeImage::no_returns(k.width, k.height);
  const Eigen::Vector3d n(-slope_x, 1.0, -slope_z);  // n . x = 0 on the plane
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d o = model_from_sensor.translation;
      const Eigen::Vector3d d = model_from_sensor.rotation * back_project_range(k, u, v, 1.0);
      const double t = -n.dot(o) / n.dot(d);
      if (t > 0) img.range_m[static_cast<std::size_t>(v) * k.width + u] = static_cast<float>(t);
    }
  return img;
}

TEST(GroundContact, RecoversAHandWrittenSlopedPlaneAndRestsTheModelOnIt) {
  // The Fort Carson rig 40 m from a 4 x 2 x 2 m box whose bottom is the plane's point
  // at the model origin; the platform looks down 3.6 degrees (2.5 m over 40 m).
  Rig rig = fort_carson_rig();
  rig.set_platform_from_world(standoff_platform_from_world(40, 0.7, std::atan2(2.5, 40)));
  const Hypothesis h = Hypothesis::from_rig(rig, Rigid3::identity());
  const Eigen::Vector3d lo(-2, 0, -1), hi(2, 2, 1);
  const double sx = std::tan(1.5 * kDeg), sz = std::tan(-2.0 * kDeg);
  const RangeImage img = plane_image(h, sx, sz);
  GroundContactOptions o;
  const std::optional<GroundPlane> g = estimate_ground(h, MatchParams{}, img, lo, hi, o);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->slope_x, sx, 2e-3);
  EXPECT_NEAR(g->slope_z, sz, 2e-3);
  EXPECT_NEAR(g->offset_m, 0.0, 0.05);
  EXPECT_GT(g->points, 50);
  EXPECT_LT(g->sigma_along_deg, 0.5);
  EXPECT_LT(g->sigma_across_deg, 0.5);
  EXPECT_EQ(g->annulus_along_m, 12.0);
  // Growing from 4 m: at 40 m the nearest annulus already measures both components.
  GroundContactOptions growing = o;
  growing.annulus_step_m = 4;
  const std::optional<GroundPlane> near = estimate_ground(h, MatchParams{}, img, lo, hi, growing);
  ASSERT_TRUE(near);
  EXPECT_EQ(near->annulus_along_m, 4.0);
  EXPECT_EQ(near->annulus_across_m, 4.0);
  EXPECT_NEAR(near->slope_x, sx, 2e-3);
  EXPECT_NEAR(near->slope_z, sz, 2e-3);
  // Resting: the model's up becomes the plane's normal, and its bottom centre stays.
  std::array<bool, 2> taken{};
  const MatchParams p = rest_on_ground(h, MatchParams{}, *g, lo, hi, o.max_sigma_deg, &taken);
  EXPECT_TRUE(taken[0] && taken[1]);
  const Rigid3 before = h.platform_from_model(MatchParams{}), after = h.platform_from_model(p);
  const Eigen::Vector3d normal_in_platform = before.rotation * Eigen::Vector3d(-sx, 1, -sz).normalized();
  EXPECT_LT(angle_deg(after.rotation * Eigen::Vector3d::UnitY(), normal_in_platform), 0.15);
  const Eigen::Vector3d bottom(0, 0, 0);
  EXPECT_LT((after * bottom - before * bottom).norm(), 1e-9);
  // The heading (the forward axis's direction within the plane) hardly changes.
  EXPECT_LT(std::abs(p[kDheading]), 0.1 * kDeg);
}

TEST(GroundContact, TooFewGroundReturnsGiveNoEstimate) {
  Rig rig = fort_carson_rig();
  rig.set_platform_from_world(standoff_platform_from_world(40, 0.7, std::atan2(2.5, 40)));
  const Hypothesis h = Hypothesis::from_rig(rig, Rigid3::identity());
  const Pinhole& k = rig.sensor(*h.range).pinhole();
  RangeImage img = RangeImage::no_returns(k.width, k.height);
  GroundContactOptions o;
  EXPECT_FALSE(estimate_ground(h, MatchParams{}, img, {-2, 0, -1}, {2, 2, 1}, o));
}

// The simulator stands its vehicles level on flat ground: resting a start tilted by
// 2 degrees on the fitted ground brings its up axis back to the truth's.
SimOptions level_frame(double range_m) {
  SimOptions o;
  o.seed = 5;
  o.vehicles[0].builtin = "apc";
  o.range_m = range_m;
  o.time_hours = 12;
  o.heading_rad = 0.9;
  return o;
}

TEST(GroundContact, ATiltedStartIsRestedLevelOnTheSimulatedGround) {
  // Within 0.3 degrees at 70 m and 0.5 at 160 m, where one LADAR row covers ~25 m of
  // ground and the slope along the line of sight rests on two or three rows.
  for (const auto& [range, bound_deg] : {std::pair{70.0, 0.3}, std::pair{160.0, 0.5}}) {
    SCOPED_TRACE(range);
    const SimOptions so = level_frame(range);
    const SimFrame f = simulate_frame(so);
    const Model model = load_vehicle_models(so)[0];
    const MatchInputs in = match_inputs_from_sim(f);
    const Hypothesis truth = Hypothesis::from_rig(*in.truth, in.world_from_model);
    MatchParams start{};
    start[kDpitch] = 1.5 * kDeg, start[kDroll] = -1.3 * kDeg;
    const Eigen::Vector3d up_true = truth.platform_from_model0().rotation * Eigen::Vector3d::UnitY();
    const double tilt_before = angle_deg(truth.platform_from_model(start).rotation * Eigen::Vector3d::UnitY(), up_true);
    ASSERT_NEAR(tilt_before, 1.98, 0.02);
    const std::optional<GroundPlane> g =
        estimate_ground(truth, start, *in.data.range, model.bbox_min(), model.bbox_max(), GroundContactOptions{});
    ASSERT_TRUE(g);
    std::array<bool, 2> taken{};
    const MatchParams rested = rest_on_ground(truth, start, *g, model.bbox_min(), model.bbox_max(), 0.5, &taken);
    EXPECT_TRUE(taken[0] && taken[1]);
    EXPECT_LT(angle_deg(truth.platform_from_model(rested).rotation * Eigen::Vector3d::UnitY(), up_true), bound_deg);
  }
}

TEST(GroundContact, TheHeldTiltTakesTheGroundsSigmasAndIsDoubtedWhereUnmeasured) {
  GroundPlane g;
  g.toward_sensor = Eigen::Vector2d(1, 0);  // the sensor lies along the model's +x
  g.sigma_along_deg = 0.2, g.sigma_across_deg = 0.1;
  MatchConfidence measured;
  add_ground_tilt(measured, g, {true, true});
  // Pitch tilts the up axis along x (toward the sensor here), roll along z.
  EXPECT_NEAR(measured.sigma[kDpitch], 0.2, 1e-12);
  EXPECT_NEAR(measured.sigma[kDroll], 0.1, 1e-12);
  EXPECT_EQ(measured.verdict, MatchVerdict::matched);
  EXPECT_TRUE(measured.ambiguous_in.empty());
  // The sensor at 45 degrees: each axis sees half of each variance.
  g.toward_sensor = Eigen::Vector2d(1, 1).normalized();
  MatchConfidence diagonal;
  add_ground_tilt(diagonal, g, {true, true});
  EXPECT_NEAR(diagonal.sigma[kDpitch], std::sqrt(0.5 * 0.04 + 0.5 * 0.01), 1e-12);
  // The slope along the line of sight not measured: the tilt is the start's.
  g.toward_sensor = Eigen::Vector2d(1, 0);
  MatchConfidence unmeasured;
  add_ground_tilt(unmeasured, g, {false, true});
  EXPECT_EQ(unmeasured.verdict, MatchVerdict::ambiguous);
  EXPECT_EQ(unmeasured.ambiguous_in, std::vector<std::string>{"tilt"});
  EXPECT_NE(unmeasured.reason.find("along the line of sight"), std::string::npos) << unmeasured.reason;
  EXPECT_TRUE(std::isinf(unmeasured.sigma[kDpitch]));
  EXPECT_NEAR(unmeasured.sigma[kDroll], 0.1, 1e-12);
  // Both measured, but the slope along the line of sight only by the 24 m annulus (a
  // regional slope): doubted; at 12 m it would not be.
  g.annulus_along_m = 24, g.annulus_across_m = 12;
  MatchConfidence regional;
  add_ground_tilt(regional, g, {true, true});
  EXPECT_EQ(regional.verdict, MatchVerdict::ambiguous);
  EXPECT_EQ(regional.ambiguous_in, std::vector<std::string>{"tilt"});
  EXPECT_NE(regional.reason.find("along the line of sight was measured only on ground out to 24 m"), std::string::npos)
      << regional.reason;
  g.annulus_along_m = 12;
  MatchConfidence local;
  add_ground_tilt(local, g, {true, true});
  EXPECT_EQ(local.verdict, MatchVerdict::matched) << local.reason;
  // No match stays no match.
  MatchConfidence none;
  none.verdict = MatchVerdict::no_match;
  add_ground_tilt(none, g, {false, true});
  EXPECT_EQ(none.verdict, MatchVerdict::no_match);
}

}  // namespace
}  // namespace mv
