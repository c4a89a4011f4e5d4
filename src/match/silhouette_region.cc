#include "match/silhouette_region.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace mv {

SilhouetteRegions silhouette_regions(const FeaturePredictor& predictor, const Pinhole& k, const Rigid3& sensor_from_world,
                                     const Rigid3& world_from_model, double band_px, int supersample) {
  const int n = std::max(1, supersample);
  const Pinhole fine = finer_pinhole(k, n);
  const SampledSurface s = predictor.sample_surface(fine, sensor_from_world, world_from_model);
  SilhouetteRegions out;
  if (s.samples.empty()) return out;
  int u0 = fine.width, u1 = -1, v0 = fine.height, v1 = -1;
  for (const SurfaceSample& p : s.samples)
    u0 = std::min(u0, p.u), u1 = std::max(u1, p.u), v0 = std::min(v0, p.v), v1 = std::max(v1, p.v);
  // A window around the hits, grown by the band (the band may reach past the image:
  // region_contrast clamps its samples).
  const int r = std::max(1, static_cast<int>(std::lround(band_px * n)));
  const int wu = u1 - u0 + 1 + 2 * r, wv = v1 - v0 + 1 + 2 * r;
  cv::Mat mask(wv, wu, CV_8UC1, cv::Scalar(0));
  for (const SurfaceSample& p : s.samples) mask.at<std::uint8_t>(p.v - v0 + r, p.u - u0 + r) = 255;
  cv::Mat grown;
  cv::dilate(mask, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
  for (int y = 0; y < wv; ++y)
    for (int x = 0; x < wu; ++x) {
      const bool in = mask.at<std::uint8_t>(y, x) != 0;
      if (!in && grown.at<std::uint8_t>(y, x) == 0) continue;
      const Eigen::Vector2f p((x + u0 - r + 0.5f) / n - 0.5f, (y + v0 - r + 0.5f) / n - 0.5f);
      (in ? out.inside : out.band).push_back(p);
    }
  return out;
}

double region_contrast(const cv::Mat& grey, const SilhouetteRegions& regions, const Eigen::Vector2d& shift) {
  if (regions.empty() || grey.cols < 2 || grey.rows < 2) return 0;
  const float maxu = static_cast<float>(grey.cols - 1), maxv = static_cast<float>(grey.rows - 1);
  const Eigen::Vector2f sh = shift.cast<float>();
  auto mean = [&](const std::vector<Eigen::Vector2f>& pts) {
    double sum = 0;
    for (const Eigen::Vector2f& q : pts) {
      const float u = std::clamp(q.x() + sh.x(), 0.0f, maxu), v = std::clamp(q.y() + sh.y(), 0.0f, maxv);
      const int a = std::min(static_cast<int>(u), grey.cols - 2), b = std::min(static_cast<int>(v), grey.rows - 2);
      const float fu = u - a, fv = v - b;
      const float* r0 = grey.ptr<float>(b);
      const float* r1 = grey.ptr<float>(b + 1);
      sum += (1 - fv) * ((1 - fu) * r0[a] + fu * r0[a + 1]) + fv * ((1 - fu) * r1[a] + fu * r1[a + 1]);
    }
    return sum / static_cast<double>(pts.size());
  };
  return mean(regions.inside) - mean(regions.band);
}

}  // namespace mv
