#include <algorithm>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "geometry/error.h"
#include "geometry/fort_carson.h"
#include "match/confidence.h"
#include "match/hypothesis.h"
#include "match/image_alignment.h"
#include "match/match_error.h"
#include "match/match_stages.h"
#include "match/run_match.h"
#include "match/search.h"
#include "match/silhouette_region.h"
#include "testing/shared_meshes.h"
#include "testing/sim_match_inputs.h"
#include "match/trace.h"
#include "model/builtin.h"
#include "sensor/image.h"
#include "sim/simulate.h"
#include "sim/world.h"

namespace mv {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// ---------------------------------------------------------------- helpers

SimOptions frame_options(const std::string& vehicle, double range_m, double hours, std::uint64_t seed) {
  SimOptions o;
  o.seed = seed;
  o.vehicles[0].builtin = vehicle;
  o.range_m = range_m;
  o.time_hours = hours;
  o.heading_rad = 0.5;
  return o;
}

// One simulated frame with its model, kept for the tests of this file (simulating
// takes a moment; every test that can shares it).
struct Frame {
  SimFrame sim;
  Model model;
  MatchInputs inputs;
};
const Frame& apc_frame() {
  static const Frame f = [] {
    const SimOptions o = frame_options("apc", 100, 12, 11);
    Frame fr{simulate_frame(o), load_vehicle_models(o)[0], MatchInputs{Rig(), {}, {}, {}, "<test>"}};
    fr.inputs = match_inputs_from_sim(fr.sim);
    return fr;
  }();
  return f;
}

// The same world rendered with the vehicle taken out (its mesh emptied): terrain,
// clutter, sun and noise unchanged.
MatchInputs vehicle_absent_inputs(const SimOptions& o) {
  const std::vector<Model> models = load_vehicle_models(o);
  SimWorld w = build_world(o, models);
  std::vector<TriangleMesh> meshes;
  for (std::size_t i = 0; i < w.scene->mesh_count(); ++i) meshes.push_back(w.scene->mesh(i));
  meshes[kFirstVehicleMesh].vertices.clear();
  meshes[kFirstVehicleMesh].triangles.clear();
  meshes[kFirstVehicleMesh].face_ids.clear();
  meshes[kFirstVehicleMesh].surface_ids.clear();
  w.scene = std::make_unique<RayScene>(std::move(meshes));
  return match_inputs_from_sim(render_frame(w, o, models));
}

Hypothesis truth_hypothesis(const Frame& f) { return Hypothesis::from_rig(*f.inputs.truth, f.inputs.world_from_model); }

// ---------------------------------------------------------------- hypothesis

TEST(Hypothesis, ZeroParametersReproduceTheStartRig) {
  const Frame& f = apc_frame();
  const Hypothesis h = truth_hypothesis(f);
  const Rig r = h.rig_at(MatchParams{});
  for (std::size_t i = 0; i < r.sensors().size(); ++i)
    EXPECT_TRUE(r.sensor_from_world(i).is_approx(h.rig.sensor_from_world(i), 1e-12)) << i;
}

TEST(Hypothesis, HeadingTurnsAboutTheModelsUpAndTranslationIsInThePlatformFrame) {
  const Frame& f = apc_frame();
  const Hypothesis h = truth_hypothesis(f);
  MatchParams p{};
  p[kDheading] = 20 * kDeg;
  p[kDx] = 0.3;
  p[kDz] = -1.0;
  const Rigid3 a = h.platform_from_model(p), a0 = h.platform_from_model0();
  // The model's up axis keeps its direction; its nose turns by 20 degrees about it.
  const Eigen::Vector3d up0 = a0.rotate(Eigen::Vector3d::UnitY()), up = a.rotate(Eigen::Vector3d::UnitY());
  EXPECT_NEAR((up - up0).norm(), 0, 1e-12);
  const Eigen::Vector3d nose0 = a0.rotate(Eigen::Vector3d::UnitX()), nose = a.rotate(Eigen::Vector3d::UnitX());
  EXPECT_NEAR(std::acos(nose0.dot(nose)), 20 * kDeg, 1e-9);
  EXPECT_NEAR((a.translation - a0.translation - Eigen::Vector3d(0.3, 0, -1.0)).norm(), 0, 1e-12);
  // The object's centre moves by exactly that in the colour (= platform) frame.
  const Rig r = h.rig_at(p);
  const Eigen::Vector3d c_color = r.sensor_from_world(*h.color) * h.world_from_model.translation;
  EXPECT_NEAR((c_color - (a0.translation + Eigen::Vector3d(0.3, 0, -1.0))).norm(), 0, 1e-9);
}

TEST(Hypothesis, OffsetChangeOfZOverSuMetresIsOnePixel) {
  const Frame& f = apc_frame();
  const Hypothesis h = truth_hypothesis(f);
  const double z = h.platform_from_model0().translation.z();
  MatchParams p{};
  p[kFlirDx] = z / fort_carson::flir().su;        // one FLIR pixel across
  p[kLadarDy] = 2 * z / fort_carson::ladar().sv;  // two LADAR pixels down
  const PoseErrors e = pose_errors(h, h.rig_at(p));
  EXPECT_NEAR(e.flir_px, 1.0, 1e-9);
  EXPECT_NEAR(e.ladar_px, 2.0, 1e-9);
  EXPECT_NEAR(e.position_m, 0, 1e-12);
  // And the FLIR image of the object centre really moves by one pixel.
  const Eigen::Vector3d c = h.world_from_model.translation;
  const auto u0 = project(fort_carson::flir(), h.rig.sensor_from_world(*h.thermal) * c);
  const auto u1 = project(fort_carson::flir(), h.rig_at(p).sensor_from_world(*h.thermal) * c);
  EXPECT_NEAR((*u1 - *u0).x(), 1.0, 1e-9);
}

// Tilt: the angle between the model's true and estimated up axes. With R = Ry(h) Rz(p)
// Rx(r) applied in the model frame, the up axis's y component is cos p cos r whatever
// the heading, so the tilt is acos(cos p cos r): about 1 deg for p = 0.6, r = 0.8 deg.
TEST(Hypothesis, TiltIsTheAngleOfTheUpAxisWhateverTheHeading) {
  const Frame& f = apc_frame();
  const Hypothesis h = truth_hypothesis(f);
  constexpr double kD = M_PI / 180;
  MatchParams p{};
  p[kDheading] = 5 * kD;
  EXPECT_NEAR(pose_errors(h, h.rig_at(p)).tilt_deg, 0, 1e-9);
  EXPECT_NEAR(pose_errors(h, h.rig_at(p)).heading_deg, 5, 1e-9);
  p[kDpitch] = 0.6 * kD;
  p[kDroll] = 0.8 * kD;
  const PoseErrors e = pose_errors(h, h.rig_at(p));
  EXPECT_NEAR(e.tilt_deg, std::acos(std::cos(0.6 * kD) * std::cos(0.8 * kD)) / kD, 1e-9);
  EXPECT_NEAR(e.tilt_deg, 1.0, 1e-4);
}

TEST(Perturbation, IsDeterministicPerSeedAndWithinItsRanges) {
  const Frame& f = apc_frame();
  const Hypothesis h = truth_hypothesis(f);
  const PerturbationRanges r;
  const double z = h.platform_from_model0().translation.z();
  EXPECT_EQ(sample_perturbation(h, r, 5), sample_perturbation(h, r, 5));
  EXPECT_NE(sample_perturbation(h, r, 5), sample_perturbation(h, r, 6));
  double max_heading = 0;
  for (std::uint64_t s = 1; s <= 200; ++s) {
    const MatchParams p = sample_perturbation(h, r, s);
    EXPECT_LE(std::abs(p[kDx]), 1.0);
    EXPECT_LE(std::abs(p[kDz]), 3.0);
    EXPECT_LE(std::abs(p[kDheading]), 15 * kDeg);
    EXPECT_LE(std::abs(p[kFlirDx]) * fort_carson::flir().su / z, 4.0 + 1e-9);
    EXPECT_LE(std::abs(p[kLadarDy]) * fort_carson::ladar().sv / z, 1.0 + 1e-9);
    max_heading = std::max(max_heading, std::abs(p[kDheading]));
  }
  EXPECT_GT(max_heading, 12 * kDeg);  // the range is actually used
}

// ---------------------------------------------------------------- error terms

TEST(Gradient, StepEdgeGivesHalfTheStepPerPixelAcrossIt) {
  // A vertical step of 80 grey levels between columns 9 and 10: the Sobel/8 gradient is
  // 80 * (1 + 2 + 1) / 8 / 2 ... = 40 per pixel on both columns, pointing +u; none along v.
  cv::Mat img(20, 20, CV_8UC1, cv::Scalar(50));
  img.colRange(10, 20).setTo(130);
  OpticalTermOptions o;
  o.blur_px = 0;
  o.gradient_upsample = 1;  // the image's own grid
  const GradientImage g = make_gradient_image(img, o);
  const Eigen::Vector2d at = sample_gradient(g, {9.5, 10});
  EXPECT_NEAR(at.x(), 40.0, 1e-4);
  EXPECT_NEAR(at.y(), 0.0, 1e-4);
  EXPECT_NEAR(sample_gradient(g, {3, 10}).norm(), 0.0, 1e-6);
  EXPECT_EQ(sample_gradient(g, {-1, 10}).norm(), 0.0);  // outside the image
  // A one-pixel image has no stencil: zero, not a read past it (either grid).
  for (int k : {1, 4}) {
    o.gradient_upsample = k;
    EXPECT_EQ(sample_gradient(make_gradient_image(cv::Mat(1, 1, CV_8UC1, cv::Scalar(9)), o), {0, 0}).norm(), 0.0);
  }
}

// Where |g_v| peaks along a vertical line through an image with a horizontal, box-filter
// antialiased step edge at row coordinate `edge_v` (pixel centres at integers).
double gradient_peak_row(double edge_v, const OpticalTermOptions& o, cv::Rect window = {}) {
  cv::Mat img(24, 24, CV_8UC1);
  for (int v = 0; v < img.rows; ++v) {
    const double covered = std::clamp(v + 0.5 - edge_v, 0.0, 1.0);  // share of the pixel below the edge
    img.row(v).setTo(std::lround(60 + 120 * covered));
  }
  const GradientImage g = make_gradient_image(img, o, window);
  double best = -1, at = 0;
  for (double v = 6; v <= 18; v += 0.01) {
    const double m = std::abs(sample_gradient(g, {12, v}).y());
    if (m > best) best = m, at = v;
  }
  return at;
}

TEST(Gradient, UpsampledGradientLocatesAnAxisAlignedEdgeBetweenPixelCentres) {
  OpticalTermOptions o;  // blur 0.7 px, the fine pass's
  double sum1 = 0, sum4 = 0, sum_window = 0;
  int n = 0;
  for (double edge = 11.5; edge < 12.49; edge += 0.1, ++n) {
    o.gradient_upsample = 1;
    const double at1 = gradient_peak_row(edge, o);
    // Bilinear interpolation of a sampled peak is piecewise linear: its maximum lies on
    // a pixel centre, whatever the edge's sub-pixel position.
    EXPECT_NEAR(at1, std::round(at1), 0.011) << edge;
    o.gradient_upsample = 4;
    const double at4 = gradient_peak_row(edge, o);
    // Not exact either: with little blur the peak leans toward the larger of the two
    // grey-level jumps a box-filtered edge makes (edge 11.8: jumps of 84 and 36 levels,
    // peak at 11.63).
    EXPECT_NEAR(at4, edge, 0.2) << edge;
    // Upsampled over a window only: the same inside it.
    const double at_window = gradient_peak_row(edge, o, cv::Rect(8, 6, 8, 12));
    EXPECT_NEAR(at_window, at4, 0.011) << edge;
    sum1 += std::abs(at1 - edge), sum4 += std::abs(at4 - edge), sum_window += std::abs(at_window - edge);
  }
  EXPECT_NEAR(sum1 / n, 0.25, 0.06);  // uniform in +-0.5 px
  EXPECT_LT(sum4 / n, 0.5 * sum1 / n);
  // The gradient stays in grey levels per IMAGE pixel: a ramp of 3 levels per row reads
  // 3 on either grid (away from the borders).
  cv::Mat ramp(24, 24, CV_32FC1);
  for (int v = 0; v < ramp.rows; ++v) ramp.row(v).setTo(40 + 3 * v);
  for (int k : {1, 4}) {
    o.gradient_upsample = k;
    const Eigen::Vector2d g = sample_gradient(make_gradient_image(ramp, o), {12.3, 11.6});
    EXPECT_NEAR(g.y(), 3.0, 1e-3) << k;
    EXPECT_NEAR(g.x(), 0.0, 1e-3) << k;
  }
}

// ---------------------------------------------------------------- silhouette regions

// The FLIR regions of the APC at the truth.
SilhouetteRegions truth_flir_regions(const Frame& f, const FeaturePredictor& pred) {
  const Hypothesis h = truth_hypothesis(f);
  const std::size_t ti = *h.thermal;
  return silhouette_regions(pred, h.rig.sensor(ti).pinhole(), h.rig.sensor_from_world(ti), h.world_from_model);
}

TEST(SilhouetteRegion, InsidePointsAreTheSimulatedObjectAndTheBandIsNot) {
  const Frame& f = apc_frame();
  const FeaturePredictor pred(f.model);
  const SilhouetteRegions r = truth_flir_regions(f, pred);
  ASSERT_FALSE(r.empty());
  // Against the simulator's own object mask (its pixel-centre rays): the 2x2 sub-pixel
  // points agree except along the outline.
  const cv::Mat& mask = f.sim.thermal.mask;
  auto on_object = [&](const Eigen::Vector2f& p) {
    return mask.at<std::uint8_t>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x()))) != 0;
  };
  const double in = std::count_if(r.inside.begin(), r.inside.end(), on_object) / static_cast<double>(r.inside.size());
  const double band = std::count_if(r.band.begin(), r.band.end(), on_object) / static_cast<double>(r.band.size());
  EXPECT_GT(in, 0.9);
  EXPECT_LT(band, 0.1);
  // 4 sub-pixel points per object pixel.
  const int object_pixels = cv::countNonZero(mask);
  EXPECT_NEAR(static_cast<double>(r.inside.size()) / (4.0 * object_pixels), 1.0, 0.1);
}

TEST(SilhouetteRegion, ContrastPeaksWhereTheFlirImageHasTheObject) {
  const Frame& f = apc_frame();
  const FeaturePredictor pred(f.model);
  const SilhouetteRegions r = truth_flir_regions(f, pred);
  const cv::Mat grey = grey_levels(f.inputs.data.thermal);
  auto peak = [&](const cv::Mat& image) {
    double best = -1e9;
    Eigen::Vector2d at(99, 99);
    for (double a = -6; a <= 6; a += 0.5)
      for (double b = -6; b <= 6; b += 0.5) {
        const double c = region_contrast(image, r, {a, b});
        if (c > best) best = c, at = {a, b};
      }
    EXPECT_GT(best, 10.0);  // grey levels: the warm hull stands out
    return at;
  };
  // Near the truth — a basin selector, not an estimate: the hull is not evenly warm
  // (here the peak is 1 px off in u), the fine edge term refines it.
  const Eigen::Vector2d at = peak(grey);
  EXPECT_LE(at.norm(), 1.01) << at.transpose();
  // The FLIR image moved by a known whole-pixel shift (3, -2): the peak moves with it.
  cv::Mat moved;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 3, 0, 1, -2);
  cv::warpAffine(grey, moved, shift, grey.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  const Eigen::Vector2d moved_at = peak(moved);
  EXPECT_LE((moved_at - at - Eigen::Vector2d(3, -2)).norm(), 0.51) << moved_at.transpose();
  EXPECT_EQ(region_contrast(grey, SilhouetteRegions{}, {0, 0}), 0.0);
}

TEST(MatchError, EachTermIsLowestNearTheTruth) {
  const Frame& f = apc_frame();
  const FeaturePredictor pred(f.model);
  // The object's edges alone: the FLIR term's scene part (match/flir_from_scene.h)
  // tells the rig's FLIR offset, not where the object is; it is checked below.
  MatchErrorOptions object_only;
  object_only.flir_scene.share = 0;
  const MatchError err(pred, truth_hypothesis(f), f.inputs.data, object_only);
  const ErrorTerms at = err.evaluate(MatchParams{});
  EXPECT_GT(at.range_pixels, 50);
  EXPECT_GT(at.color_samples, 50);
  EXPECT_GT(at.flir_samples, 20);
  MatchParams off{};
  off[kDx] = 0.8;  // the object 0.8 m to the right in every sensor
  const ErrorTerms moved = err.evaluate(off);
  EXPECT_LT(at.range + 0.1, moved.range);
  EXPECT_LT(at.color + 0.03, moved.color);
  EXPECT_LT(at.flir + 0.03, moved.flir);
  EXPECT_LT(at.total, moved.total);
  // Depth: only the range term sees 2 m clearly.
  MatchParams deeper{};
  deeper[kDz] = 2.0;
  EXPECT_LT(at.range + 0.2, err.evaluate(deeper).range);
  // With the scene part (the default), the FLIR term rises when the FLIR offset moves
  // 3 px and the object stays put, by more than the object's edges alone make it rise.
  const MatchError with_scene(pred, truth_hypothesis(f), f.inputs.data);
  MatchParams flir_off{};
  flir_off[kFlirDx] = 3 * truth_hypothesis(f).platform_from_model0().translation.z() /
                      truth_hypothesis(f).rig.sensor(*truth_hypothesis(f).thermal).pinhole().su;
  const double rise_scene = with_scene.evaluate(flir_off).flir - with_scene.evaluate(MatchParams{}).flir;
  const double rise_object = err.evaluate(flir_off).flir - at.flir;
  EXPECT_GT(rise_scene, 0.03);
  EXPECT_GT(rise_scene, rise_object) << rise_object;
}

// The FLIR's silhouette score is signed: the vehicle is hotter than its surroundings,
// so only a grey level rising INTO the silhouette earns. Inverting the image (a colder
// object) must then cost a lot at the truth, exactly as much as polarity -1 on the
// original, while the unsigned score cannot tell the two apart.
TEST(MatchError, FlirPolarityRewardsOnlyAHotterObject) {
  const Frame& f = apc_frame();
  const FeaturePredictor pred(f.model);
  MatchInputs inverted = f.inputs;
  cv::Mat inv;
  cv::subtract(cv::Scalar::all(255), f.inputs.data.thermal, inv);
  inverted.data.thermal = inv;
  MatchErrorOptions o;
  o.weights = {0, 0, 1};
  o.flir_scene.share = 0;       // the object's edges alone (the scene part has no polarity)
  o.optical.flir_polarity = 1;  // hotter than the background (the coarse pass's default)
  const MatchError hot(pred, truth_hypothesis(f), f.inputs.data, o);
  const MatchError cold(pred, truth_hypothesis(f), inverted.data, o);
  const double e_hot = hot.evaluate(MatchParams{}).flir, e_cold = cold.evaluate(MatchParams{}).flir;
  EXPECT_LT(e_hot + 0.1, e_cold);
  o.optical.flir_polarity = -1;
  const MatchError cold_expected(pred, truth_hypothesis(f), inverted.data, o);
  EXPECT_NEAR(cold_expected.evaluate(MatchParams{}).flir, e_hot, 0.02);
  o.optical.flir_polarity = 0;
  o.optical.flir_signed_share = 0;  // all unsigned: blind to the polarity
  const MatchError a(pred, truth_hypothesis(f), f.inputs.data, o), b(pred, truth_hypothesis(f), inverted.data, o);
  const double e_unsigned = a.evaluate(MatchParams{}).flir;
  EXPECT_NEAR(e_unsigned, b.evaluate(MatchParams{}).flir, 0.02);
  EXPECT_LE(e_unsigned, e_hot + 1e-9);  // signed earns no more than unsigned
  // Half and half (the default): per sample the mean of the two scores, so the term
  // is the mean of the unsigned and the hot-object signed terms.
  o.optical.flir_signed_share = 0.5;
  const MatchError mixed(pred, truth_hypothesis(f), f.inputs.data, o);
  EXPECT_NEAR(mixed.evaluate(MatchParams{}).flir, 0.5 * (e_unsigned + e_hot), 1e-9);
}

// The FLIR's minimum over its offset box lies at the truth (within a pixel) with the
// signed score, the pose held, on the sharp and the coarse pass's gradients.
TEST(MatchError, FlirTermAloneIsMinimalAtTheTrueOffset) {
  const Frame& f = apc_frame();
  const FeaturePredictor pred(f.model);
  const Hypothesis th = truth_hypothesis(f);
  const double z = th.platform_from_model0().translation.z();
  const Pinhole& k = th.rig.sensor(*th.thermal).pinhole();
  for (double blur : {0.7, 1.5}) {
    MatchErrorOptions o;
    o.weights = {0, 0, 1};
    o.optical.blur_px = blur;
    o.optical.flir_polarity = 1;
    const MatchError fe(pred, th, f.inputs.data, o);
    double best = 9, bu = 0, bv = 0;
    for (int a = -8; a <= 8; ++a)
      for (int b = -8; b <= 8; ++b) {
        MatchParams q{};
        q[kFlirDx] = a * z / k.su, q[kFlirDy] = b * z / k.sv;
        const double e = fe.evaluate(q).total;
        if (e < best) best = e, bu = a, bv = b;
      }
    EXPECT_LE(std::hypot(bu, bv), 1.5) << "blur " << blur << ": minimum at (" << bu << ", " << bv << ") px";
  }
}

// A model pushed behind the terrain is "occluded" everywhere; the cost keeps rising
// with the depth behind the data, so that is a slope the search descends, not a
// plateau at occluded_cost.
TEST(MatchError, RangeTermKeepsRisingBehindTheData) {
  const Frame& f = apc_frame();
  const FeaturePredictor pred(f.model);
  const MatchError err(pred, truth_hypothesis(f), f.inputs.data);
  auto range_at = [&](double dz) {
    MatchParams q{};
    q[kDz] = dz;
    return err.evaluate(q).range;
  };
  const double at = range_at(0), r3 = range_at(3), r5 = range_at(5), r6 = range_at(6);
  EXPECT_LT(at + 0.2, r3);
  EXPECT_LT(r3 + 0.02, r5);
  EXPECT_LT(r5, r6);
  EXPECT_LE(r6, 1.0);
}

TEST(MatchError, RangeTermClassifiesOmissionAndUnexplainedPixels) {
  const Frame& f = apc_frame();
  const FeaturePredictor pred(f.model);
  MatchErrorOptions object_only;
  object_only.ladar_scene.share = 0;  // the object's fit alone: the mean of its pixels' costs
  const MatchError err(pred, truth_hypothesis(f), f.inputs.data, object_only);
  MatchParams p{};
  p[kDx] = 1.5;  // model 1.5 m right: its right part sees through, the data's left part is unexplained
  MatchDetails d;
  const ErrorTerms e = err.evaluate(p, &d);
  int omission = 0, unexplained = 0;
  double cost = 0;
  for (const MatchedRangePixel& r : d.range) {
    omission += r.kind == RangeMatchKind::omission;
    unexplained += r.kind == RangeMatchKind::unexplained;
    cost += r.cost;
    if (r.kind == RangeMatchKind::omission) {
      EXPECT_TRUE(!std::isfinite(r.data_range_m) || r.data_range_m > r.model_range_m + 1.0);
    }
  }
  EXPECT_GT(omission, 5);
  EXPECT_GT(unexplained, 5);
  EXPECT_EQ(unexplained, e.range_unexplained);
  EXPECT_NEAR(e.range, cost / static_cast<double>(d.range.size()), 1e-9);
}

// The matcher's first-return prediction (model + the ground plane it rests on) against
// the simulator's true LADAR range (model + the real terrain, no noise): at the truth
// the object's lower-edge pixels return from the ground in front of it. Without the
// plane those pixels read "data in front of the model".
TEST(MatchError, RangePredictionIncludesTheGroundInFrontOfTheLowerEdge) {
  const Frame& f = apc_frame();
  const FeaturePredictor pred(f.model);
  MatchErrorOptions without;
  without.range.ground_plane = false;
  const RangeImage& true_range = f.sim.range.truth;
  struct Count {
    int model_pixels = 0, agree = 0, occluded = 0;
  };
  auto count = [&](const MatchErrorOptions& o) {
    const MatchError err(pred, truth_hypothesis(f), f.inputs.data, o);
    MatchDetails d;
    err.evaluate(MatchParams{}, &d);
    Count c;
    for (const MatchedRangePixel& r : d.range) {
      if (!std::isfinite(r.model_range_m)) continue;  // unexplained data pixels
      ++c.model_pixels;
      c.occluded += r.kind == RangeMatchKind::occluded;
      const double t = true_range.at(r.u, r.v);
      c.agree += std::isfinite(t) && std::abs(t - r.model_range_m) < 0.05;
    }
    return c;
  };
  const Count with_plane = count(MatchErrorOptions{}), no_plane = count(without);
  ASSERT_GT(with_plane.model_pixels, 100);
  EXPECT_EQ(with_plane.model_pixels, no_plane.model_pixels);  // the plane adds no pixels, it only shortens ranges
  // Flat patch under the vehicle, so the plane is the terrain there: nearly every
  // predicted first return is the true one.
  EXPECT_GE(with_plane.agree, 0.97 * with_plane.model_pixels) << with_plane.agree << " of " << with_plane.model_pixels;
  EXPECT_LT(no_plane.agree, with_plane.agree - 5);
  EXPECT_GE(no_plane.occluded, 5);
  EXPECT_LE(with_plane.occluded, no_plane.occluded / 3);
}

// Far off, the LADAR's bottom row grazes the ground at under a degree, so terrain a
// few centimetres above the plane the model rests on returns metres in front of the
// object. Those returns are the ground (RangeTermOptions::ground_band_m): checked
// against the simulator's own first-return labels, not against the matcher. The
// shared chassis meshes rest on their lowest point, so the terrain beside it rises
// above that plane (the built-ins' running gear spans the patch: none there).
TEST(MatchError, ReturnsInFrontOfTheLowerEdgeAtGroundHeightAreTheGround) {
  const std::vector<testing_meshes::SharedMesh> meshes = testing_meshes::shared_vehicle_meshes(MODELVIEW_SHARED_DIR);
  if (meshes.empty()) GTEST_SKIP() << "no shared vehicle meshes";
  int ground_pixels = 0, frames = 0;
  for (const testing_meshes::SharedMesh& mesh : meshes) {
    if (mesh.name != "sedan" && mesh.name != "van" && mesh.name != "gclass") continue;
    for (int i = 0; i < 2; ++i) {
      SimOptions base;
      base.seed = 5;
      SimOptions o = dataset_frame_options(base, i);  // terrain, bearing and heading vary per frame
      o.vehicles[0].model_path = mesh.path;
      o.vehicles[0].import = mesh.import;
      o.range_m = 170;
      const SimFrame sim = simulate_frame(o);
      const Model model = load_vehicle_models(o)[0];
      const MatchInputs in = match_inputs_from_sim(sim);
      const FeaturePredictor pred(model);
      const Hypothesis truth = Hypothesis::from_rig(*in.truth, in.world_from_model);
      MatchErrorOptions with, without;
      with.ladar_scene.share = without.ladar_scene.share = 0;  // the object's fit alone
      with.range.ground_band_m = 0.25;  // off by default
      without.range.ground_band_m = 0;
      MatchDetails dw, dn;
      const double e_with = MatchError(pred, truth, in.data, with).evaluate(MatchParams{}, &dw).range;
      const double e_without = MatchError(pred, truth, in.data, without).evaluate(MatchParams{}, &dn).range;
      ASSERT_EQ(dw.range.size(), dn.range.size());
      int here = 0;
      for (std::size_t j = 0; j < dw.range.size(); ++j) {
        if (dw.range[j].kind != RangeMatchKind::ground) {
          EXPECT_EQ(dw.range[j].kind, dn.range[j].kind);
          continue;
        }
        ++here;
        const int u = dw.range[j].u, v = dw.range[j].v;
        EXPECT_EQ(dn.range[j].kind, RangeMatchKind::occluded) << u << "," << v;
        // The simulator's noise-free first return there is not the vehicle (object id 1).
        EXPECT_NE(sim.range.mask.at<std::uint8_t>(v, u), 1) << mesh.name << " frame " << i << " pixel " << u << "," << v;
        EXPECT_DOUBLE_EQ(dw.range[j].cost, 0.0);
      }
      ground_pixels += here;
      ++frames;
      // Each such pixel cost 0.5-0.75 without the band (occluded), nothing with it.
      const double n = static_cast<double>(dw.range.size());
      EXPECT_LE(e_without - e_with, 0.75 * here / n + 1e-12);
      EXPECT_GE(e_without - e_with, 0.5 * here / n - 1e-12);
    }
  }
  if (frames == 0) GTEST_SKIP() << "none of the sedan, van, G-class meshes";
  EXPECT_GE(ground_pixels, 5) << "over " << frames << " frames";
}

// ---------------------------------------------------------------- search

TEST(Search, StartingAtTheTruthStaysWithinNoise) {
  const Frame& f = apc_frame();
  MatchOptions o;
  o.init = MatchInit::truth;
  const MatchResult r = match_frame(f.model, f.inputs, o);
  ASSERT_TRUE(r.errors);
  EXPECT_LT(r.errors->position_m, 0.15);
  EXPECT_LT(r.errors->heading_deg, 1.5);
  EXPECT_LT(r.errors->flir_px, 1.0);
  EXPECT_LT(r.errors->ladar_px, 0.5);
  EXPECT_LE(r.search.terms.total, r.search.start_terms.total);
}

TEST(Search, EachTermAlonePullsTowardTheTruth) {
  const Frame& f = apc_frame();
  const Hypothesis truth = truth_hypothesis(f);
  const double z = truth.platform_from_model0().translation.z();
  const FeaturePredictor pred(f.model);
  struct Case {
    const char* name;
    MatchWeights w;
    std::vector<int> free;
    MatchParams start;
  };
  MatchParams range_start{}, color_start{}, flir_start{};
  range_start[kDz] = 1.5, range_start[kDx] = 0.5;
  color_start[kDx] = -0.4, color_start[kDy] = 0.2, color_start[kDheading] = 6 * kDeg;
  flir_start[kFlirDx] = 2.5 * z / fort_carson::flir().su, flir_start[kFlirDy] = -2 * z / fort_carson::flir().sv;
  const std::vector<Case> cases = {{"range", {1, 0, 0}, {kDx, kDy, kDz}, range_start},
                                   {"color", {0, 1, 0}, {kDx, kDy, kDheading}, color_start},
                                   {"flir", {0, 0, 1}, {kFlirDx, kFlirDy}, flir_start}};
  for (const Case& c : cases) {
    // The whole pipeline (coarse then fine gradients) from the moved start, one sensor only.
    MatchInputs in = f.inputs;
    in.rig = truth.rig_at(c.start);
    MatchOptions o;
    o.init = MatchInit::pose;
    o.error.weights = c.w;
    MatchParamMask m{};
    for (int i : c.free) m[i] = true;
    o.free = m;
    const MatchResult r = match_frame(f.model, in, o);
    ASSERT_TRUE(r.errors && r.start_errors);
    const PoseErrors& before = *r.start_errors;
    const PoseErrors& after = *r.errors;
    SCOPED_TRACE(c.name);
    EXPECT_LT(r.search.terms.total, r.search.start_terms.total);
    if (std::string(c.name) == "flir") {
      EXPECT_LT(after.flir_px, 1.0);
      EXPECT_GT(before.flir_px, 3.0);
    } else {
      EXPECT_LT(after.position_m, 0.35 * before.position_m);
    }
    if (std::string(c.name) == "color") {
      EXPECT_LT(after.heading_deg, 3.0);
    }
  }
  (void)pred;
  (void)z;
}

TEST(Search, VehicleAbsentGivesAClearlyWorseBestError) {
  const SimOptions o = frame_options("apc", 100, 12, 11);
  const Frame& f = apc_frame();
  const MatchInputs absent = vehicle_absent_inputs(o);
  MatchOptions mo;
  mo.init = MatchInit::perturb;
  mo.seed = 3;
  const MatchResult with = match_frame(f.model, f.inputs, mo);
  const MatchResult without = match_frame(f.model, absent, mo);
  std::printf("best error with the vehicle %.3f (range %.3f color %.3f flir %.3f), without %.3f (range %.3f color %.3f flir %.3f)\n",
              with.search.terms.total, with.search.terms.range, with.search.terms.color, with.search.terms.flir,
              without.search.terms.total, without.search.terms.range, without.search.terms.color,
              without.search.terms.flir);
  EXPECT_GT(without.search.terms.total, with.search.terms.total + 0.15);
  EXPECT_GT(without.search.terms.range, with.search.terms.range + 0.3);
}

TEST(Search, IsDeterministicForASeed) {
  const Frame& f = apc_frame();
  MatchOptions o;
  o.init = MatchInit::perturb;
  o.seed = 9;
  const MatchResult a = match_frame(f.model, f.inputs, o);
  const MatchResult b = match_frame(f.model, f.inputs, o);
  EXPECT_EQ(a.search.params, b.search.params);
  EXPECT_EQ(a.search.evaluations, b.search.evaluations);
}

TEST(Search, HeadingRestartsRecoverAStartFarOffInHeading) {
  // A start 14 deg off in heading (and 0.4 m across): the coarse pass also runs from
  // +-10 deg about it, and the best coarse result is refined.
  const Frame& f = apc_frame();
  const Hypothesis truth = truth_hypothesis(f);
  MatchParams s{};
  s[kDheading] = 14 * kDeg, s[kDx] = 0.4;
  MatchInputs in = f.inputs;
  in.rig = truth.rig_at(s);
  MatchOptions o;
  o.init = MatchInit::pose;
  o.restarts = 0;
  const MatchResult single = match_frame(f.model, in, o);
  o.restarts = 1;
  const MatchResult multi = match_frame(f.model, in, o);
  const MatchResult again = match_frame(f.model, in, o);
  ASSERT_TRUE(single.errors && multi.errors);
  std::printf("single start: %.3f m %.2f deg total %.4f (%d evaluations); restarts: %.3f m %.2f deg total %.4f (%d)\n",
              single.errors->position_m, single.errors->heading_deg, single.search.terms.total, single.search.evaluations,
              multi.errors->position_m, multi.errors->heading_deg, multi.search.terms.total, multi.search.evaluations);
  EXPECT_GT(multi.search.evaluations, single.search.evaluations);
  // Within a hair: the offset scan keeps its re-run by the match error minus the FLIR
  // region score (MatchOptions::flir_region_scan), so the plain total can differ a little.
  EXPECT_LE(multi.search.terms.total, single.search.terms.total + 0.002);
  EXPECT_LT(multi.errors->position_m, 0.25);
  EXPECT_LT(multi.errors->heading_deg, 2.0);
  EXPECT_EQ(multi.search.params, again.search.params);  // deterministic
}

TEST(Search, OffsetScanNeverRaisesTheMatchError) {
  const Frame& f = apc_frame();
  MatchOptions o;
  o.init = MatchInit::perturb;
  o.seed = 5;
  // Without the FLIR region score, whose acceptance rule is the match error minus that
  // score (FlirOffsetScanFindsAnOffsetSixPixelsOff below).
  o.flir_region_scan = false;
  o.offset_scan = false;
  const MatchResult plain = match_frame(f.model, f.inputs, o);
  o.offset_scan = true;
  const MatchResult scanned = match_frame(f.model, f.inputs, o);
  EXPECT_LE(scanned.search.terms.total, plain.search.terms.total + 1e-12);
  EXPECT_GE(scanned.search.evaluations, plain.search.evaluations + 17 * 17);
}

// Only the FLIR offset free, started 6 px and 5.7 px off (three of the local search's
// 2 px steps): the offset scans find it over the whole box.
TEST(Search, FlirOffsetScanFindsAnOffsetSixPixelsOff) {
  const Frame& f = apc_frame();
  const Hypothesis th = truth_hypothesis(f);
  const double z = th.platform_from_model0().translation.z();
  const Pinhole& kf = th.rig.sensor(*th.thermal).pinhole();
  for (const Eigen::Vector2d& off_px : {Eigen::Vector2d(6, 0), Eigen::Vector2d(-4, 4)}) {
    MatchParams off{};
    off[kFlirDx] = off_px.x() * z / kf.su, off[kFlirDy] = off_px.y() * z / kf.sv;
    MatchInputs in = f.inputs;
    in.rig = th.rig_at(off);
    MatchOptions o;
    o.init = MatchInit::pose;
    MatchParamMask only_flir{};
    only_flir[kFlirDx] = only_flir[kFlirDy] = true;
    o.free = only_flir;
    const MatchResult r = match_frame(f.model, in, o);
    ASSERT_TRUE(r.errors && r.start_errors);
    EXPECT_NEAR(r.start_errors->flir_px, off_px.norm(), 0.05);
    EXPECT_LT(r.errors->flir_px, 0.75) << off_px.transpose();
    EXPECT_EQ(r.errors->position_m, 0.0);  // the pose locked
  }
}

// The range stage: a start 3 m too deep and 1 m off across (and 12 deg in heading)
// is brought back by the range term alone before the restarts; the whole match
// ends within the benchmark's tolerance, and the stage is counted in the evaluations.
TEST(Search, RangeStageRecoversAStartMetresOffInDepth) {
  const Frame& f = apc_frame();
  const Hypothesis th = truth_hypothesis(f);
  MatchParams off{};
  off[kDx] = 1.0, off[kDz] = 3.0, off[kDheading] = 12 * kDeg;
  MatchInputs in = f.inputs;
  in.rig = th.rig_at(off);
  MatchOptions o;
  o.init = MatchInit::pose;
  ASSERT_TRUE(o.range_stage);
  const MatchResult r = match_frame(f.model, in, o);
  ASSERT_TRUE(r.errors);
  EXPECT_LT(r.errors->position_m, 0.25);
  EXPECT_LT(r.errors->heading_deg, 2.0);
  o.range_stage = false;
  const MatchResult without = match_frame(f.model, in, o);
  EXPECT_NE(r.search.evaluations, without.search.evaluations);
}

// The range stage's restarts: a start 24 deg off in heading and 0.8 m across; the
// range stage also runs from the start turned by +-15 deg, and the lowest range term's
// result goes on. On this frame a single range stage recovers as well (its range basin
// is wide); on the benchmark's seed 3, 2 frames were recovered only with the restarts.
TEST(Search, RangeStageRestartsRecoverAStartFarOffInHeading) {
  const Frame& f = apc_frame();
  const Hypothesis th = truth_hypothesis(f);
  MatchParams off{};
  off[kDx] = 0.8, off[kDheading] = -24 * kDeg;
  MatchInputs in = f.inputs;
  in.rig = th.rig_at(off);
  MatchOptions o;
  o.init = MatchInit::pose;
  ASSERT_EQ(o.range_stage_restarts, 1);
  const MatchResult r = match_frame(f.model, in, o);
  o.range_stage_restarts = 0;
  const MatchResult single = match_frame(f.model, in, o);
  ASSERT_TRUE(r.errors && single.errors);
  std::printf("range stage from 3 headings: %.3f m %.2f deg (%d evaluations); from the start only: %.3f m %.2f deg (%d)\n",
              r.errors->position_m, r.errors->heading_deg, r.search.evaluations, single.errors->position_m,
              single.errors->heading_deg, single.search.evaluations);
  EXPECT_LT(r.errors->position_m, 0.25);
  EXPECT_LT(r.errors->heading_deg, 2.0);
  EXPECT_GT(r.search.evaluations, single.search.evaluations);
}

// Cancelling ends a long run early with a cancelled result. How soon it ends (the
// 100 ms target) is a speed figure: bench_match's BM_CancelLatency measures it.
TEST(MatchJob, CancellingEndsTheRunEarlyWithACancelledResult) {
  const Frame& f = apc_frame();
  const SimScene s = scene_from_sim(f.sim, f.model);
  MatchOptions o;
  o.init = MatchInit::headings;  // many searches: long enough to be cancelled in the middle
  o.headings = 36;
  MatchJob job(s.scene, s.data, o);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ASSERT_FALSE(job.done());
  job.cancel();
  const MatchResult r = job.wait();
  EXPECT_TRUE(r.search.cancelled);
}

// A cancel during the coarse pass's restarts (the sink's first step) marks the whole
// result cancelled, although the restart the stages keep ran to its end (session 20:
// the last stage's SearchResult said "not cancelled").
TEST(MatchJob, ACancelDuringTheRestartsMarksTheResultCancelled) {
  const Frame& f = apc_frame();
  const SimScene s = scene_from_sim(f.sim, f.model);
  MatchOptions o;
  o.init = MatchInit::pose;  // this scene has no truth to perturb
  o.restarts = 3;
  std::atomic<bool> cancel{false};
  const MatchResult r = run_match(s.scene, s.data, o, [&](const TraceStep&) { cancel.store(true); }, &cancel);
  EXPECT_TRUE(r.search.cancelled);
  const MatchResult full = run_match(s.scene, s.data, o);
  EXPECT_FALSE(full.search.cancelled);
  EXPECT_LT(r.search.evaluations, full.search.evaluations);
}

// ---------------------------------------------------------------- stages

// The search's trap on detailed meshes: the object slid across the line of sight with
// the LADAR and FLIR offsets compensating, so those images are as at the truth and only
// the colour image (and the scene parts) disagree. The rig's calibration (the start)
// is itself 0.4 LADAR px off the truth. The calibration return must bring the result
// back within the success rule; without it the result stays where it was.
TEST(MatchStages, CalibrationReturnUndoesTheObjectAndTheLadarOffsetSlidTogether) {
  const Frame& f = apc_frame();
  const Hypothesis truth = truth_hypothesis(f);
  const Pinhole& kl = truth.rig.sensor(*truth.range).pinhole();
  const double z = truth.depth_m();
  MatchParams calibration_error{};
  calibration_error[kLadarDx] = 0.4 * z / kl.su;
  const Hypothesis start = truth.moved_to(calibration_error);
  const double slide_m = 1.5 * z / kl.su;  // 1.5 LADAR pixels, metres
  for (bool enabled : {true, false}) {
    MatchOptions o;
    o.calibration_return = enabled;
    MatchStages stages(matched_predictor(f.model, start, o), f.inputs, o, start, nullptr);
    SearchResult slid;
    slid.params[kDx] = slide_m, slid.params[kLadarDx] = -slide_m, slid.params[kFlirDx] = -slide_m;
    slid.terms = stages.match_error().evaluate(slid.params);
    const MatchParams before = slid.params;
    stages.calibration_return(slid, {});
    const PoseErrors e = pose_errors(truth, start.rig_at(slid.params));
    if (enabled) {
      EXPECT_LT(e.position_m, 0.25) << "the object should be back on its colour edges";
      EXPECT_LT(e.ladar_px, 0.5);
      EXPECT_LT(slid.terms.total, stages.match_error().evaluate(before).total);
    } else {
      EXPECT_EQ(slid.params, before);
      EXPECT_NEAR(e.position_m, slide_m, 1e-9);
    }
  }
}

// A result left 2.5 degrees off in heading (the rest at the truth), as a search from 15
// degrees off leaves one in a neighbouring basin: the heading return searches again from
// it turned either way and keeps what ends lower, and reports the loser as a rival.
TEST(MatchStages, HeadingReturnSearchesAgainFromTheResultTurnedEitherWay) {
  const Frame& f = apc_frame();
  const Hypothesis truth = truth_hypothesis(f);
  for (double turn_deg : {2.5, 0.0}) {
    MatchOptions o;
    o.heading_return_deg = turn_deg;
    MatchStages stages(matched_predictor(f.model, truth, o), f.inputs, o, truth, nullptr);
    SearchResult off;
    off.params[kDheading] = 2.5 * kDeg;
    off.terms = stages.match_error().evaluate(off.params);
    const MatchParams before = off.params;
    stages.heading_return(off, {});
    const PoseErrors e = pose_errors(truth, truth.rig_at(off.params));
    if (turn_deg > 0) {
      EXPECT_LT(e.heading_deg, 1.0);
      EXPECT_LT(off.terms.total, stages.match_error().evaluate(before).total);
      EXPECT_EQ(stages.rivals().size(), 2u);  // one per turn
    } else {
      EXPECT_EQ(off.params, before);
      EXPECT_TRUE(stages.rivals().empty());
    }
  }
}

// ---------------------------------------------------------------- confidence

// The search started at the truth of the APC frame, and its match error.
struct AtTruth {
  MatchError error;
  SearchResult result;
  SearchOptions search;
};
const AtTruth& at_truth() {
  static const AtTruth a = [] {
    const Frame& f = apc_frame();
    const Hypothesis h = truth_hypothesis(f);
    static const FeaturePredictor pred(f.model);
    MatchError e(pred, h, f.inputs.data, MatchErrorOptions{});
    SearchOptions so = default_search_options(h);
    SearchResult r = local_search(e, so);
    return AtTruth{std::move(e), r, so};
  }();
  return a;
}

TEST(Confidence, AMatchAtTheTruthIsMatchedWithSigmasInsideTheSuccessRule) {
  const AtTruth& a = at_truth();
  const MatchConfidence c = assess_match(a.error, a.result, a.search.free, a.search.floor_steps, {});
  EXPECT_EQ(c.verdict, MatchVerdict::matched) << c.reason;
  EXPECT_LT(std::hypot(c.sigma[kDx], c.sigma[kDy], c.sigma[kDz]), 0.25);
  EXPECT_LT(c.sigma[kDheading], 2.0);  // degrees
  EXPECT_GT(c.sigma[kDx], 0);
  // The colour scales are held by default: no sigma.
  EXPECT_FALSE(a.search.free[kColorSuScale]);
  EXPECT_TRUE(std::isnan(c.sigma[kColorSuScale]));
  int free = 0;
  for (bool b : a.search.free) free += b;
  EXPECT_EQ(c.evaluations, 2 * free);
}

TEST(Confidence, ARivalBasinAsGoodButAMetreAwayMakesItAmbiguousInPosition) {
  const AtTruth& a = at_truth();
  RivalBasin rival{a.result.params, a.result.terms.total};
  rival.params[kDx] += 1.0;
  const MatchConfidence c = assess_match(a.error, a.result, a.search.free, a.search.floor_steps, {rival});
  EXPECT_EQ(c.verdict, MatchVerdict::ambiguous);
  EXPECT_NE(std::find(c.ambiguous_in.begin(), c.ambiguous_in.end(), "position"), c.ambiguous_in.end()) << c.reason;
  // A rival clearly worse than the best is no rival.
  rival.total += 0.05;
  EXPECT_EQ(assess_match(a.error, a.result, a.search.free, a.search.floor_steps, {rival}).verdict, MatchVerdict::matched);
}

TEST(Confidence, AParameterNoTermSeesIsFlatAndNamed) {
  const Frame& f = apc_frame();
  const Hypothesis h = truth_hypothesis(f);
  const FeaturePredictor pred(f.model);
  MatchErrorOptions eo;
  eo.weights.flir = 0;  // the FLIR offset then changes nothing
  const MatchError e(pred, h, f.inputs.data, eo);
  const SearchOptions so = default_search_options(h);
  SearchResult r;
  r.terms = e.evaluate(MatchParams{});
  MatchParamMask mask = so.free;
  mask[kFlirDx] = mask[kFlirDy] = true;
  const MatchConfidence c = assess_match(e, r, mask, so.floor_steps, {});
  EXPECT_TRUE(std::isinf(c.sigma[kFlirDx]));
  EXPECT_EQ(c.verdict, MatchVerdict::ambiguous);
  EXPECT_NE(std::find(c.ambiguous_in.begin(), c.ambiguous_in.end(), "flir_offset"), c.ambiguous_in.end()) << c.reason;
}

TEST(Confidence, TheModelFiveMetresOffItsDataIsNoMatch) {
  const AtTruth& a = at_truth();
  SearchResult off = a.result;
  off.params[kDx] += 5.0;
  off.terms = a.error.evaluate(off.params);
  ASSERT_GT(off.terms.range, 0.7) << "the model five metres off should leave the LADAR data unexplained";
  const MatchConfidence c = assess_match(a.error, off, a.search.free, a.search.floor_steps, {});
  EXPECT_EQ(c.verdict, MatchVerdict::no_match) << c.reason;
}

TEST(Confidence, TooFewLadarPixelsOnTheModelMakeItAmbiguousInPositionAndHeading) {
  const AtTruth& a = at_truth();
  const int pixels = a.result.terms.range_pixels;
  ASSERT_GT(pixels, 0);
  ConfidenceOptions o;
  o.min_range_pixels = pixels;  // exactly enough
  EXPECT_EQ(assess_match(a.error, a.result, a.search.free, a.search.floor_steps, {}, o).verdict, MatchVerdict::matched);
  o.min_range_pixels = pixels + 1;  // one short
  const MatchConfidence c = assess_match(a.error, a.result, a.search.free, a.search.floor_steps, {}, o);
  EXPECT_EQ(c.verdict, MatchVerdict::ambiguous);
  EXPECT_EQ(c.ambiguous_in, (std::vector<std::string>{"position", "heading"})) << c.reason;
  EXPECT_NE(c.reason.find(std::to_string(pixels) + " LADAR pixels on the model"), std::string::npos) << c.reason;
}

TEST(Confidence, ARangeTermAboveTheDoubtLevelMakesItAmbiguousInPosition) {
  const AtTruth& a = at_truth();
  const double range = a.result.terms.range;
  ASSERT_GT(range, 0.01);
  ConfidenceOptions o;
  o.doubt_range_term = range + 0.001;
  EXPECT_EQ(assess_match(a.error, a.result, a.search.free, a.search.floor_steps, {}, o).verdict, MatchVerdict::matched);
  o.doubt_range_term = range - 0.001;
  const MatchConfidence c = assess_match(a.error, a.result, a.search.free, a.search.floor_steps, {}, o);
  EXPECT_EQ(c.verdict, MatchVerdict::ambiguous);
  EXPECT_EQ(c.ambiguous_in, std::vector<std::string>{"position"}) << c.reason;
  EXPECT_NE(c.reason.find("explains the range data poorly"), std::string::npos) << c.reason;
}

TEST(Confidence, AnOffsetMovedBeyondTheRigsCalibrationIsDoubtedWithItsMove) {
  const AtTruth& a = at_truth();
  const Hypothesis& h = a.error.hypothesis();
  const Pinhole& k = h.rig.sensor(*h.range).pinhole();
  const double z = h.moved_to(a.result.params).depth_m();
  // The result's LADAR offset moved 2 px (3-4-5: 1.2 px across, 1.6 px down) from the
  // start, the rig's calibration; 1 px is allowed by default.
  SearchResult moved = a.result;
  moved.params[kLadarDx] = 1.2 * z / k.su, moved.params[kLadarDy] = 1.6 * z / k.sv;
  moved.terms = a.error.evaluate(moved.params);
  const MatchConfidence c = assess_match(a.error, moved, a.search.free, a.search.floor_steps, {});
  EXPECT_EQ(c.verdict, MatchVerdict::ambiguous);
  EXPECT_NE(std::find(c.ambiguous_in.begin(), c.ambiguous_in.end(), "ladar_offset"), c.ambiguous_in.end()) << c.reason;
  EXPECT_NE(c.reason.find("ladar_offset moved 2.00 px from the rig's calibration (at most 1.00)"), std::string::npos) << c.reason;
  // Allowed 2.1 px, the same move is no calibration doubt.
  ConfidenceOptions o;
  o.ladar_calibration_px = 2.1;
  EXPECT_EQ(assess_match(a.error, moved, a.search.free, a.search.floor_steps, {}, o).reason.find("moved"), std::string::npos);
}

// ---------------------------------------------------------------- trace

TEST(Trace, EveryAcceptedStepIsALineThatRoundTripsAndReplays) {
  const Frame& f = apc_frame();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "mv_match_trace_test";
  std::filesystem::remove_all(dir);  // a failed earlier run may have left a trace
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "trace.jsonl").string();
  MatchOptions o;
  o.init = MatchInit::perturb;
  o.seed = 4;
  MatchResult r;
  {
    TraceWriter w(path);
    r = match_frame(f.model, f.inputs, o, w.sink());
    EXPECT_FALSE(std::filesystem::exists(path));  // only the temporary until close()
    w.close();
  }
  const std::vector<TraceStep> steps = load_trace(path);
  // One "start" line per pass shown (the coarse and the fine pass, or the fine pass
  // alone when the candidate from the range stage wins), the first line of each kept
  // re-run ("offset scan", "calibration return", "heading return": the point it jumped
  // to), one line per accepted move, and nothing else.
  const auto starts = std::count_if(steps.begin(), steps.end(), [](const TraceStep& t) { return t.phase == "start"; });
  const auto jumps = std::count_if(steps.begin(), steps.end(),
                                   [](const TraceStep& t) {
                                     return t.phase == "offset scan" || t.phase == "calibration return" || t.phase == "heading return";
                                   });
  EXPECT_GE(starts, 1);
  EXPECT_LE(starts, 2);
  EXPECT_LE(jumps, 4);  // offset scan, calibration return, a heading return each way
  ASSERT_EQ(static_cast<int>(steps.size()), static_cast<int>(starts + jumps) + r.search.accepted_steps);
  EXPECT_EQ(steps.front().phase, "start");
  EXPECT_FALSE(steps.back().matched.color.empty());
  EXPECT_FALSE(steps.back().matched.range.empty());
  // The last step is the result.
  EXPECT_NEAR(steps.back().terms.total, r.search.terms.total, 1e-9);
  EXPECT_TRUE(steps.back().platform_from_world.is_approx(r.rig.platform_from_world(), 1e-9));
  // Errors fall along the accepted steps of one pass.
  for (std::size_t k = 2; k < steps.size(); ++k)
    if (steps[k].step == steps[k - 1].step + 1 && steps[k].phase == steps[k - 1].phase) {
      EXPECT_LT(steps[k].terms.total, steps[k - 1].terms.total + 1e-12) << k;
    }
  // Round trip of one line.
  const TraceStep again = trace_step_from_json(trace_step_to_json(steps.back()));
  EXPECT_EQ(again.params, steps.back().params);
  EXPECT_EQ(again.matched.color.size(), steps.back().matched.color.size());
  // A scene at the last step has the result's rig.
  Scene scene = default_scene();
  const Scene at = scene_at_trace_step(scene, steps.back());
  const Rig rig = at.rig();
  EXPECT_TRUE(rig.sensor_from_world(1).is_approx(r.rig.sensor_from_world(1), 1e-9));
  EXPECT_TRUE(rig.sensor_from_world(2).is_approx(r.rig.sensor_from_world(2), 1e-9));
  std::filesystem::remove_all(dir);
}

TEST(Trace, BadLineNamesTheFileAndLine) {
  try {
    trace_step_from_json("{\"step\": 1}", "t.jsonl", 7);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "t.jsonl");
    EXPECT_EQ(e.key(), "line 7");
  }
}

// ---------------------------------------------------------------- bad input

TEST(BadInput, SceneWithoutAModelIsAnInputError) {
  Scene s = default_scene();
  s.models.clear();
  SceneData d;
  EXPECT_THROW(run_match(s, d, MatchOptions{}), InputError);
}

TEST(BadInput, ModelOutsideEverySensorsViewIsAnInputError) {
  const Frame& f = apc_frame();
  MatchInputs in = f.inputs;
  Rigid3 away = in.rig.platform_from_world();
  away.translation.x() += 500;  // far to the right of every field of view
  in.rig.set_platform_from_world(away);
  try {
    match_frame(f.model, in, MatchOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outside every sensor's view"), std::string::npos) << e.what();
  }
}

TEST(BadInput, AllEmptyRangeDataIsAnInputErrorAndNoResultIsWritten) {
  const Frame& f = apc_frame();
  Scene scene = default_scene();
  SceneData data;
  data.models.push_back(f.model);
  data.images["color"] = f.inputs.data.color;
  data.ranges["ladar"] = RangeImage::no_returns(120, 24);
  const std::string out = (std::filesystem::temp_directory_path() / "mv_match_never_written.yaml").string();
  std::filesystem::remove(out);
  try {
    const MatchResult r = run_match(scene, data, MatchOptions{});
    save_match_result(r, out);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no returns"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(BadInput, PerturbWithoutTruthIsAnInputError) {
  const Frame& f = apc_frame();
  MatchInputs in = f.inputs;
  in.truth.reset();
  MatchOptions o;
  o.init = MatchInit::perturb;
  EXPECT_THROW(match_frame(f.model, in, o), InputError);
}

// ---------------------------------------------------------------- result file

TEST(RunMatch, ResultIsASceneWithTheRefinedRigThatLoadsBack) {
  const Frame& f = apc_frame();
  auto [scene, data] = scene_from_sim(f.sim, f.model);
  GroundTruth t;
  t.platform_from_world = f.sim.rig.platform_from_world();
  for (const RigSensor& s : f.sim.rig.sensors()) t.sensor_from_platform[s.name] = s.sensor_from_platform;
  scene.truth = t;
  MatchOptions o;
  o.init = MatchInit::perturb;
  o.seed = 2;
  const MatchResult r = run_match(scene, data, o);
  const std::string out = (std::filesystem::temp_directory_path() / "mv_match_result_test.yaml").string();
  save_match_result(r, out);
  const Scene back = load_scene(out);
  const Rig rig = back.rig();
  for (std::size_t i = 0; i < rig.sensors().size(); ++i)
    EXPECT_TRUE(rig.sensor_from_world(i).is_approx(r.rig.sensor_from_world(i), 1e-9)) << i;
  ASSERT_TRUE(r.errors);
  ASSERT_TRUE(r.start_errors);
  EXPECT_LT(r.errors->position_m, r.start_errors->position_m);
  std::filesystem::remove(out);
}

// ---------------------------------------------------------------- real imagery

TEST(ImageAlignment, RecoversAKnownThermalShiftOnTnoPairs) {
  const std::filesystem::path root = std::filesystem::path(MODELVIEW_SHARED_DIR) / "data" / "tno-vis-ir";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no ../shared/data/tno-vis-ir";
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"tank/Vis.tif", "tank/LWIR.tif"},
      {"Athena_images/APC_1/view_1/VIS_fk_06_005.bmp", "Athena_images/APC_1/view_1/IR_fk_06_005.bmp"},
      {"Athena_images/APC_1/view_2/VIS_fk_ref_01_005.bmp", "Athena_images/APC_1/view_2/IR_fk_ref_01_005.bmp"},
      {"Athena_images/APC_1/view_3/VIS_fk_ref_02_005.bmp", "Athena_images/APC_1/view_3/IR_fk_ref_02_005.bmp"},
      {"Athena_images/APC_4/VIS_fennek01_005.bmp", "Athena_images/APC_4/IR_fennek01_005.bmp"},
      {"Triclobs_images/soldiers_with_jeep/Jeep_Vis.bmp", "Triclobs_images/soldiers_with_jeep/Jeep_IR.bmp"},
  };
  const std::vector<Eigen::Vector2d> shifts = {{5.0, -3.0}, {-7.5, 2.0}, {2.5, 7.0}, {-4.0, -6.5}};
  int total = 0, consistent = 0, absolute = 0;
  for (const auto& [vis, ir] : pairs) {
    const cv::Mat a = read_image_file((root / vis).string()), b = read_image_file((root / ir).string());
    cv::Mat ga, gb;
    if (a.channels() == 3) cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY); else ga = a;
    if (b.channels() == 3) cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY); else gb = b;
    // What the search finds with no shift applied: the pair's own residual offset as
    // the optical term sees it (the camera's registration is not perfect to the pixel,
    // and visible and thermal edges of one object need not coincide).
    const Eigen::Vector2d own = align_images(ga, gb, ImageAlignmentOptions{}).shift_px;
    for (const Eigen::Vector2d& s : shifts) {
      const ImageAlignment r = align_images(ga, shift_image(gb, s), ImageAlignmentOptions{});
      const double err = (r.shift_px - s).norm(), rel = (r.shift_px - s - own).norm();
      std::printf("%-48s own (%5.2f, %5.2f) shift (%4.1f, %4.1f) found (%6.2f, %6.2f) error %5.2f px, after own %5.2f px\n",
                  ir.c_str(), own.x(), own.y(), s.x(), s.y(), r.shift_px.x(), r.shift_px.y(), err, rel);
      ++total;
      consistent += rel <= 0.5;
      absolute += err <= 1.0;
    }
  }
  std::printf("within 1 px of the applied shift: %d/%d; within 0.5 px of applied + own offset: %d/%d\n", absolute, total,
              consistent, total);
  // The applied shift must be recovered on top of the pair's own offset on most pairs.
  EXPECT_GE(consistent, total * 3 / 4);
}

TEST(ImageAlignment, RecoversAShiftBetweenTwoRenderingsOfOneScene) {
  const Frame& f = apc_frame();
  // The colour image against the same image shifted by a known amount: exact answer.
  cv::Mat grey;
  cv::cvtColor(f.inputs.data.color, grey, cv::COLOR_RGB2GRAY);
  const Eigen::Vector2d s(3.25, -5.5);
  const ImageAlignment r = align_images(grey, shift_image(grey, s), ImageAlignmentOptions{});
  EXPECT_NEAR(r.shift_px.x(), s.x(), 0.2);
  EXPECT_NEAR(r.shift_px.y(), s.y(), 0.2);
}

}  // namespace
}  // namespace mv
