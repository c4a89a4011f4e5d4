// Tests of match/ladar_from_scene.h: the LADAR offset told by the depth edges around
// the object, against the simulator's truth.
#include "match/ladar_from_scene.h"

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

std::vector<LadarScenePoint> scene_points(const SimMatchFrame& f) {
  return ladar_scene_points(f.truth, {}, f.inputs.data, f.model.bbox_min(), f.model.bbox_max(), {}, RangeTermOptions{}.footprint_samples);
}

// LADAR pixels at the object's depth -> the hypothesis' ladar_dx, ladar_dy (metres).
MatchParams ladar_moved_px(const Hypothesis& h, double du, double dv) {
  const double z = h.platform_from_model0().translation.z();
  const Pinhole& k = h.rig.sensor(*h.range).pinhole();
  MatchParams p{};
  p[kLadarDx] = du * z / k.su, p[kLadarDy] = dv * z / k.sv;
  return p;
}

// E_scene of the points with the offsets moved by p, on the colour gradient g.
double error_at(const Hypothesis& h, const std::vector<LadarScenePoint>& pts, const GradientImage& g, const MatchParams& p) {
  const Rig rig = h.rig_at(p);
  return ladar_scene_error(pts, g, rig.sensor(*h.color).pinhole(), rig.sensor_from_sensor(*h.color, *h.range));
}

GradientImage scene_gradient(const cv::Mat& colour) {
  OpticalTermOptions go;
  go.gradient_upsample = 1;
  go.blur_px = LadarSceneOptions{}.blur_px;
  return make_gradient_image(colour, go);
}

// Each point is a depth edge of the range image: the LADAR pixel it lies in has about
// the point's range (noise, 1 ft), and a 4-neighbour of that pixel is at least
// min_jump_m farther.
TEST(LadarFromScene, PointsAreDepthEdgesOfTheRangeImage) {
  const SimMatchFrame f("tank", 90, 12, 2);
  const std::vector<LadarScenePoint> pts = scene_points(f);
  ASSERT_GE(pts.size(), 30u);
  const RangeImage& r = *f.inputs.data.range;
  const Pinhole& kl = f.truth.rig.sensor(*f.truth.range).pinhole();
  int edges = 0;
  for (const LadarScenePoint& p : pts) {
    const std::optional<Eigen::Vector2d> px = project(kl, p.in_ladar);
    ASSERT_TRUE(px);
    const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
    ASSERT_TRUE(r.has_return(u, v));
    EXPECT_NEAR(r.at(u, v), p.in_ladar.norm(), 1e-3 * p.in_ladar.norm());
    EXPECT_NEAR(p.normal.norm(), 1.0, 1e-9);
    bool jump = false;
    for (const auto& [du, dv] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      const int a = u + du, b = v + dv;
      if (a < 0 || b < 0 || a >= r.width || b >= r.height || !r.has_return(a, b)) continue;
      jump = jump || r.at(a, b) >= r.at(u, v) + LadarSceneOptions{}.min_jump_m;
    }
    edges += jump;
  }
  EXPECT_EQ(edges, static_cast<int>(pts.size()));
}

// The LADAR offset moved by up to 2 px from the truth: over a grid of offsets (0.25 px,
// +-3 px) E_scene alone is lowest within 0.6 px of the truth on every frame, and the
// median miss is below 0.35 px, whatever the vehicle, range and time.
TEST(LadarFromScene, TheSceneAloneIsLowestNearTheTrueLadarOffset) {
  std::vector<double> misses;
  int n = 0;
  for (const char* vehicle : {"apc", "truck"})
    for (const auto& [range, hours] : {std::pair{80.0, 8.0}, std::pair{120.0, 12.0}, std::pair{160.0, 16.0}}) {
      SCOPED_TRACE(std::string(vehicle) + " " + std::to_string(range));
      const SimMatchFrame f(vehicle, range, hours, 3 + n++);
      const std::vector<LadarScenePoint> pts = scene_points(f);
      ASSERT_FALSE(pts.empty());
      const GradientImage g = scene_gradient(f.inputs.data.color);
      double best = 2;
      Eigen::Vector2d at(9, 9);
      for (int a = -12; a <= 12; ++a)
        for (int b = -12; b <= 12; ++b) {
          const double e = error_at(f.truth, pts, g, ladar_moved_px(f.truth, 0.25 * a, 0.25 * b));
          if (e < best) best = e, at = Eigen::Vector2d(0.25 * a, 0.25 * b);
        }
      std::printf("%s %.0f m: %zu points, minimum at (%+.2f, %+.2f) px: %.3f (truth %.3f, 2 px off %.3f)\n", vehicle, range,
                  pts.size(), at.x(), at.y(), best, error_at(f.truth, pts, g, {}), error_at(f.truth, pts, g, ladar_moved_px(f.truth, 2, 0)));
      misses.push_back(at.norm());
      EXPECT_LT(at.norm(), 0.6);
      EXPECT_GT(error_at(f.truth, pts, g, ladar_moved_px(f.truth, 2, 0)), best + 0.02);
    }
  std::sort(misses.begin(), misses.end());
  EXPECT_LT(0.5 * (misses[2] + misses[3]), 0.35);
}

// In the match error: share 1 makes the range term E_scene itself, computed here from
// the points on their own gradient; share 0.5 blends it half and half with the
// object's fit (range_term). A pose step that keeps the offsets keeps E_scene.
TEST(LadarFromScene, TheRangeTermBlendsTheSceneByItsShare) {
  const SimMatchFrame f("truck", 110, 12, 4);
  const FeaturePredictor pred(f.model);
  MatchErrorOptions o;
  o.weights = {1, 0, 0};
  o.ladar_scene.share = 1;
  const MatchError scene_only(pred, f.truth, f.inputs.data, o);
  o.ladar_scene.share = 0.5;
  const MatchError half(pred, f.truth, f.inputs.data, o);
  const std::vector<LadarScenePoint> pts = scene_points(f);
  ASSERT_FALSE(pts.empty());
  MatchParams p = ladar_moved_px(f.truth, 0.7, -0.4);
  p[kDx] = 0.1;
  const double by_hand = error_at(f.truth, pts, scene_gradient(f.inputs.data.color), p);
  EXPECT_NEAR(scene_only.evaluate(p).range, by_hand, 1e-12);
  ErrorTerms counts;
  const double object = half.range_term(f.truth.rig_at(p), counts, nullptr);
  EXPECT_NEAR(half.evaluate(p).range, 0.5 * by_hand + 0.5 * object, 1e-12);
  MatchParams q = p;
  q[kDheading] = 0.02, q[kDz] = 0.5;  // the pose moves, the offsets stay: the same E_scene
  EXPECT_EQ(scene_only.evaluate(q).range, scene_only.evaluate(p).range);
  EXPECT_NE(scene_only.evaluate(ladar_moved_px(f.truth, 1, 0)).range, scene_only.evaluate(p).range);
}

// Without a colour image there is nothing to score the edges on: no scene part.
TEST(LadarFromScene, NoColourNoPoints) {
  SimMatchFrame f("apc", 100, 12, 1);
  ASSERT_FALSE(scene_points(f).empty());
  f.inputs.data.color = cv::Mat();
  EXPECT_TRUE(scene_points(f).empty());
  EXPECT_DOUBLE_EQ(ladar_scene_error({}, GradientImage{}, f.truth.rig.sensor(*f.truth.color).pinhole(), Rigid3{}), 1.0);
}

}  // namespace
}  // namespace mv
