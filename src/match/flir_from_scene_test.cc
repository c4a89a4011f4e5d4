// Tests of match/flir_from_scene.h: the FLIR offset told by the scene around the
// object, against the simulator's truth.
#include "match/flir_from_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "geometry/range_projection.h"
#include "predict/features.h"
#include "sim/simulate.h"
#include "testing/sim_match_inputs.h"

namespace mv {
namespace {

std::vector<FlirScenePoint> scene_points(const SimMatchFrame& f) {
  return flir_scene_points(f.truth, {}, f.inputs.data, f.model.bbox_min(), f.model.bbox_max(), {});
}

// FLIR pixels at the object's depth -> the hypothesis' flir_dx, flir_dy (metres).
MatchParams flir_moved_px(const Hypothesis& h, double du, double dv) {
  const double z = h.platform_from_model0().translation.z();
  const Pinhole& k = h.rig.sensor(*h.thermal).pinhole();
  MatchParams p{};
  p[kFlirDx] = du * z / k.su, p[kFlirDy] = dv * z / k.sv;
  return p;
}

// Each point, placed by the true rig, lies where the LADAR measured: its range from
// the LADAR equals the range image's at the LADAR pixel it projects to (5%, the
// spread the points are allowed over a footprint, plus the range noise).
TEST(FlirFromScene, PointsLieAtTheirLadarRange) {
  const SimMatchFrame f("tank", 100, 12, 2);
  const Hypothesis& truth = f.truth;
  const MatchInputs& in = f.inputs;
  const std::vector<FlirScenePoint> pts = scene_points(f);
  ASSERT_GE(pts.size(), 200u);
  const Rigid3 ladar_from_colour = truth.rig.sensor_from_world(*truth.range) * truth.rig.sensor_from_world(*truth.color).inverse();
  const Pinhole& kl = truth.rig.sensor(*truth.range).pinhole();
  int agree = 0, looked = 0;
  for (const FlirScenePoint& p : pts) {
    const Eigen::Vector3d x = ladar_from_colour * p.in_colour;
    const std::optional<Eigen::Vector2d> px = project(kl, x);
    ASSERT_TRUE(px);
    const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
    if (u < 0 || v < 0 || u >= kl.width || v >= kl.height || !in.data.range->has_return(u, v)) continue;
    ++looked;
    agree += std::abs(in.data.range->at(u, v) - x.norm()) < 0.05 * x.norm() + 3 * 0.3048;
    EXPECT_NEAR(p.normal.norm(), 1.0, 1e-6);  // from float gradients
  }
  EXPECT_GT(looked, static_cast<int>(pts.size()) * 8 / 10);
  EXPECT_GT(agree, looked * 9 / 10) << agree << " of " << looked;
}

// The FLIR offset moved by (3, -2) px from the truth is moved back by the scene alone,
// whatever the vehicle: the median miss below 0.5 px and every one below 1.2 px (on
// the benchmark's frames the median miss is 0.35 px; a few frames in six dozen have a
// second basin 5-8 px off along v, which the object's own edges then decide).
TEST(FlirFromScene, TheSceneMovesAMovedFlirOffsetBack) {
  std::vector<double> misses;
  int n = 0;
  for (const char* vehicle : {"apc", "truck"})
    for (const auto& [range, hours] : {std::pair{80.0, 8.0}, std::pair{120.0, 12.0}, std::pair{160.0, 16.0}}) {
      SCOPED_TRACE(std::string(vehicle) + " " + std::to_string(range));
      const SimMatchFrame f(vehicle, range, hours, 3 + n);
      const MatchParams moved = flir_moved_px(f.truth, 3, -2), box = flir_moved_px(f.truth, 8, 8);
      const std::optional<FlirSceneEstimate> e = estimate_flir_offset_from_scene(
          f.truth, moved, f.inputs.data, f.model.bbox_min(), f.model.bbox_max(), Eigen::Vector2d(box[kFlirDx], box[kFlirDy]), {});
      ++n;
      ASSERT_TRUE(e);
      const double miss = (e->shift_px - Eigen::Vector2d(-3, 2)).norm();
      std::printf("%s %.0f m: shift %.2f %.2f, miss %.2f px, sigma %.2f %.2f\n", vehicle, range, e->shift_px.x(), e->shift_px.y(),
                  miss, e->sigma_px.x(), e->sigma_px.y());
      misses.push_back(miss);
      EXPECT_LT(miss, 1.2);
      EXPECT_LT(e->error, e->error_at_p);
    }
  std::sort(misses.begin(), misses.end());
  EXPECT_LT(0.5 * (misses[2] + misses[3]), 0.5);
}

// In the match error: share 1 makes the FLIR term E_scene itself, computed here from
// the points and the error's own FLIR gradient; share 0.5 blends it half and half with
// the object's edges (share 0). A pose step that keeps the offsets keeps E_scene (the
// cached value), and the values do not depend on the order of evaluation.
TEST(FlirFromScene, TheFlirTermBlendsTheSceneByItsShare) {
  const SimMatchFrame f("truck", 110, 12, 4);
  const Hypothesis& truth = f.truth;
  const MatchInputs& in = f.inputs;
  const FeaturePredictor pred(f.model);
  MatchErrorOptions o;
  o.weights = {0, 0, 1};
  o.flir_scene.share = 1;
  const MatchError scene_only(pred, truth, in.data, o);
  o.flir_scene.share = 0;
  const MatchError object_only(pred, truth, in.data, o);
  o.flir_scene.share = 0.5;
  const MatchError half(pred, truth, in.data, o);
  const std::vector<FlirScenePoint> pts = scene_points(f);
  ASSERT_FALSE(pts.empty());
  MatchParams p = flir_moved_px(truth, 1.5, -0.5);
  p[kDx] = 0.1;
  const Rig rig = truth.rig_at(p);
  const double by_hand = flir_scene_error(pts, scene_only.flir_gradient(), rig.sensor(*truth.thermal).pinhole(),
                                          rig.sensor_from_world(*truth.thermal) * rig.sensor_from_world(*truth.color).inverse());
  EXPECT_NEAR(scene_only.evaluate(p).flir, by_hand, 1e-9);
  EXPECT_NEAR(half.evaluate(p).flir, 0.5 * by_hand + 0.5 * object_only.evaluate(p).flir, 1e-9);
  MatchParams q = p;
  q[kDheading] = 0.02, q[kDz] = 0.5;  // the pose moves, the offsets stay: the same E_scene
  EXPECT_EQ(scene_only.evaluate(q).flir, scene_only.evaluate(p).flir);
  const MatchError again(pred, truth, in.data, [] {
    MatchErrorOptions a;
    a.weights = {0, 0, 1};
    a.flir_scene.share = 1;
    return a;
  }());
  EXPECT_EQ(again.evaluate(q).flir, scene_only.evaluate(q).flir);
}

// With no range data there is no depth, so no scene part.
TEST(FlirFromScene, NoRangeDataNoPoints) {
  SimMatchFrame f("apc", 100, 12, 1);
  f.inputs.data.range.reset();
  EXPECT_TRUE(scene_points(f).empty());
  EXPECT_DOUBLE_EQ(flir_scene_error({}, GradientImage{}, f.truth.rig.sensor(*f.truth.thermal).pinhole(), Rigid3{}), 1.0);
}

}  // namespace
}  // namespace mv
