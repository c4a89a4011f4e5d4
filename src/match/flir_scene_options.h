// match/flir_scene_options.h
// Options of the FLIR term's scene part (match/flir_from_scene.h), a group of
// MatchErrorOptions; checked through the error.flir_scene.* keys of
// match/match_options.h.
#pragma once

namespace mv {

struct FlirSceneOptions {
  // The FLIR term is (1 - share) x the object's edges' error + share x the scene's;
  // 0: the object's edges only (the paper's term).
  double share = 0.85;
  double window_boxes = 3.0;       // the window reaches this many object boxes beyond its colour box on each side
  double feature_quantile = 0.9;   // colour edge points: |g| at or above this quantile over the window
  int max_features = 1000;         // evenly thinned to at most this many
  double max_depth_spread = 0.05;  // a point's LADAR depths may differ by at most this fraction over its splat
  double blur_px = 1.0;            // Gaussian sigma of the colour gradient the points are found on, pixels
  int min_features = 50;           // fewer points with a depth: no scene part
};

}  // namespace mv
