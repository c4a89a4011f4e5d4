// match/recognize.h
// Model-based recognition from range points (issue 16): which model of a library stands
// at each vehicle candidate, where, how it is turned, and how sure that is. Works on
// points in the world frame W (metres, +y up; a lidar's sweep, or a LADAR image
// back-projected), seen from one origin; match/recognize_scene.h brings a scene's range
// sensor to that.
//
//  1. Candidates: detect_vehicles_in_lidar (match/lidar_detect.h).
//  2. Screen: every (candidate, model) pair whose sizes allow it (size_slack_m). The model stands on the candidate's ground
//     with its near faces on the cluster's (the cluster is the sides the sensor sees),
//     at each of the candidate's heading hypotheses (each started from the best of a
//     scan of turns about it), and is fitted (match/lidar_fit.h)
//     to at most screen_points of the candidate's region with the coarse taus only and
//     coarse floor steps. The pairs run in parallel (oneTBB); each model's ray scene and
//     surface samples are built once (LidarFitModel).
//  3. Refine: each candidate's `refine` best screened models (when the best screen
//     error is at most max_screen_error; else the candidate is "no match") are fitted again from
//     their screened poses, fully: at most refine_points of the region, every tau, the
//     rival heading, the fit's confidence.
//  4. Rank: the refined models by their error (those the sensor sees through, below:
//     max_see_through), then the others by their screen error.
//     The region of a candidate is the same for every model (see RecognizeOptions), so
//     the errors compare: a model larger than the vehicle has the vehicle's returns
//     inside it (the sensor sees through it: cost up to 1), a smaller one leaves returns
//     unexplained (cost unexplained_cost).
//  5. The candidate's verdict: "no match" when its best model's fit is "no match", its
//     error exceeds RecognizeOptions::max_error, the sensor sees through it, or the
//     colour cameras (when given) see no edges along its outline (clutter the detector
//     let through); "ambiguous"
//     when that fit is ambiguous (pose) or the runner-up's error is within the error's
//     noise E sqrt(2 / N) of the best (identity); else "matched".
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "geometry/rigid3.h"
#include "geometry/sensor_model.h"
#include "sensor/range_image.h"
#include "match/confidence.h"
#include "match/lidar_detect.h"
#include "match/lidar_fit.h"
#include "model/model.h"

namespace mv {

struct RecognizeOptions {
  LidarDetectOptions detect;
  LidarFitOptions fit;  // the refine stage's fit, and the verdict's rules (min_points, max_error, sigmas)
  // The region: returns within (the library's largest horizontal half-diagonal +
  // region_margin_m) of the candidate's centre, from fit.ground_clearance_m above its
  // ground to the tallest model's height + region_margin_m.
  double region_margin_m = 1.0;
  int screen_points = 400;       // region points the screen fits to (every k-th)
  int refine_points = 1500;      // and the refine stage (a near vehicle has 5,000)
  // Turns about each heading hypothesis whose error (at the coarsest screen tau) picks
  // the screen's start, degrees.
  std::vector<double> screen_heading_scan_deg = {-30, -20, -10, 0, 10, 20, 30};
  std::vector<double> screen_tau_m = {1.0, 0.3};
  double screen_floor_m = 0.05, screen_floor_deg = 1.0;
  double max_shift_m = 2.0;      // the start's move from the cluster's centre to the model's, at most
  int refine = 3;                // models per candidate refined fully (1 .. library size)
  // A model is not screened at a candidate it cannot be: the cluster (the sides seen) is
  // longer than the model's length by more than size_slack_m, or its top higher than
  // the model's height by more than that.
  double size_slack_m = 1.0;
  // A candidate whose best screen error exceeds this is "no match" without a refine
  // (the screen's error at its coarser tau is below the refined one's for the same pose).
  double max_screen_error = 0.3;
  // A candidate whose best refined error exceeds this is "no match". On simulated
  // KITTI-format frames (lidar noise of a few cm, tau 0.2 m) vehicles fit their own model
  // with errors 0.04-0.08 and trees and rocks the detector lets through fit the best model
  // with 0.19-0.37 (seed 1, bench_recognize --rig kitti).
  double max_error = 0.15;
  // Free space: the candidate's ground returns (below its region) go to every fit as
  // free-space returns (fit_model_to_points), at most screen_points / refine_points of
  // them. After the refine, a model whose pose the sensor sees through
  // (LidarFitModel::see_through over all the candidate's returns, margin
  // fit.free_space_margin_m) more than max_see_through is ranked below every model that
  // is not, and a best model above it is "no match": a 7 m truck laid over a 2 m bush
  // explains the bush's 34 returns (error 0.086) but hides ground the lidar saw (88%).
  double max_see_through = 0.2;
  bool free_space = true;        // false: the fits get no free-space returns (the verdict's check stays)
  // The cameras' confirmation (recognize_in_points' `cameras`): a best model whose
  // outline, at its refined pose, the colour images' edges do not follow (the mean of
  // camera_silhouette_term over the cameras that see it, 0 all along edges, 1 none)
  // more than max_camera_term is "no match".
  double max_camera_term = 0.75;
  int top_k = 3;                 // hypotheses kept per candidate
  // Threads for the screen and refine stages (0: all cores).
  int threads = 0;
  // Throws InputError("<recognize>", key, ...).
  void validate() const;
};

// The angular spacing of a sensor's neighbouring returns, radians (footprint_m at 1 m),
// within LidarDetectOptions::angular_spacing_rad's bound (0.05): the detector's cluster
// reach for that sensor.
double angular_spacing_of(const SensorModel& sensor);

// Every pixel of `image` with a return, back-projected along its ray (eq 16's D(u, v, D))
// and brought to W by `world_from_sensor`: a LADAR image as the points recognition takes.
std::vector<Eigen::Vector3f> range_image_points(const SensorModel& sensor, const Rigid3& world_from_sensor, const RangeImage& image);

// The paper's LADAR range noise: 1 ft (paper section 3.2; sim/options.h ladar_sigma_m).
inline constexpr double kPaperLadarNoiseM = 0.3048;

// Options for a range sensor whose noise is `sigma_m` (1-sigma, metres): the fit's tau
// max(0.2, 1.5 sigma) and the coarser taus and the screen's scaled with it, so that a
// vehicle fits its model with the same error whatever the noise (E depends on s / tau)
// and max_error keeps its meaning; the free-space margin at least 3 sigma. sigma_m <= 0.13 m
// leaves the defaults.
RecognizeOptions recognize_options_for_range_noise(double sigma_m);

// The paper's rig (a LADAR image: 1 ft of noise, vehicles 60-200 m away): the options
// for its noise and a detection range of 1000 m.
RecognizeOptions paper_rig_recognize_options();

struct RecognitionHypothesis {
  std::size_t model = 0;     // index into the library
  std::string name;          // the library's name for it
  Rigid3 world_from_model;   // W, metres
  double error = 1;          // the fit's E (refined: at fit.tau_m; screened only: at the last screen tau)
  bool refined = false;
  bool coregistered = false; // error is the multisensor match's total (match/recognize_frame.h); `fit` unset
  double see_through = 0;    // refined only: the share of the returns meeting the model that lie beyond it
  double camera_term = std::numeric_limits<double>::quiet_NaN();  // refined only, with cameras: their silhouette term
  LidarFitResult fit;        // the whole fit (refined ones carry the confidence)
};

struct RecognizedCandidate {
  LidarDetection detection;
  std::vector<RecognitionHypothesis> ranked;  // best first, at most top_k
  int region_points = 0;
  MatchVerdict verdict = MatchVerdict::no_match;
  std::string reason;        // for "no match" and "ambiguous", in words
  // The runner-up's error above the best's, in units of the error's noise E sqrt(2/N)
  // (both refined); infinity with one model.
  double identity_margin = 0;
};

struct Recognition {
  std::vector<RecognizedCandidate> candidates;  // nearest first (as detected)
  // "matched" when any candidate is matched, else "ambiguous" when any is, else "no match".
  MatchVerdict verdict = MatchVerdict::no_match;
  double seconds_prepare = 0, seconds_detect = 0, seconds_screen = 0, seconds_refine = 0;
  int fits = 0;              // model fits run (screen and refine)
  // The run was cancelled (RecognitionMonitor::cancel): fits not started were left out,
  // so a candidate may rank fewer models, or none ("not fitted: the recognition was cancelled").
  bool cancelled = false;
};

// What a recognition reports while it runs, so a viewer can show the search: the
// candidates once detected, then every fit as it ends (its candidate, model, pose in W
// and error E). `done` of `total` counts the fits of its stage.
struct RecognitionEvent {
  enum class Stage { detected, screened, refined, coregistered };
  Stage stage = Stage::detected;
  std::size_t candidate = 0, model = 0;       // indices: detections, library
  Rigid3 world_from_model;                    // W, metres
  double error = 1;                           // the fit's E, or the match's total (coregistered)
  int done = 0, total = 0;
  std::vector<LidarDetection> detections;     // detected only
};
const char* to_string(RecognitionEvent::Stage stage);

// A recognition's observer and its cancel switch. on_event is called from the worker
// threads, concurrently: it must be thread-safe, and quick (the fits wait on it).
// Once *cancel is true no further fit starts (a coregistration stops within one error
// evaluation) and the run returns what it has, with Recognition::cancelled set.
struct RecognitionMonitor {
  std::function<void(const RecognitionEvent&)> on_event;
  const std::atomic<bool>* cancel = nullptr;
  bool cancelled() const { return cancel && cancel->load(); }
  void report(const RecognitionEvent& e) const {
    if (on_event) on_event(e);
  }
};

// A frame's verdict from its candidates': "matched" when any is, else "ambiguous" when
// any is, else "no match".
MatchVerdict frame_verdict(const std::vector<RecognizedCandidate>& candidates);

struct LibraryModel {
  std::string name;
  const Model* model = nullptr;  // not owned; must outlive the call
};

// Recognition (above) among `cloud_in_world` seen from `origin_in_world`, confirmed by
// `cameras` (colour images, their gradients; optional), reporting to `monitor`. Throws
// InputError("<recognize>", ...) for an empty library or invalid options.
Recognition recognize_in_points(const std::vector<Eigen::Vector3f>& cloud_in_world, const Eigen::Vector3d& origin_in_world,
                                const std::vector<LibraryModel>& library, const RecognizeOptions& options = {},
                                const std::vector<FitCamera>& cameras = {}, const RecognitionMonitor& monitor = {});

// The start of `model` at a candidate with heading `heading_rad` (W, about +y): its
// bounding box on the candidate's ground, its centre moved from the cluster's away from
// the sensor until its near faces meet the cluster's (at most max_shift_m).
Rigid3 start_at_candidate(const Model& model, const LidarDetection& candidate, double heading_rad, const Eigen::Vector3d& origin_in_world,
                          double max_shift_m);

// A candidate's returns within (the library's largest horizontal half-diagonal
// `half_diagonal_m` + region_margin_m) of its centre: its region (above its ground by
// fit.ground_clearance_m, up to the tallest model's `height_m` + region_margin_m) and its
// ground returns (below that, down to 1 m under its ground: the fits' free-space
// returns). One pass over the cloud.
struct CandidatePoints {
  std::vector<Eigen::Vector3d> region, ground;
};
CandidatePoints candidate_points(const LidarDetection& candidate, const std::vector<Eigen::Vector3f>& cloud_in_world,
                                 double half_diagonal_m, double height_m, const RecognizeOptions& options);

// The screen's fit of one model at one candidate (stage 2), from every heading hypothesis.
LidarFitResult screen_at_candidate(const LidarFitModel& model, const LidarDetection& candidate, const std::vector<Eigen::Vector3d>& region,
                                   const std::vector<Eigen::Vector3d>& ground, const Eigen::Vector3d& origin_in_world,
                                   const RecognizeOptions& options);

// Where one known model stands among `cloud_in_world` (`match --init detect`): the
// candidate and screened pose (stage 2) with the lowest error over every candidate not
// in `taken` (candidate indices), or none when nothing was detected. `candidate`
// (optional) receives the chosen candidate's index.
struct LocatedModel {
  Rigid3 world_from_model;
  double error = 1;
  std::size_t candidate = 0;
};
std::optional<LocatedModel> locate_model(const LidarFitModel& model, const std::vector<LidarDetection>& candidates,
                                         const std::vector<Eigen::Vector3f>& cloud_in_world, const Eigen::Vector3d& origin_in_world,
                                         const RecognizeOptions& options, const std::vector<std::size_t>& taken = {});

}  // namespace mv
