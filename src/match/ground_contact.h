// match/ground_contact.h
// The ground an object stands on, estimated from the range data around it, and the
// pose that rests the model on it.
//
// Why: a vehicle stands on its running gear, so its up axis is the local ground's
// normal. The images and the range data constrain tilt weakly at 60-200 m: a 1° tilt
// toward the sensor moves a 2 m tall hull's top by 3.5 cm (half a colour pixel at
// 100 m, a tenth of a LADAR pixel), and a search started at the truth drifted 1-1.3°
// in pitch or roll on detailed meshes. The ground beside the vehicle is measured by
// dozens of LADAR returns whose heights are precise even with 0.3 m range noise (at
// grazing incidence the noise moves a return along the ground, not up or down).
//
// Frames: the fit is made in the MODEL frame of a hypothesis (+y up; the model's
// lowest points at bbox_min.y), from returns back-projected in the range sensor's
// frame and carried through that sensor's pose, so a LADAR offset error (a
// translation) does not tilt it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"
#include "match/hypothesis.h"
#include "sensor/range_image.h"

namespace mv {

// Checked, with every other match option, through the ground.* keys of
// match/match_options.h (validate(MatchOptions)).
struct GroundContactOptions {
  bool enabled = true;
  // Ground returns are taken from the model's footprint (its bounding box in model x
  // and z) out to an annulus beyond it, but at least clearance_m (and clearance_px
  // range pixels) outside it, so that returns of the hull itself, smeared by the
  // footprint and the position's error, stay out. The annulus starts at
  // annulus_step_m and grows by that step up to annulus_m until both slope components
  // are measured; each component is taken from the smallest annulus that measures it.
  // Far off one LADAR row covers 10-64 m of ground (mast 2.5 m at 100-200 m), so the
  // slope along the line of sight needs rows 12 m out. Default: 12 m, then 24 and 36 m
  // for a component 12 m did not measure (beyond ~150 m, the slope along the line of
  // sight). Starting nearer (4 or 8 m) did worse: at 120-150 m the small annuli's few
  // returns gave confident slopes 2-4 degrees off (docs/matching.md has both). The choice
  // assumes the ground is one plane within about 15 m of the vehicle; where it is not,
  // the fit's chi-square inflates its sigmas and the component is not taken.
  double annulus_step_m = 12.0;
  double annulus_m = 36.0;
  double clearance_m = 0.5;
  double clearance_px = 2.0;  // range pixels' widths at the return's range
  // Only returns within this height of the model's lowest point (clutter, the hull's
  // upper parts and returns far behind stay out of the fit), metres.
  double height_window_m = 1.0;
  // Tukey cut-off of the height residuals (iteratively reweighted least squares), in
  // units of each return's height uncertainty (its footprint's vertical extent at its
  // range over sqrt(12), at least 2 cm): returns farther off get no weight.
  double robust_cutoff_sigmas = 4.0;
  // Fewer inliers than this: no estimate.
  int min_points = 12;
  // A tilt component is taken from the fit only where its 1-sigma is below this,
  // degrees; the other keeps the hypothesis' own.
  double max_sigma_deg = 0.5;
  // After resting the model on the ground, the later stages hold pitch and roll.
  bool hold_tilt = true;
};

// A ground plane in the model frame of the hypothesis it was fitted at:
// height above the model's lowest point h(x, z) = slope_x x + slope_z z + offset.
struct GroundPlane {
  double slope_x = 0, slope_z = 0, offset_m = 0;  // dimensionless, dimensionless, metres
  // The horizontal unit direction (model x, z) from the object toward the range
  // sensor, and the tilt's 1-sigmas along it (the ground sloping toward the sensor)
  // and across it, degrees. Far off, one LADAR row covers 10-20 m of ground, so the
  // slope along the line of sight is hardly measured while the slope across it is.
  Eigen::Vector2d toward_sensor = Eigen::Vector2d(1, 0);
  double sigma_along_deg = 0, sigma_across_deg = 0;
  double annulus_along_m = 0, annulus_across_m = 0;  // the annulus each component was fitted in, metres
  double rms_m = 0;                         // weighted rms of the inliers' heights, metres
  int points = 0;                           // inliers (Tukey weight > 0) of the widest fit used
  // The plane's unit normal in the model frame (+y side).
  Eigen::Vector3d normal_in_model() const;
};

// Fits the ground around the model at hypothesis parameters p from the range image
// of sensor `h.range`, in growing annuli (GroundContactOptions): each slope component
// comes from the smallest annulus whose 1-sigma for it is at most max_sigma_deg, or
// from the widest when none is. `model_min`/`model_max`: the model's bounding box, model frame,
// metres. Empty when there is no range sensor or image, or fewer than min_points
// ground returns.
std::optional<GroundPlane> estimate_ground(const Hypothesis& h, const MatchParams& p, const RangeImage& range,
                                           const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max,
                                           const GroundContactOptions& options);

// p with pitch and roll changed so that the model's up axis follows the plane's
// normal in the components whose 1-sigma is at most max_sigma_deg (along and across
// the line of sight; the others keep p's), by the smallest rotation about the model's
// bottom centre, which stays where it is. Heading, offsets and the rest are kept up
// to that rotation's heading component. `changed` (optional) tells which components
// were taken: [0] along the line of sight, [1] across it.
MatchParams rest_on_ground(const Hypothesis& h, const MatchParams& p, const GroundPlane& ground,
                           const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max, double max_sigma_deg,
                           std::array<bool, 2>* changed = nullptr);

}  // namespace mv
