// match/hypothesis.h
// The search space of coregistration (paper §4.3, §5.2-5.4): the object's 6-DOF pose
// relative to the sensor platform plus the image-plane (XY) translation of the FLIR
// and of the LADAR relative to the colour camera — the paper's constrained rig — and,
// optionally, the colour camera's two scale factors (calibration refinement, §5.3).
//
// Parameters are deltas around a start hypothesis (a Rig and the matched model's
// world_from_model), so that zero is the start and every step is small and local:
//
//   platform_from_model(p) = [ R0 R(dheading, dpitch, droll) | t0 + (dx, dy, dz) ]
//     where platform_from_model0 = [R0 | t0] = rig0.platform_from_world * world_from_model;
//     R(...) = rotation_from_heading_pitch_roll (geometry/rigid3.h), applied in the
//     MODEL frame (heading about the vehicle's up +y, pitch about its +z, roll about
//     its +x), so a heading step turns the vehicle about its own vertical axis;
//     (dx, dy, dz) moves the object in the PLATFORM frame (= the colour camera's frame
//     in fort_carson_rig(): +X right, +Y down, +Z depth), metres.
//   platform_from_world(p) = platform_from_model(p) * world_from_model^-1
//     (only the platform moves; the models stay where they are in W).
//   xy_offset(flir)(p)  = xy_offset0(flir)  + (flir_dx, flir_dy)     metres (sensor/rig.h)
//   xy_offset(ladar)(p) = xy_offset0(ladar) + (ladar_dx, ladar_dy)   metres
//   colour su(p) = su0 (1 + su_scale), sv(p) = sv0 (1 + sv_scale)    (dimensionless)
//
// An XY offset change of dT metres moves the image of a point at depth Z by
// su dT / Z pixels (eq 2); offsets_in_pixels reports them that way.
#pragma once

#include <algorithm>
#include <array>
#include <optional>
#include <string>

#include "geometry/rigid3.h"
#include "sensor/rig.h"

namespace mv {

enum MatchParam : int {
  kDx = 0,       // object X in the platform frame, metres
  kDy,           // object Y (down), metres
  kDz,           // object depth, metres
  kDheading,     // radians, about the model's +y
  kDpitch,       // radians, about the model's +z
  kDroll,        // radians, about the model's +x
  kFlirDx,       // FLIR XY offset change, metres
  kFlirDy,
  kLadarDx,      // LADAR XY offset change, metres
  kLadarDy,
  kColorSuScale, // fractional change of the colour su
  kColorSvScale, // fractional change of the colour sv
  kMatchParamCount
};

using MatchParams = std::array<double, kMatchParamCount>;
// Which parameters the search may move (true = free).
using MatchParamMask = std::array<bool, kMatchParamCount>;

// "dx", "dy", "dz", "dheading", "dpitch", "droll", "flir_dx", "flir_dy", "ladar_dx",
// "ladar_dy", "color_su_scale", "color_sv_scale".
const char* match_param_name(int param);
std::optional<int> match_param_from_name(const std::string& name);

inline MatchParams zero_params() { return MatchParams{}; }
// The 10 parameters of the issue: pose + FLIR and LADAR offsets free, intrinsics locked.
MatchParamMask default_free_params();
// Only the 6 pose parameters free.
MatchParamMask pose_only_params();

// The start of a search and how parameters map onto a rig.
struct Hypothesis {
  Rig rig;                   // the start rig (constrained mode for the offsets' meaning)
  Rigid3 world_from_model;   // the matched model's pose in W (not changed by the search)
  std::optional<std::size_t> color, thermal, range;  // sensor indices in `rig`, if present

  // Builds the hypothesis for `rig`, picking the first sensor of each kind.
  static Hypothesis from_rig(const Rig& rig, const Rigid3& world_from_model);

  Rigid3 platform_from_model0() const { return rig.platform_from_world() * world_from_model; }
  // The object's depth in the platform (colour) frame at zero parameters, metres, at
  // least 1 m: what pixel offsets and footprints are converted at.
  double depth_m() const { return std::max(1.0, platform_from_model0().translation.z()); }
  // The object's pose in the platform frame for parameters p (formula above).
  Rigid3 platform_from_model(const MatchParams& p) const;
  // The whole rig for parameters p: platform, FLIR/LADAR offsets and colour intrinsics.
  // Throws InputError if a scale change makes su/sv non-positive.
  Rig rig_at(const MatchParams& p) const;
  // The hypothesis re-based at p (its rig becomes rig_at(p)), so that zero = p.
  Hypothesis moved_to(const MatchParams& p) const;
};

// Image-plane offset of each sensor relative to colour, pixels at depth `depth_m`
// (su x / Z, sv y / Z of the sensor's XY offset minus colour's). NaN when absent.
struct OffsetsPx {
  Eigen::Vector2d flir = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector2d ladar = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
};
OffsetsPx offsets_in_pixels(const Hypothesis& h, const Rig& rig, double depth_m);

// How far an estimate is from the truth (both rigs share sensor order).
struct PoseErrors {
  double position_m = 0;     // |t_est - t_true| of platform_from_model, metres
  double heading_deg = 0;    // |heading of R_true^-1 R_est| (model frame), degrees, wrapped to [0, 180]
  double rotation_deg = 0;   // full rotation angle between the two, degrees
  double tilt_deg = 0;       // angle between the true and estimated model up axes (+y): pitch and roll together, degrees
  double flir_px = 0;        // |FLIR offset error| in FLIR pixels at the true depth (0 when absent)
  double ladar_px = 0;       // |LADAR offset error| in LADAR pixels at the true depth (0 when absent)
};
PoseErrors pose_errors(const Hypothesis& truth, const Rig& estimate);

// The coregistration success rule (docs/matching.md): position within 0.25 m, heading
// within 2 degrees, tilt (the up axis: pitch and roll together) within 1 degree and,
// where the match estimates them, the FLIR offset within 1 px and the LADAR's within
// 0.5 px. `judge_tilt` false gives issue 5's rule (before tilt was judged), for
// comparison with earlier tables.
bool within_success_rule(const PoseErrors& e, bool flir, bool ladar, bool judge_tilt = true);

}  // namespace mv
