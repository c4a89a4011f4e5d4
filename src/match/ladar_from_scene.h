// match/ladar_from_scene.h
// The LADAR offset told by the scene around the object: the scene part of the range
// term (MatchError).
//
// Why: the LADAR offset (§5.4, the LADAR's XY offset relative to the colour camera) and
// the object's position across the image trade against each other. The range term
// fixes the object against the LADAR only; where the colour camera sees the object is
// decided by the colour term alone, and on the meshes users bring that term often
// prefers the object half a metre to a metre off, its predicted edges on tree lines
// and shadows, with the LADAR offset moved 1.5-2 px to follow (5 of 12 failures of a
// search started at the truth, seed 4). But the offset belongs to the rig: every depth
// edge the LADAR measures around the object (tree trunks against the ground behind,
// the object's own outline) is an edge the colour camera sees, wherever the object is.
//
// The points: LADAR pixel pairs (N, F), 4-neighbours inside a window of `window_boxes`
// object boxes around the object's LADAR box, where F's range exceeds N's by at least
// min_jump_m, min_jump_fraction x N's, and jump_ratio x N's step from its neighbour on
// the other side (so that ground, whose range grows quickly from row to row but
// smoothly, gives none). The edge between them lies, for a sensor taking the nearest of
// n x n rays per pixel (RangeTermOptions::footprint_samples, as the range term
// predicts), anywhere from N's first ray to F's first ray: on average 1/(2n) of a pixel
// from N's centre toward F, at N's range; the point is put there, in the LADAR frame.
// Its normal in the colour image is the direction N -> F carried over by the start's
// rig. So the points depend on the rig's offsets only, never on the object's pose.
//
// The error, scored as the optical term scores model edges (polarity-free):
//   E_scene(rig) = 1 - mean_i tanh(|g_colour(c_i) . n_i| / g_sat),
// c_i = project(K_colour, colour_from_ladar * P_i), on the colour image's gradient
// blurred by blur_px, points that leave the colour image scoring 0.
//
// Frames: pixels u right, v down; metres; W the world frame of the hypothesis' rig.
#pragma once

#include <vector>

#include "match/hypothesis.h"
#include "match/match_error.h"

namespace mv {

struct LadarScenePoint {
  Eigen::Vector3d in_ladar;  // the edge point in the LADAR's frame, metres
  Eigen::Vector2d normal;    // the edge's unit normal in the colour image (pixels)
};

// The points at hypothesis parameters p (the object's box placed by p). Empty when the
// hypothesis lacks a colour or range sensor, data is missing, the object is not in the
// LADAR's view, or fewer than options.min_features depth edges are found.
// `model_min`, `model_max`: the object's bounding box in the model frame;
// footprint_samples: n of the LADAR's n x n rays per pixel.
std::vector<LadarScenePoint> ladar_scene_points(const Hypothesis& h, const MatchParams& p, const MatchData& data,
                                                const Eigen::Vector3d& model_min, const Eigen::Vector3d& model_max,
                                                const LadarSceneOptions& options, int footprint_samples);

// E_scene of `points` under a rig whose colour camera (pinhole `colour`) sees the LADAR
// frame through colour_from_ladar, on the colour gradient `g`; `standard_error`, if
// given, receives the score's standard error over the points. 1 for no points.
double ladar_scene_error(const std::vector<LadarScenePoint>& points, const GradientImage& g, const Pinhole& colour,
                         const Rigid3& colour_from_ladar, double* standard_error = nullptr);

}  // namespace mv
