// match/image_alignment.h
// The 2-DOF optical search between two images of one scene (e.g. a visible and a
// thermal image, paper §5.4: for distant objects a sensor-to-sensor misalignment is an
// image-plane translation). Features of the reference image — edge points where its
// gradient is strong and locally maximal across the edge, each with the unit normal of
// that edge — are scored in the moving image exactly as the match error's optical term
// scores predicted model edges (match/match_error.h): s = tanh(|g . n| / g_sat),
// error = 1 - mean s, so edges of either contrast polarity match (visible and thermal
// contrasts often have opposite signs). The search: a 1-pixel grid over
// +-max_shift_px on strongly blurred gradients (a wide capture range), then the local
// search of §4.3 (+- step in u and v, best improvement, halve to the floor) on the
// fine gradients.
//
// Convention: moving(p + shift) shows what reference(p) shows; pixels, u right, v down.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "match/match_error.h"

namespace mv {

struct ImageAlignmentOptions {
  double max_shift_px = 12;        // the grid covers [-max, max]^2
  double coarse_blur_px = 3.0;     // Gaussian sigma for the grid stage
  double fine_blur_px = 1.0;       // and for the local search
  double feature_quantile = 0.9;   // reference points: |g| above this quantile, and a local maximum across the edge
  int max_features = 4000;         // evenly thinned to at most this many
  double initial_step_px = 1.0;    // local search
  double floor_step_px = 0.05;
  double saturation_quantile = 0.95;
};

struct ImageAlignment {
  Eigen::Vector2d shift_px = Eigen::Vector2d::Zero();
  double error = 1;        // 1 - mean score at the shift, [0, 1]
  double error_at_zero = 1;
  int features = 0;
  int evaluations = 0;
};

// An edge point of an image: sub-pixel position p (pixels, u right, v down) of a local
// maximum of |g| across the edge, and n, the unit gradient direction there.
struct EdgeFeature {
  Eigen::Vector2d p, n;
};

// `v` evenly thinned to at most max_count elements (0: all kept), in order: element
// floor(i * size / max_count) for i < max_count. Keeps the spatial spread of features
// listed in image order, and is deterministic.
template <class T>
void thin_evenly(std::vector<T>& v, int max_count) {
  if (max_count <= 0 || static_cast<int>(v.size()) <= max_count) return;
  std::vector<T> thin;
  thin.reserve(static_cast<std::size_t>(max_count));
  const double stride = static_cast<double>(v.size()) / max_count;
  for (int i = 0; i < max_count; ++i) thin.push_back(v[static_cast<std::size_t>(i * stride)]);
  v = std::move(thin);
}

// The reference features of align_images, from the pixels of `window` (clipped to the
// image less a 1-pixel border): |g| at or above its `quantile` over the window, a
// maximum along n, located across the edge by a parabola; evenly thinned to at most
// max_features (0: all), in row-major order.
std::vector<EdgeFeature> edge_features(const GradientImage& g, double quantile, int max_features, cv::Rect window);

// Both images single-channel (8 or 16 bit) or RGB, same size. Throws InputError
// ("<align>", ...) for empty images, different sizes, or a reference without edges.
ImageAlignment align_images(const cv::Mat& reference, const cv::Mat& moving, const ImageAlignmentOptions& options);

// The image's content moved by `shift_px` (bilinear, borders replicated): out(p + s) = in(p).
cv::Mat shift_image(const cv::Mat& image, const Eigen::Vector2d& shift_px);

}  // namespace mv
