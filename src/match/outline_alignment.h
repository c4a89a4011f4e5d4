// match/outline_alignment.h
// The lidar-to-camera extrinsic from the fitted vehicles' outlines (issue 15,
// "alignment ... recovered jointly with the car poses"). Each vehicle's pose comes from
// the lidar alone (match/lidar_fit.h), so it is known in the LIDAR frame whatever the
// extrinsic; the camera must then see that vehicle's outline where the extrinsic puts
// it. The extrinsic that best lays every vehicle's predicted silhouette on the image's
// edges is the alignment, shared by every vehicle in the frame.
//
// Why vehicles and not the sweep's depth edges (tried in session 16, branch
// wip/lidar-camera-alignment): a spinning lidar locates a depth edge only to its beam
// spacing (0.3-0.5 deg across beams), while a fitted model's outline is located by
// hundreds of points to a few cm, and predicted as a continuous curve.
//
// The samples: every visible silhouette edge (FeaturePredictor, with the other vehicles
// as occluders) of each vehicle at its lidar-frame pose, seen by the camera at the
// START extrinsic, sampled every sample_spacing_px pixels; each sample keeps its 3-D
// point and the edge's 3-D direction (lidar frame). For extrinsics within a degree and
// a few cm the visible silhouette does not change by a pixel, so the samples are
// re-projected, not re-predicted.
//
// The error (the paper's optical term, polarity-free, eq 23 without the range part):
//   E(camera_from_lidar) = 1 - (1 / N) sum_i tanh(max(0, |g . n_i| - k |g . t_i|) / g_sat),
// c_i = project(camera, camera_from_lidar * P_i), t_i and n_i the unit projected edge
// direction at c_i and its normal, g = g(c_i) the image gradient blurred by the level's blur; a sample off
// the image scores 0 (N is fixed: leaving the image earns nothing).
//
// The search: camera_from_lidar(x): p -> exp(w) (p - c) + c + t applied after the start
// [R0 | t0], x = (w, t) in the CAMERA frame (w a rotation vector in radians, t metres),
// c the samples' centroid when the translation is free (a rotation and a translation
// across the view trade against each other about it), else the camera's centre (so a
// rotation alone keeps the camera where the start put it). Coarse to fine over blur_px;
// at each level a pattern search along the free parameters (every +-step, the best
// improvement taken, steps halved when none improves, down to the floors), then twice
// along the principal axes of the error's Hessian there (central differences of 0.1 deg
// and 1 cm), which follow the valleys. Deterministic. Frames: lidar as given (KITTI velo: +x forward, +y left,
// +z up), camera +x right, +y down, +z forward (pinhole, eq 1-2); metres, radians.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"
#include "model/model.h"

namespace mv {

struct OutlineAlignmentOptions {
  std::vector<double> blur_px{4.0, 2.0, 1.0};  // gradient blur per level, pixels, coarse to fine
  double sample_spacing_px = 2.0;              // along each visible silhouette edge
  double min_range_m = 3.0;                    // vehicles nearer than this (centre) are left out
  // Score max(0, |g.n| - k |g.t|) (t the edge's direction; match_error.h's optical
  // term): texture has gradients of every direction and earns little.
  double tangential_weight = 1.0;
  int gradient_upsample = 4;  // the finest level's gradient that much finer around the vehicles (sub-pixel edges)
  // First steps: rotations initial_rotation_deg on the coarse levels (a degree is 13 px
  // in a KITTI image), fine_rotation_deg on the finest; translations initial_translation_m.
  double initial_rotation_deg = 0.5, fine_rotation_deg = 0.05, initial_translation_m = 0.04;
  double floor_rotation_deg = 0.005, floor_translation_m = 0.001;   // steps stop halving below these
  // wx, wy, wz, tx, ty, tz (camera frame). The rotation alone by default: the camera's
  // centre is then held where the rig's lever arm puts it (measured to a cm on a rig),
  // since from one frame's vehicles the translation is barely observable. A translation
  // across the view and a rotation shift every vehicle alike in the image and differ
  // only by parallax, 1 cm at 25 m being 0.3 px in a KITTI image: on simulated frames
  // with exact poses, all six free ended 9-38 cm and 0.2-1.1 deg off where the vehicles
  // stood 17-31 m away (docs/lidar-fit.md, "Extrinsic").
  std::array<bool, 6> free{true, true, true, false, false, false};
  int max_evaluations = 20000;
  // The search stays within this of the start (the camera's turn, degrees; its centre's
  // move, metres): the rig's extrinsic is known to a degree or so, and where the vehicles
  // leave a direction unconstrained (one vehicle far away: the roll about its line of
  // sight) the search would otherwise walk on (the KITTI 000001 truck at 69 m: 36 deg).
  double max_rotation_deg = 2.0, max_translation_m = 0.1;
  // At least this many vehicles with 20 samples or more in the image: one vehicle's
  // outline leaves the roll about its line of sight nearly free.
  int min_vehicles = 2;
  // Throws InputError("<outline alignment>", key, ...) for a value out of range.
  void validate() const;
};

// A vehicle as the lidar fit left it: its model and lidar_from_model (lidar frame).
struct PosedVehicle {
  const Model* model = nullptr;
  Rigid3 lidar_from_model;
};

// A point on a vehicle's visible outline (lidar frame, metres) and the unit direction
// of its edge there (lidar frame).
struct OutlineSample {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d along = Eigen::Vector3d::UnitX();
  int vehicle = 0;  // index into the vehicles given
};

// The samples above of every vehicle seen by `camera` at `camera_from_lidar`, each
// vehicle's edges hidden by the others removed.
std::vector<OutlineSample> outline_samples(const std::vector<PosedVehicle>& vehicles, const Pinhole& camera,
                                           const Rigid3& camera_from_lidar, const OutlineAlignmentOptions& options);

// E above for one extrinsic on a gradient image (match_error.h's make_gradient_image).
struct GradientImage;
double outline_error(const std::vector<OutlineSample>& samples, const GradientImage& gradient, const Pinhole& camera,
                     const Rigid3& camera_from_lidar, double tangential_weight = 1.0);

struct OutlineAlignmentResult {
  Rigid3 camera_from_lidar;           // the alignment found
  double start_error = 1, error = 1;  // E at the start and at the end, on the finest level's gradient
  std::size_t samples = 0;            // outline samples used
  int evaluations = 0;
};

// Aligns from `start` (above). `image`: the camera's image (8- or 16-bit, grey or
// colour) of the pinhole's size. Throws InputError(source, ...) when the image is empty
// or not the pinhole's size, fewer than 50 outline samples fall in the image, or fewer
// than min_vehicles vehicles have 20 there.
OutlineAlignmentResult align_by_outlines(const std::vector<PosedVehicle>& vehicles, const cv::Mat& image, const Pinhole& camera,
                                         const Rigid3& start, const OutlineAlignmentOptions& options,
                                         const std::string& source = "<outline alignment>");

// An extrinsic's error against a reference: the angle of estimate.R reference.R^-1,
// degrees, and the distance between the translations, metres.
struct ExtrinsicError {
  double rotation_deg = 0, translation_m = 0;
};
ExtrinsicError extrinsic_error(const Rigid3& estimate, const Rigid3& reference);

// `reference` moved by a rotation of angle_deg about a unit axis and a translation of
// length distance_m along a unit direction, both in the camera frame (a perturbation of
// exactly that size).
Rigid3 perturbed_extrinsic(const Rigid3& reference, const Eigen::Vector3d& axis, double angle_deg,
                           const Eigen::Vector3d& direction, double distance_m);

}  // namespace mv
