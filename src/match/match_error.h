// match/match_error.h
// The match error of one hypothesis (paper §4.3, §8): how well the model's predicted
// features explain the colour image, the FLIR image and the LADAR range image at once.
// Each term lies in [0, 1] (0 = perfect, 1 = nothing explained), is reported on its
// own and enters a weighted mean:
//
//   total = (w_range E_range + w_color E_color + w_flir E_flir) / (sum of the weights of
//           the terms that have data and a positive weight)
//
// Range term E_range (LADAR pixels; metres). The model is sampled with the LADAR's
// own footprint (n x n rays per pixel, the nearest hit kept — a first-pulse sensor,
// like the simulator's) so that predicted and measured silhouettes have the same
// extent. For every pixel with a model range m and data range d, r = d - m:
//   fit / sees through:  cost = r^2 / (r^2 + tau^2)  (-> 1 when the data lies far
//                         behind the model: the omission penalty, smoothly reached)
//   no return at all:    cost = 1                    (omission: the data sees through)
//   data in front:       cost = min(r^2/(r^2+tau^2), occluded_cost)  (something occludes
//                         the model: no reward, but no more than a mediocre fit)
// plus, within the model's pixel box grown by `window_px`, every pixel where the model
// predicts nothing but the data returns at the model's range (within tau of its
// nearest..farthest sample): cost = unexplained_cost (the data shows vehicle the model
// does not cover). E_range = sum of costs / number of pixels counted (1 when none).
// This makes the term two-sided at the silhouette, so it pins the LADAR's XY offset.
//
// Optical terms E_color, E_flir (pixels). The image's gradient g (grey levels per
// pixel, after a Gaussian blur of sigma blur_px) is computed once per frame. Along
// every visible predicted edge a sample is taken every `sample_spacing_px`; each
// scores s = tanh(|g . n| / g_sat), n the edge's image normal, so only the gradient
// component ACROSS the edge counts (a model edge is pulled to an image edge of the same
// direction, never to one crossing it) and tanh saturates so that strong clutter cannot
// dominate. g_sat = the `saturation_quantile` of |g| over the image (per image, so the
// colour and FLIR terms are on the same scale whatever the images' contrast).
// E = 1 - mean(s) over all samples: normalised by the number of samples, so hiding
// edges earns nothing. Polarity: |g . n| rather than a signed g . n, because an edge's
// contrast sign is not known a priori and changes ALONG one silhouette edge (a vehicle
// darker than the sky above it may be lighter than the shaded ground below it; in the
// FLIR a sun-lit cold side can be darker than warm soil in the evening), so a signed
// score would reward the wrong edges as often as the right ones. The FLIR's fine score
// is half unsigned, half signed for a hot object (OpticalTermOptions::flir_signed_share):
// a running vehicle is mostly warmer than its surroundings, and there a clutter edge of
// the wrong polarity earns only half.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "match/flir_scene_options.h"
#include "match/ladar_scene_options.h"
#include "match/hypothesis.h"
#include "match/visibility_cache.h"
#include "predict/features.h"
#include "sensor/range_image.h"

namespace mv {

struct MatchWeights {
  // Each term is in [0, 1] with 0 at a perfect explanation. The weights balance the
  // sensors on the parameters they share — the object's heading, depth, pitch and
  // roll (lateral position in each image is free through the sensor offsets, so each
  // optical term keeps its own image to itself). Near the truth on the benchmark's
  // frames (bench_match --accuracy --sensitivity), a 2 deg heading change raises the
  // range term by 0.019 on average but the colour term by only 0.004 and the FLIR
  // term not at all (-0.002: clutter and shadow edges), while the terms' noise floors
  // are alike; at weight 1 each, the optical terms' biases decided the heading (77% of
  // 60 frames matched), at range weight 4 the range term does (90%; 3: 87%, 5: 87%).
  // 0 locks a sensor out of the match.
  double range = 4, color = 1, flir = 1;
};

struct RangeTermOptions {
  double tau_m = 1.0;            // scale of the robust residual, metres (about 3 sigma of a 1 ft LADAR)
  double occluded_cost = 0.5;    // cap of the cost where the data is in front of the model
  // Beyond the cap, the cost of data in front rises by occluded_slope per tau the model
  // lies behind the data, up to occluded_max: without it a model pushed metres behind
  // the terrain scores a flat 0.5 everywhere (no unexplained returns, no omissions), a
  // plateau the search cannot leave (the traps metres off in depth on the benchmark).
  double occluded_slope = 0.05;
  double occluded_max = 0.75;
  double unexplained_cost = 1.0; // a return at model range that no model sample explains
  int window_px = 3;             // how far around the model's pixels unexplained returns count
  int footprint_samples = 3;     // n: n x n rays per LADAR pixel (1 = pixel centres only)
  // Footprint rays of the object's pixels also hit the ground plane it rests on (the
  // model frame's y = bbox_min.y, near the object), the nearest hit kept: at the
  // object's lower edge the first return is the ground in front of it.
  bool ground_plane = true;
  // A return in front of the model (by more than tau_m) is the ground the object stands
  // on, not an occluder, where one of the pixel's footprint rays at the data's range
  // lies within ground_band_m of that plane (in height) and the model's own hit there
  // is within ground_band_object_m of its lowest point: it then costs ground_band_cost.
  // Why: far off, a LADAR row grazes the ground at under 1 degree, so terrain 10 cm
  // above the plane meets the bottom row's rays metres in front of the object; at the
  // truth that row read "data in front" (0.5 each) and the search moved the object to
  // shed it. 0 = off (needs ground_plane). Off by default: on the benchmark it
  // gained nothing (docs/matching.md, session 14); 0.25 m is the value measured there.
  double ground_band_m = 0.0;
  double ground_band_object_m = 1.0;
  double ground_band_cost = 0.0;
};

struct OpticalTermOptions {
  double blur_px = 0.7;               // Gaussian sigma before the gradient, pixels (sharp: less bias from clipped, saturated edges)
  // Near the object the gradient is also computed on the image upsampled by this
  // factor (bicubic), and sampled (bilinearly) there. At 1, the bilinearly interpolated
  // |g . n| across an edge is piecewise linear with its peaks on pixel centres, so an
  // axis-aligned edge (a boxy vehicle seen side-on) is located only to the nearest
  // pixel row or column: errors uniform in +-0.5 px. Upsampling by k shrinks that to
  // +-0.5/k px (test: Gradient.UpsampledGradientLocatesAnAxisAlignedEdgeBetweenPixelCentres).
  // Sampling the x1 gradient bicubically instead was worse on the benchmark (106 vs 113
  // of 120 frames matched).
  int gradient_upsample = 4;
  // The upsampled window (MatchError): the model's bounding sphere at the start pose
  // grown by this much motion across (metres; the search box's 3 m) and 12 px.
  double fine_window_margin_m = 3.0;
  double flir_blur_px = -1;           // the FLIR image's sigma; < 0 = blur_px
  double sample_spacing_px = 2.0;     // along each edge, pixels
  double saturation_quantile = 0.95;  // of |g| over the image: the tanh scale g_sat
  double match_search_px = 4.0;       // (trace only) how far along the normal to look for the matched image edge
  // Which predicted edges each optical sensor scores. Internal edges are predicted from
  // a shading difference under a light (features.h), which is what a colour camera
  // sees; a thermal image's contrast follows the parts' temperatures, not the facets'
  // orientation, so by default the FLIR scores silhouettes only.
  // Score max(0, |g.n| - k |g.t|) instead of |g.n| (t the edge's direction): textured
  // clutter (foliage, rocks) has gradients of every direction and so earns little,
  // while a real edge of the right direction has g.t ~ 0 and keeps its full score.
  double tangential_weight = 1.0;
  bool color_internal_edges = true;
  bool flir_internal_edges = false;
  // Weight of an internal edge's sample against a silhouette's in the mean score.
  double internal_edge_weight = 1.0;
  // Visibility decided once per view cell of this many pixels (match/visibility_cache.h:
  // a boundary within 0.71 of this of its exact place) and re-projected at every pose;
  // 0 = predicted anew at every pose (as it always is for a predictor with occluders,
  // whose visibility depends on the pose in the world). It takes the visibility rays,
  // two thirds of an evaluation's on the meshes users bring, out of most evaluations.
  double visibility_cell_px = 0.25;
  // FLIR contrast polarity at the silhouette: +1 = the object is hotter (brighter)
  // than its surroundings, so across a silhouette edge the grey level rises INTO the
  // object and only -g.n_out (n_out the outward normal) earns; 0 = unsigned |g.n| as
  // for colour. A running vehicle's hull is warmer than soil and vegetation and the
  // simulated FLIR's auto gain saturates it into a bright blob, so the signed score
  // removes the false basins where the silhouette sits on the far side of a bright band
  // or on a dark-to-bright edge of clutter (half of all edges). Default 0 here: the
  // match's coarse stages use +1 (MatchOptions::coarse_flir_polarity), the fine pass
  // unsigned, since where the hull is cooler than sun-heated ground (noon) the signed
  // score drops the lower silhouette and biases the offset by ~0.1 px.
  double flir_polarity = 0.0;
  // With a polarity, the weight of a reversed-polarity gradient (0 = none earns).
  double flir_reverse_weight = 0.0;
  // With polarity 0: the share of each FLIR silhouette sample's score taken from the
  // hot-object (+1) score, the rest unsigned: s = (1 - w) tanh(|g.n|..) + w tanh(-g.n_out..).
  // A reversed edge then earns half. With the pose at the truth on 120 benchmark frames
  // (bench_match --flir-dump), the fine FLIR term's minimum over the +-8 px offset box
  // lay more than 1 px from the true offset in 7 unsigned (w 0), 4 signed (w 1) and 2
  // at w 0.5: unsigned scoring takes clutter's dark-to-bright edges, signed scoring loses
  // the lower silhouette where sun-heated ground is warmer than the hull.
  double flir_signed_share = 0.5;
};

struct MatchErrorOptions {
  MatchWeights weights;
  RangeTermOptions range;
  OpticalTermOptions optical;
  EdgePredictionOptions edges;
  FlirSceneOptions flir_scene;  // the FLIR term's scene part (match/flir_from_scene.h)
  LadarSceneOptions ladar_scene;  // the range term's scene part (match/ladar_from_scene.h)
};

// One frame of sensor data. Empty images / no range image = that sensor has no data.
struct MatchData {
  cv::Mat color;    // CV_8UC3 RGB (or CV_8UC1), the colour sensor's size
  cv::Mat thermal;  // CV_8UC1 or CV_16UC1, the thermal sensor's size
  std::optional<RangeImage> range;  // metres, NaN = no return, the range sensor's size
};

// A precomputed gradient image (paper §6.1.1's edge features' data side).
struct GradientImage {
  cv::Mat g;               // CV_32FC2: (d/du, d/dv) of the blurred grey image, grey levels per pixel
  // The same gradient on a grid `scale` times finer over `window` (image pixels
  // [x, x + width) x [y, y + height)), empty when not made: image pixel (u, v) is
  // g_fine's ((u - x + 0.5) scale - 0.5, (v - y + 0.5) scale - 0.5).
  cv::Mat g_fine;
  int scale = 1;
  cv::Rect window;
  double saturation = 1;   // g_sat, grey levels per pixel (from g)
  int width = 0, height = 0;  // the image's size, pixels
  bool empty() const { return g.empty(); }
};
// The image as CV_32FC1 grey levels 0..255: RGB(A) -> luma, 16-bit scaled by 255/65535.
cv::Mat grey_levels(const cv::Mat& image);
// Grey (grey_levels), Gaussian blur (sigma blur_px), Sobel / 8; and with
// options.gradient_upsample > 1 the same on the image upsampled bicubically over
// `window` (image pixels; an empty window = the whole image).
GradientImage make_gradient_image(const cv::Mat& image, const OpticalTermOptions& options, cv::Rect window = {});
// Bilinear gradient at (u, v) (pixel centres at integers), from g_fine inside its window
// and g elsewhere; zero outside [0, w-1] x [0, h-1].
Eigen::Vector2d sample_gradient(const GradientImage& image, const Eigen::Vector2d& pixel);

inline constexpr double kNoTerm = std::numeric_limits<double>::quiet_NaN();

struct ErrorTerms {
  double range = kNoTerm;  // E_range in [0, 1]; NaN when the term is not used (no data or weight 0)
  double color = kNoTerm;  // E_color
  double flir = kNoTerm;   // E_flir
  double total = 1;        // the weighted mean of the used terms
  int range_pixels = 0;    // LADAR pixels with a model range
  int range_unexplained = 0;  // data pixels at model range the model does not cover
  int color_samples = 0, flir_samples = 0;  // edge samples inside each image
  int color_edges = 0, flir_edges = 0;      // visible predicted edges
};

// What matched what, for the trace and the display (§6.2's yellow/cyan pairs).
struct MatchedEdge {
  int edge = 0;                  // Model::edges index of the model matched (the reduced one, model/reduce.h)
  EdgeKind kind = EdgeKind::silhouette;
  Eigen::Vector2d model_a, model_b;  // predicted segment, pixels
  Eigen::Vector2d data_a, data_b;    // the image edge it matched: the model segment moved along its
                                     // normal by the median offset of the strongest |g.n| within
                                     // +-match_search_px of each sample, pixels
  double score = 0;                  // mean tanh(|g.n| / g_sat) over its samples, [0, 1]
};
enum class RangeMatchKind { fit, omission, occluded, unexplained, ground };
const char* to_string(RangeMatchKind k);
struct MatchedRangePixel {
  int u = 0, v = 0;
  double model_range_m = kNoTerm;  // NaN for an unexplained pixel
  double data_range_m = kNoTerm;   // NaN for no return
  RangeMatchKind kind = RangeMatchKind::fit;
  double cost = 0;
};
struct MatchDetails {
  std::vector<MatchedEdge> color, flir;
  std::vector<MatchedRangePixel> range;
};

// Scores hypotheses of one model against one frame. The predictor is referenced, not
// owned: it must outlive this object. evaluate() is const and thread-safe.
struct FlirScenePoint;   // match/flir_from_scene.h
struct LadarScenePoint;  // match/ladar_from_scene.h

class MatchError {
 public:
  // Throws InputError("<match>", ...) when a data image's size differs from its sensor's.
  // The upsampled gradient window of each optical image: where the object can be in a
  // search from `start` (OpticalTermOptions::fine_window_margin_m).
  // gradients_from: another MatchError of the same data and start whose gradient images are taken
  // over where they were made with the same blur, upsampling and saturation quantile
  // (an upsampled colour gradient costs tens of milliseconds to make).
  MatchError(const FeaturePredictor& predictor, Hypothesis start, const MatchData& data,
             MatchErrorOptions options = {}, const MatchError* gradients_from = nullptr);

  // The error at parameters p around the start hypothesis (match/hypothesis.h).
  ErrorTerms evaluate(const MatchParams& p, MatchDetails* details = nullptr) const;
  // The error of a whole rig (same sensors as the hypothesis).
  ErrorTerms evaluate_rig(const Rig& rig, MatchDetails* details = nullptr) const;

  const Hypothesis& hypothesis() const { return start_; }
  const MatchErrorOptions& options() const { return options_; }
  bool uses_range() const { return use_range_; }
  bool uses_color() const { return use_color_; }
  bool uses_flir() const { return use_flir_; }
  const FeaturePredictor& predictor() const { return *predictor_; }
  const GradientImage& color_gradient() const { return color_grad_; }
  const GradientImage& flir_gradient() const { return flir_grad_; }
  const std::optional<RangeImage>& range_data() const { return range_; }
  // The optical terms' visibility by view cell; nullptr when predicted at every pose.
  const VisibilityCache* visibility_cache() const { return visibility_.get(); }

  // The individual terms (for tests and the benchmark), at a full rig.
  double range_term(const Rig& rig, ErrorTerms& counts, std::vector<MatchedRangePixel>* details) const;
  // polarity: 0 = |g.n|; +1 (-1) = only -g.n_out (+g.n_out) earns, the object brighter (darker).
  // signed_share (polarity 0 only): that share of each silhouette sample's score is the +1 score.
  double optical_term(const GradientImage& image, std::size_t sensor, const Rig& rig, bool internal_edges,
                      int& samples, int& edges, std::vector<MatchedEdge>* details, double polarity = 0,
                      double signed_share = 0) const;

 private:
  const FeaturePredictor* predictor_;  // not owned
  Hypothesis start_;
  MatchErrorOptions options_;
  GradientImage color_grad_, flir_grad_;
  std::optional<RangeImage> range_;
  bool use_range_ = false, use_color_ = false, use_flir_ = false;
  // The FLIR term's scene part (options.flir_scene.share > 0), made at the start.
  std::shared_ptr<const std::vector<FlirScenePoint>> flir_scene_;
  // E_scene depends on the rig's FLIR-from-colour transform only, which most of a local
  // search's neighbours share (every pose step): the last few values, by transform.
  struct SceneErrorCache;
  std::shared_ptr<SceneErrorCache> scene_cache_;
  double scene_error(const Rig& rig) const;
  // The range term's scene part (options.ladar_scene.share > 0): its points, the colour
  // gradient they are scored on, and its values by the rig's colour-from-LADAR transform.
  std::shared_ptr<const std::vector<LadarScenePoint>> ladar_scene_;
  std::shared_ptr<const GradientImage> ladar_scene_grad_;
  std::shared_ptr<SceneErrorCache> ladar_scene_cache_;
  double ladar_scene_error_at(const Rig& rig) const;
  // Prediction workspaces, kept across evaluations (for the range term they hold the
  // footprint rays of the whole LADAR image, which depend on the sensor alone); lent per
  // call, since evaluations run on many threads at once. A match error made with
  // gradients_from shares that one's pool (the same sensor), so a frame's family of
  // match errors holds one set.
  struct WorkspacePool;
  std::shared_ptr<WorkspacePool> workspaces_;
  // The optical terms' visible runs by view cell (OpticalTermOptions::
  // visibility_cell_px > 0), shared with gradients_from when it would hold the same.
  std::shared_ptr<const VisibilityCache> visibility_;
  // The colour or FLIR sensor's visible edges at `rig`, into `out`.
  void predicted_edges(std::size_t sensor, const Rig& rig, PredictionWorkspace& workspace, PredictedEdges& out) const;
};

}  // namespace mv
