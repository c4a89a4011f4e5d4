#include "match/image_alignment.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "geometry/error.h"

namespace mv {

cv::Mat shift_image(const cv::Mat& image, const Eigen::Vector2d& s) {
  cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, s.x(), 0, 1, s.y());
  cv::Mat out;
  cv::warpAffine(image, out, m, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

std::vector<EdgeFeature> edge_features(const GradientImage& g, double quantile, int max_features, cv::Rect window) {
  window &= cv::Rect(1, 1, std::max(0, g.width - 2), std::max(0, g.height - 2));
  if (window.empty()) return {};
  std::vector<float> mags;
  mags.reserve(static_cast<std::size_t>(window.area()));
  for (int v = window.y; v < window.y + window.height; ++v)
    for (int u = window.x; u < window.x + window.width; ++u) {
      const cv::Vec2f gr = g.g.at<cv::Vec2f>(v, u);
      mags.push_back(std::hypot(gr[0], gr[1]));
    }
  std::vector<float> sorted = mags;
  const std::size_t k = static_cast<std::size_t>(std::clamp(quantile, 0.0, 1.0) * static_cast<double>(sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  const double thresh = std::max(1e-3, static_cast<double>(sorted[k]));
  std::vector<EdgeFeature> fs;
  for (int v = window.y; v < window.y + window.height; ++v)
    for (int u = window.x; u < window.x + window.width; ++u) {
      const double m = mags[static_cast<std::size_t>(v - window.y) * window.width + (u - window.x)];
      if (m < thresh) continue;
      const cv::Vec2f gr = g.g.at<cv::Vec2f>(v, u);
      const Eigen::Vector2d n = Eigen::Vector2d(gr[0], gr[1]) / m;
      const Eigen::Vector2d p(u, v);
      const double mp = sample_gradient(g, p + n).norm(), mm = sample_gradient(g, p - n).norm();
      if (mp > m || mm > m) continue;
      // Sub-pixel position of the maximum across the edge (parabola through the three
      // values): with every feature at an integer pixel, bilinear sampling of the other
      // image would favour integer shifts ("pixel locking").
      const double den = mp - 2 * m + mm;
      const double t = den < 0 ? std::clamp(0.5 * (mm - mp) / den, -0.5, 0.5) : 0.0;
      fs.push_back({p + t * n, n});
    }
  thin_evenly(fs, max_features);
  return fs;
}

namespace {

double score(const std::vector<EdgeFeature>& fs, const GradientImage& g, const Eigen::Vector2d& s) {
  double sum = 0;
  const double inv = 1.0 / g.saturation;
  for (const EdgeFeature& f : fs) sum += std::tanh(std::abs(sample_gradient(g, f.p + s).dot(f.n)) * inv);
  return 1.0 - sum / static_cast<double>(fs.size());
}

}  // namespace

ImageAlignment align_images(const cv::Mat& reference, const cv::Mat& moving, const ImageAlignmentOptions& o) {
  if (reference.empty() || moving.empty()) throw InputError("<align>", "an image is empty");
  if (reference.size() != moving.size())
    throw InputError("<align>", "images differ in size (" + std::to_string(reference.cols) + "x" +
                                    std::to_string(reference.rows) + " and " + std::to_string(moving.cols) + "x" +
                                    std::to_string(moving.rows) + ")");
  OpticalTermOptions fine;
  // The image's own grid: the reference features are located to sub-pixel precision
  // below (parabola fit), and the shift is scored on both images alike.
  fine.gradient_upsample = 1;
  fine.blur_px = o.fine_blur_px;
  fine.saturation_quantile = o.saturation_quantile;
  OpticalTermOptions coarse = fine;
  coarse.blur_px = o.coarse_blur_px;
  const GradientImage ref = make_gradient_image(reference, fine);
  const GradientImage mov_fine = make_gradient_image(moving, fine), mov_coarse = make_gradient_image(moving, coarse);

  const int margin = static_cast<int>(std::ceil(o.max_shift_px)) + 2;
  const std::vector<EdgeFeature> fs = edge_features(ref, o.feature_quantile, o.max_features,
                                                    cv::Rect(margin, margin, ref.width - 2 * margin, ref.height - 2 * margin));
  if (fs.empty()) throw InputError("<align>", "the reference image has no edges");

  ImageAlignment r;
  r.features = static_cast<int>(fs.size());
  r.error_at_zero = score(fs, mov_fine, Eigen::Vector2d::Zero());
  // Grid stage.
  Eigen::Vector2d best = Eigen::Vector2d::Zero();
  double best_e = 2;
  const int n = static_cast<int>(std::floor(o.max_shift_px));
  for (int dv = -n; dv <= n; ++dv)
    for (int du = -n; du <= n; ++du) {
      const double e = score(fs, mov_coarse, Eigen::Vector2d(du, dv));
      ++r.evaluations;
      if (e < best_e) best_e = e, best = Eigen::Vector2d(du, dv);
    }
  // Local search (§4.3) on the fine gradients.
  double e = score(fs, mov_fine, best);
  ++r.evaluations;
  double step = o.initial_step_px;
  while (true) {
    Eigen::Vector2d cand = best;
    double ce = e;
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(step, 0), Eigen::Vector2d(-step, 0), Eigen::Vector2d(0, step),
                                    Eigen::Vector2d(0, -step)}) {
      const double x = score(fs, mov_fine, best + d);
      ++r.evaluations;
      if (x < ce) ce = x, cand = best + d;
    }
    if (ce < e - 1e-9) {
      e = ce, best = cand;
      continue;
    }
    if (step <= o.floor_step_px) break;
    step = std::max(step * 0.5, o.floor_step_px);
  }
  r.shift_px = best;
  r.error = e;
  return r;
}

}  // namespace mv
