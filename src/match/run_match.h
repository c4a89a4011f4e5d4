// match/run_match.h
// Coregistration of one model with one frame of colour, FLIR and LADAR data, as one
// call (what `modelview match` runs): pick the start hypothesis, run the local search
// (match/search.h), and return the refined pose and rig as a scene.
//
//   run_match(scene, data, options, sink, cancel) -> MatchResult
//   save_match_result(result, "RESULT.yaml")          (atomic: temporary + rename)
//
// Starts (MatchInit):
//   pose      the scene's own platform_from_world and sensor mountings;
//   truth     the scene's ground truth (scene.truth) — a search from there should stay;
//   perturb   the truth moved by a seeded random perturbation (PerturbationRanges);
//   headings  recognition from a detection: the scene's pose with `headings` evenly
//             spaced headings about the model's up axis; the best result wins;
//   detect    no pose given: vehicle candidates detected in the range data (LADAR
//             back-projected, or a lidar's points) and the model screened at each
//             (match/recognize.h, locate_model); the search starts from the best.
// Everything is deterministic for a given seed. Frames and units: match/hypothesis.h.
#pragma once

#include <atomic>
#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "match/hypothesis.h"
#include "match/match_error.h"
#include "match/search.h"
#include "model/model.h"
#include "match/confidence.h"
#include "match/ground_contact.h"
#include "model/reduce.h"
#include "scene/scene.h"

namespace mv {

enum class MatchInit { pose, truth, perturb, headings, detect };
const char* to_string(MatchInit i);
std::optional<MatchInit> match_init_from_string(const std::string& s);

// Uniform perturbations in [-x, x] of each (the benchmark's defaults, the issue's).
struct PerturbationRanges {
  double across_m = 1.0;        // object X and Y in the platform frame, metres
  double depth_m = 3.0;         // object Z, metres
  double heading_deg = 15.0;
  double pitch_roll_deg = 2.0;
  double flir_px = 4.0;         // each axis, FLIR pixels at the object's depth
  double ladar_px = 1.0;        // each axis, LADAR pixels at the object's depth
};
// A perturbation of hypothesis h (parameters relative to it), drawn with std::mt19937_64
// seeded by `seed`. Offsets are converted from pixels to metres at h's depth.
MatchParams sample_perturbation(const Hypothesis& h, const PerturbationRanges& ranges, std::uint64_t seed);

struct MatchOptions {
  MatchInit init = MatchInit::pose;
  std::uint64_t seed = 1;
  PerturbationRanges perturbation;
  std::size_t model = 0;          // which scene model to match (Scene::models index)
  int headings = 12;              // MatchInit::headings: starts every 360/headings degrees
  MatchErrorOptions error;
  // Overrides default_search_options(start) field by field when set.
  std::optional<MatchParamMask> free;
  bool polish = false;
  bool parallel = true;
  // Match a model reduced to the colour camera's footprint (model/reduce.h) at the
  // start's depth: reduction.footprint_m is set from the start pose, the rest here.
  bool reduce_model = true;
  ReductionOptions reduction;
  // Range samples from the model as given, edges from the reduced one: the
  // simplification can open or shrink a part by more than a LADAR pixel (the G-class at
  // 134 m: 6 data returns at the truth that the reduced model no longer explained, and
  // the range term's minimum 7 degrees off in heading), while a ray cast costs about the
  // same on either.
  bool range_from_full_model = true;
  ConfidenceOptions confidence;  // the verdict's thresholds (match/confidence.h)
  // Coarse-to-fine: first a search on gradients blurred by coarse_blur_px (a wide
  // capture range for starts several pixels off) down to coarse_floor_factor x the
  // floor steps, then the fine search (error.optical.blur_px) from there with the
  // steps at fine_start_factor x the initial ones. 0 = no coarse pass.
  double coarse_blur_px = 3.0;
  // The coarse pass's FLIR blur: the FLIR has ~1.7x fewer pixels across the object than
  // the colour camera, and at sigma 3 its silhouette's minimum over the offset box is
  // often metres off (a flat, wide term); sigma 1.5 keeps it near the truth. < 0 =
  // coarse_blur_px.
  double coarse_flir_blur_px = 1.5;
  // The FLIR polarity of the coarse pass and the offset scan's box-wide grid
  // (OpticalTermOptions::flir_polarity): +1, the vehicle hotter than its surroundings,
  // which removes the false basins 5-8 px off; the fine pass keeps error.optical's.
  double coarse_flir_polarity = 1.0;
  double coarse_floor_factor = 8.0;
  double fine_start_factor = 0.25;
  int max_evaluations = 20000;
  // Restarts (every init but `headings`, which has its own): the coarse pass also runs
  // from the start turned by +-k restart_heading_deg, k = 1..restarts, and the fine pass
  // continues from the coarse result with the lowest (coarse) match error. A start
  // more than ~8 deg off in heading often ends in a wrong basin (the vehicle's
  // silhouette and range profile fit a turned, shifted pose nearly as well), which a
  // start on the other side of the truth avoids. 0 = a single start.
  int restarts = 1;
  double restart_heading_deg = 10.0;
  // Range stage (every init but `headings`; needs range data): before the restarts, a
  // search on the range term alone moves the object's position, depth and heading (the
  // LADAR offset, pitch and roll held) down to coarse_floor_factor x the floors, and
  // the restarts start from its result. A start metres off in depth otherwise ends,
  // a few times in 20, in a basin where the colour and FLIR silhouettes fit a wrong,
  // nearer or farther object (range term ~0.5 against ~0.15 at the truth).
  bool range_stage = true;
  // The range stage also runs from the start turned by +-k range_stage_restart_deg,
  // k = 1..range_stage_restarts, and the lowest range term's result goes on. A start
  // ~15 deg off in heading otherwise sometimes settled in a range basin 20 deg off, from
  // which no later stage returned (totals ~0.55 against ~0.27 at the truth). Range-only
  // evaluations are cheap (no edge prediction): +0.05 s per frame.
  int range_stage_restarts = 1;
  double range_stage_restart_deg = 15.0;
  // The restarts' coarse passes stop at restart_floor_factor x the coarse floors; only
  // the winner continues down to the coarse floors (1 = every start searched in full).
  // Off (1) by default: at 4 the 20-frame benchmark sample lost 4 of 14 successes (the
  // capped passes' errors do not yet rank the starts right); it saves ~25% evaluations.
  double restart_floor_factor = 1.0;
  // After the search (every init but `headings`): the FLIR offset scanned over its whole
  // box (on the FLIR term alone, or with flir_region_scan the fine FLIR term minus the
  // region score) and the LADAR offset over +-1 px on the range term alone, the pose
  // held; then the fine search from the best offsets, kept if the match error (minus
  // the region score) drops (see run_match.cc). With the signed box-wide FLIR grid it
  // fixed the FLIR offset of 1 more frame of the 20-frame sample; it costs ~15% of the
  // evaluations.
  bool offset_scan = true;
  // With a range stage and restarts: also run the fine pass straight from the range
  // stage's result and keep whichever of the two fine results has the lower match
  // error. The coarse objective (blurred gradients) sometimes prefers a pose a few
  // pixels off, on background edges (a tree line, a shadow), from which the fine pass
  // cannot return; the range stage's result is unbiased but farther from the optical
  // minimum. Costs one more fine pass.
  bool fine_from_range_stage = true;
  // The FLIR offset scans (after the colour scan and after the search; the pose held)
  // minimise, over the offset box, the fine FLIR term minus a region score: the
  // contrast between the mean grey inside the predicted silhouette and a band of
  // flir_region_band_px around it (match/silhouette_region.h; signed by
  // coarse_flir_polarity, unsigned at 0), divided by flir_region_scale grey levels.
  // The offset scan's re-run is then kept if the match error minus the region score
  // (weighted as the FLIR term) drops. Why: the edge term's minimum over the box lay on
  // clutter several pixels off in some frames; with the pose at the truth on 120
  // benchmark frames (bench_match --flir-dump), the minimum lay more than 1 px from the
  // true offset in 2 (the region score alone: 2, other frames; together: 1). Off: the
  // coarse edge term over the box, then the fine one over +-1 px.
  bool flir_region_scan = true;
  double flir_region_band_px = 3.0;
  double flir_region_scale = 50.0;
  // After the range stage and the colour scan (which leave the LADAR offset within
  // ~0.3 px of the truth on the benchmark), the coarse passes hold the LADAR offset;
  // the fine passes and the offset scan move it again. The blurred coarse objective
  // otherwise slid the object 0.3-0.6 m across with the LADAR (1-2 px) and FLIR (2-3 px)
  // offsets compensating, onto background edges in colour: 8 of 60 frames on seed 3.
  // Holding the FLIR offset as well did worse (49 vs 52 of 60 on seed 3).
  bool coarse_holds_ladar_offset = true;
  // After the range stage: the colour-only lateral shift (object across the colour
  // image, FLIR and LADAR offsets compensating) scanned over +-colour_scan_px at
  // colour_scan_step_px on the colour term alone (gradients blurred by
  // colour_scan_blur_px, sharp: at 1.5 px the blurred term preferred background edges
  // more often, 43 vs 46 of 60 frames), then the FLIR offset over its box as in
  // offset_scan; the restarts start from there. The range stage leaves the object
  // where the LADAR sees it, i.e. off in colour by the start's LADAR offset error (up
  // to ~1 LADAR px = ~2.3 colour px, more with the position error). 0 = off.
  double colour_scan_px = 6.0;
  double colour_scan_step_px = 0.5;
  double colour_scan_blur_px = 0.7;
  // Stage 5b (match_stages.h): after the offset scan, the object slid so the LADAR
  // offset returns to the rig's calibration (all and half the way), the fine search
  // re-run from there and kept if better.
  bool calibration_return = true;
  // Stage 5c (match_stages.h): the fine search re-run from the result turned by
  // +-heading_return_deg, each kept if it ends lower; 0 = off.
  double heading_return_deg = 2.5;
  // After the range stage (needs range data): the ground around the object fitted from
  // the range returns and the model rested on it, its up axis the ground's normal;
  // with ground.hold_tilt the later stages hold pitch and roll (match/ground_contact.h).
  GroundContactOptions ground;
};

// One frame, in memory (what a scene and its data files give, or a simulated frame).
struct MatchInputs {
  Rig rig;                      // the scene's rig at its own pose ("pose" start)
  Rigid3 world_from_model;      // the matched model's pose in W
  std::optional<Rig> truth;     // the true rig (scene ground truth), if known
  MatchData data;
  std::string source = "<match>";  // for error messages (the scene file)
};

struct MatchResult {
  Rig rig;                          // the refined rig: platform_from_world and mountings
  Scene scene;                      // the input scene with the refined rig (run_match on a scene)
  Hypothesis start;                 // where the search began (absolute)
  SearchResult search;              // params relative to `start`, terms, counts, time
  OffsetsPx offsets_px;             // refined FLIR / LADAR offsets relative to colour, pixels at the object's depth
  std::optional<PoseErrors> start_errors, errors;  // against the truth, when known
  MatchConfidence confidence;       // per-parameter uncertainty and the verdict (match/confidence.h)
  std::optional<GroundPlane> ground;  // the ground the model was rested on (match/ground_contact.h), if fitted
  std::array<bool, 2> ground_taken{};  // which tilt components it set: along, across the line of sight
  double seconds = 0;               // wall time of the whole call
  // The optical terms' view-cell lookups (match/visibility_cache.h): served from the
  // cache, and cells whose visibility was cast. Both 0 with error.optical.visibility_cell_px 0.
  std::uint64_t visibility_hits = 0, visibility_misses = 0;
};

// The model match_frame predicts features from when it starts at `start`: `model`
// reduced to one pixel of the finest optical sensor (colour, else FLIR, else LADAR) at
// the start's depth (options.reduce_model, options.reduction; model/reduce.h), or
// `model` itself.
Model matched_model(const Model& model, const Hypothesis& start, const MatchOptions& options);
// The predictor match_frame scores with: edges from matched_model, range samples from
// `model` itself when options.range_from_full_model (and the model was reduced).
// Diagnostics that examine the match error should use this, so they look at the
// objective the search minimises.
FeaturePredictor matched_predictor(const Model& model, const Hypothesis& start, const MatchOptions& options);

// The core: match `model` against `inputs`. Throws InputError(inputs.source, key, ...)
// for: no sensor with data, a range image with no returns at all, a start that needs
// truth when there is none, or a model outside every sensor's view at the start (no
// predicted edge sample inside any optical image and no range sample). `sink` may be empty,
// `cancel` may be null (see local_search).
MatchResult match_frame(const Model& model, const MatchInputs& inputs, const MatchOptions& options,
                        const TraceSink& sink = {}, const std::atomic<bool>* cancel = nullptr);

// What the result scene's `match:` section records (scene/scene.h MatchRecord): the
// verdict, sigmas, terms and, with a truth, the errors.
MatchRecord match_record(const MatchResult& result, const std::string& model_name);

// The same from a scene and its loaded data (scene/scene.h load_scene_data). Throws
// InputError(scene.path, "models", "the scene has no model to match") and the above.
// The matcher's inputs from a scene: its rig, the first colour, FLIR and range sensors'
// data, model `model`'s pose as W's anchor (identity when the scene has no such model)
// and the truth, when the scene has it, expressed with that pose.
MatchInputs match_inputs(const Scene& scene, const SceneData& data, std::size_t model = 0);

MatchResult run_match(const Scene& scene, const SceneData& data, const MatchOptions& options,
                      const TraceSink& sink = {}, const std::atomic<bool>* cancel = nullptr);
// Loads the scene's data files first.
MatchResult run_match(const Scene& scene, const MatchOptions& options, const TraceSink& sink = {},
                      const std::atomic<bool>* cancel = nullptr);

// Writes result.scene as a scene file (save_scene: temporary file + rename, so no half
// file is ever left). Throws InputError(path, ...).
void save_match_result(const MatchResult& result, const std::string& path);

// run_match on a worker thread, cancellable (a viewer keeps drawing while it runs).
class MatchJob {
 public:
  // Copies the scene, data and options; starts at once.
  MatchJob(Scene scene, SceneData data, MatchOptions options, TraceSink sink = {});
  ~MatchJob();  // cancels and joins
  MatchJob(const MatchJob&) = delete;
  MatchJob& operator=(const MatchJob&) = delete;

  void cancel() { cancel_->store(true); }
  bool done() const;
  // Waits for the result; rethrows the search's exception (e.g. InputError). Call once.
  MatchResult wait();

 private:
  std::shared_ptr<std::atomic<bool>> cancel_;
  std::future<MatchResult> result_;
  std::thread thread_;
};

}  // namespace mv
