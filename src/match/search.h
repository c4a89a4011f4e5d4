// match/search.h
// Local search over the coregistration parameters (paper §4.3): from a start
// hypothesis try every neighbour (+- step in each free parameter), move to the best
// one that improves the match error, re-predicting the model's features at every
// hypothesis tried (the paper's interleaving of prediction and matching: every edge is
// projected at the hypothesis' own pose; which runs of edges are visible is decided
// once per view cell, match/visibility_cache.h, within a quarter pixel); when no
// neighbour improves, halve the steps; stop when the steps are at their floor and still
// nothing improves. Then, optionally, a least-squares polish with Ceres of the same
// terms (features fixed per round at the current hypothesis, re-predicted between
// rounds; a round is kept only if it lowers the true match error).
//
// Parameters are those of match/hypothesis.h (metres, radians, dimensionless scales).
// Deterministic: neighbours are evaluated in parallel (oneTBB) but chosen by a fixed
// rule (lowest total, ties to the lower parameter index, + before -).
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "match/hypothesis.h"
#include "match/match_error.h"

namespace mv {

struct SearchOptions {
  MatchParamMask free = default_free_params();
  MatchParams initial_steps{};  // per parameter, its units; see default_search_options
  MatchParams floor_steps{};    // steps never go below these
  // The search box: |p[i]| <= limits[i] around the hypothesis (0 = unbounded). The
  // sensors' relative alignment is known to a few pixels before matching (the rig was
  // measured; §5.4); without a box, a LADAR offset of many pixels can "explain" a
  // wrong object position in the range data (the valley the default box closes).
  MatchParams limits{};
  double min_improvement = 1e-6;  // a neighbour must lower the total by more than this
  int max_evaluations = 20000;
  bool parallel = true;         // evaluate the neighbours of one step on oneTBB
  // Neighbour directions. Besides +- each free parameter, with decoupled_xy also a step
  // in dx (dy) that moves the object across the COLOUR image only: the free FLIR and
  // LADAR offsets move the opposite way, so the object stays put in those sensors'
  // images. Without it, a lateral step moves all three images at once and the search
  // stalls in the valley where the sharp range term holds the LADAR image while the
  // colour term wants the object elsewhere.
  bool decoupled_xy = true;
  bool polish = false;          // Ceres polish after the local search
  int polish_rounds = 2;
  int polish_iterations = 15;   // Ceres iterations per round
};

// Steps at the scale of the benchmark's start perturbations, as pixels converted to
// metres at the hypothesis' depth Z (dT = px Z / su):
//   initial: 0.5 m across, 0.5 m down, 1.5 m in depth, 8 deg heading, 1 deg pitch and
//            roll, 2 px FLIR, 0.5 px LADAR, 0.005 colour scale;
//   floor:   1 cm, 0.1 deg, 0.1 px, 1e-4;
//   limits:  3 m across and down, 6 m in depth, 8 deg pitch and roll, 8 px FLIR,
//            2 px LADAR, 0.05 colour scale; heading unbounded.
// `free` = default_free_params().
SearchOptions default_search_options(const Hypothesis& h);

// One accepted hypothesis, for a display to replay the search.
struct TraceStep {
  int step = 0;             // 0 = the start; then 1, 2, ... per accepted move
  std::string phase;        // "start", "search", "polish", "final"
  int evaluations = 0;      // error evaluations so far
  MatchParams params{};     // relative to the search's start hypothesis
  MatchParams steps{};      // the step sizes in force
  Rigid3 platform_from_world;      // the absolute rig at this step
  Eigen::Vector2d flir_offset_m = Eigen::Vector2d::Zero();   // xy_offset of the FLIR, metres (0 when absent)
  Eigen::Vector2d ladar_offset_m = Eigen::Vector2d::Zero();  // xy_offset of the LADAR, metres
  OffsetsPx offsets_px;     // FLIR and LADAR relative to colour, pixels at the object's depth
  double color_su = 0, color_sv = 0;  // colour intrinsics in force (0 when absent)
  ErrorTerms terms;
  MatchDetails matched;     // which model and data features were matched
};
using TraceSink = std::function<void(const TraceStep&)>;

struct SearchResult {
  MatchParams params{};     // the best hypothesis, relative to the start
  ErrorTerms start_terms, terms;
  int evaluations = 0;
  int accepted_steps = 0;
  int polish_rounds_kept = 0;
  bool cancelled = false;
  double seconds = 0;
};

// Runs the local search (and polish) from parameters `start` (usually zero). Checks
// `cancel` (may be null) before every evaluation, so a cancel takes effect within one
// evaluation (~1 ms); the best hypothesis so far is returned with cancelled = true.
// `sink` (may be empty) receives every accepted step, with its matched features.
SearchResult local_search(const MatchError& error, const SearchOptions& options, const TraceSink& sink = {},
                          const std::atomic<bool>* cancel = nullptr, const MatchParams& start = MatchParams{});

// The trace record of parameters p (evaluates once more with details).
TraceStep make_trace_step(const MatchError& error, const MatchParams& p, int step, const std::string& phase,
                          int evaluations, const MatchParams& steps);

}  // namespace mv
