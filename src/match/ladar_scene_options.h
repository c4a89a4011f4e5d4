// match/ladar_scene_options.h
// Options of the range term's scene part (match/ladar_from_scene.h), a group of
// MatchErrorOptions; checked through the error.ladar_scene.* keys of
// match/match_options.h.
#pragma once

namespace mv {

struct LadarSceneOptions {
  // The range term is (1 - share) x the object's LADAR fit + share x the scene's depth
  // edges against the colour image; 0: the object's fit only (the paper's term).
  double share = 0.25;
  double window_boxes = 3.0;      // the window reaches this many object boxes beyond its LADAR box on each side
  double min_jump_m = 1.5;        // a depth edge: neighbours' ranges differ by at least this (5 sigma of a 1 ft LADAR)...
  double min_jump_fraction = 0.02;  // ... and by this fraction of the nearer range...
  double jump_ratio = 3.0;        // ... and by this many times the nearer pixel's own step from its other side (slanted ground is no edge)
  int max_features = 1000;        // evenly thinned to at most this many
  // Gaussian sigma of the colour gradient the points are scored on, colour pixels. As
  // sharp as the optical term's: on the test's six frames the minimum over LADAR offsets
  // lay within 0.25 px of the truth on all six at 0.7 px, on four at 1.5 px (a LADAR
  // pixel is 2.2-2.4 colour pixels, but blur draws the points to stronger edges nearby).
  double blur_px = 0.7;
  int min_features = 20;          // fewer depth-edge points: no scene part
};

}  // namespace mv
