// match/lidar_fit.h
// Fitting a model's pose to a lidar's points (issue 15's range term for lidar
// points): point to surface, robust, with the paper's LADAR-term logic for occlusion
// and omission (match/match_error.h) decided ray by ray. For each lidar point near the
// object, with s its distance to the model's surface (at the hypothesis pose) and
// c(s) = s^2 / (s^2 + tau^2), the cost is min(c(s), cap) where the ray from the lidar
// through the point, cast at the model, decides the cap:
//   the model's surface lies in front of the point (the point is on, in or behind the
//     model):                     cap 1 — a point well behind the model's surface is
//                                  the lidar seeing through where the model would be
//                                  (omission), a point on it costs nothing;
//   the point lies in front of the model: cap occluded_cost (something occludes the
//                                  model: no reward, but no more than a mediocre fit);
//   the ray misses the model:      cap unexplained_cost (a return the model does not
//                                  explain: the vehicle's, or clutter in the region).
// Point to surface rather than along the ray, because a label's box or a mesh scaled
// to it encloses the vehicle loosely (the bonnet below the box's top, rounded corners):
// along the ray those points lie 0.2-0.5 m behind the box's face and would pull the
// box onto them; to the surface they lie as close as they are. s is the distance to
// the nearest of the surface's samples (spacing 5 cm, so within 3.5 cm of the true
// distance), taken as 0.5 m when none is within 0.5 m (c(0.5 m) = 0.86 at tau 0.2 m).
// E = sum of costs / the region's points (1 when none). Every region point counts at
// every pose, so errors of different poses compare and a model cannot earn by moving
// where no ray meets it (it then explains nothing: E = unexplained_cost); clutter adds
// the same cost at every pose unless the model covers it, when the lidar sees through
// the model (cost -> 1). Two-sided at the silhouette, as the LADAR term, so the model
// is pinned from every side the lidar sees.
//
// The points: those within the START pose's box grown by region_margin_m, above its
// bottom by ground_clearance_m (the ground under a vehicle is not the vehicle's), fixed
// for the whole search so that errors of different poses compare. World frame W
// (metres, +y up); the model frame as model/model.h (+x nose, +y up).
//
// The search: local, over x, z (ground plane) and heading (about +y) by default — a
// labelled or detected vehicle stands on the ground; y, pitch and roll can be freed. Step
// halving from 0.5 m / 8 deg to 1 cm / 0.1 deg, the best of +-step in each free
// parameter each round (deterministic). Coarse to fine in tau: with tau = 0.1 m every
// cost saturates within a few tau, so from a metre off the error is a plateau; the
// search runs with each tau of tau_schedule_m in turn (1 m, 0.5 m, then tau_m), each
// from where the last ended, steps reset.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"
#include "match/confidence.h"
#include "match/match_error.h"
#include "model/model.h"

namespace mv {

// A camera that sees the object, for the optical term: its pinhole, pose and gradient
// image (make_gradient_image, match/match_error.h; made once per frame).
struct FitCamera {
  Pinhole camera;
  Rigid3 camera_from_world;
  GradientImage gradient;
};

struct LidarFitOptions {
  // Weight of each camera's silhouette term against the lidar term's 1: along every
  // visible predicted silhouette edge (FeaturePredictor) a sample every 2 pixels scores
  // tanh(|g . n| / g_sat), n the edge's image normal (match_error.h's optical term,
  // silhouettes only: a box's or a scaled mesh's internal edges are not the vehicle's);
  // E_camera = 1 - mean score. E = (E_lidar + w sum E_camera) / (1 + w * cameras with
  // samples). 0: the lidar alone.
  double camera_weight = 0;
  // A lidar's range noise is a few cm; a label's box or a library mesh scaled to it
  // differs from the vehicle's surface by 0.1-0.3 m.
  double tau_m = 0.2;
  std::vector<double> tau_schedule_m = {1.0, 0.5};  // coarser taus searched first (then tau_m)
  double occluded_cost = 0.5;
  double unexplained_cost = 0.5;
  double region_margin_m = 1.5;       // points counted: the start box grown by this (start error ~1 m)
  double ground_clearance_m = 0.25;   // and above its bottom by this
  // Free parameters, in order x, y, z (metres, world), heading, pitch, roll (radians,
  // about the model's +y, +z, +x at its centre).
  std::array<bool, 6> free = {true, false, true, true, false, false};
  std::array<double, 6> initial_steps = {0.5, 0.2, 0.5, 0.1396, 0.02, 0.02};
  std::array<double, 6> floor_steps = {0.01, 0.01, 0.01, 0.00175, 0.00175, 0.00175};
  int max_evaluations = 4000;
  // Headings tried as starts besides the given one (radians added to it: a box's
  // front and back look alike to a lidar); the best after a coarse search is refined.
  std::vector<double> heading_restarts = {};
  // The result's confidence (LidarFitConfidence): each free parameter probed this far
  // either way (x, y, z metres; heading, pitch, roll radians) for the error's curvature.
  std::array<double, 6> probe_steps = {0.05, 0.05, 0.05, 0.01745, 0.01745, 0.01745};
  // Rival basins: after the fit, the search again from the result turned by each of
  // these (radians; a vehicle's two ends look alike to a lidar); one that ends
  // elsewhere within the error's noise (or below it) makes the heading ambiguous. Each
  // costs about one more fit. Empty: none.
  std::vector<double> rival_headings = {M_PI};
  // Verdict: "no match" with fewer rays meeting the model than min_points or an error
  // above max_error; "ambiguous" where a centre sigma (x, z) exceeds max_centre_sigma_m
  // or the heading's exceeds max_heading_sigma_deg (each half the label benchmark's
  // success rule, 0.3 m and 5 deg), or a rival fits as well; "matched" otherwise.
  // fit_model_to_points' free-space returns: beyond the model by more than this.
  double free_space_margin_m = 0.5;
  int min_points = 10;
  double max_error = 0.6;
  double max_centre_sigma_m = 0.15;
  double max_heading_sigma_deg = 2.5;
  void validate() const;  // InputError("<lidar fit>", field, ...)
};

// One pose against another (a fit against the truth, or a rival basin against the
// fit): the horizontal (world x-z) distance of the centres, metres, and the heading
// difference about world +y, degrees in [0, 180].
struct GroundPoseError {
  double centre_m = 0, heading_deg = 0;
};
GroundPoseError ground_pose_error(const Rigid3& estimate, const Rigid3& truth);

// How sure a lidar fit is. Per free parameter i, the error's curvature c_i at the result
// (central differences over probe_steps) gives sigma_i = sqrt(2 E / (N c_i)), E the error
// and N the region's points: for E = mean of r^2 / tau^2 over residuals r of noise sigma_r,
// E estimates sigma_r^2 / tau^2 at the minimum and N E'' / (2 sigma_r^2 / tau^2) is the
// Fisher information, so sigma_i is the parameter's 1-sigma (robust costs that saturate
// make it larger: conservative). A curvature <= 0 (flat or not at a minimum) gives
// infinity. Metres for x, y, z; degrees for heading, pitch, roll; 0 for held parameters.
// A rival basin (rival_headings) ending more than 0.3 m or 5 degrees away with an error
// within E sqrt(2 / N) of the fit's makes the heading ambiguous too.
struct LidarFitConfidence {
  std::array<double, 6> sigma{};
  MatchVerdict verdict = MatchVerdict::no_match;
  std::vector<std::string> ambiguous_in;  // "x", "z", "heading" whose sigma is too large
  std::string reason;                     // for "no match" and "ambiguous", in words
};

struct LidarFitResult {
  Rigid3 world_from_model;
  double error = 1;        // E at the result, [0, 1] (with the cameras' terms when they were used)
  double start_error = 1;  // the same at the start
  int points = 0;          // points in the region
  int counted = 0;         // rays meeting the model at the result
  int evaluations = 0;
  LidarFitConfidence confidence;
};

// Where a rival search (LidarFitOptions::rival_headings) ended, and its error.
struct LidarFitRival {
  Rigid3 world_from_model;
  double error = 1;
};

// The confidence of `fit` (its error and counted rays set) from the error at the result
// moved by q (lidar_fit.cc's parameters: x, y, z in metres, heading, pitch, roll in
// radians, about the model's axes at the result); region_points: N above.
LidarFitConfidence lidar_fit_confidence(const LidarFitResult& fit, int region_points, const LidarFitOptions& options,
                                        const std::function<double(const std::array<double, 6>&)>& error_at,
                                        const std::vector<LidarFitRival>& rivals = {});

// A model made ready for lidar fits: its ray scene (Embree) and surface samples, in its
// own frame, built once and used by any number of fits and threads (read-only). Keeps
// a reference to `model`, which must outlive it.
class LidarFitModel {
 public:
  explicit LidarFitModel(const Model& model);
  ~LidarFitModel();
  LidarFitModel(const LidarFitModel&) = delete;
  LidarFitModel& operator=(const LidarFitModel&) = delete;
  const Model& model() const;
  // E (below) at `world_from_model` for `points` (world frame, metres) seen from `lidar`.
  double error(const Rigid3& world_from_model, const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& lidar,
               const LidarFitOptions& options, int* counted = nullptr) const;

  // Free-space evidence at a pose: of the returns in `points` (world frame, any height,
  // the ground's too) whose rays from `lidar` meet the model, how many lie on its
  // surface (within margin_m of where the ray meets it) and how many lie beyond it by
  // more than margin_m (the sensor saw through where the model would be).
  struct SeeThrough {
    int on_surface = 0, beyond = 0;
    double fraction() const { return on_surface + beyond ? double(beyond) / (on_surface + beyond) : 0.0; }
  };
  SeeThrough see_through(const Rigid3& world_from_model, const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& lidar,
                         double margin_m) const;

  struct ModelRays;

 private:
  std::unique_ptr<ModelRays> rays_;
};

// E (above) of `model` at `world_from_model` for the points (world frame) seen from
// `lidar_in_world`; `counted` (optional) receives the number of rays meeting the model.
double lidar_fit_error(const Model& model, const Rigid3& world_from_model, const std::vector<Eigen::Vector3d>& points_in_world,
                       const Eigen::Vector3d& lidar_in_world, const LidarFitOptions& options, int* counted = nullptr);

// The points of `cloud_in_world` in the region of the start pose (above).
std::vector<Eigen::Vector3d> lidar_region(const Model& model, const Rigid3& start_world_from_model,
                                          const std::vector<Eigen::Vector3f>& cloud_in_world, const LidarFitOptions& options);

// The local search from `start` (above), with the cameras' silhouette terms when
// options.camera_weight > 0 and cameras are given.
LidarFitResult fit_model_to_lidar(const Model& model, const Rigid3& start, const std::vector<Eigen::Vector3f>& cloud_in_world,
                                  const Eigen::Vector3d& lidar_in_world, const LidarFitOptions& options = {},
                                  const std::vector<FitCamera>& cameras = {});

// The same search on region points chosen by the caller (world frame), for errors that
// must compare across models: recognition (match/recognize.h) fits every model of a
// library to one candidate's points.
// `free_space` (optional, world frame): returns that only say where the model is not,
// such as the ground around a candidate: each one lying more than
// options.free_space_margin_m beyond where its ray meets the model (the sensor saw
// through the model) adds 1 / region_points.size() to E. They let the search refuse
// poses that hide ground the sensor saw, which the region (above the ground) cannot.
LidarFitResult fit_model_to_points(const LidarFitModel& model, const Rigid3& start, const std::vector<Eigen::Vector3d>& region_points,
                                   const Eigen::Vector3d& lidar_in_world, const LidarFitOptions& options = {},
                                   const std::vector<FitCamera>& cameras = {}, const std::vector<Eigen::Vector3d>& free_space = {});

// One camera's silhouette term (above) of `model` at `world_from_model`; NaN when no
// silhouette sample lands on the image.
double camera_silhouette_term(const FeaturePredictor& predictor, const FitCamera& camera, const Rigid3& world_from_model);

}  // namespace mv
