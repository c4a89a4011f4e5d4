// bench_match: coregistration accuracy and speed (issue 5).
//
//   bench_match --accuracy [--frames 60] [--seed 1] [--options FILE] [--set key=value ...]
//       Simulates the frames (all built-in vehicles in turn, 80-150 m, 08:00 / 12:00 /
//       16:00), perturbs the truth (±1 m across and down, ±3 m depth, ±15° heading,
//       ±2° pitch and roll, ±4 px FLIR, ±1 px LADAR; seeded per frame) and runs: the
//       full match, range only, optical only and (when built with Open3D) a
//       point-to-plane ICP baseline. Prints one table. The match options are
//       match/match_options.h's (bench_match --accuracy --help lists the modes).
//   bench_match [Google Benchmark flags]
//       One match-error evaluation at the Fort Carson preset on one core, and one whole
//       search (median per frame).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <iostream>
#include <map>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/cli_checks.h"
#include "apps/match_options_file.h"
#include "geometry/error.h"
#include "geometry/range_projection.h"
#include "match/flir_from_scene.h"
#include "match/match_stages.h"
#include "match/silhouette_region.h"
#include "testing/shared_meshes.h"
#include "testing/sim_match_inputs.h"
#include "model/builtin.h"
#include "raycast/ray_scene.h"

#ifdef MV_HAVE_OPEN3D
#include <open3d/Open3D.h>
#endif

namespace mv {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kLadarSigmaM = 0.3048;  // 1 ft (geometry/fort_carson.h)

SimOptions builtin_frame_options(int i, std::uint64_t seed) {
  SimOptions base;
  base.seed = seed;
  SimOptions o = dataset_frame_options(base, i);  // seed, heading, range 80-150 m, bearing vary per frame
  const char* vehicles[3] = {"apc", "tank", "truck"};
  o.vehicles[0] = SimVehicle{};
  o.vehicles[0].builtin = vehicles[i % 3];
  const double hours[3] = {8.0, 12.0, 16.0};  // morning, noon, evening
  o.time_hours = hours[(i / 3) % 3];
  return o;
}

// The models of `--frames-from users`: every shared mesh present, then the built-ins.
std::vector<SimVehicle> user_vehicles() {
  std::vector<SimVehicle> v;
  for (const testing_meshes::SharedMesh& m : testing_meshes::shared_vehicle_meshes(MODELVIEW_SHARED_DIR)) {
    SimVehicle s;
    s.model_path = m.path;
    s.import = m.import;
    v.push_back(s);
  }
  for (const char* b : {"apc", "tank", "truck"}) {
    SimVehicle s;
    s.builtin = b;
    v.push_back(s);
  }
  return v;
}

// Frame i of the users' set: model i mod N; heading all around, range 60-200 m and
// bearing drawn per frame; the three times of day in turn per pass over the models.
SimOptions user_frame_options(int i, std::uint64_t seed) {
  static const std::vector<SimVehicle> vehicles = user_vehicles();
  SimOptions base;
  base.seed = seed;
  SimOptions o = dataset_frame_options(base, i);  // heading 0-360, bearing, the frame's seed
  const int n = static_cast<int>(vehicles.size());
  o.vehicles[0] = vehicles[static_cast<std::size_t>(i % n)];
  std::mt19937_64 rng(o.seed ^ 0x5eed5eedULL);
  o.range_m = std::uniform_real_distribution<double>(60, 200)(rng);
  const double hours[3] = {8.0, 12.0, 16.0};
  o.time_hours = hours[(i / n) % 3];
  return o;
}

SimOptions frame_options(const std::string& set, int i, std::uint64_t seed) {
  return set == "users" ? user_frame_options(i, seed) : builtin_frame_options(i, seed);
}

std::string vehicle_name(const SimVehicle& v) {
  return v.model_path.empty() ? v.builtin : std::filesystem::path(v.model_path).stem().string();
}

// Benchmark frame i: its options, the simulated frame, the vehicle's model and the
// frame as matcher inputs.
struct BenchFrame {
  SimOptions options;
  SimFrame sim;
  Model model;
  MatchInputs inputs;
};
// noise_scale multiplies every sensor's noise (1 = the simulator's defaults; 0 = noise-free
// frames, which tell an objective's bias from the estimation error the noise alone causes).
BenchFrame load_bench_frame(const std::string& set, int i, std::uint64_t seed, double noise_scale) {
  BenchFrame b;
  b.options = frame_options(set, i, seed);
  b.options.color_noise_dn *= noise_scale;
  b.options.thermal_netd_k *= noise_scale;
  b.options.ladar_sigma_m *= noise_scale;
  b.sim = simulate_frame(b.options);
  b.model = load_vehicle_models(b.options)[0];
  b.inputs = match_inputs_from_sim(b.sim);
  return b;
}

struct Outcome {
  PoseErrors e;
  double seconds = 0;
  bool success = false;
  std::string model;  // the frame's vehicle (vehicle_name)
  MatchVerdict verdict = MatchVerdict::matched;
  std::string flagged;  // the confidence's ambiguous parameters, comma-separated
  ErrorTerms terms;     // the match error at the result
  std::string reason;   // the verdict's reason (MatchConfidence::reason)
  double ladar_moved_px = 0, flir_moved_px = 0;  // the offsets' move from the start, pixels at the start's depth
  std::uint64_t visibility_hits = 0, visibility_misses = 0;  // MatchResult's view-cell lookups
  double range_m = 0; // the frame's range
};

struct Variant {
  std::string name;
  std::vector<Outcome> runs;
  bool judges_flir = true, judges_ladar = true;
};

// What the command line sets for every mode (no environment variables): the match
// options the modes start from (--options FILE, --set key=value: the names of
// match/match_options.h) and the diagnostics' switches.
struct BenchSettings {
  MatchOptions base;
  std::string frames_from = "builtin";  // "builtin": apc, tank, truck, 80-150 m; "users": the shared meshes too, 60-200 m
  bool diag_truth_only = false;   // --diag: only the search from the truth (the objective's bias)
  std::string grid_png;           // --range-grid: colour and FLIR crops, 8x, predicted edges drawn, into this folder
  bool full_only = false;         // --accuracy: the full match only
  std::vector<int> only_frames;   // --accuracy: only these frames
  bool icp_debug = false;         // the ICP baseline's per-frame details
  bool icp_from_truth = false;    // the ICP baseline started at the truth
  double noise_scale = 1;         // every sensor's noise times this (0: noise-free frames)
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

// The success rule (match/hypothesis.h within_success_rule).
bool success(const PoseErrors& e, bool flir, bool ladar, bool judge_tilt = true) { return within_success_rule(e, flir, ladar, judge_tilt); }

#ifdef MV_HAVE_OPEN3D
// Range-only ICP baseline, point-to-plane (Open3D), from the same start as the others.
//   target: the model surface visible from the LADAR at the start pose, sampled 3x3 per
//           LADAR pixel (about 8 cm apart at 100 m), model frame, each with its face's
//           exact outward normal, turned toward the sensor;
//   source: the LADAR returns in the predicted model's pixel box grown by 3 px and
//           within 3.5 m of its range span (the start's depth error is up to 3 m), in the
//           LADAR frame;
//   correspondences within 2 m, then 1 m, then 0.5 m (coarse to fine), 30 iterations
//   each, Tukey-weighted (k = min(max distance, 3 sigma of the LADAR's range noise)):
//   without a robust kernel, terrain returns next to the vehicle and the near-planar
//   side views (a degenerate point-to-plane system) flip some solutions by 180 deg. The LADAR offset stays at the start's: ICP only moves the object.
Outcome icp_baseline(const BenchSettings& settings, const Model& model, const MatchInputs& in, const Hypothesis& truth,
                     const Hypothesis& start) {
  const auto t0 = std::chrono::steady_clock::now();
  const FeaturePredictor pred(model);
  const std::size_t li = *start.range;
  const Pinhole& k = start.rig.sensor(li).pinhole();
  constexpr int n = 3;
  Pinhole fine = k;  // the footprint pattern of match_error.cc: sub-pixel rays n x n per pixel
  fine.su *= n, fine.sv *= n, fine.tu = k.tu * n + (n - 1) / 2.0, fine.tv = k.tv * n + (n - 1) / 2.0;
  fine.width *= n, fine.height *= n;
  const Rigid3 ladar_from_world = start.rig.sensor_from_world(li);
  const SampledSurface s = pred.sample_surface(fine, ladar_from_world, start.world_from_model);
  open3d::geometry::PointCloud model_pts, data_pts;
  int u0 = k.width, u1 = -1, v0 = k.height, v1 = -1;
  double rmin = 1e9, rmax = -1e9;
  const Rigid3 model_from_world = start.world_from_model.inverse();
  const Rigid3 model_from_ladar = model_from_world * ladar_from_world.inverse();
  const Eigen::Vector3d sensor_in_model = model_from_ladar.translation;
  for (const SurfaceSample& p : s.samples) {
    const Eigen::Vector3d q = model_from_world * p.p_in_world;
    Eigen::Vector3d nrm = model.faces[static_cast<std::size_t>(p.face)].normal;
    if (nrm.dot(sensor_in_model - q) < 0) nrm = -nrm;
    model_pts.points_.push_back(q);
    model_pts.normals_.push_back(nrm);
    u0 = std::min(u0, p.u / n), u1 = std::max(u1, p.u / n), v0 = std::min(v0, p.v / n), v1 = std::max(v1, p.v / n);
    rmin = std::min(rmin, p.range_m), rmax = std::max(rmax, p.range_m);
  }
  const RangeImage& r = *in.data.range;
  for (int v = std::max(0, v0 - 3); v <= std::min(k.height - 1, v1 + 3); ++v)
    for (int u = std::max(0, u0 - 3); u <= std::min(k.width - 1, u1 + 3); ++u)
      if (r.has_return(u, v) && r.at(u, v) > rmin - 3.5 && r.at(u, v) < rmax + 3.5)
        data_pts.points_.push_back(back_project_range(k, u, v, r.at(u, v)));
  Outcome o;
  if (model_pts.points_.size() < 10 || data_pts.points_.size() < 10) {
    o.e = pose_errors(truth, start.rig);
  } else {
    Eigen::Matrix4d model_from_ladar_m = model_from_ladar.matrix();
    if (settings.icp_debug) {
      std::vector<double> d;
      for (const Eigen::Vector3d& p : data_pts.points_) {
        const Eigen::Vector3d q = model_from_ladar * p;
        double b = 1e9;
        for (const Eigen::Vector3d& m : model_pts.points_) b = std::min(b, (m - q).norm());
        d.push_back(b);
      }
      std::fprintf(stderr, "    init nn distance median %.3f p90 %.3f\n", quantile(d, 0.5), quantile(d, 0.9));
    }
    for (double max_d : {1.5, 1.0, 0.5}) {
      const auto res = open3d::pipelines::registration::RegistrationICP(
          data_pts, model_pts, max_d, model_from_ladar_m,
          open3d::pipelines::registration::TransformationEstimationPointToPlane(
              std::make_shared<open3d::pipelines::registration::TukeyLoss>(std::min(max_d, 3 * kLadarSigmaM))),
          open3d::pipelines::registration::ICPConvergenceCriteria(1e-7, 1e-7, 30));
      model_from_ladar_m = res.transformation_;
      if (settings.icp_debug)
        std::fprintf(stderr, "    icp d %.1f: %zu data, %zu model, fitness %.3f rmse %.3f\n", max_d, data_pts.points_.size(),
                     model_pts.points_.size(), res.fitness_, res.inlier_rmse_);
    }
    const Rigid3 ladar_from_model_icp = Rigid3::from_matrix(model_from_ladar_m).inverse();
    Rig rig = start.rig;
    const Rigid3 platform_from_ladar = rig.sensor(li).sensor_from_platform.inverse();
    rig.set_platform_from_world(platform_from_ladar * ladar_from_model_icp * start.world_from_model.inverse());
    o.e = pose_errors(truth, rig);
  }
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.success = success(o.e, false, false);
  return o;
}
#endif


// --diag: per frame, the full search's start / final errors and terms, the terms at the
// truth, and a search started at the truth: final total > truth total = the search is
// trapped; final total < truth total = the objective prefers a wrong pose.
int diagnose(const BenchSettings& settings, int frames, std::uint64_t seed, int first) {
  for (int i = first; i < first + frames; ++i) {
    const BenchFrame bf = load_bench_frame(settings.frames_from, i, seed, settings.noise_scale);
    const SimOptions& so = bf.options;
    const Model& model = bf.model;
    const MatchInputs& in = bf.inputs;
    MatchOptions mo = settings.base;
    mo.init = MatchInit::perturb;
    mo.seed = seed * 1000 + static_cast<std::uint64_t>(i);
    MatchOptions mt = mo;
    mt.init = MatchInit::truth;
    const MatchResult rt = match_frame(model, in, mt);
    // --diag-truth-only: only the search from the truth (the objective's bias), twice as fast.
    const MatchResult r = settings.diag_truth_only ? rt : match_frame(model, in, mo);
    const FeaturePredictor pred = matched_predictor(model, r.start, mo);
    const MatchError err(pred, r.start, in.data, mo.error);
    const ErrorTerms at_truth = err.evaluate_rig(*in.truth);
    {  // where the colour (FLIR) term is minimal around the truth, image px
      const Hypothesis th = Hypothesis::from_rig(*in.truth, in.world_from_model);
      MatchErrorOptions co;
      co.weights = {0, 1, 0};
      const MatchError ce(pred, th, in.data, co);
      co.weights = {0, 0, 1};
      const MatchError fe(pred, th, in.data, co);
      const double z = th.platform_from_model0().translation.z();
      double bc = 9, bf = 9, cu = 0, cv = 0, fu = 0, fv = 0;
      for (int a = -8; a <= 8; ++a)
        for (int b = -8; b <= 8; ++b) {
          MatchParams q{};
          q[kDx] = 0.25 * a * z / 978, q[kDy] = 0.25 * b * z / 947;
          const double ec = ce.evaluate(q).total;
          if (ec < bc) bc = ec, cu = 0.25 * a, cv = 0.25 * b;
          MatchParams qf{};
          qf[kFlirDx] = 0.25 * a * z / 580, qf[kFlirDy] = 0.25 * b * z / 630;
          const double ef = fe.evaluate(qf).total;
          if (ef < bf) bf = ef, fu = 0.25 * a, fv = 0.25 * b;
        }
      std::printf("  colour min at (%+.2f, %+.2f) px: %.3f (truth %.3f); FLIR min at (%+.2f, %+.2f) px: %.3f (truth %.3f)\n", cu, cv, bc,
                  ce.evaluate(MatchParams{}).total, fu, fv, bf, fe.evaluate(MatchParams{}).total);
    }
    auto pe = [](const PoseErrors& e) {
      char b[128];
      std::snprintf(b, sizeof b, "%.2fm %.1fdeg f%.1f l%.2f", e.position_m, e.heading_deg, e.flir_px, e.ladar_px);
      return std::string(b);
    };
    auto te = [](const ErrorTerms& t) {
      char b[128];
      std::snprintf(b, sizeof b, "%.4f (r%.3f c%.3f f%.3f)", t.total, t.range, t.color, t.flir);
      return std::string(b);
    };
    {  // the search from the truth: where the objective's basin lies, relative to the truth
      const MatchParams& q = rt.search.params;
      const Hypothesis th = Hypothesis::from_rig(*in.truth, in.world_from_model);
      const double z = th.platform_from_model0().translation.z();
      const Pinhole& kf = th.rig.sensor(*th.thermal).pinhole();
      const Pinhole& kl = th.rig.sensor(*th.range).pinhole();
      std::printf("  from-truth params: dx %+.3f dy %+.3f dz %+.3f m, hdg %+.2f pitch %+.2f roll %+.2f deg, flir %+.2f %+.2f px, ladar %+.2f %+.2f px\n",
                  q[kDx], q[kDy], q[kDz], q[kDheading] / kDeg, q[kDpitch] / kDeg, q[kDroll] / kDeg, q[kFlirDx] * kf.su / z,
                  q[kFlirDy] * kf.sv / z, q[kLadarDx] * kl.su / z, q[kLadarDy] * kl.sv / z);
    }
    const bool ok = success(*r.errors, true, true);
    std::printf("frame %2d %-5s %3.0f m %02.0f h %s\n  start %s\n  final %s  %s  evals %d %.2fs\n  truth %s\n  from-truth %s  %s\n  -> %s\n", i,
                vehicle_name(so.vehicles[0]).c_str(), so.range_m, so.time_hours, ok ? "ok" : "FAIL", pe(*r.start_errors).c_str(),
                pe(*r.errors).c_str(), te(r.search.terms).c_str(), r.search.evaluations, r.seconds, te(at_truth).c_str(),
                pe(*rt.errors).c_str(), te(rt.search.terms).c_str(),
                ok ? "" : (r.search.terms.total > rt.search.terms.total ? "SEARCH (final above truth basin)" : "OBJECTIVE (final below truth basin)"));
    std::fflush(stdout);
  }
  return 0;
}

// --range-grid I: frame I's range term per LADAR pixel at the truth and where the
// search from the truth ends (f fit, F fit with cost >= 0.3, o omission, c occluded,
// u unexplained, . not counted, # data return not counted), for looking at the bias.
int range_grid(const BenchSettings& settings, int i, std::uint64_t seed) {
  const BenchFrame bf = load_bench_frame(settings.frames_from, i, seed, settings.noise_scale);
  const Model& model = bf.model;
  const MatchInputs& in = bf.inputs;
  MatchOptions mt = settings.base;
  mt.init = MatchInit::truth;
  const MatchResult rt = match_frame(model, in, mt);
  const Hypothesis th = Hypothesis::from_rig(*in.truth, in.world_from_model);
  const FeaturePredictor pred = matched_predictor(model, th, mt);
  const MatchError err(pred, th, in.data, mt.error);
  {  // the coarse pass's objective (run_match.cc) at both
    MatchErrorOptions co = mt.error;
    co.optical.blur_px = mt.coarse_blur_px;
    co.optical.flir_blur_px = mt.coarse_flir_blur_px;
    co.optical.flir_polarity = mt.coarse_flir_polarity;
    const MatchError ce(pred, th, in.data, co);
    for (int which = 0; which < 2; ++which) {
      const ErrorTerms t = ce.evaluate(which == 0 ? MatchParams{} : rt.search.params);
      std::printf("coarse objective at %s: %.4f (r%.3f c%.3f f%.3f)\n", which == 0 ? "truth" : "from-truth end", t.total, t.range,
                  t.color, t.flir);
    }
  }
  for (int which = 0; which < 2; ++which) {
    MatchDetails d;
    const ErrorTerms t = err.evaluate(which == 0 ? MatchParams{} : rt.search.params, &d);
    const RangeImage& r = *in.data.range;
    std::vector<char> g(static_cast<std::size_t>(r.width * r.height), ' ');
    for (int k = 0; k < r.width * r.height; ++k) g[k] = std::isfinite(r.range_m[k]) ? '#' : ' ';
    int u0 = r.width, u1 = 0;
    for (const MatchedRangePixel& p : d.range) {
      char c = '?';
      switch (p.kind) {
        case RangeMatchKind::fit: c = p.cost >= 0.3 ? 'F' : 'f'; break;
        case RangeMatchKind::omission: c = 'o'; break;
        case RangeMatchKind::occluded: c = 'c'; break;
        case RangeMatchKind::unexplained: c = 'u'; break;
        case RangeMatchKind::ground: c = 'g'; break;
      }
      g[static_cast<std::size_t>(p.v * r.width + p.u)] = c;
      u0 = std::min(u0, p.u), u1 = std::max(u1, p.u);
    }
    if (const std::string& dir = settings.grid_png; !dir.empty()) {  // colour and FLIR crops, 8x, predicted edges drawn
      constexpr int kCropScale = 8;  // a vehicle at 150 m is 30 colour pixels long
      for (int s = 0; s < 2; ++s) {
        const cv::Mat& img = s == 0 ? in.data.color : in.data.thermal;
        const auto& edges = s == 0 ? d.color : d.flir;
        if (img.empty() || edges.empty()) continue;
        double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
        for (const MatchedEdge& e : edges)
          for (const Eigen::Vector2d& q : {e.model_a, e.model_b})
            x0 = std::min(x0, q.x()), y0 = std::min(y0, q.y()), x1 = std::max(x1, q.x()), y1 = std::max(y1, q.y());
        const int pad = 12;
        const cv::Rect roi = cv::Rect(static_cast<int>(x0) - pad, static_cast<int>(y0) - pad, static_cast<int>(x1 - x0) + 2 * pad,
                                      static_cast<int>(y1 - y0) + 2 * pad) & cv::Rect(0, 0, img.cols, img.rows);
        cv::Mat crop, big;
        if (img.channels() == 1) {
          cv::Mat g8;
          img(roi).convertTo(g8, CV_8U, img.depth() == CV_16U ? 1.0 / 256 : 1.0);
          cv::cvtColor(g8, crop, cv::COLOR_GRAY2BGR);
        } else {
          cv::cvtColor(img(roi), crop, cv::COLOR_RGB2BGR);
        }
        cv::resize(crop, big, {}, kCropScale, kCropScale, cv::INTER_NEAREST);
        for (const MatchedEdge& e : edges) {
          auto at = [&](const Eigen::Vector2d& q) {
            return cv::Point2d((q.x() - roi.x + 0.5) * kCropScale, (q.y() - roi.y + 0.5) * kCropScale);
          };
          cv::line(big, at(e.model_a), at(e.model_b), e.kind == EdgeKind::silhouette ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
        }
        cv::imwrite(std::string(dir) + "/grid" + std::to_string(i) + (s == 0 ? "_color_" : "_flir_") + (which == 0 ? "truth" : "end") + ".png", big);
      }
    }
    std::printf("%s: range %.3f (%d model px, %d unexplained) colour %.3f FLIR %.3f\n", which == 0 ? "truth" : "from-truth end",
                t.range, t.range_pixels, t.range_unexplained, t.color, t.flir);
    for (int v = 0; v < r.height; ++v) {
      std::printf("  %2d |", v);
      for (int u = std::max(0, u0 - 4); u <= std::min(r.width - 1, u1 + 4); ++u) std::putchar(g[static_cast<std::size_t>(v * r.width + u)]);
      std::printf("|\n");
    }
  }
  return 0;
}

// --sensitivity: per frame, each term's rise (fine objective, at the truth) for a
// one-pixel move in its own sensor's image: the object 1 colour px across (colour), the
// FLIR offset 1 FLIR px (FLIR), the LADAR offset 1 LADAR px (range), averaged over
// +-x and +-y; and the heading's effect (2 deg) on each term. For choosing the weights.
int sensitivity(const BenchSettings& settings, int frames, std::uint64_t seed) {
  double sum[3] = {0, 0, 0}, sum_h[3] = {0, 0, 0};
  for (int i = 0; i < frames; ++i) {
    const BenchFrame bf = load_bench_frame(settings.frames_from, i, seed, settings.noise_scale);
    const SimOptions& so = bf.options;
    const Model& model = bf.model;
    const MatchInputs& in = bf.inputs;
    const Hypothesis th = Hypothesis::from_rig(*in.truth, in.world_from_model);
    const FeaturePredictor pred = matched_predictor(model, th, settings.base);
    const MatchError err(pred, th, in.data, settings.base.error);
    const double z = th.platform_from_model0().translation.z();
    const Pinhole& kc = th.rig.sensor(*th.color).pinhole();
    const Pinhole& kf = th.rig.sensor(*th.thermal).pinhole();
    const Pinhole& kl = th.rig.sensor(*th.range).pinhole();
    const ErrorTerms t0 = err.evaluate(MatchParams{});
    double d[3] = {0, 0, 0}, dh[3] = {0, 0, 0};
    for (int axis = 0; axis < 2; ++axis)
      for (double sgn : {1.0, -1.0}) {
        MatchParams q{};  // colour: the object moves in the colour image only
        const double ec = sgn * z / (axis == 0 ? kc.su : kc.sv);
        q[axis == 0 ? kDx : kDy] = ec;
        q[axis == 0 ? kFlirDx : kFlirDy] = -ec;
        q[axis == 0 ? kLadarDx : kLadarDy] = -ec;
        d[1] += (err.evaluate(q).color - t0.color) / 4;
        MatchParams qf{};
        qf[axis == 0 ? kFlirDx : kFlirDy] = sgn * z / (axis == 0 ? kf.su : kf.sv);
        d[2] += (err.evaluate(qf).flir - t0.flir) / 4;
        MatchParams ql{};
        ql[axis == 0 ? kLadarDx : kLadarDy] = sgn * z / (axis == 0 ? kl.su : kl.sv);
        d[0] += (err.evaluate(ql).range - t0.range) / 4;
      }
    for (double sgn : {1.0, -1.0}) {
      MatchParams q{};
      q[kDheading] = sgn * 2 * kDeg;
      const ErrorTerms t = err.evaluate(q);
      dh[0] += (t.range - t0.range) / 2, dh[1] += (t.color - t0.color) / 2, dh[2] += (t.flir - t0.flir) / 2;
    }
    for (int k = 0; k < 3; ++k) sum[k] += d[k], sum_h[k] += dh[k];
    std::printf("frame %2d %-5s %3.0f m %02.0f h  per px: range %.4f colour %.4f FLIR %.4f | heading 2 deg: range %.4f colour %.4f FLIR %.4f\n",
                i, vehicle_name(so.vehicles[0]).c_str(), so.range_m, so.time_hours, d[0], d[1], d[2], dh[0], dh[1], dh[2]);
    std::fflush(stdout);
  }
  std::printf("mean per px: range %.4f colour %.4f FLIR %.4f | heading 2 deg: range %.4f colour %.4f FLIR %.4f\n", sum[0] / frames,
              sum[1] / frames, sum[2] / frames, sum_h[0] / frames, sum_h[1] / frames, sum_h[2] / frames);
  return 0;
}

// --flir-dump: per frame, with the pose held at the truth, every
// FLIR offset over +-8 px at 0.5 px relative to the truth's: the fine FLIR edge term
// unsigned and signed (polarity +1), and the region contrast (match/silhouette_region.h).
// One line "frame du dv unsigned signed contrast" per offset, for offline analysis.
int flir_dump(const BenchSettings& settings, int frames, std::uint64_t seed) {
  for (int i = 0; i < frames; ++i) {
    const BenchFrame bf = load_bench_frame(settings.frames_from, i, seed, settings.noise_scale);
    const MatchInputs& in = bf.inputs;
    const Hypothesis th = Hypothesis::from_rig(*in.truth, in.world_from_model);
    const FeaturePredictor pred = matched_predictor(bf.model, th, settings.base);
    const std::size_t ti = *th.thermal;
    const double z = th.platform_from_model0().translation.z();
    const Pinhole& k = th.rig.sensor(ti).pinhole();
    MatchOptions mo = settings.base;
    MatchErrorOptions eo = mo.error;
    eo.weights = {0, 0, 1};
    eo.optical.flir_polarity = 0;
    const MatchError unsigned_term(pred, th, in.data, eo);
    eo.optical.flir_polarity = 1;
    const MatchError signed_term(pred, th, in.data, eo);
    const SilhouetteRegions reg = silhouette_regions(pred, k, th.rig.sensor_from_world(ti), th.world_from_model);
    const cv::Mat grey = grey_levels(in.data.thermal);
    // Which way the silhouette moves for a positive offset change: measured from the
    // model centre's projection, not assumed.
    MatchParams one{};
    one[kFlirDx] = z / k.su;
    const Eigen::Vector3d c = bf.model.bbox_min() + 0.5 * bf.model.size();
    auto centre = [&](const MatchParams& q) {
      const Rig r = th.rig_at(q);
      return *project(r.sensor(ti).pinhole(), r.sensor_from_world(ti) * (th.world_from_model * c));
    };
    const double sign = (centre(one) - centre(MatchParams{})).x() > 0 ? 1.0 : -1.0;
    for (int a = -16; a <= 16; ++a)
      for (int b = -16; b <= 16; ++b) {
        MatchParams q{};
        q[kFlirDx] = 0.5 * a * z / k.su, q[kFlirDy] = 0.5 * b * z / k.sv;
        std::printf("%d %.1f %.1f %.5f %.5f %.4f\n", i, 0.5 * a, 0.5 * b, unsigned_term.evaluate(q).total,
                    signed_term.evaluate(q).total, region_contrast(grey, reg, sign * Eigen::Vector2d(0.5 * a, 0.5 * b)));
      }
    std::fflush(stdout);
  }
  return 0;
}

// --flir-background: per frame, the FLIR offset from the scene around the object
// (match/flir_from_scene.h) at the true pose with the FLIR offset moved by a known
// (3, -2) px: the estimate should move it back.
int flir_background(const BenchSettings& settings, int frames, std::uint64_t seed, int first) {
  const Eigen::Vector2d moved_px(3.0, -2.0);
  for (int i = first; i < first + frames; ++i) {
    const BenchFrame bf = load_bench_frame(settings.frames_from, i, seed, settings.noise_scale);
    const MatchInputs& in = bf.inputs;
    const Hypothesis th = Hypothesis::from_rig(*in.truth, in.world_from_model);
    const double z = th.platform_from_model0().translation.z();
    const Pinhole& fk = th.rig.sensor(*th.thermal).pinhole();
    MatchParams q{};
    q[kFlirDx] = moved_px.x() * z / fk.su, q[kFlirDy] = moved_px.y() * z / fk.sv;
    const Eigen::Vector2d limits = 8.0 * Eigen::Vector2d(z / fk.su, z / fk.sv);
    const auto t0 = std::chrono::steady_clock::now();
    const std::optional<FlirSceneEstimate> e = estimate_flir_offset_from_scene(
        th, q, in.data, bf.model.bbox_min(), bf.model.bbox_min() + bf.model.size(), limits, settings.base.error.flir_scene);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!e) {
      std::printf("frame %3d %-16s %3.0f m %02.0f h: no estimate\n", i, vehicle_name(bf.options.vehicles[0]).c_str(), bf.options.range_m,
                  bf.options.time_hours);
      continue;
    }
    const Eigen::Vector2d miss = e->shift_px + moved_px;
    if (const std::string& dir = settings.grid_png; !dir.empty()) {
      // The FLIR image, 2x, with the scene points where the moved offset puts them (red)
      // and where the estimate puts them (green).
      const std::vector<FlirScenePoint> pts =
          flir_scene_points(th, q, in.data, bf.model.bbox_min(), bf.model.bbox_min() + bf.model.size(), settings.base.error.flir_scene);
      cv::Mat g8, big;
      cv::normalize(in.data.thermal, g8, 0, 255, cv::NORM_MINMAX, CV_8U);  // the display window: the image's range
      cv::cvtColor(g8, big, cv::COLOR_GRAY2BGR);
      constexpr int kScale = 4;
      cv::resize(big, big, {}, kScale, kScale, cv::INTER_NEAREST);
      MatchParams est = q;
      est[kFlirDx] = e->flir_dx, est[kFlirDy] = e->flir_dy;
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      for (const auto& [params, colour] : {std::pair{q, cv::Scalar(0, 0, 255)}, std::pair{est, cv::Scalar(0, 255, 0)}}) {
        const Rig r = th.rig_at(params);
        const Rigid3 fc = r.sensor_from_world(*th.thermal) * r.sensor_from_world(*th.color).inverse();
        for (const FlirScenePoint& sp : pts)
          if (const auto f = project(fk, fc * sp.in_colour)) {
            cv::circle(big, cv::Point2d(kScale * (f->x() + 0.5), kScale * (f->y() + 0.5)), 1, colour, cv::FILLED);
            x0 = std::min(x0, f->x()), y0 = std::min(y0, f->y()), x1 = std::max(x1, f->x()), y1 = std::max(y1, f->y());
          }
      }
      const cv::Rect roi = cv::Rect(cv::Point(static_cast<int>(kScale * x0) - 16, static_cast<int>(kScale * y0) - 16),
                                    cv::Point(static_cast<int>(kScale * x1) + 16, static_cast<int>(kScale * y1) + 16)) &
                           cv::Rect(0, 0, big.cols, big.rows);
      cv::imwrite(dir + "/flir_scene" + std::to_string(i) + ".png", big(roi));
    }
    std::printf("frame %3d %-16s %3.0f m %02.0f h: shift %6.2f %6.2f miss %5.2f px sigma %.2f %.2f error %.3f at p %.3f median %.3f "
                "features %4d %.0f ms\n",
                i, vehicle_name(bf.options.vehicles[0]).c_str(), bf.options.range_m, bf.options.time_hours, e->shift_px.x(),
                e->shift_px.y(), miss.norm(), e->sigma_px.x(), e->sigma_px.y(), e->error, e->error_at_p, e->grid_median, e->features, ms);
    std::fflush(stdout);
  }
  return 0;
}

// --flir-profile: per frame, the FLIR term alone around the truth (the pose held) over
// the FLIR offset: the 2-D argmin over +-8 px at 0.5 px and the profile along flir_dx,
// for the unsigned and the polarity-signed score, fine (0.7 px) and coarse (3 px) blur.
int flir_profile(const BenchSettings& settings, int frames, std::uint64_t seed, int first) {
  for (int i = first; i < first + frames; ++i) {
    const BenchFrame bf = load_bench_frame(settings.frames_from, i, seed, settings.noise_scale);
    const SimOptions& so = bf.options;
    const Model& model = bf.model;
    const MatchInputs& in = bf.inputs;
    const Hypothesis th = Hypothesis::from_rig(*in.truth, in.world_from_model);
    const FeaturePredictor pred = matched_predictor(model, th, settings.base);
    const double z = th.platform_from_model0().translation.z();
    const Pinhole& k = th.rig.sensor(*th.thermal).pinhole();
    std::printf("frame %2d %-5s %3.0f m %02.0f h\n", i, vehicle_name(so.vehicles[0]).c_str(), so.range_m, so.time_hours);
    for (double pol : {0.0, 1.0})
      for (double blur : {0.7, 1.5, 3.0}) {
        MatchErrorOptions eo;
        eo.weights = {0, 0, 1};
        eo.optical.gradient_upsample = settings.base.error.optical.gradient_upsample;
        eo.optical.flir_polarity = pol;
        eo.optical.blur_px = blur;
        const MatchError fe(pred, th, in.data, eo);
        double best = 9, bu = 0, bv = 0;
        for (int a = -16; a <= 16; ++a)
          for (int b = -16; b <= 16; ++b) {
            MatchParams q{};
            q[kFlirDx] = 0.5 * a * z / k.su, q[kFlirDy] = 0.5 * b * z / k.sv;
            const double e = fe.evaluate(q).total;
            if (e < best) best = e, bu = 0.5 * a, bv = 0.5 * b;
          }
        std::printf("  pol %.0f blur %.1f: min (%+.1f, %+.1f) px %.3f, truth %.3f | dx:", pol, blur, bu, bv, best,
                    fe.evaluate(MatchParams{}).total);
        for (int a = -8; a <= 8; a += 2) {
          MatchParams q{};
          q[kFlirDx] = a * z / k.su;
          std::printf(" %.2f", fe.evaluate(q).total);
        }
        std::printf("\n");
      }
    std::fflush(stdout);
  }
  return 0;
}

// --ground-profile: per frame, the ground fitted around the model (match/ground_contact.h)
// at the truth and at the perturbed start: inliers, 1-sigmas, and the angle between the
// fitted normal and the true up axis (the vehicles stand level in the simulator).
int ground_profile(const BenchSettings& settings, int frames, std::uint64_t seed, int first) {
  std::vector<double> at_truth, at_start;
  for (int i = first; i < first + frames; ++i) {
    const BenchFrame bf = load_bench_frame(settings.frames_from, i, seed, settings.noise_scale);
    const MatchInputs& in = bf.inputs;
    const Hypothesis th = Hypothesis::from_rig(*in.truth, in.world_from_model);
    const Model m = matched_model(bf.model, th, settings.base);
    const Eigen::Vector3d lo = m.bbox_min(), hi = m.bbox_max();
    const Eigen::Vector3d up = th.platform_from_model0().rotation * Eigen::Vector3d::UnitY();
    const auto degrees_from_up = [&](const Eigen::Vector3d& u) {
      return std::acos(std::clamp(u.dot(up), -1.0, 1.0)) * 180 / std::numbers::pi;
    };
    const auto model_up = [&](const MatchParams& q) { return th.platform_from_model(q).rotation * Eigen::Vector3d::UnitY(); };
    std::printf("frame %2d %-20s %3.0f m %02.0f h", i, vehicle_name(bf.options.vehicles[0]).c_str(), bf.options.range_m,
                bf.options.time_hours);
    const MatchParams starts[2] = {MatchParams{}, sample_perturbation(th, settings.base.perturbation, settings.base.seed + i)};
    for (int k = 0; k < 2; ++k) {
      const std::optional<GroundPlane> g = estimate_ground(th, starts[k], *in.data.range, lo, hi, settings.base.ground);
      if (!g) {
        std::printf(" | %s: none", k ? "start" : "truth");
        continue;
      }
      const double err = degrees_from_up(th.platform_from_model(starts[k]).rotation * g->normal_in_model());
      (k ? at_start : at_truth).push_back(err);
      // The error of the rested model's up (only the measured components taken).
      std::array<bool, 2> taken{};
      const MatchParams rested = rest_on_ground(th, starts[k], *g, lo, hi, settings.base.ground.max_sigma_deg, &taken);
      const double rested_err = degrees_from_up(model_up(rested)), before = degrees_from_up(model_up(starts[k]));
      std::printf(" | %s: %3d pts sigma along %.2f across %.2f deg rms %.3f m, normal %.2f, up %.2f -> %.2f deg (%c%c)",
                  k ? "start" : "truth", g->points, g->sigma_along_deg, g->sigma_across_deg, g->rms_m, err, before,
                  rested_err, taken[0] ? 'A' : '-', taken[1] ? 'X' : '-');
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  std::printf("normal error, degrees: at the truth median %.2f p90 %.2f (%zu fits); at the start median %.2f p90 %.2f (%zu fits)\n",
              quantile(at_truth, 0.5), quantile(at_truth, 0.9), at_truth.size(), quantile(at_start, 0.5),
              quantile(at_start, 0.9), at_start.size());
  return 0;
}

// The confidence's calibration (match/confidence.h) on the full match: how often each
// verdict is right, and what share of the failures it flags (not "matched").
void print_verdicts(const Variant& v) {
  std::printf("\n| verdict (%s) | frames | succeeded |\n|---|---|---|\n", v.name.c_str());
  int failures = 0, flagged = 0;
  for (MatchVerdict verdict : {MatchVerdict::matched, MatchVerdict::ambiguous, MatchVerdict::no_match}) {
    int n = 0, ok = 0;
    for (const Outcome& o : v.runs)
      if (o.verdict == verdict) ++n, ok += o.success;
    std::printf("| %s | %d | %d = %.0f%% |\n", to_string(verdict), n, ok, n ? 100.0 * ok / n : 0.0);
  }
  for (const Outcome& o : v.runs)
    if (!o.success) ++failures, flagged += o.verdict != MatchVerdict::matched;
  std::printf("failures flagged (not \"matched\"): %d of %d\n", flagged, failures);
}

// Success per group (model, range band) for every variant, and the full match's time.
template <class GroupOf>
void print_breakdown(const std::vector<Variant>& variants, const char* what, GroupOf group_of) {
  std::map<std::string, std::vector<std::size_t>> groups;  // group -> frame indices
  for (std::size_t k = 0; k < variants[0].runs.size(); ++k) groups[group_of(variants[0].runs[k])].push_back(k);
  std::printf("\n| %s | frames |", what);
  for (const Variant& v : variants) std::printf(" %s |", v.name.c_str());
  std::printf(" full: time median / p90 | full: tilt ° median |\n|---|---|");
  for (std::size_t v = 0; v < variants.size(); ++v) std::printf("---|");
  std::printf("---|---|\n");
  for (const auto& [name, ks] : groups) {
    std::printf("| %s | %zu |", name.c_str(), ks.size());
    for (const Variant& v : variants) {
      int ok = 0;
      for (std::size_t k : ks) ok += v.runs[k].success;
      std::printf(" %.0f%% |", 100.0 * ok / static_cast<double>(ks.size()));
    }
    std::vector<double> t, ti;
    for (std::size_t k : ks) t.push_back(variants[0].runs[k].seconds), ti.push_back(variants[0].runs[k].e.tilt_deg);
    std::printf(" %.2f / %.2f s | %.2f |\n", quantile(t, 0.5), quantile(t, 0.9), quantile(ti, 0.5));
  }
}

int accuracy(const BenchSettings& settings, int frames, std::uint64_t seed) {
  std::vector<Variant> variants = {{"full (color+FLIR+LADAR)", {}, true, true},
                                   {"range only", {}, false, false},
                                   {"optical only", {}, true, false}};
#ifdef MV_HAVE_OPEN3D
  variants.push_back({"ICP point-to-plane (Open3D)", {}, false, false});
#endif
  if (settings.full_only) variants.resize(1);
  const std::vector<int>& only = settings.only_frames;
  for (int i = 0; i < frames; ++i) {
    if (!only.empty() && std::find(only.begin(), only.end(), i) == only.end()) continue;
    const BenchFrame bf = load_bench_frame(settings.frames_from, i, seed, settings.noise_scale);
    const SimOptions& so = bf.options;
    const Model& model = bf.model;
    const MatchInputs& in = bf.inputs;
    MatchOptions mo = settings.base;
    // The truth perturbed, unless the options ask for another start (--set init=detect:
    // no pose given, the vehicle found in the LADAR image first).
    if (mo.init == MatchInit::pose) mo.init = MatchInit::perturb;
    mo.seed = seed * 1000 + static_cast<std::uint64_t>(i);
    for (std::size_t v = 0; v < variants.size(); ++v) {
      Outcome o;
      if (variants[v].name.starts_with("ICP")) {
#ifdef MV_HAVE_OPEN3D
        const Hypothesis truth = Hypothesis::from_rig(*in.truth, in.world_from_model);
        const Hypothesis start = settings.icp_from_truth ? truth : truth.moved_to(sample_perturbation(truth, mo.perturbation, mo.seed));
        o = icp_baseline(settings, model, in, truth, start);
#endif
      } else {
        MatchOptions m = mo;
        if (v == 1) {  // range only: the LADAR offset cannot be told from the position, so it stays
          m.error.weights = {1, 0, 0};
          m.free = pose_only_params();
        } else if (v == 2) {
          m.error.weights = {0, 1, 1};
          MatchParamMask fm = pose_only_params();
          fm[kFlirDx] = fm[kFlirDy] = true;
          m.free = fm;
        }
        MatchResult r;
        try {
          r = match_frame(model, in, m);
        } catch (const InputError& e) {  // --set init=detect: nothing detected; a failure
          o.success = false;
          o.e.position_m = o.e.heading_deg = 1e9;
          o.reason = e.what();
          variants[v].runs.push_back(o);
          continue;
        }
        o.e = *r.errors;
        o.seconds = r.seconds;
        o.success = success(o.e, variants[v].judges_flir, variants[v].judges_ladar);
        o.verdict = r.confidence.verdict;
        for (const std::string& a : r.confidence.ambiguous_in) o.flagged += (o.flagged.empty() ? "" : ",") + a;
        o.terms = r.search.terms;
        o.reason = r.confidence.reason;
        o.visibility_hits = r.visibility_hits;
        o.visibility_misses = r.visibility_misses;
        {
          const double z = r.start.depth_m();
          const auto moved = [&](std::optional<std::size_t> sensor, int ix, int iy) {
            if (!sensor) return 0.0;
            const Pinhole& k = r.start.rig.sensor(*sensor).pinhole();
            return std::hypot(r.search.params[ix] * k.su / z, r.search.params[iy] * k.sv / z);
          };
          o.ladar_moved_px = moved(r.start.range, kLadarDx, kLadarDy);
          o.flir_moved_px = moved(r.start.thermal, kFlirDx, kFlirDy);
        }
      }
      o.model = vehicle_name(so.vehicles[0]);
      o.range_m = so.range_m;
      variants[v].runs.push_back(o);
    }
    const Outcome& full = variants[0].runs.back();
    if (variants.size() > 3) {
      const Outcome& icp = variants[3].runs.back();
      std::fprintf(stderr, "          ICP: pos %.3f m hdg %.2f deg rot %.2f deg %.3f s\n", icp.e.position_m, icp.e.heading_deg, icp.e.rotation_deg, icp.seconds);
    }
    std::fprintf(stderr,
                 "frame %2d %-5s %3.0f m %02.0f:00  full: pos %.3f m hdg %.2f deg tilt %.2f deg flir %.2f px ladar %.2f px %s %.2f s  "
                 "%s%s%s  E %.3f r %.3f c %.3f f %.3f px %d moved l %.2f f %.2f  (%s)\n",
                 i, vehicle_name(so.vehicles[0]).c_str(), so.range_m, so.time_hours, full.e.position_m, full.e.heading_deg,
                 full.e.tilt_deg, full.e.flir_px, full.e.ladar_px, full.success ? "ok" : "FAIL", full.seconds,
                 to_string(full.verdict), full.flagged.empty() ? "" : ": ", full.flagged.c_str(), full.terms.total, full.terms.range, full.terms.color,
                 full.terms.flir, full.terms.range_pixels, full.ladar_moved_px,
                 full.flir_moved_px, full.reason.c_str());
  }
  if (settings.frames_from == "users")
    std::printf("\nCoregistration accuracy: %d simulated frames (the shared meshes and the built-ins; headings 0-360°; 60-200 m; "
                "08/12/16 h), seed %llu\n", frames, static_cast<unsigned long long>(seed));
  else
    std::printf("\nCoregistration accuracy: %d simulated frames (apc, tank, truck; 80-150 m; 08/12/16 h), seed %llu\n", frames,
                static_cast<unsigned long long>(seed));
  std::printf("start: ±1 m across/down, ±3 m depth, ±15° heading, ±2° pitch/roll, ±4 px FLIR, ±1 px LADAR\n");
  std::printf("success: ≤ 0.25 m, ≤ 2° heading, ≤ 1° tilt, ≤ 1 px FLIR, ≤ 0.5 px LADAR (offsets only where the variant estimates them);\n"
              "without tilt: the same but the tilt (issue 5's rule)\n\n");
  std::printf("| variant | success | without tilt | position m (median / p90) | heading ° (median / p90) | tilt ° (median / p90) | FLIR px (median / p90) | LADAR px (median / p90) | time / frame (median) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const Variant& v : variants) {
    std::vector<double> p, h, ti, fl, la, t;
    int ok = 0, ok_no_tilt = 0;
    for (const Outcome& o : v.runs) {
      p.push_back(o.e.position_m), h.push_back(o.e.heading_deg), ti.push_back(o.e.tilt_deg), fl.push_back(o.e.flir_px),
          la.push_back(o.e.ladar_px);
      t.push_back(o.seconds);
      ok += o.success;
      ok_no_tilt += success(o.e, v.judges_flir, v.judges_ladar, false);
    }
    auto cell = [](const std::vector<double>& x, bool used) {
      char b[64];
      if (!used) return std::string("(start kept)");
      std::snprintf(b, sizeof b, "%.3f / %.3f", quantile(x, 0.5), quantile(x, 0.9));
      return std::string(b);
    };
    const double n = static_cast<double>(std::max<std::size_t>(1, v.runs.size()));
    std::printf("| %s | %d/%d = %.0f%% | %.0f%% | %s | %s | %s | %s | %s | %.3f s |\n", v.name.c_str(), ok,
                static_cast<int>(v.runs.size()), 100.0 * ok / n, 100.0 * ok_no_tilt / n, cell(p, true).c_str(),
                cell(h, true).c_str(), cell(ti, true).c_str(), cell(fl, v.judges_flir).c_str(), cell(la, v.judges_ladar).c_str(),
                quantile(t, 0.5));
  }
  {
    std::uint64_t hits = 0, misses = 0;
    for (const Outcome& o : variants[0].runs) hits += o.visibility_hits, misses += o.visibility_misses;
    if (hits + misses > 0)
      std::printf("\n%s: visibility by view cell served %.1f%% of %llu edge predictions from the cache (%llu cells cast)\n",
                  variants[0].name.c_str(), 100.0 * static_cast<double>(hits) / static_cast<double>(hits + misses),
                  static_cast<unsigned long long>(hits + misses), static_cast<unsigned long long>(misses));
  }
  print_verdicts(variants[0]);
  print_breakdown(variants, "model", [](const Outcome& o) { return o.model; });
  print_breakdown(variants, "range band", [](const Outcome& o) {
    const int lo = static_cast<int>(std::floor(o.range_m / 50.0)) * 50;
    return std::to_string(lo) + "-" + std::to_string(lo + 50) + " m";
  });
  return 0;
}

// ---------------------------------------------------------------- speed

struct SpeedFixture {
  SimFrame frame;
  Model model;
  MatchInputs inputs;
  SpeedFixture() {
    SimOptions o;  // the Fort Carson preset: APC at 100 m
    o.seed = 3;
    frame = simulate_frame(o);
    model = load_vehicle_models(o)[0];
    inputs = match_inputs_from_sim(frame);
  }
};
const SpeedFixture& fixture() {
  static const SpeedFixture f;
  return f;
}

void BM_MatchErrorEvaluation(benchmark::State& state) {
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  const SpeedFixture& f = fixture();
  const FeaturePredictor pred(f.model);
  const MatchError err(pred, Hypothesis::from_rig(f.inputs.rig, f.inputs.world_from_model), f.inputs.data);
  MatchParams p{};
  int i = 0;
  for (auto _ : state) {
    p[kDx] = 0.01 * (i++ % 7);  // a different pose each time, as in a search
    benchmark::DoNotOptimize(err.evaluate(p).total);
  }
  state.counters["evaluations/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MatchErrorEvaluation)->Unit(benchmark::kMicrosecond);

// What users bring: a shared mesh at 100 m (heading 30 degrees, noon, seed 3), matched
// as `modelview match` does (the model reduced to the sensors, range samples from the
// mesh as given: matched_predictor), its fine match error at the truth's rig.
// Arg: 0 HMMWV (15k triangles), 1 MAN 5t truck, 2 M113.
struct UsersSpeedFixture {
  bool present = false;
  SimFrame frame;
  Model model;
  MatchInputs inputs;
  MatchOptions options;
  Hypothesis start;
  std::unique_ptr<FeaturePredictor> predictor;
  std::unique_ptr<MatchStages> stages;
  explicit UsersSpeedFixture(const std::string& name) {
    for (const testing_meshes::SharedMesh& m : testing_meshes::shared_vehicle_meshes(MODELVIEW_SHARED_DIR)) {
      if (m.name != name) continue;
      SimOptions o;
      o.seed = 3;
      o.vehicles[0].model_path = m.path;
      o.vehicles[0].import = m.import;
      frame = simulate_frame(o);
      model = load_vehicle_models(o)[0];
      inputs = match_inputs_from_sim(frame);
      start = Hypothesis::from_rig(inputs.rig, inputs.world_from_model);
      predictor = std::make_unique<FeaturePredictor>(matched_predictor(model, start, options));
      stages = std::make_unique<MatchStages>(*predictor, inputs, options, start, nullptr);
      present = true;
    }
  }
};
const UsersSpeedFixture& users_fixture(int i) {
  static const char* names[3] = {"hmmwv", "man", "m113"};
  static std::map<int, std::unique_ptr<UsersSpeedFixture>> fixtures;
  std::unique_ptr<UsersSpeedFixture>& f = fixtures[i];
  if (!f) f = std::make_unique<UsersSpeedFixture>(names[i]);
  return *f;
}

// The benchmark's fixture (its Arg), or null with the benchmark skipped when the
// shared meshes are absent.
const UsersSpeedFixture* users_fixture_or_skip(benchmark::State& state) {
  const UsersSpeedFixture& f = users_fixture(static_cast<int>(state.range(0)));
  if (f.present) return &f;
  state.SkipWithError("the shared meshes are absent");
  return nullptr;
}

// The rays one evaluation of the fixture's match error casts: the LADAR footprint
// rays over the model's window (sample_surface) and the visibility rays of the colour
// and FLIR edge predictions.
struct RaysPerEvaluation {
  std::size_t ladar = 0, color = 0, flir = 0;
  std::size_t total() const { return ladar + color + flir; }
};
RaysPerEvaluation rays_per_evaluation(const UsersSpeedFixture& f) {
  const Hypothesis& h = f.start;
  const MatchErrorOptions& eo = f.options.error;
  RaysPerEvaluation r;
  const Pinhole fine = finer_pinhole(h.rig.sensor(*h.range).pinhole(), eo.range.footprint_samples);
  r.ladar = f.predictor->sample_surface(fine, h.rig.sensor_from_world(*h.range), h.world_from_model).rays_cast;
  r.color = f.predictor->predict_edges(h.rig.sensor(*h.color).pinhole(), h.rig.sensor_from_world(*h.color), h.world_from_model, eo.edges).rays_cast;
  r.flir = f.predictor->predict_edges(h.rig.sensor(*h.thermal).pinhole(), h.rig.sensor_from_world(*h.thermal), h.world_from_model, eo.edges).rays_cast;
  return r;
}

// One evaluation of the fine match error on a user's mesh, one core (issue 12's target:
// 5,000 per second), with the rays it casts.
void BM_MatchErrorEvaluationUsers(benchmark::State& state) {
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  const UsersSpeedFixture* fp = users_fixture_or_skip(state);
  if (!fp) return;
  const UsersSpeedFixture& f = *fp;
  // Arg 1: 1 = visibility by view cell as matched (these poses lie in one cell, so every
  // evaluation after the first is served from the cache: the rate of a cache hit),
  // 0 = visibility cast at every pose (the rate of a miss, and of session 14's code).
  const bool cells = state.range(1) != 0;
  MatchErrorOptions eo = f.stages->match_error().options();
  if (!cells) eo.optical.visibility_cell_px = 0;
  const MatchError err(*f.predictor, f.stages->match_error().hypothesis(), f.inputs.data, eo, &f.stages->match_error());
  MatchParams p{};
  int i = 0;
  for (auto _ : state) {
    p[kDx] = 0.01 * (i++ % 7);  // a different pose each time, as in a search
    benchmark::DoNotOptimize(err.evaluate(p).total);
  }
  const RaysPerEvaluation r = rays_per_evaluation(f);
  state.SetLabel(f.model.name + (cells ? " (visibility from the cell)" : " (visibility cast)"));
  state.counters["evaluations/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["rays/eval"] = static_cast<double>(r.total());
  state.counters["ladar rays"] = static_cast<double>(r.ladar);
  state.counters["visibility rays"] = static_cast<double>(r.color + r.flir);
}
BENCHMARK(BM_MatchErrorEvaluationUsers)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMicrosecond);

// The baseline for the evaluation's speed: Embree alone casting as many rays as one
// evaluation does, on one core, against the mesh as given (the range samples' model):
// the LADAR footprint rays of the model's window, cycled to the evaluation's ray count
// (visibility rays are shadow queries, cheaper than these closest-hit casts, so the
// ratio evaluation / Embree is if anything an underestimate of our own overhead's share).
// Arg 1 as BM_MatchErrorEvaluationUsers': 0 = an evaluation that casts its visibility
// (LADAR and visibility rays), 1 = one served from the view cell (LADAR rays alone).
void BM_EmbreeSameRaysUsers(benchmark::State& state) {
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  const UsersSpeedFixture* fp = users_fixture_or_skip(state);
  if (!fp) return;
  const UsersSpeedFixture& f = *fp;
  const Hypothesis& h = f.start;
  const int n = f.options.error.range.footprint_samples;
  const Pinhole fine = finer_pinhole(h.rig.sensor(*h.range).pinhole(), n);
  const Rigid3 sensor_from_model = h.rig.sensor_from_world(*h.range) * h.world_from_model;
  const Rigid3 model_from_sensor = sensor_from_model.inverse();
  const SampledSurface s = f.predictor->sample_surface(fine, h.rig.sensor_from_world(*h.range), h.world_from_model);
  int u0 = fine.width, u1 = -1, v0 = fine.height, v1 = -1;
  for (const SurfaceSample& ss : s.samples) u0 = std::min(u0, ss.u), u1 = std::max(u1, ss.u), v0 = std::min(v0, ss.v), v1 = std::max(v1, ss.v);
  std::vector<Ray> window;
  for (int v = std::max(0, v0 - 2); v <= std::min(fine.height - 1, v1 + 2); ++v)
    for (int u = std::max(0, u0 - 2); u <= std::min(fine.width - 1, u1 + 2); ++u) {
      Ray r;
      r.origin = model_from_sensor.translation;
      r.direction = model_from_sensor.rotate(pixel_to_ray(fine, Eigen::Vector2d(u, v)));
      window.push_back(r);
    }
  const RaysPerEvaluation per_evaluation = rays_per_evaluation(f);
  const std::size_t count = state.range(1) != 0 ? per_evaluation.ladar : per_evaluation.total();
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < count; ++i) rays.push_back(window[i % window.size()]);
  const RayScene scene({mesh_from_model(f.model, Rigid3(), 1)});
  std::vector<std::optional<Hit>> hits(rays.size());
  for (auto _ : state) {
    scene.intersect(rays, hits);  // 16-ray packets over consecutive rays (one core here)
    benchmark::DoNotOptimize(hits.data());
  }
  state.SetLabel(f.model.name + (state.range(1) != 0 ? " (LADAR rays)" : " (LADAR and visibility rays)"));
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(state.iterations() * rays.size()), benchmark::Counter::kIsRate);
  state.counters["evaluations' rays/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EmbreeSameRaysUsers)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMicrosecond);

// Making the gradient images of one frame (colour 720x480 and FLIR 256x256) at the
// fine pass's blur, on one core: x1 (the image's grid) and x4 over the whole images
// (BM_MatchErrorConstruction: x4 over the object's window only, as a match makes them).
void BM_GradientImages(benchmark::State& state) {
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  const SpeedFixture& f = fixture();
  OpticalTermOptions o;
  o.gradient_upsample = static_cast<int>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(make_gradient_image(f.inputs.data.color, o).saturation);
    benchmark::DoNotOptimize(make_gradient_image(f.inputs.data.thermal, o).saturation);
  }
}
BENCHMARK(BM_GradientImages)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

void BM_MatchErrorConstruction(benchmark::State& state) {
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  const SpeedFixture& f = fixture();
  const FeaturePredictor pred(f.model);
  const Hypothesis h = Hypothesis::from_rig(f.inputs.rig, f.inputs.world_from_model);
  for (auto _ : state) benchmark::DoNotOptimize(MatchError(pred, h, f.inputs.data).uses_color());
}
BENCHMARK(BM_MatchErrorConstruction)->Unit(benchmark::kMillisecond);

void BM_WholeSearchFromPerturbation(benchmark::State& state) {
  const SpeedFixture& f = fixture();
  std::uint64_t seed = 1;
  for (auto _ : state) {
    MatchOptions o;
    o.init = MatchInit::perturb;
    o.seed = seed++;
    benchmark::DoNotOptimize(match_frame(f.model, f.inputs, o).search.terms.total);
  }
}
BENCHMARK(BM_WholeSearchFromPerturbation)->Unit(benchmark::kMillisecond)->Iterations(10)->Repetitions(3)->ReportAggregatesOnly(true);

// How long cancel() takes to end a running MatchJob (the viewer's Cancel button; target
// 100 ms). Each iteration starts a 36-heading search, lets it run 150 ms (untimed), then
// times cancel() + wait(). The baseline is joining a thread that is already done.
void BM_CancelLatency(benchmark::State& state) {
  const SpeedFixture& f = fixture();
  const SimScene s = scene_from_sim(f.frame, f.model);
  MatchOptions o;
  o.init = MatchInit::headings;
  o.headings = 36;
  for (auto _ : state) {
    MatchJob job(s.scene, s.data, o);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    const auto t0 = std::chrono::steady_clock::now();
    job.cancel();
    const MatchResult r = job.wait();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (!r.search.cancelled) state.SkipWithError("the search ended before it was cancelled");
  }
}
BENCHMARK(BM_CancelLatency)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(10)->Repetitions(3)->ReportAggregatesOnly(true);

void BM_JoinFinishedThreadBaseline(benchmark::State& state) {
  for (auto _ : state) {
    std::thread t([] {});
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const auto t0 = std::chrono::steady_clock::now();
    t.join();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
}
BENCHMARK(BM_JoinFinishedThreadBaseline)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(10);

}  // namespace
}  // namespace mv

// The accuracy modes (--accuracy ...) parse their flags strictly; anything else is
// Google Benchmark's command line.
int accuracy_main(int argc, char** argv) {
  CLI::App app{"bench_match --accuracy: coregistration accuracy on simulated frames (docs/matching.md)"};
  int frames = 60, first = 0, range_grid = -1;
  std::uint64_t seed = 1;
  bool flir_background_mode = false;
  bool accuracy = false, flir_profile = false, sensitivity = false, flir_dump = false, diag = false, ground_profile = false;
  std::string options_file;
  std::vector<std::string> assignments;
  mv::BenchSettings settings;
  app.add_flag("--accuracy", accuracy, "the accuracy table (the default mode)");
  app.add_option("--frames", frames, "frames")->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "the frames' seed")->check(mv::app::whole_number_check());
  app.add_option("--first", first, "first frame (--diag, --flir-profile)")->check(CLI::Range(0, 100000));
  app.add_flag("--flir-profile", flir_profile, "the FLIR term alone around the truth");
  app.add_flag("--sensitivity", sensitivity, "each term's rise for a small move from the truth");
  app.add_flag("--flir-background", flir_background_mode, "per frame: the FLIR offset from the scene around the object (colour warped, aligned)");
  app.add_flag("--flir-dump", flir_dump, "the fine FLIR term's minimum over the offset box at the truth");
  app.add_option("--range-grid", range_grid, "frame I's range term per LADAR pixel")->check(CLI::Range(0, 100000));
  app.add_flag("--ground-profile", ground_profile, "per frame: the ground fitted around the model against the true up axis");
  app.add_flag("--diag", diag, "per frame: start, final and truth errors, and a search from the truth");
  app.add_option("--options", options_file, "match options file (YAML; docs/matching.md)");
  app.add_option("--set", assignments, "one match option, key=value (repeatable; after --options)");
  app.add_flag("--diag-truth-only", settings.diag_truth_only, "--diag: only the search from the truth");
  app.add_option("--grid-png", settings.grid_png, "--range-grid: write colour and FLIR crops with predicted edges here");
  app.add_option("--frames-from", settings.frames_from, "builtin: apc, tank, truck at 80-150 m; users: every shared mesh and the built-ins, headings 0-360, 60-200 m")
      ->check(CLI::IsMember({"builtin", "users"}));
  app.add_flag("--full-only", settings.full_only, "--accuracy: the full match only");
  app.add_option("--only-frames", settings.only_frames, "--accuracy: only these frames (0,6,11)")->delimiter(',');
  app.add_flag("--icp-debug", settings.icp_debug, "the ICP baseline's details per frame");
  app.add_option("--noise-scale", settings.noise_scale, "every sensor's noise times this (0: noise-free frames)")->check(CLI::Range(0.0, 10.0));
  app.add_flag("--icp-from-truth", settings.icp_from_truth, "start the ICP baseline at the truth");
  if (const auto status = mv::app::parse_command_line(app, argc, argv)) return *status;
  try {
    if (!options_file.empty()) mv::app::apply_match_options_file(settings.base, options_file);
    mv::app::apply_match_option_assignments(settings.base, assignments);
  } catch (const mv::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  if (flir_profile) return mv::flir_profile(settings, frames, seed, first);
  if (sensitivity) return mv::sensitivity(settings, frames, seed);
  if (flir_dump) return mv::flir_dump(settings, frames, seed);
  if (flir_background_mode) return mv::flir_background(settings, frames, seed, first);
  if (range_grid >= 0) return mv::range_grid(settings, range_grid, seed);
  if (diag) return mv::diagnose(settings, frames, seed, first);
  if (ground_profile) return mv::ground_profile(settings, frames, seed, first);
  return mv::accuracy(settings, frames, seed);
}

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--accuracy") == 0) return accuracy_main(argc, argv);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
