#include "match/match_stages.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <tbb/parallel_for.h>

#include "geometry/error.h"
#include "geometry/pinhole.h"

namespace mv {

namespace {

SearchOptions search_options(const Hypothesis& h, const MatchOptions& o) {
  SearchOptions s = default_search_options(h);
  if (o.free) s.free = *o.free;
  s.polish = o.polish;
  s.parallel = o.parallel;
  s.max_evaluations = o.max_evaluations;
  // A parameter of an absent (or locked-out) sensor has nothing to pull on it.
  const MatchWeights& w = o.error.weights;
  if (!h.thermal || w.flir <= 0) s.free[kFlirDx] = s.free[kFlirDy] = false;
  if (!h.range || w.range <= 0) s.free[kLadarDx] = s.free[kLadarDy] = false;
  if (!h.color || w.color <= 0) s.free[kColorSuScale] = s.free[kColorSvScale] = false;
  return s;
}

}  // namespace

MatchStages::MatchStages(const FeaturePredictor& predictor_, const MatchInputs& inputs, const MatchOptions& options, const Hypothesis& start_,
                         const std::atomic<bool>* cancel_)
    : in(inputs),
      o(options),
      start(start_),
      cancel(cancel_),
      predictor(predictor_),
      error(predictor, start_, inputs.data, options.error),
      so(search_options(start_, options)),
      centre_in_model(predictor_.model().bbox_min() + 0.5 * predictor_.model().size()),
      model_min(predictor_.model().bbox_min()),
      model_max(predictor_.model().bbox_min() + predictor_.model().size()),
      use_flir_region(options.flir_region_scan && error.uses_flir() && so.free[kFlirDx] && so.free[kFlirDy]) {
  if (o.coarse_blur_px > 0 && (error.uses_color() || error.uses_flir())) {
    MatchErrorOptions co = o.error;
    co.optical.blur_px = o.coarse_blur_px;
    co.optical.flir_blur_px = o.coarse_flir_blur_px;
    co.optical.flir_polarity = o.coarse_flir_polarity;
    // At a blur of pixels the bilinear peak's pixel-centre bias does not matter.
    co.optical.gradient_upsample = 1;
    coarse.emplace(predictor, start, in.data, co, &error);  // shares the scene parts; its gradients are its own (other blur)
  }
}

SearchResult MatchStages::coarse_pass(const MatchParams& s0, const TraceSink& trace, double extra_floor, double start_factor) {
  SearchOptions c = so;
  c.polish = false;
  if (hold_ladar_in_coarse) c.free[kLadarDx] = c.free[kLadarDy] = false;
  for (double& f : c.floor_steps) f *= o.coarse_floor_factor;
  if (start_factor > 0)
    for (int i = 0; i < kMatchParamCount; ++i)
      c.initial_steps[i] = std::max(c.floor_steps[i], std::min(c.initial_steps[i], start_factor * c.floor_steps[i]));
  for (double& f : c.floor_steps) f *= std::max(1.0, extra_floor);
  return local_search(*coarse, c, trace, cancel, s0);
}

// The fine pass from a coarse result; counts and time of `before` are added.
SearchResult MatchStages::fine_pass(const SearchResult& before, const MatchParams& s0, const TraceSink& trace) {
  SearchOptions fine = so;
  for (int i = 0; i < kMatchParamCount; ++i)
    fine.initial_steps[i] = std::max(so.floor_steps[i], so.initial_steps[i] * o.fine_start_factor);
  SearchResult rf = local_search(error, fine, trace, cancel, before.params);
  rf.evaluations += before.evaluations;
  rf.accepted_steps += before.accepted_steps;
  rf.seconds += before.seconds;
  rf.start_terms = error.evaluate(s0);
  return rf;
}

// One search from parameters s: the coarse pass, then the fine one.
SearchResult MatchStages::search(const MatchParams& s0, const TraceSink& trace) {
  if (!coarse) return local_search(error, so, trace, cancel, s0);
  const SearchResult rc = coarse_pass(s0, trace);
  if (rc.cancelled) return rc;
  return fine_pass(rc, s0, trace);
}

int MatchStages::take_best(const Score& score, const std::vector<MatchParams>& cand, MatchParams& p) {
  std::vector<double> tot(cand.size(), std::numeric_limits<double>::infinity());
  auto one = [&](std::size_t j) {
    if (cancel && cancel->load()) return;
    tot[j] = score(cand[j]);
  };
  if (o.parallel) tbb::parallel_for(std::size_t{0}, cand.size(), one);
  else for (std::size_t j = 0; j < cand.size(); ++j) one(j);
  double best = score(p);
  MatchParams chosen = p;
  for (std::size_t j = 0; j < cand.size(); ++j)
    if (tot[j] < best - 1e-9) best = tot[j], chosen = cand[j];
  p = chosen;
  return static_cast<int>(cand.size()) + 1;
}

// Grid scan of parameters ix, iy of p: +-range at step around p (inside the search
// box), p moved to the best score; returns the evaluations made.
int MatchStages::grid_scan(const Score& score, MatchParams& p, int ix, int iy, double range_x, double range_y, double step_x, double step_y) {
  const int nx = static_cast<int>(std::lround(range_x / step_x)), ny = static_cast<int>(std::lround(range_y / step_y));
  std::vector<MatchParams> cand;
  for (int a = -nx; a <= nx; ++a)
    for (int b = -ny; b <= ny; ++b) {
      MatchParams q = p;
      q[ix] += a * step_x, q[iy] += b * step_y;
      if (so.limits[ix] > 0 && std::abs(q[ix]) > so.limits[ix]) continue;
      if (so.limits[iy] > 0 && std::abs(q[iy]) > so.limits[iy]) continue;
      cand.push_back(q);
    }
  return take_best(score, cand, p);
}

std::optional<Eigen::Vector2d> MatchStages::flir_centre_px(const MatchParams& q) {
  const std::size_t ti = *start.thermal;
  const Rig r = start.rig_at(q);
  return project(r.sensor(ti).pinhole(), r.sensor_from_world(ti) * (start.world_from_model * centre_in_model));
}

MatchStages::FlirRegions MatchStages::regions_at(const MatchParams& p) {
  const std::size_t ti = *start.thermal;
  if (flir_grey.empty()) flir_grey = grey_levels(in.data.thermal);
  FlirRegions fr;
  const std::optional<Eigen::Vector2d> c = flir_centre_px(p);
  if (!c) return fr;
  const Rig rig = start.rig_at(p);
  fr.regions = silhouette_regions(predictor, rig.sensor(ti).pinhole(), rig.sensor_from_world(ti), start.world_from_model,
                                  o.flir_region_band_px);
  fr.centre_px = *c;
  return fr;
}

double MatchStages::region_score(const FlirRegions& fr, const MatchParams& q) {
  if (fr.regions.empty()) return 0.0;
  const std::optional<Eigen::Vector2d> c = flir_centre_px(q);
  if (!c) return 0.0;
  const double d = region_contrast(flir_grey, fr.regions, *c - fr.centre_px);
  return (o.coarse_flir_polarity != 0 ? o.coarse_flir_polarity * d : std::abs(d)) / o.flir_region_scale;
}

// The FLIR offset of p, the pose held. Without the region scan: the whole box at 1 px
// on the coarse FLIR edge term, then +-1 px at 0.25 px on the fine FLIR term. With it,
// both grids minimise the fine FLIR term minus the region score (see MatchOptions).
int MatchStages::flir_offset_scan(MatchParams& p) {
  if (!so.free[kFlirDx] || !so.free[kFlirDy] || !error.uses_flir()) return 0;
  const MatchParams fs = so.initial_steps;  // 2 px FLIR (default_search_options)
  MatchErrorOptions fo = o.error;
  fo.weights = {0, 0, 1};
  const MatchError flir_fine(predictor, start, in.data, fo, &error);
  if (use_flir_region) {
    const FlirRegions fr = regions_at(p);
    const Score flir_and_region = [&](const MatchParams& q) {
      return flir_fine.evaluate(q).total - region_score(fr, q);
    };
    int n = grid_scan(flir_and_region, p, kFlirDx, kFlirDy, so.limits[kFlirDx], so.limits[kFlirDy], fs[kFlirDx] / 2,
                      fs[kFlirDy] / 2);
    return n + grid_scan(flir_and_region, p, kFlirDx, kFlirDy, fs[kFlirDx] / 2, fs[kFlirDy] / 2, fs[kFlirDx] / 8,
                         fs[kFlirDy] / 8);
  }
  fo.optical.blur_px = std::max(o.coarse_blur_px, o.error.optical.blur_px);
  if (o.coarse_flir_blur_px >= 0) fo.optical.flir_blur_px = std::max(o.coarse_flir_blur_px, o.error.optical.blur_px);
  fo.optical.flir_polarity = o.coarse_flir_polarity;
  fo.optical.gradient_upsample = 1;
  const MatchError flir_coarse(predictor, start, in.data, fo, coarse ? &*coarse : nullptr);
  int n = grid_scan(total_of(flir_coarse), p, kFlirDx, kFlirDy, so.limits[kFlirDx], so.limits[kFlirDy], fs[kFlirDx] / 2,
                    fs[kFlirDy] / 2);
  return n + grid_scan(total_of(flir_fine), p, kFlirDx, kFlirDy, fs[kFlirDx] / 2, fs[kFlirDy] / 2, fs[kFlirDx] / 8,
                       fs[kFlirDy] / 8);
}

// The match error with the region score (weighted as the FLIR term is): what the
// offset scan compares its re-run against the search's result by.
double MatchStages::total_with_region(const MatchParams& q, double total) {
  if (!use_flir_region) return total;
  const MatchWeights& w = o.error.weights;
  const double wsum = (error.uses_range() ? w.range : 0) + (error.uses_color() ? w.color : 0) + w.flir;
  return total - w.flir / wsum * region_score(regions_at(q), q);
}

// Stage 1 (range_stage.*): the object's position, depth and heading on the range term
// alone. Returns the winning search (params relative to the start) with the
// evaluations and time of every restart; params zero when the stage does not run.
SearchResult MatchStages::range_stage() {
  int evaluations = 0;
  double seconds = 0;
  if (!(o.range_stage && error.uses_range() && (error.uses_color() || error.uses_flir()))) return SearchResult{};
  MatchErrorOptions ro = o.error;
  ro.weights = {1, 0, 0};
  const MatchError range_only(predictor, start, in.data, ro, &error);
  SearchOptions rs = so;
  rs.polish = false;
  rs.free = MatchParamMask{};
  for (int i : {kDx, kDy, kDz, kDheading}) rs.free[i] = so.free[i];
  for (double& f : rs.floor_steps) f *= o.coarse_floor_factor;
  // From the start and from the start turned by +-k range_stage_restart_deg; the
  // lowest range term wins (ties to the earlier start).
  SearchResult rr;
  for (int k = 0; k <= 2 * std::max(0, so.free[kDheading] ? o.range_stage_restarts : 0); ++k) {
    MatchParams s0{};
    s0[kDheading] = ((k + 1) / 2) * (k % 2 ? 1.0 : -1.0) * o.range_stage_restart_deg * std::numbers::pi / 180.0;
    const SearchResult r1 = local_search(range_only, rs, {}, cancel, s0);
    evaluations += r1.evaluations, seconds += r1.seconds;
    if (k == 0 || r1.terms.total < rr.terms.total) rr = r1;
    if (r1.cancelled) {
      rr.cancelled = true;
      break;
    }
  }
  rr.evaluations = evaluations, rr.seconds = seconds;
  return rr;
}

bool MatchStages::ground_contact(MatchParams& p) {
  ground_.reset();
  ground_taken_ = {};
  if (!o.ground.enabled || !in.data.range || !error.uses_range() || !so.free[kDpitch] || !so.free[kDroll]) return false;
  const std::optional<GroundPlane> g = estimate_ground(start, p, *in.data.range, model_min, model_max, o.ground);
  if (!g) return false;
  ground_ = g;
  std::array<bool, 2> taken{};
  const MatchParams rested = rest_on_ground(start, p, *g, model_min, model_max, o.ground.max_sigma_deg, &taken);
  ground_taken_ = taken;
  if (!taken[0] && !taken[1]) return false;
  p = rested;
  if (o.ground.hold_tilt) so.free[kDpitch] = so.free[kDroll] = false;
  return true;
}

// p with the object moved (ex, ey) metres across the line of sight and the free FLIR
// and LADAR offsets moved back as much: those sensors' images of the object unchanged.
MatchParams MatchStages::slid(MatchParams p, double ex, double ey) const {
  p[kDx] += ex, p[kDy] += ey;
  if (so.free[kFlirDx]) p[kFlirDx] -= ex;
  if (so.free[kFlirDy]) p[kFlirDy] -= ey;
  if (so.free[kLadarDx]) p[kLadarDx] -= ex;
  if (so.free[kLadarDy]) p[kLadarDy] -= ey;
  return p;
}

// Stage 2 (colour_scan.*), from `base` (moved to the best candidate); returns the
// evaluations made.
int MatchStages::colour_scan(MatchParams& base) {
  // The range stage placed the object in the LADAR's image, but the
  // LADAR offset is still the start's (up to ~1 px, several colour pixels), so the
  // object is off by as much in the colour image. Scan the colour-only lateral shift
  // (the FLIR and LADAR offsets compensating, so those images do not change) on the
  // colour term alone, over a grid: a local search cannot cross the few pixels where
  // the blurred colour term's basin is shallower than background edges' (a tree
  // line, a shadow).
  if (!(o.colour_scan_px > 0 && error.uses_color() && so.free[kDx] && so.free[kDy] &&
        (so.free[kFlirDx] || so.free[kLadarDx])))
    return 0;
  int evaluations = 0;
  MatchErrorOptions co = o.error;
  co.weights = {0, 1, 0};
  co.optical.blur_px = o.colour_scan_blur_px;
  const MatchError colour_only(predictor, start, in.data, co, &error);
  const Pinhole& kc = start.rig.sensor(*start.color).pinhole();
  const double z = std::max(1.0, start.platform_from_model0().translation.z() + base[kDz]);
  const int n = static_cast<int>(std::lround(o.colour_scan_px / o.colour_scan_step_px));
  std::vector<MatchParams> cand;
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b) {
      const MatchParams q = slid(base, a * o.colour_scan_step_px * z / kc.su, b * o.colour_scan_step_px * z / kc.sv);
      bool inside = true;
      for (int k = 0; k < kMatchParamCount; ++k)
        if (so.limits[k] > 0 && std::abs(q[k]) > so.limits[k]) inside = false;
      if (inside) cand.push_back(q);
    }
  evaluations += take_best(total_of(colour_only), cand, base);
  // The FLIR offset likewise (the colour scan kept the FLIR image fixed).
  evaluations += flir_offset_scan(base);
  hold_ladar_in_coarse = o.coarse_holds_ladar_offset;
  return evaluations;
}

// Stages 1-4 (6 inside each local_search): the range stage, the colour scan, then the
// coarse pass from the start and from the start turned by +-k restarts.heading_deg, the
// fine pass from the coarse winner and, with fine.from_range_stage, from stage 2's result;
// the lower fine error wins and only its steps reach the trace.
SearchResult MatchStages::search_with_restarts(const TraceSink& trace) {
  const SearchResult ranged = range_stage();
  int evaluations = ranged.evaluations;
  double seconds = ranged.seconds;
  if (ranged.cancelled) {
    SearchResult c = ranged;
    c.start_terms = c.terms = error.evaluate(MatchParams{});
    return c;
  }
  MatchParams base = ranged.params;
  ground_contact(base);
  evaluations += colour_scan(base);
  if (!coarse || o.restarts <= 0 || !so.free[kDheading]) {
    SearchResult r = search(base, trace);
    r.evaluations += evaluations, r.seconds += seconds;
    r.start_terms = error.evaluate(MatchParams{});
    return r;
  }
  std::vector<MatchParams> starts(1, base);
  for (int k = 1; k <= o.restarts; ++k)
    for (double sgn : {1.0, -1.0}) {
      MatchParams s = base;
      s[kDheading] += sgn * k * o.restart_heading_deg * std::numbers::pi / 180.0;
      starts.push_back(s);
    }
  SearchResult best;
  std::vector<TraceStep> best_trace;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    std::vector<TraceStep> steps;
    TraceSink collect;
    if (trace) collect = [&steps](const TraceStep& t) { steps.push_back(t); };
    const SearchResult rc = coarse_pass(starts[i], collect, o.restart_floor_factor);
    evaluations += rc.evaluations, seconds += rc.seconds;
    if (!rc.cancelled) rivals_.push_back({rc.params, error.evaluate(rc.params).total});  // where each restart ends, on the fine error
    if (i == 0 || rc.terms.total < best.terms.total) best = rc, best_trace = std::move(steps);
    if (rc.cancelled) break;
  }
  // With two fine candidates (fine_from_range_stage) the coarse steps reach the trace
  // only if the candidate that continues from them wins.
  const bool two_candidates = o.fine_from_range_stage && base != MatchParams{};
  TraceSink coarse_sink = trace;
  if (two_candidates && trace) coarse_sink = [&best_trace](const TraceStep& t) { best_trace.push_back(t); };
  else for (const TraceStep& t : best_trace) trace(t);
  if (o.restart_floor_factor > 1 && !best.cancelled) {
    // The winner continues down to the coarse floors (from twice the capped floors).
    const SearchResult rc = coarse_pass(best.params, coarse_sink, 1.0, 2.0 * o.restart_floor_factor);
    evaluations += rc.evaluations, seconds += rc.seconds;
    best = rc;
  }
  best.evaluations = evaluations, best.seconds = seconds;
  if (best.cancelled) {
    if (two_candidates)
      for (const TraceStep& t : best_trace) trace(t);
    best.start_terms = error.evaluate(MatchParams{});
    return best;
  }
  if (!two_candidates) return fine_pass(best, MatchParams{}, trace);
  // Second candidate: the fine pass straight from the range stage's (and scans')
  // result, which the blurred coarse objective cannot drag onto background edges; the
  // lower (fine) match error wins. Only the winner's steps reach the trace.
  std::vector<TraceStep> steps_a, steps_b;
  TraceSink collect_a, collect_b;
  if (trace) {
    collect_a = [&steps_a](const TraceStep& t) { steps_a.push_back(t); };
    collect_b = [&steps_b](const TraceStep& t) { steps_b.push_back(t); };
  }
  SearchResult a = fine_pass(best, MatchParams{}, collect_a);
  SearchResult b;
  bool take_b = false;
  if (!a.cancelled) {
    SearchResult from_range;
    from_range.params = base;
    b = fine_pass(from_range, MatchParams{}, collect_b);
    take_b = !b.cancelled && b.terms.total < a.terms.total;
    if (!b.cancelled) rivals_.push_back({take_b ? a.params : b.params, take_b ? a.terms.total : b.terms.total});
  }
  if (take_b) {
    for (const TraceStep& t : steps_b) trace(t);
  } else {
    for (const TraceStep& t : best_trace) trace(t);
    for (const TraceStep& t : steps_a) trace(t);
  }
  SearchResult& w = take_b ? b : a;
  w.evaluations = a.evaluations + b.evaluations;
  w.seconds = a.seconds + b.seconds;
  w.cancelled = a.cancelled || b.cancelled;
  return w;
}

// Offset scan: with the pose fixed, the FLIR offset changes only the FLIR term and the
// LADAR offset only the range term, so each is scanned over a grid on its own term
// (FLIR: flir_offset_scan over the whole box; LADAR: +-1 px at 0.25 px), and the fine
// search continues from there.
// This catches an offset left in a wrong local minimum of a weak term (the FLIR's).
void MatchStages::offset_scan(SearchResult& rs, const TraceSink& trace) {
  if (!o.offset_scan || rs.cancelled) return;
  MatchParams p = rs.params;
  int evals = 0;
  auto scan = [&](const MatchError& e, int ix, int iy, double range_x, double range_y, double step_x, double step_y) {
    evals += grid_scan(total_of(e), p, ix, iy, range_x, range_y, step_x, step_y);
  };
  const MatchParams fs = so.initial_steps;  // 2 px FLIR, 0.5 px LADAR (default_search_options)
  evals += flir_offset_scan(p);
  if (so.free[kLadarDx] && so.free[kLadarDy] && error.uses_range()) {
    MatchErrorOptions ro = o.error;
    ro.weights = {1, 0, 0};
    const MatchError range_only(predictor, start, in.data, ro, &error);
    scan(range_only, kLadarDx, kLadarDy, 2 * fs[kLadarDx], 2 * fs[kLadarDy], fs[kLadarDx] / 2, fs[kLadarDy] / 2);
  }
  rerun_from(rs, p, evals, "offset scan", trace);
}

// The fine search re-run from p (which a scan moved from rs.params, costing `evals`),
// kept if the whole match error (with the region score) improves on rs. Its start line
// becomes a `label` line in the trace (the trace has one start per pass it shows).
void MatchStages::rerun_from(SearchResult& rs, const MatchParams& p, int evals, const char* label, const TraceSink& trace) {
  if (p == rs.params) {
    rs.evaluations += evals;
    return;
  }
  SearchOptions fine = so;
  for (int i = 0; i < kMatchParamCount; ++i)
    fine.initial_steps[i] = std::max(so.floor_steps[i], so.initial_steps[i] * o.fine_start_factor * 0.5);
  std::vector<TraceStep> steps;
  TraceSink collect;
  if (trace) collect = [&steps](const TraceStep& t) { steps.push_back(t); };
  SearchResult rf = local_search(error, fine, collect, cancel, p);
  const bool better = total_with_region(rf.params, rf.terms.total) < total_with_region(rs.params, rs.terms.total);
  // The loser is another basin (for the verdict: match/confidence.h).
  if (!rf.cancelled) rivals_.push_back(better ? RivalBasin{rs.params, rs.terms.total} : RivalBasin{rf.params, rf.terms.total});
  if (better) {
    // The scan moved the parameters by a jump the local search did not make: its first
    // line (the scanned point) is shown as such, and the re-run's steps follow.
    for (TraceStep t : steps) {
      if (t.phase == "start") t.phase = label;
      trace(t);
    }
    rf.evaluations += rs.evaluations + evals;
    rf.accepted_steps += rs.accepted_steps;
    rf.seconds += rs.seconds;
    rf.start_terms = rs.start_terms;
    rs = rf;
  } else {
    rs.evaluations += evals + rf.evaluations;
  }
}

// Calibration return: the object slid across the line of sight by the LADAR offset's
// move (all of it, and half), so the LADAR offset returns toward the rig's calibration
// while the LADAR and FLIR images of the object stay as they are; the fine search re-run
// from the better of the two, kept if it ends lower. This undoes the object and the
// LADAR offset slid together onto background edges, a move no single-parameter step
// of the local search can reverse.
void MatchStages::calibration_return(SearchResult& rs, const TraceSink& trace) {
  if (!o.calibration_return || rs.cancelled || !so.free[kDx] || !so.free[kDy] || !so.free[kLadarDx] || !so.free[kLadarDy]) return;
  std::vector<MatchParams> cand;
  for (double f : {1.0, 0.5}) cand.push_back(slid(rs.params, f * rs.params[kLadarDx], f * rs.params[kLadarDy]));
  std::vector<double> tot(cand.size());
  for (std::size_t j = 0; j < cand.size(); ++j) tot[j] = error.evaluate(cand[j]).total;
  const std::size_t best = tot[1] < tot[0] ? 1 : 0;
  rerun_from(rs, cand[best], static_cast<int>(cand.size()), "calibration return", trace);
}

// Heading return: the fine search re-run from the result turned either way. On detailed
// meshes the error has basins 2-3 degrees apart in heading (the range term's 0.3 m
// noise and the optical terms barely tell them apart side-on), and which one a search
// from 15 degrees off ends in depends on its path (docs/matching.md, stage 5c).
void MatchStages::heading_return(SearchResult& rs, const TraceSink& trace) {
  if (o.heading_return_deg <= 0 || rs.cancelled || !so.free[kDheading]) return;
  const double turn = o.heading_return_deg * std::numbers::pi / 180;
  for (double sign : {1.0, -1.0}) {
    if (cancel && cancel->load()) return;
    MatchParams p = rs.params;
    p[kDheading] += sign * turn;
    rerun_from(rs, p, 0, "heading return", trace);
  }
}

SearchResult MatchStages::search_headings(const TraceSink& sink, const ErrorTerms& at_start) {
  // Recognition from a detection: every start heading searched, the best kept. Only
  // the winner's trace is passed on, so a replay shows one coherent search.
  SearchResult best;
  const int n = std::max(1, o.headings);
  std::vector<TraceStep> best_trace;
  bool have = false;
  for (int i = 0; i < n; ++i) {
    if (cancel && cancel->load()) {
      best.cancelled = true;  // also when no search has run yet
      break;
    }
    MatchParams s{};
    s[kDheading] = 2 * std::numbers::pi * i / n;
    std::vector<TraceStep> trace;
    TraceSink collect;
    if (sink) collect = [&trace](const TraceStep& t) { trace.push_back(t); };
    SearchResult sr = search(s, collect);
    if (!sr.cancelled) rivals_.push_back({sr.params, sr.terms.total});
    const int evaluations_before = have ? best.evaluations : 0;
    if (!have || sr.terms.total < best.terms.total) {
      sr.evaluations += evaluations_before;
      best = sr;
      best_trace = std::move(trace);
      have = true;
    } else {
      best.evaluations += sr.evaluations;
    }
    best.cancelled = sr.cancelled;
  }
  best.start_terms = at_start;
  if (sink)
    for (const TraceStep& t : best_trace) sink(t);
  return best;
}

}  // namespace mv
