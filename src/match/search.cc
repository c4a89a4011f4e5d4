#include "match/search.h"

#include <ceres/ceres.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <numbers>

namespace mv {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;


// Pixels of sensor i to metres of XY offset at depth z, per axis.
Eigen::Vector2d px_to_m(const Hypothesis& h, const std::optional<std::size_t>& i, double px, double z) {
  if (!i) return Eigen::Vector2d::Zero();
  const Pinhole& k = h.rig.sensor(*i).pinhole();
  return {px * z / k.su, px * z / k.sv};
}
}  // namespace

SearchOptions default_search_options(const Hypothesis& h) {
  SearchOptions o;
  const double z = h.depth_m();
  MatchParams& s = o.initial_steps;
  s[kDx] = 0.5, s[kDy] = 0.5, s[kDz] = 1.5;
  s[kDheading] = 8 * kDeg, s[kDpitch] = 1 * kDeg, s[kDroll] = 1 * kDeg;
  const Eigen::Vector2d f = px_to_m(h, h.thermal, 2.0, z), l = px_to_m(h, h.range, 0.5, z);
  s[kFlirDx] = f.x(), s[kFlirDy] = f.y(), s[kLadarDx] = l.x(), s[kLadarDy] = l.y();
  s[kColorSuScale] = s[kColorSvScale] = 0.005;
  MatchParams& m = o.floor_steps;
  m[kDx] = m[kDy] = m[kDz] = 0.01;
  m[kDheading] = m[kDpitch] = m[kDroll] = 0.1 * kDeg;
  const Eigen::Vector2d ff = px_to_m(h, h.thermal, 0.1, z), lf = px_to_m(h, h.range, 0.1, z);
  m[kFlirDx] = ff.x(), m[kFlirDy] = ff.y(), m[kLadarDx] = lf.x(), m[kLadarDy] = lf.y();
  m[kColorSuScale] = m[kColorSvScale] = 1e-4;
  MatchParams& b = o.limits;
  b[kDx] = b[kDy] = 3.0, b[kDz] = 6.0;
  b[kDpitch] = b[kDroll] = 8 * kDeg;
  const Eigen::Vector2d fb = px_to_m(h, h.thermal, 8.0, z), lb = px_to_m(h, h.range, 2.0, z);
  b[kFlirDx] = fb.x(), b[kFlirDy] = fb.y(), b[kLadarDx] = lb.x(), b[kLadarDy] = lb.y();
  b[kColorSuScale] = b[kColorSvScale] = 0.05;
  return o;
}

TraceStep make_trace_step(const MatchError& error, const MatchParams& p, int step, const std::string& phase,
                          int evaluations, const MatchParams& steps) {
  TraceStep t;
  t.step = step;
  t.phase = phase;
  t.evaluations = evaluations;
  t.params = p;
  t.steps = steps;
  const Hypothesis& h = error.hypothesis();
  const Rig rig = h.rig_at(p);
  t.platform_from_world = rig.platform_from_world();
  if (h.thermal) t.flir_offset_m = rig.xy_offset(*h.thermal);
  if (h.range) t.ladar_offset_m = rig.xy_offset(*h.range);
  t.offsets_px = offsets_in_pixels(h, rig, (rig.platform_from_world() * h.world_from_model).translation.z());
  if (h.color) t.color_su = rig.sensor(*h.color).pinhole().su, t.color_sv = rig.sensor(*h.color).pinhole().sv;
  t.terms = error.evaluate_rig(rig, &t.matched);
  return t;
}

namespace {

bool cancelled(const std::atomic<bool>* c) { return c && c->load(std::memory_order_relaxed); }

// Least-squares residuals of the match terms with the features fixed at a base
// hypothesis p: edge samples as 3-D points with their 3-D edge direction (re-projected
// for each candidate, so the image normal turns with the pose), model surface samples
// as 3-D points (re-projected into the LADAR and compared with the data range at the
// pixel they land on). Squared residuals sum to a smooth stand-in of the weighted
// terms: r = sqrt(w / W N) (1 - tanh(|g . n| / g_sat)) per edge sample and
// r = sqrt(w / W N) sqrt(rho(d - m)) per range sample. The unknowns x are deltas of the
// free parameters added to p.
class PolishResiduals {
 public:
  PolishResiduals(const MatchError& error, const MatchParams& base, std::vector<int> free)
      : error_(error), base_(base), free_(std::move(free)) {
    const Hypothesis& h = error.hypothesis();
    const MatchErrorOptions& opt = error.options();
    const double wsum = (error.uses_range() ? opt.weights.range : 0) + (error.uses_color() ? opt.weights.color : 0) +
                        (error.uses_flir() ? opt.weights.flir : 0);
    const Rig rig = h.rig_at(base);
    auto edges_of = [&](std::size_t sensor, bool internal, std::vector<EdgeSample>& out) {
      const PredictedEdges pe = error.predictor().predict_edges(rig.sensor(sensor).pinhole(),
                                                                rig.sensor_from_world(sensor), h.world_from_model, opt.edges);
      for (const PredictedEdge& e : pe.edges) {
        if (!internal && e.kind == EdgeKind::internal) continue;
        const double len = (e.b_pixel - e.a_pixel).norm();
        if (!std::isfinite(len)) continue;
        const int ns = std::max(1, static_cast<int>(std::lround(len / std::max(0.25, opt.optical.sample_spacing_px))));
        const Eigen::Vector3d d = e.b_in_world - e.a_in_world;
        if (d.norm() <= 0) continue;
        for (int j = 0; j < ns; ++j) out.push_back({e.a_in_world + d * ((j + 0.5) / ns), d.normalized()});
      }
    };
    if (error.uses_color()) edges_of(*h.color, opt.optical.color_internal_edges, color_);
    if (error.uses_flir()) edges_of(*h.thermal, opt.optical.flir_internal_edges, flir_);
    if (error.uses_range()) {
      const SampledSurface s = error.predictor().sample_surface(rig.sensor(*h.range).pinhole(),
                                                                rig.sensor_from_world(*h.range), h.world_from_model);
      for (const SurfaceSample& ss : s.samples) range_.push_back(ss.p_in_world);
    }
    auto weight = [&](double w, std::size_t n) {
      return n > 0 && wsum > 0 ? std::sqrt(w / wsum / static_cast<double>(n)) : 0.0;
    };
    wc_ = weight(opt.weights.color, color_.size());
    wf_ = weight(opt.weights.flir, flir_.size());
    wr_ = weight(opt.weights.range, range_.size());
  }

  int count() const { return static_cast<int>(color_.size() + flir_.size() + range_.size()); }
  MatchParams params_at(const double* x) const {
    MatchParams p = base_;
    for (std::size_t i = 0; i < free_.size(); ++i) p[free_[i]] += x[i];
    return p;
  }

  bool operator()(double const* const* x, double* residuals) const {
    const Hypothesis& h = error_.hypothesis();
    Rig rig;
    try {
      rig = h.rig_at(params_at(x[0]));
    } catch (const std::exception&) {
      return false;  // outside the valid space: Ceres shrinks the step
    }
    int r = 0;
    auto optical = [&](const std::vector<EdgeSample>& samples, std::size_t sensor, const GradientImage& g, double w) {
      const Pinhole& k = rig.sensor(sensor).pinhole();
      const Rigid3 t = rig.sensor_from_world(sensor);
      for (const EdgeSample& s : samples) {
        const auto pa = project(k, t * s.p_in_world), pb = project(k, t * (s.p_in_world + 0.1 * s.dir_in_world));
        double res = 1.0;
        if (pa && pb && (*pb - *pa).norm() > 1e-12) {
          const Eigen::Vector2d tan = (*pb - *pa).normalized();
          res = 1.0 - std::tanh(std::abs(sample_gradient(g, *pa).dot(Eigen::Vector2d(-tan.y(), tan.x()))) / g.saturation);
        }
        residuals[r++] = w * res;
      }
    };
    if (!color_.empty()) optical(color_, *h.color, error_.color_gradient(), wc_);
    if (!flir_.empty()) optical(flir_, *h.thermal, error_.flir_gradient(), wf_);
    if (!range_.empty()) {
      const Pinhole& k = rig.sensor(*h.range).pinhole();
      const Rigid3 t = rig.sensor_from_world(*h.range);
      const RangeImage& data = *error_.range_data();
      const double tau2 = error_.options().range.tau_m * error_.options().range.tau_m;
      for (const Eigen::Vector3d& p : range_) {
        const Eigen::Vector3d q = t * p;
        const auto px = project(k, q);
        double c = 1.0;
        if (px) {
          const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
          if (u >= 0 && v >= 0 && u < data.width && v < data.height && data.has_return(u, v)) {
            const double rr = data.at(u, v) - q.norm();
            c = rr * rr / (rr * rr + tau2);
            if (rr < 0) c = std::min(c, error_.options().range.occluded_cost);
          }
        }
        residuals[r++] = wr_ * std::sqrt(c);
      }
    }
    return true;
  }

 private:
  struct EdgeSample {
    Eigen::Vector3d p_in_world, dir_in_world;
  };
  const MatchError& error_;
  MatchParams base_;
  std::vector<int> free_;
  std::vector<EdgeSample> color_, flir_;
  std::vector<Eigen::Vector3d> range_;
  double wc_ = 0, wf_ = 0, wr_ = 0;
};

// One Ceres round around p; false when there is nothing to solve or the solver fails.
bool polish_round(const MatchError& error, const MatchParams& p, const SearchOptions& o, MatchParams& out) {
  std::vector<int> free;
  for (int i = 0; i < kMatchParamCount; ++i)
    if (o.free[i]) free.push_back(i);
  if (free.empty()) return false;
  PolishResiduals residuals(error, p, free);
  if (residuals.count() == 0) return false;
  std::vector<double> x(free.size(), 0.0);
  ceres::Problem problem;
  // Ceres's API takes ownership of the cost function it is given (Problem deletes it);
  // the functor itself stays ours (DO_NOT_TAKE_OWNERSHIP).
  auto* cost = new ceres::DynamicNumericDiffCostFunction<PolishResiduals, ceres::CENTRAL>(
      &residuals, ceres::DO_NOT_TAKE_OWNERSHIP);
  cost->AddParameterBlock(static_cast<int>(free.size()));
  cost->SetNumResiduals(residuals.count());
  problem.AddResidualBlock(cost, nullptr, x.data());
  ceres::Solver::Options so;
  so.max_num_iterations = o.polish_iterations;
  so.linear_solver_type = ceres::DENSE_QR;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  out = residuals.params_at(x.data());
  return true;
}

}  // namespace

SearchResult local_search(const MatchError& error, const SearchOptions& o, const TraceSink& sink,
                          const std::atomic<bool>* cancel, const MatchParams& start) {
  const auto t0 = std::chrono::steady_clock::now();
  SearchResult res;
  MatchParams p = start;
  ErrorTerms e = error.evaluate(p);
  res.evaluations = 1;
  res.start_terms = e;
  MatchParams steps{};
  std::vector<int> free;
  for (int i = 0; i < kMatchParamCount; ++i) {
    if (!o.free[i]) continue;
    free.push_back(i);
    steps[i] = std::max(o.initial_steps[i], o.floor_steps[i]);
  }
  int step_no = 0;
  if (sink) sink(make_trace_step(error, p, step_no, "start", res.evaluations, steps));

  std::vector<MatchParams> cand;
  std::vector<ErrorTerms> cand_e;
  std::vector<char> done;
  while (!free.empty() && res.evaluations < o.max_evaluations) {
    if (cancelled(cancel)) {
      res.cancelled = true;
      break;
    }
    cand.clear();
    auto add = [&](const MatchParams& q) {
      for (int k = 0; k < kMatchParamCount; ++k)
        if (o.limits[k] > 0 && std::abs(q[k]) > o.limits[k]) return;
      cand.push_back(q);
    };
    for (int i : free)
      for (double sgn : {1.0, -1.0}) {
        MatchParams q = p;
        q[i] += sgn * steps[i];
        add(q);
      }
    if (o.decoupled_xy)
      for (int i : {kDx, kDy}) {
        const int f = i == kDx ? kFlirDx : kFlirDy, l = i == kDx ? kLadarDx : kLadarDy;
        if (!o.free[i] || (!o.free[f] && !o.free[l])) continue;
        for (double sgn : {1.0, -1.0}) {
          MatchParams q = p;
          q[i] += sgn * steps[i];
          if (o.free[f]) q[f] -= sgn * steps[i];
          if (o.free[l]) q[l] -= sgn * steps[i];
          add(q);
        }
      }
    cand_e.assign(cand.size(), ErrorTerms{});
    done.assign(cand.size(), 0);
    auto eval_one = [&](std::size_t j) {
      if (cancelled(cancel)) return;
      try {
        cand_e[j] = error.evaluate(cand[j]);
        done[j] = 1;
      } catch (const std::exception&) {
        // A neighbour outside the valid space (e.g. a non-positive scale factor) is
        // simply not a candidate.
      }
    };
    if (o.parallel) {
      tbb::parallel_for(std::size_t{0}, cand.size(), eval_one);
    } else {
      for (std::size_t j = 0; j < cand.size(); ++j) eval_one(j);
    }
    for (char d : done) res.evaluations += d;
    if (cancelled(cancel)) {
      res.cancelled = true;
      break;
    }
    int best = -1;
    for (std::size_t j = 0; j < cand.size(); ++j)
      if (done[j] && (best < 0 || cand_e[j].total < cand_e[best].total)) best = static_cast<int>(j);
    if (best >= 0 && cand_e[best].total < e.total - o.min_improvement) {
      p = cand[best];
      e = cand_e[best];
      ++res.accepted_steps;
      if (sink) sink(make_trace_step(error, p, ++step_no, "search", res.evaluations, steps));
      continue;
    }
    bool all_floor = true;
    for (int i : free) {
      if (steps[i] > o.floor_steps[i] * (1 + 1e-9)) all_floor = false;
      steps[i] = std::max(steps[i] * 0.5, o.floor_steps[i]);
    }
    if (all_floor) break;
  }

  if (o.polish && !res.cancelled) {
    for (int round = 0; round < o.polish_rounds && !cancelled(cancel); ++round) {
      MatchParams q{};
      if (!polish_round(error, p, o, q)) break;
      const ErrorTerms eq = error.evaluate(q);
      ++res.evaluations;
      if (eq.total >= e.total) break;
      p = q, e = eq;
      ++res.polish_rounds_kept;
      if (sink) sink(make_trace_step(error, p, ++step_no, "polish", res.evaluations, steps));
    }
  }
  res.params = p;
  res.terms = e;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace mv
