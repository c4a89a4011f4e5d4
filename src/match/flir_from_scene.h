// match/flir_from_scene.h
// The FLIR offset told by the scene around the object, whatever the object's own heat:
// the scene part of the FLIR term (MatchError) and an estimate for diagnostics.
//
// Why: the paper's FLIR term (§6.1.1) judges the FLIR offset (§5.4, the FLIR's XY offset
// relative to the colour camera) by the object's edges alone, and a thermally bland
// object (an imported mesh is all passive material: at noon a HMMWV hardly differs from
// sun-heated ground) leaves that term flat or minimal 2-4 px off. But the offset belongs
// to the rig, not to the object: every edge both cameras see (terrain patches, shadows,
// the object's outline where it shows) tells it once its depth is known, and the LADAR
// measures that depth.
//
// The points: colour edge points (match/image_alignment.h edge_features) in a window of
// `window_boxes` object boxes on each side of the object's colour bounding box; each
// one's depth from the LADAR returns that fall on it (back-projected into the colour
// camera and splatted over one LADAR pixel's footprint there), kept only where that
// depth is uniform (max / min <= 1 + max_depth_spread): at silhouettes and depth edges
// a LADAR offset of a pixel would pick the wrong surface. Each point is kept in the
// COLOUR camera's frame, so that it depends on the rig's offsets only, never on the
// object's pose: under a rig its FLIR pixel is project(K_flir, flir_from_colour * P).
//
// The error, scored as the optical term scores model edges (polarity-free, visible and
// thermal contrasts often have opposite signs):
//   E_scene(rig) = 1 - mean_i tanh(|g_flir(f_i) . n_i| / g_sat)
// with n_i the colour edge's unit normal (the cameras look the same way) and points
// that leave the FLIR image scoring 0.
//
// Frames: pixels u right, v down; metres; W the world frame of the hypothesis' rig.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "match/hypothesis.h"
#include "match/match_error.h"

namespace mv {

struct FlirScenePoint {
  Eigen::Vector3d in_colour;  // the point in the colour camera's frame, metres
  Eigen::Vector2d normal;     // the colour edge's unit normal (pixels)
};

// The points at hypothesis parameters p (colour and LADAR placed by p). Empty when the
// hypothesis lacks a colour, FLIR or range sensor, data is missing, the object is not
// in the colour view, or fewer than options.min_features points have a depth.
// `model_min`, `model_max`: the object's bounding box in the model frame.
std::vector<FlirScenePoint> flir_scene_points(const Hypothesis& h, const MatchParams& p, const MatchData& data,
                                              const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max,
                                              const FlirSceneOptions& options);

// E_scene of `points` under `rig` (flir_from_colour = its FLIR from its colour camera,
// K = its FLIR pinhole) on the FLIR gradient `g`; `standard_error`, if given, receives
// the score's standard error over the points. 1 for no points.
double flir_scene_error(const std::vector<FlirScenePoint>& points, const GradientImage& g, const Pinhole& flir,
                        const Rigid3& flir_from_colour, double* standard_error = nullptr);

// For diagnostics and tests: the FLIR offset that minimises E_scene alone, the rest of
// p held. A grid over |flir_dx|, |flir_dy| <= flir_limits_m at 1 FLIR pixel (at the
// object's depth) on gradients blurred by coarse_blur_px, then the local search of §4.3
// to 0.05 px on gradients blurred by fine_blur_px.
struct FlirSceneEstimate {
  double flir_dx = 0, flir_dy = 0;                     // the hypothesis' parameters there (metres, absolute)
  Eigen::Vector2d shift_px = Eigen::Vector2d::Zero();  // the change from p's, FLIR pixels at the object's depth
  Eigen::Vector2d sigma_px = Eigen::Vector2d::Zero();  // the move raising the fine error by its standard error
  double error = 1, error_at_p = 1, grid_median = 1;
  int features = 0;
};
std::optional<FlirSceneEstimate> estimate_flir_offset_from_scene(const Hypothesis& h, const MatchParams& p, const MatchData& data,
                                                                 const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max,
                                                                 const Eigen::Vector2d& flir_limits_m, const FlirSceneOptions& options,
                                                                 double coarse_blur_px = 3.0, double fine_blur_px = 1.0);

}  // namespace mv
