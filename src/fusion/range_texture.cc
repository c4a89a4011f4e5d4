#include "fusion/range_texture.h"

#include <algorithm>
#include <cmath>

#include "geometry/range_projection.h"

namespace mv {
namespace {

RangeColors empty_colors(const RangeImage& range) {
  RangeColors c;
  c.width = range.width;
  c.height = range.height;
  c.rgb.assign(range.range_m.size(), Eigen::Vector3f::Zero());
  c.valid.assign(range.range_m.size(), 0);
  return c;
}

Eigen::Vector3f texel(const cv::Mat& img, int u, int v) {
  if (img.channels() == 3) {
    const cv::Vec3b p = img.at<cv::Vec3b>(v, u);
    return Eigen::Vector3f(p[0], p[1], p[2]) / 255.0f;
  }
  return Eigen::Vector3f::Constant(img.at<std::uint8_t>(v, u) / 255.0f);
}

// Bilinear sample at a pixel position (pixel centres at integers), clamped at the border.
Eigen::Vector3f bilinear(const cv::Mat& img, const Eigen::Vector2d& p) {
  const double x = std::clamp(p.x(), 0.0, img.cols - 1.0), y = std::clamp(p.y(), 0.0, img.rows - 1.0);
  const int u0 = static_cast<int>(std::floor(x)), v0 = static_cast<int>(std::floor(y));
  const int u1 = std::min(u0 + 1, img.cols - 1), v1 = std::min(v0 + 1, img.rows - 1);
  const float a = static_cast<float>(x - u0), b = static_cast<float>(y - v0);
  return (1 - a) * (1 - b) * texel(img, u0, v0) + a * (1 - b) * texel(img, u1, v0) + (1 - a) * b * texel(img, u0, v1) +
         a * b * texel(img, u1, v1);
}

}  // namespace

RangeColors color_range_by_back_projection(const RangeImage& range, const Pinhole& range_sensor,
                                           const Rigid3& optical_from_range, const Pinhole& optical_sensor,
                                           const cv::Mat& optical) {
  RangeColors c = empty_colors(range);
  for (int v = 0; v < range.height; ++v)
    for (int u = 0; u < range.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * range.width + u;
      const float d = range.range_m[i];
      if (!std::isfinite(d)) {
        ++c.no_return;
        continue;
      }
      const Eigen::Vector3d p_in_optical = optical_from_range * back_project_range(range_sensor, u, v, d);
      const auto pixel = project(optical_sensor, p_in_optical);
      if (!pixel) {
        ++c.behind;
        continue;
      }
      if (!optical_sensor.contains(*pixel)) {
        ++c.outside;
        continue;
      }
      c.rgb[i] = bilinear(optical, *pixel);
      c.valid[i] = 1;
    }
  return c;
}

RangeColors color_range_by_pixel_averaging(const RangeImage& range, const Pinhole& range_sensor,
                                           const Rigid3& optical_from_range, const Pinhole& optical_sensor,
                                           const cv::Mat& optical, double depth_m) {
  RangeColors c = empty_colors(range);
  for (int v = 0; v < range.height; ++v)
    for (int u = 0; u < range.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * range.width + u;
      if (!std::isfinite(range.range_m[i])) {
        ++c.no_return;
        continue;
      }
      // The footprint corners at the constant depth (Z = depth_m), not at the measured range.
      double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
      bool behind = false;
      for (const auto& corner : range_pixel_corners(range_sensor, u, v, 1.0)) {
        const auto p = project(optical_sensor, optical_from_range * (corner * (depth_m / corner.z())));
        if (!p) {
          behind = true;
          break;
        }
        umin = std::min(umin, p->x()), umax = std::max(umax, p->x());
        vmin = std::min(vmin, p->y()), vmax = std::max(vmax, p->y());
      }
      if (behind) {
        ++c.behind;
        continue;
      }
      const int u0 = std::max(0, static_cast<int>(std::ceil(umin))), u1 = std::min(optical.cols - 1, static_cast<int>(std::floor(umax)));
      const int v0 = std::max(0, static_cast<int>(std::ceil(vmin))), v1 = std::min(optical.rows - 1, static_cast<int>(std::floor(vmax)));
      if (u0 > u1 || v0 > v1) {
        ++c.outside;
        continue;
      }
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (int y = v0; y <= v1; ++y)
        for (int x = u0; x <= u1; ++x) sum += texel(optical, x, y);
      c.rgb[i] = sum / static_cast<float>((u1 - u0 + 1) * (v1 - v0 + 1));
      c.valid[i] = 1;
    }
  return c;
}

std::vector<float> optical_depth_from_range(const RangeImage& range, const Pinhole& range_sensor,
                                            const Rigid3& optical_from_range, const Pinhole& optical_sensor) {
  std::vector<float> depth(static_cast<std::size_t>(optical_sensor.width) * optical_sensor.height, std::nanf(""));
  for (int v = 0; v < range.height; ++v)
    for (int u = 0; u < range.width; ++u) {
      const float d = range.range_m[static_cast<std::size_t>(v) * range.width + u];
      if (!std::isfinite(d)) continue;
      const double z = (optical_from_range * back_project_range(range_sensor, u, v, d)).z();
      if (!(z > 0)) continue;
      double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
      bool ok = true;
      for (const auto& corner : range_pixel_corners(range_sensor, u, v, d)) {
        const auto p = project(optical_sensor, optical_from_range * corner);
        if (!p) {
          ok = false;
          break;
        }
        umin = std::min(umin, p->x()), umax = std::max(umax, p->x());
        vmin = std::min(vmin, p->y()), vmax = std::max(vmax, p->y());
      }
      if (!ok) continue;
      const int u0 = std::max(0, static_cast<int>(std::ceil(umin))), u1 = std::min(optical_sensor.width - 1, static_cast<int>(std::floor(umax)));
      const int v0 = std::max(0, static_cast<int>(std::ceil(vmin))), v1 = std::min(optical_sensor.height - 1, static_cast<int>(std::floor(vmax)));
      for (int y = v0; y <= v1; ++y)
        for (int x = u0; x <= u1; ++x) {
          float& cell = depth[static_cast<std::size_t>(y) * optical_sensor.width + x];
          if (!(cell <= static_cast<float>(z))) cell = static_cast<float>(z);
        }
    }
  return depth;
}

}  // namespace mv
