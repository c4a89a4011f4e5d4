#include "match/recognize.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <iomanip>
#include <numeric>
#include <sstream>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "geometry/error.h"
#include "predict/features.h"

namespace mv {

void RecognizeOptions::validate() const {
  const auto bad = [](const std::string& key, const std::string& problem) { throw InputError("<recognize>", key, problem); };
  detect.validate();
  fit.validate();
  if (!(region_margin_m >= 0 && region_margin_m <= 10)) bad("region_margin_m", "must be in [0, 10] m");
  if (screen_points < 20) bad("screen_points", "must be at least 20");
  if (refine_points < 20) bad("refine_points", "must be at least 20");
  if (screen_heading_scan_deg.empty()) bad("screen_heading_scan_deg", "needs at least one turn (0: the hypothesis itself)");
  for (const double t : screen_heading_scan_deg)
    if (!(std::abs(t) <= 90)) bad("screen_heading_scan_deg", "each turn must be within +-90 degrees");
  if (screen_tau_m.empty()) bad("screen_tau_m", "needs at least one tau");
  for (const double t : screen_tau_m)
    if (!(t > 0 && t <= 10)) bad("screen_tau_m", "each tau must be in (0, 10] m");
  if (!(screen_floor_m > 0 && screen_floor_m <= 1)) bad("screen_floor_m", "must be in (0, 1] m");
  if (!(screen_floor_deg > 0 && screen_floor_deg <= 10)) bad("screen_floor_deg", "must be in (0, 10] degrees");
  if (!(max_error > 0 && max_error <= 1)) bad("max_error", "must be in (0, 1]");
  if (!(max_camera_term > 0 && max_camera_term <= 1)) bad("max_camera_term", "must be in (0, 1]");
  if (!(size_slack_m >= 0 && size_slack_m <= 20)) bad("size_slack_m", "must be in [0, 20] m");
  if (!(max_screen_error > 0 && max_screen_error <= 1)) bad("max_screen_error", "must be in (0, 1]");
  if (!(max_see_through >= 0 && max_see_through <= 1)) bad("max_see_through", "must be in [0, 1]");
  if (!(max_shift_m >= 0 && max_shift_m <= 10)) bad("max_shift_m", "must be in [0, 10] m");
  if (refine < 1) bad("refine", "must be at least 1");
  if (top_k < 1) bad("top_k", "must be at least 1");
  if (threads < 0 || threads > 1024) bad("threads", "must be in [0, 1024] (0: all cores)");
}

RecognizeOptions recognize_options_for_range_noise(double sigma_m) {
  RecognizeOptions o;
  const double scale = std::max(1.0, 1.5 * sigma_m / o.fit.tau_m);
  o.fit.tau_m *= scale;
  for (double& t : o.fit.tau_schedule_m) t *= scale;
  for (double& t : o.screen_tau_m) t *= scale;
  o.fit.free_space_margin_m = std::max(o.fit.free_space_margin_m, 3 * sigma_m);
  return o;
}

double angular_spacing_of(const SensorModel& sensor) { return std::min(0.05, footprint_m(sensor, 1.0)); }

std::vector<Eigen::Vector3f> range_image_points(const SensorModel& sensor, const Rigid3& world_from_sensor, const RangeImage& r) {
  std::vector<Eigen::Vector3f> out;
  for (int v = 0; v < r.height; ++v)
    for (int u = 0; u < r.width; ++u) {
      const float d = r.range_m[static_cast<std::size_t>(v) * r.width + u];
      if (std::isfinite(d) && d > 0) out.push_back((world_from_sensor * back_project(sensor, Eigen::Vector2d(u, v), d)).cast<float>());
    }
  return out;
}

RecognizeOptions paper_rig_recognize_options() {
  RecognizeOptions o = recognize_options_for_range_noise(kPaperLadarNoiseM);
  o.detect.max_range_m = 1000;
  return o;
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The identity's noise (recognize.h, step 5): E sqrt(2 / N), at least 1e-6.
double error_noise(double error, int points) { return std::max(1e-6, error * std::sqrt(2.0 / std::max(1, points))); }

// Every k-th of `points`, k the least that leaves at most `most`.
std::vector<Eigen::Vector3d> every_kth(const std::vector<Eigen::Vector3d>& points, int most) {
  const std::size_t step = std::max<std::size_t>(1, (points.size() + most - 1) / static_cast<std::size_t>(most));
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < points.size(); i += step) out.push_back(points[i]);
  return out;
}

}  // namespace

Rigid3 start_at_candidate(const Model& model, const LidarDetection& d, double heading, const Eigen::Vector3d& origin, double max_shift_m) {
  const Eigen::Vector3d lo = model.bbox_min(), hi = model.bbox_max(), centre = (lo + hi) / 2;
  // The footprint's axes (W, x-z): along its long side and across it.
  const Eigen::Vector3d along(std::cos(d.heading_rad), 0, -std::sin(d.heading_rad)), across(-along.z(), 0, along.x());
  // The model's extent along each: its length along the long side when it is turned
  // along it (within 45 degrees), else its width.
  const double turn = std::abs(std::remainder(heading - d.heading_rad, M_PI));
  const bool lengthwise = turn < M_PI / 4;
  const double model_along = lengthwise ? hi.x() - lo.x() : hi.z() - lo.z();
  const double model_across = lengthwise ? hi.z() - lo.z() : hi.x() - lo.x();
  Eigen::Vector3d view = d.centre - origin;
  view.y() = 0;
  const auto away = [&](const Eigen::Vector3d& axis, double model_extent, double seen_extent) {
    const double s = view.dot(axis) >= 0 ? 1.0 : -1.0;
    return axis * (s * std::clamp((model_extent - seen_extent) / 2, 0.0, max_shift_m));
  };
  Eigen::Vector3d target = d.centre + away(along, model_along, d.length_m) + away(across, model_across, d.width_m);
  target.y() = d.ground_y + (centre.y() - lo.y());
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()));
  return Rigid3(rotation, target - rotation * centre);
}

CandidatePoints candidate_points(const LidarDetection& d, const std::vector<Eigen::Vector3f>& cloud, double half_diagonal_m,
                                 double height_m, const RecognizeOptions& o) {
  const double radius = half_diagonal_m + o.region_margin_m, r2 = radius * radius;
  const double bottom = d.ground_y - 1.0, clearance = d.ground_y + o.fit.ground_clearance_m;
  const double top = d.ground_y + height_m + o.region_margin_m;
  CandidatePoints out;
  for (const Eigen::Vector3f& p : cloud) {
    const double dx = p.x() - d.centre.x(), dz = p.z() - d.centre.z();
    if (dx * dx + dz * dz > r2 || !(p.y() >= bottom && p.y() <= top)) continue;
    (p.y() < clearance ? out.ground : out.region).push_back(p.cast<double>());
  }
  return out;
}

LidarFitResult screen_at_candidate(const LidarFitModel& model, const LidarDetection& d, const std::vector<Eigen::Vector3d>& region,
                                   const std::vector<Eigen::Vector3d>& ground, const Eigen::Vector3d& origin, const RecognizeOptions& o) {
  const std::vector<Eigen::Vector3d> subset = every_kth(region, o.screen_points);
  const std::vector<Eigen::Vector3d> free_space = every_kth(ground, o.screen_points);
  LidarFitOptions screen = o.fit;
  screen.tau_m = o.screen_tau_m.back();
  screen.tau_schedule_m.assign(o.screen_tau_m.begin(), o.screen_tau_m.end() - 1);
  screen.rival_headings.clear();
  for (int i = 0; i < 6; ++i) screen.floor_steps[i] = i < 3 ? o.screen_floor_m : o.screen_floor_deg * M_PI / 180;
  screen.heading_restarts.clear();
  const std::vector<double>& headings = d.heading_hypotheses;
  // Each heading hypothesis has its own start (the shift depends on how the model is
  // turned), so each is its own fit; the best is kept.
  LidarFitResult best;
  bool have = false;
  LidarFitOptions coarsest = screen;
  coarsest.tau_m = o.screen_tau_m.front();
  for (std::size_t k = 0; k < std::max<std::size_t>(1, headings.size()); ++k) {
    // The footprint's heading can be 20-25 deg off a vehicle's (a tank's gun, an SUV's
    // mirrors and wheels; KITTI-format frames, seed 2), farther than the fit's first
    // step reaches: the start is the best of a scan about the hypothesis at the
    // coarsest tau, a few error evaluations.
    Rigid3 start;
    double start_error = 2;
    for (const double turn_deg : o.screen_heading_scan_deg) {
      const double h = (headings.empty() ? d.heading_rad : headings[k]) + turn_deg * M_PI / 180;
      const Rigid3 pose = start_at_candidate(model.model(), d, h, origin, o.max_shift_m);
      const double e = model.error(pose, subset, origin, coarsest);
      if (e < start_error) start_error = e, start = pose;
    }
    const LidarFitResult r = fit_model_to_points(model, start, subset, origin, screen, {}, free_space);
    if (!have || r.error < best.error) best = r, have = true;
  }
  return best;
}

std::optional<LocatedModel> locate_model(const LidarFitModel& model, const std::vector<LidarDetection>& candidates,
                                         const std::vector<Eigen::Vector3f>& cloud, const Eigen::Vector3d& origin,
                                         const RecognizeOptions& o, const std::vector<std::size_t>& taken) {
  o.validate();
  const Eigen::Vector3d size = model.model().bbox_max() - model.model().bbox_min();
  std::optional<LocatedModel> best;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    if (std::find(taken.begin(), taken.end(), c) != taken.end()) continue;
    const CandidatePoints near = candidate_points(candidates[c], cloud, std::hypot(size.x(), size.z()) / 2, size.y(), o);
    const LidarFitResult r = screen_at_candidate(model, candidates[c], near.region, near.ground, origin, o);
    if (!best || r.error < best->error) best = LocatedModel{r.world_from_model, r.error, c};
  }
  return best;
}

namespace {

// Stage 5 (recognize.h): the candidate's verdict from its ranked hypotheses.
void decide(RecognizedCandidate& c, const RecognizeOptions& o) {
  if (c.ranked.empty()) {
    c.verdict = MatchVerdict::no_match;
    std::ostringstream s;
    s << "no model was fitted: what the sensor saw (" << std::setprecision(2) << c.detection.length_m << " m long, "
      << c.detection.height_m << " m high) is larger than every model";
    c.reason = s.str();
    return;
  }
  const RecognitionHypothesis& best = c.ranked.front();
  c.identity_margin = std::numeric_limits<double>::infinity();
  // Against the runner-up the sensor does not see through (ranked before any it does).
  if (c.ranked.size() > 1 && c.ranked[1].refined && c.ranked[1].see_through <= o.max_see_through)
    c.identity_margin = (c.ranked[1].error - best.error) / error_noise(best.error, c.region_points);
  if (best.see_through > o.max_see_through) {
    c.verdict = MatchVerdict::no_match;
    std::ostringstream s;
    s << "the sensor sees through the best model (" << best.name << "): " << std::setprecision(2) << 100 * best.see_through
      << "% of the returns meeting it lie beyond it";
    c.reason = s.str();
  } else if (best.camera_term > o.max_camera_term) {  // false when NaN (no camera sees it)
    c.verdict = MatchVerdict::no_match;
    std::ostringstream s;
    s << "the colour images show no edges along the best model's (" << best.name << ") outline (camera term " << std::setprecision(2)
      << best.camera_term << " > " << o.max_camera_term << ")";
    c.reason = s.str();
  } else if (best.fit.confidence.verdict == MatchVerdict::no_match) {
    c.verdict = MatchVerdict::no_match;
    c.reason = best.name + ": " + best.fit.confidence.reason;
  } else if (best.error > o.max_error) {
    c.verdict = MatchVerdict::no_match;
    std::ostringstream s;
    s << "the best model (" << best.name << ") leaves error " << std::setprecision(3) << best.error << " > max_error " << o.max_error;
    c.reason = s.str();
  } else if (best.fit.confidence.verdict == MatchVerdict::ambiguous) {
    c.verdict = MatchVerdict::ambiguous;
    c.reason = best.name + ": " + best.fit.confidence.reason;
  } else if (c.identity_margin < 1) {
    c.verdict = MatchVerdict::ambiguous;
    c.reason = best.name + " and " + c.ranked[1].name + " fit within the error's noise";
  } else {
    c.verdict = MatchVerdict::matched;
  }
}

void report_fit(const RecognitionMonitor& monitor, RecognitionEvent::Stage stage, std::size_t d, std::size_t m, const LidarFitResult& r,
                int done, int total) {
  if (!monitor.on_event) return;
  RecognitionEvent e;
  e.stage = stage;
  e.candidate = d, e.model = m;
  e.world_from_model = r.world_from_model;
  e.error = r.error;
  e.done = done, e.total = total;
  monitor.report(e);
}

// What the stages (recognize.h, steps 1-5) leave, candidate-major, for each candidate's ranking.
struct StageResults {
  std::vector<LidarDetection> detections;
  std::vector<std::vector<Eigen::Vector3d>> regions;
  std::vector<std::vector<std::size_t>> order;   // per candidate, the models by screen error
  std::vector<LidarFitResult> screened;          // `models` per candidate
  std::vector<LidarFitResult> refined;           // `refine` per candidate, in `order`
  std::vector<double> see_through, camera_term;  // as refined
  std::vector<bool> worth;                       // the best screen was good enough to refine
  std::size_t models = 0, refine = 0;
};

// Candidate d's ranked hypotheses (step 4) and verdict (step 6).
RecognizedCandidate assemble(const StageResults& st, std::size_t d, const std::vector<LibraryModel>& library, const RecognizeOptions& o) {
  const std::size_t nm = st.models, refine = st.refine;
  RecognizedCandidate c;
  c.detection = st.detections[d];
  c.region_points = static_cast<int>(st.regions[d].size());
  std::vector<RecognitionHypothesis> full, rest;
  for (std::size_t r = 0; r < nm; ++r) {
    const std::size_t m = st.order[d][r];
    if (st.screened[d * nm + m].evaluations == 0) continue;  // not screened: too small for what was seen
    RecognitionHypothesis h;
    h.model = m;
    h.name = library[m].name;
    h.refined = r < refine && st.worth[d] && st.refined[d * refine + r].evaluations > 0;  // not when cancelled first
    h.fit = h.refined ? st.refined[d * refine + r] : st.screened[d * nm + m];
    if (h.refined) h.see_through = st.see_through[d * refine + r], h.camera_term = st.camera_term[d * refine + r];
    h.world_from_model = h.fit.world_from_model;
    h.error = h.fit.error;
    (h.refined ? full : rest).push_back(std::move(h));
  }
  std::stable_sort(full.begin(), full.end(), [&](const auto& a, const auto& b) {
    const bool seen_a = a.see_through > o.max_see_through, seen_b = b.see_through > o.max_see_through;
    return seen_a != seen_b ? seen_b : a.error < b.error;
  });
  for (auto& h : full) c.ranked.push_back(std::move(h));
  for (auto& h : rest) c.ranked.push_back(std::move(h));
  decide(c, o);
  if (!st.worth[d] && !c.ranked.empty()) {
    c.verdict = MatchVerdict::no_match;
    std::ostringstream s;
    s << "the best screen (" << c.ranked.front().name << ") leaves error " << std::setprecision(3) << c.ranked.front().error
      << " > max_screen_error " << o.max_screen_error;
    c.reason = s.str();
  }
  if (c.ranked.size() > static_cast<std::size_t>(o.top_k)) c.ranked.resize(static_cast<std::size_t>(o.top_k));
  return c;
}

}  // namespace

MatchVerdict frame_verdict(const std::vector<RecognizedCandidate>& candidates) {
  MatchVerdict v = MatchVerdict::no_match;
  for (const RecognizedCandidate& c : candidates)
    if (c.verdict == MatchVerdict::matched) v = MatchVerdict::matched;
    else if (c.verdict == MatchVerdict::ambiguous && v == MatchVerdict::no_match) v = MatchVerdict::ambiguous;
  return v;
}

const char* to_string(RecognitionEvent::Stage stage) {
  switch (stage) {
    case RecognitionEvent::Stage::detected: return "detected";
    case RecognitionEvent::Stage::screened: return "screened";
    case RecognitionEvent::Stage::refined: return "refined";
    case RecognitionEvent::Stage::coregistered: return "coregistered";
  }
  return "?";
}

Recognition recognize_in_points(const std::vector<Eigen::Vector3f>& cloud, const Eigen::Vector3d& origin,
                                const std::vector<LibraryModel>& library, const RecognizeOptions& o,
                                const std::vector<FitCamera>& cameras, const RecognitionMonitor& monitor) {
  o.validate();
  if (library.empty()) throw InputError("<recognize>", "models", "the library has no model");
  for (const LibraryModel& m : library)
    if (!m.model || m.model->faces.empty()) throw InputError("<recognize>", "models", "model '" + m.name + "' has no faces");
  std::unique_ptr<tbb::global_control> limit;
  if (o.threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);
  Recognition out;
  auto t0 = std::chrono::steady_clock::now();
  // Each model's ray scene and surface samples, once (in parallel).
  std::vector<std::unique_ptr<LidarFitModel>> prepared(library.size());
  tbb::parallel_for(std::size_t{0}, library.size(), [&](std::size_t m) { prepared[m] = std::make_unique<LidarFitModel>(*library[m].model); });
  double half_diagonal = 0, height = 0;
  for (const LibraryModel& m : library) {
    const Eigen::Vector3d size = m.model->bbox_max() - m.model->bbox_min();
    half_diagonal = std::max(half_diagonal, std::hypot(size.x(), size.z()) / 2);
    height = std::max(height, size.y());
  }
  out.seconds_prepare = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  StageResults st;
  st.detections = detect_vehicles_in_lidar(cloud, origin, o.detect);
  const std::vector<LidarDetection>& detections = st.detections;
  out.seconds_detect = seconds_since(t0);
  {
    RecognitionEvent e;
    e.stage = RecognitionEvent::Stage::detected;
    e.detections = detections;
    e.done = e.total = static_cast<int>(detections.size());
    monitor.report(e);
  }

  // Stage 2: every (candidate, model) pair.
  t0 = std::chrono::steady_clock::now();
  const std::size_t nd = detections.size(), nm = library.size();
  st.models = nm;
  std::vector<std::vector<Eigen::Vector3d>>& regions = st.regions;
  regions.resize(nd);
  std::vector<std::vector<Eigen::Vector3d>> grounds(nd);
  for (std::size_t d = 0; d < nd; ++d) {
    CandidatePoints near = candidate_points(detections[d], cloud, half_diagonal, height, o);
    regions[d] = std::move(near.region);
    grounds[d] = std::move(near.ground);
  }
  const std::vector<std::vector<Eigen::Vector3d>> no_ground(nd);
  const auto& fit_grounds = o.free_space ? grounds : no_ground;
  std::vector<LidarFitResult>& screened = st.screened;
  screened.resize(nd * nm);
  // A model smaller than what the sensor saw of the candidate is not screened there.
  const auto fits_in = [&](std::size_t d, std::size_t m) {
    const Eigen::Vector3d size = library[m].model->bbox_max() - library[m].model->bbox_min();
    return detections[d].length_m <= std::max(size.x(), size.z()) + o.size_slack_m && detections[d].height_m <= size.y() + o.size_slack_m;
  };
  std::atomic<int> screens{0};
  int screen_total = 0;
  for (std::size_t k = 0; k < nd * nm; ++k) screen_total += fits_in(k / nm, k % nm);
  tbb::parallel_for(std::size_t{0}, nd * nm, [&](std::size_t k) {
    const std::size_t d = k / nm, m = k % nm;
    if (!fits_in(d, m) || monitor.cancelled()) return;  // left at error 1, ranked last (not screened)
    screened[k] = screen_at_candidate(*prepared[m], detections[d], regions[d], fit_grounds[d], origin, o);
    report_fit(monitor, RecognitionEvent::Stage::screened, d, m, screened[k], ++screens, screen_total);
  });
  out.fits += screens.load();
  out.seconds_screen = seconds_since(t0);

  // Stage 3: each candidate's best screened models, fully.
  t0 = std::chrono::steady_clock::now();
  const std::size_t refine = st.refine = std::min<std::size_t>(static_cast<std::size_t>(o.refine), nm);
  std::vector<std::vector<std::size_t>>& order = st.order;
  order.resize(nd);
  for (std::size_t d = 0; d < nd; ++d) {
    order[d].resize(nm);
    std::iota(order[d].begin(), order[d].end(), std::size_t{0});
    std::stable_sort(order[d].begin(), order[d].end(),
                     [&](std::size_t a, std::size_t b) { return screened[d * nm + a].error < screened[d * nm + b].error; });
  }
  std::vector<std::vector<Eigen::Vector3d>> refine_regions(nd);
  std::vector<std::vector<Eigen::Vector3d>> refine_grounds(nd);
  for (std::size_t d = 0; d < nd; ++d) {
    refine_regions[d] = every_kth(regions[d], o.refine_points);
    refine_grounds[d] = every_kth(fit_grounds[d], o.refine_points);
  }
  std::vector<LidarFitResult>& refined = st.refined;
  refined.resize(nd * refine);
  std::vector<bool>& worth = st.worth;  // the candidate's best screen is good enough to refine
  worth.resize(nd);
  for (std::size_t d = 0; d < nd; ++d) worth[d] = screened[d * nm + order[d][0]].error <= o.max_screen_error;
  std::atomic<int> refines{0};
  const auto to_refine = [&](std::size_t k) {
    const std::size_t d = k / refine, m = order[d][k % refine];
    return worth[d] && screened[d * nm + m].evaluations > 0;
  };
  int refine_total = 0;
  for (std::size_t k = 0; k < nd * refine; ++k) refine_total += to_refine(k);
  tbb::parallel_for(std::size_t{0}, nd * refine, [&](std::size_t k) {
    const std::size_t d = k / refine, m = order[d][k % refine];
    if (!to_refine(k) || monitor.cancelled()) return;
    refined[k] = fit_model_to_points(*prepared[m], screened[d * nm + m].world_from_model, refine_regions[d], origin, o.fit, {},
                                     refine_grounds[d]);
    report_fit(monitor, RecognitionEvent::Stage::refined, d, m, refined[k], ++refines, refine_total);
  });
  // The free-space evidence of each refined pose, on every return near the candidate.
  std::vector<double>& see_through = st.see_through;
  see_through.assign(nd * refine, 0);
  tbb::parallel_for(std::size_t{0}, nd * refine, [&](std::size_t k) {
    const std::size_t d = k / refine, m = order[d][k % refine];
    if (!worth[d] || refined[k].evaluations == 0) return;
    std::vector<Eigen::Vector3d> near = regions[d];
    near.insert(near.end(), grounds[d].begin(), grounds[d].end());
    see_through[k] = prepared[m]->see_through(refined[k].world_from_model, near, origin, o.fit.free_space_margin_m).fraction();
  });
  out.fits += refines.load();
  // The cameras' confirmation of each refined pose: one predictor per model, built when
  // first needed (sequential: the predictor is not shared between threads).
  std::vector<double>& camera_term = st.camera_term;
  camera_term.assign(nd * refine, std::numeric_limits<double>::quiet_NaN());
  if (!cameras.empty()) {
    std::vector<std::unique_ptr<FeaturePredictor>> predictors(nm);
    for (std::size_t k = 0; k < nd * refine; ++k) {
      const std::size_t d = k / refine, m = order[d][k % refine];
      if (!worth[d] || refined[k].evaluations == 0) continue;
      if (!predictors[m]) predictors[m] = std::make_unique<FeaturePredictor>(*library[m].model);
      double sum = 0;
      int seen = 0;
      for (const FitCamera& c : cameras) {
        const double e = camera_silhouette_term(*predictors[m], c, refined[k].world_from_model);
        if (!std::isnan(e)) sum += e, ++seen;
      }
      if (seen) camera_term[k] = sum / seen;
    }
  }
  out.seconds_refine = seconds_since(t0);

  out.cancelled = monitor.cancelled();
  for (std::size_t d = 0; d < nd; ++d) {
    out.candidates.push_back(assemble(st, d, library, o));
    if (out.cancelled && out.candidates.back().ranked.empty()) out.candidates.back().reason = "not fitted: the recognition was cancelled";
  }
  out.verdict = frame_verdict(out.candidates);
  return out;
}

}  // namespace mv
