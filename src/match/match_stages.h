// match/match_stages.h (internal to match/)
// The stages of one coregistration search, composed by match_frame (run_match.cc) in
// this pipeline; each stage's options are its group of match/match_options.h's keys.
//
//   start (MatchInit)                       the hypothesis the search is relative to
//   1. range stage       range_stage.*      range term alone: position, depth, heading,
//                                           from the start and +-k restart_deg
//   1b. ground contact   ground.*           the ground fitted around the object, the model
//                                           rested on it (up = its normal); pitch and roll
//                                           then held (ground.hold_tilt)
//   2. colour scan       colour_scan.*      colour term alone: the lateral shift over a
//                                           grid, the FLIR and LADAR offsets compensating;
//                                           then the FLIR offset over its box
//   3. coarse + restarts coarse.*,          blurred gradients, from the result and turned
//                        restarts.*         by +-k heading_deg; the lowest coarse error wins
//   4. fine              fine.*             sharp gradients from the coarse winner (and,
//                                           fine.from_range_stage, from stage 2's result)
//   5. offset scan       offset_scan.*      the FLIR offset over its box and the LADAR
//                                           offset over +-1 px, the pose held; the fine
//                                           search re-run from there, kept if better
//   5b. calibration      calibration_return.*  the object slid so the LADAR offset goes
//       return                              back to the rig's calibration (the start's),
//                                           the sensors' images of it held; re-run, kept
//                                           if better
//   5c. heading return   heading_return.deg the fine search re-run from the result turned
//                                           by +-2.5 degrees, each kept if it ends lower
//   6. polish            polish.enabled     Ceres least squares (in local_search)
// init headings instead runs stages 3-4 from every start heading (search_headings).
//
// A MatchStages holds the frame's shared work (predictor, match errors, search
// options) for one start; its stages may be called in any order, but the pipeline above
// is the one that is measured (docs/matching.md).
#pragma once

#include "match/confidence.h"

#include <atomic>
#include <functional>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "match/run_match.h"
#include "match/silhouette_region.h"

namespace mv {

class MatchStages {
 public:
  // Throws InputError(inputs.source, ...) as match_frame documents.
  // `predictor`: the matched model's (matched_predictor, run_match.h); shared, not copied.
  MatchStages(const FeaturePredictor& predictor, const MatchInputs& inputs, const MatchOptions& options, const Hypothesis& start,
              const std::atomic<bool>* cancel);
  MatchStages(const MatchStages&) = delete;
  MatchStages& operator=(const MatchStages&) = delete;

  const MatchError& match_error() const { return error; }

  using Score = std::function<double(const MatchParams&)>;
  struct FlirRegions {
    SilhouetteRegions regions;
    Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  };

  SearchResult coarse_pass(const MatchParams& s0, const TraceSink& trace, double extra_floor = 1.0, double start_factor = 0.0);
  // The fine pass from a coarse result; counts and time of `before` are added.
  SearchResult fine_pass(const SearchResult& before, const MatchParams& s0, const TraceSink& trace);
  // One search from parameters s: the coarse pass, then the fine one.
  SearchResult search(const MatchParams& s0, const TraceSink& trace);
  int take_best(const Score& score, const std::vector<MatchParams>& cand, MatchParams& p);
  // Grid scan of parameters ix, iy of p: +-range at step around p (inside the search
  // box), p moved to the best score; returns the evaluations made.
  int grid_scan(const Score& score, MatchParams& p, int ix, int iy, double range_x, double range_y, double step_x, double step_y);
  std::optional<Eigen::Vector2d> flir_centre_px(const MatchParams& q);
  FlirRegions regions_at(const MatchParams& p);
  double region_score(const FlirRegions& fr, const MatchParams& q);
  // The FLIR offset of p, the pose held. Without the region scan: the whole box at 1 px
  // on the coarse FLIR edge term, then +-1 px at 0.25 px on the fine FLIR term. With it,
  // both grids minimise the fine FLIR term minus the region score (see MatchOptions).
  int flir_offset_scan(MatchParams& p);
  // The match error with the region score (weighted as the FLIR term is): what the
  // offset scan compares its re-run against the search's result by.
  double total_with_region(const MatchParams& q, double total);
  // A search with restarts: the coarse pass from the start and from the start turned by
  // +-k restart_heading_deg (k = 1..restarts), the fine pass from the coarse result with
  // the lowest coarse error (ties to the earlier start). Only the winner's trace is kept.
  SearchResult range_stage();
  // Stage 1b: rests the model at p on the ground fitted around it (p changed) and,
  // with ground.hold_tilt, holds pitch and roll from then on. Returns whether it did.
  bool ground_contact(MatchParams& p);
  // The ground fitted at the last ground_contact, if any, and which tilt components
  // (along, across the line of sight) it set.
  const std::optional<GroundPlane>& ground() const { return ground_; }
  std::array<bool, 2> ground_taken() const { return ground_taken_; }
  int colour_scan(MatchParams& base);
  SearchResult search_with_restarts(const TraceSink& trace);
  // Offset scan: with the pose fixed, the FLIR offset changes only the FLIR term and the
  // LADAR offset only the range term, so each is scanned over a grid on its own term
  // (FLIR: flir_offset_scan over the whole box; LADAR: +-1 px at 0.25 px), and the fine
  // search continues from there.
  // This catches an offset left in a wrong local minimum of a weak term (the FLIR's).
  void offset_scan(SearchResult& rs, const TraceSink& trace);
  // Calibration return (calibration_return.enabled): the object slid so the LADAR offset
  // returns toward the rig's calibration, the sensors' images of the object held; the
  // fine search re-run from there, kept if better.
  void calibration_return(SearchResult& rs, const TraceSink& trace);
  // Heading return (heading_return.deg): the fine search re-run from the result turned
  // by +-heading_return_deg, each kept if it ends lower.
  void heading_return(SearchResult& rs, const TraceSink& trace);
  // init headings: stages 3-4 from every start heading; the lowest error wins and only
  // its trace reaches `sink`.
  SearchResult search_headings(const TraceSink& sink, const ErrorTerms& at_start);

  // Other basins the stages found (restart ends on the fine error, the losing fine
  // candidate, every heading's result), for the result's confidence (match/confidence.h).
  const std::vector<RivalBasin>& rivals() const { return rivals_; }
  const SearchOptions& local_search_options() const { return so; }

 private:
  MatchParams slid(MatchParams p, double ex, double ey) const;
  void rerun_from(SearchResult& rs, const MatchParams& p, int evals, const char* label, const TraceSink& trace);
  static Score total_of(const MatchError& e) {
    return [&e](const MatchParams& q) { return e.evaluate(q).total; };
  }

  const MatchInputs& in;
  const MatchOptions& o;
  const Hypothesis& start;
  const std::atomic<bool>* cancel;
  const FeaturePredictor predictor;
  const MatchError error;  // the fine match error (error.*)
  SearchOptions so;  // pitch and roll become locked once the ground holds them
  std::optional<MatchError> coarse;  // blurred gradients (coarse.*); none without optical terms or at blur 0
  bool hold_ladar_in_coarse = false;  // set once the range stage and the colour scan have placed the LADAR offset
  cv::Mat flir_grey;  // made on first use
  const Eigen::Vector3d centre_in_model;
  const Eigen::Vector3d model_min, model_max;  // the matched model's bounding box, model frame
  std::optional<GroundPlane> ground_;
  std::array<bool, 2> ground_taken_{};
  const bool use_flir_region;
  std::vector<RivalBasin> rivals_;
};

}  // namespace mv
