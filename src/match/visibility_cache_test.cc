#include "match/visibility_cache.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "geometry/error.h"
#include "geometry/fort_carson.h"
#include "match/match_error.h"
#include "model/builtin.h"
#include "model/import.h"
#include "sim/simulate.h"
#include "testing/look_at.h"
#include "testing/shared_meshes.h"
#include "testing/sim_match_inputs.h"

namespace mv {
namespace {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
constexpr double kDeg = std::numbers::pi / 180.0;

using testing_poses::look_at;

V3 viewpoint(const V3& centre, double range_m, double azimuth, double elevation) {
  return centre + range_m * V3(std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
                               std::cos(elevation) * std::cos(azimuth));
}

double angle_between(const V3& a, const V3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(ViewCell, EveryCentreLiesWithinTheToleranceOfItsCellsViewpoint) {
  const V3 box_centre(0.3, 1.1, -0.2);
  const double diagonal = 6.0, focal = 978, cell_px = 0.25;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> range(60, 200), azimuth(-std::numbers::pi, std::numbers::pi),
      elevation(-10 * kDeg, 30 * kDeg);
  double worst_px = 0;
  for (int i = 0; i < 5000; ++i) {
    const double r = range(rng);
    const V3 c = viewpoint(box_centre, r, azimuth(rng), elevation(rng));
    const ViewCell cell = view_cell(c, box_centre, diagonal, focal, cell_px);
    const V3 a = c - box_centre, b = cell.centre_in_model - box_centre;
    // A boundary cast by an occluder a diagonal away moves f D angle / R pixels.
    const double px = focal * diagonal * angle_between(a, b) / r;
    worst_px = std::max(worst_px, px);
    ASSERT_LE(px, 0.71 * cell_px + 1e-9) << "range " << r;
    ASSERT_NEAR(b.norm() / a.norm(), 1.0, 0.0101);
    // The cell's viewpoint is a fixed point of the cell: a pure function of the cell.
    const ViewCell again = view_cell(cell.centre_in_model, box_centre, diagonal, focal, cell_px);
    ASSERT_EQ(again.index, cell.index);
    ASSERT_EQ(again.centre_in_model, cell.centre_in_model);
  }
  // The cells are as large as the tolerance allows (a cache of tiny cells never hits).
  EXPECT_GT(worst_px, 0.6 * cell_px);
  EXPECT_THROW(view_cell(V3(1, 2, 3), box_centre, diagonal, focal, 0), InputError);
}

// Distance from p to segment a-b, pixels.
double to_segment(const V2& p, const V2& a, const V2& b) {
  const V2 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

// Length of `from`'s edges (sampled every 0.1 px) farther than `tol_px` from every
// edge of `to` of the same kind, pixels.
double length_astray(const PredictedEdges& from, const PredictedEdges& to, double tol_px) {
  double astray = 0;
  for (const PredictedEdge& e : from.edges) {
    const double len = (e.b_pixel - e.a_pixel).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / 0.1)));
    for (int i = 0; i < n; ++i) {
      const V2 p = e.a_pixel + (e.b_pixel - e.a_pixel) * ((i + 0.5) / n);
      double best = 1e9;
      for (const PredictedEdge& f : to.edges)
        if (f.kind == e.kind) best = std::min(best, to_segment(p, f.a_pixel, f.b_pixel));
      if (best > tol_px) astray += len / n;
    }
  }
  return astray;
}

// Runs from the cell, projected at the exact pose, against predict_edges at that pose,
// for the built-in APC and (when ../shared is there) the HMMWV mesh as given, at 60,
// 120 and 200 m all around. A boundary lies within 0.71 cell_px of the exact one plus
// the two bisections' 0.25 px each; what is farther is a silhouette that jumped to the
// next facet at a slightly different view: a few pixels of edge at most.
TEST(VisibilityCache, RunsFromACellProjectNearTheExactPredictionAllAround) {
  std::vector<Model> models = {builtin_model("apc")};
  for (const testing_meshes::SharedMesh& m : testing_meshes::shared_vehicle_meshes(MODELVIEW_SHARED_DIR))
    if (m.name == "hmmwv") models.push_back(import_model(m.path, m.import));
  const Pinhole k = fort_carson::color();
  const double cell_px = 0.25, tol_px = 0.71 * cell_px + 2 * 0.25 + 0.05;
  for (const Model& model : models) {
    const FeaturePredictor pred(model);
    const V3 centre = model.bbox_min() + 0.5 * model.size();
    const EdgePredictionOptions edges;
    const V3 light = edges.light_in_world.normalized();  // world = model frame here
    const VisibilityCache cache(pred, edges, light, cell_px);
    PredictionWorkspace ws;
    double worst_px = 0, total_px = 0;
    int views = 0;
    for (const double range : {60.0, 120.0, 200.0})
      for (int a = 0; a < 8; ++a) {
        const V3 eye = viewpoint(centre, range, (a * 45 + 10) * kDeg, 2.5 * kDeg);
        const Rigid3 sensor_from_model = look_at(eye, centre);
        const PredictedEdges exact = pred.predict_edges(k, sensor_from_model, Rigid3::identity(), edges);
        PredictedEdges cached;
        pred.project_runs(*cache.runs(0, eye, std::max(k.su, k.sv), ws), k, sensor_from_model, Rigid3::identity(), cached);
        ASSERT_GT(exact.edges.size(), 10u);
        const double px = length_astray(cached, exact, tol_px) + length_astray(exact, cached, tol_px);
        worst_px = std::max(worst_px, px);
        total_px += px;
        ++views;
        EXPECT_LE(px, 1.0) << model.name << " at " << range << " m, azimuth " << a * 45 + 10;
      }
    std::printf("%s: edge length farther than %.2f px from the exact prediction: mean %.2f px, worst %.2f px per view\n",
                model.name.c_str(), tol_px, total_px / views, worst_px);
  }
}

// One frame, two match errors with fresh caches, the same poses in opposite orders:
// the same values to the bit (the runs are the cell's, not the first caller's), the
// later neighbours served from the cache, and the values close to exact prediction.
TEST(VisibilityCache, ValuesDoNotDependOnTheOrderCellsWereFilledAndStayNearExact) {
  SimOptions o;
  o.seed = 11;
  o.vehicles[0].builtin = "apc";
  o.range_m = 100;
  o.heading_rad = 0.5;
  const SimFrame sim = simulate_frame(o);
  const Model model = load_vehicle_models(o)[0];
  const MatchInputs in = match_inputs_from_sim(sim);
  const FeaturePredictor pred(model);
  const Hypothesis truth = Hypothesis::from_rig(*in.truth, in.world_from_model);
  MatchErrorOptions exact_options;
  exact_options.optical.visibility_cell_px = 0;
  const MatchError forward(pred, truth, in.data), backward(pred, truth, in.data), exact(pred, truth, in.data, exact_options);
  std::vector<MatchParams> poses;
  for (int i = -3; i <= 3; ++i) {
    MatchParams p{};
    p[kDx] = 0.02 * i;
    p[kDheading] = 0.05 * kDeg * i;
    p[kFlirDx] = 0.001 * i;
    poses.push_back(p);
  }
  std::vector<double> f, b(poses.size());
  for (const MatchParams& p : poses) f.push_back(forward.evaluate(p).total);
  for (std::size_t i = poses.size(); i-- > 0;) b[i] = backward.evaluate(poses[i]).total;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(f[i], b[i]) << i;
    const ErrorTerms e = exact.evaluate(poses[i]);
    const ErrorTerms c = forward.evaluate(poses[i]);
    EXPECT_NEAR(c.color, e.color, 0.01) << i;
    EXPECT_NEAR(c.flir, e.flir, 0.01) << i;
    EXPECT_EQ(c.range, e.range) << i;  // the range term casts its own rays, always
  }
  // A predictor with occluders in the world (here a copy of the APC 1 km away) is
  // predicted at every pose: its visibility depends on the pose in the world.
  FeaturePredictor occluded = pred;
  Rigid3 far_away = Rigid3::identity();
  far_away.translation = V3(0, 0, 1000);
  const RayScene occluders(std::vector<TriangleMesh>{mesh_from_model(model, far_away, 1)});
  occluded.set_occluders(&occluders);
  const MatchError with_occluders(occluded, truth, in.data);
  EXPECT_EQ(with_occluders.visibility_cache(), nullptr);
  EXPECT_EQ(with_occluders.evaluate(poses[0]).total, exact.evaluate(poses[0]).total);
  // Seven poses within a few centimetres and a third of a degree: a handful of cells.
  ASSERT_NE(forward.visibility_cache(), nullptr);
  EXPECT_EQ(exact.visibility_cache(), nullptr);
  EXPECT_LE(forward.visibility_cache()->misses(), 2u * 4u);  // colour and FLIR
  EXPECT_GE(forward.visibility_cache()->hits(), 2u * 7u);
}

}  // namespace
}  // namespace mv
