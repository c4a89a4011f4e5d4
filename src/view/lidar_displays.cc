#include "view/lidar_displays.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "view/displays.h"

namespace mv {

LidarWindow lidar_window(bool given, double given_min_m, double given_max_m, const std::vector<Eigen::Vector3f>& points) {
  if (given) return {given_min_m, given_max_m};
  if (points.empty()) return {0, 1};
  std::vector<float> r(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) r[i] = points[i].norm();
  const auto at = [&](double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(r.size() - 1));
    std::nth_element(r.begin(), r.begin() + k, r.end());
    return static_cast<double>(r[static_cast<std::size_t>(k)]);
  };
  const double lo = at(0.02), hi = at(0.98);
  return {lo, hi > lo ? hi : lo + 1};
}

namespace {

cv::Mat as_rgb8(const cv::Mat& image) {
  cv::Mat out;
  if (image.depth() == CV_16U) {
    image.convertTo(out, CV_8U, 1.0 / 257);
  } else {
    out = image.clone();
  }
  if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2RGB);
  return out;
}

}  // namespace

std::vector<Rgba> camera_colors(const std::vector<Eigen::Vector3f>& points, const Pinhole& camera,
                                const Rigid3& camera_from_lidar, const cv::Mat& image) {
  const cv::Mat rgb = as_rgb8(image);
  std::vector<Rgba> out(points.size(), Rgba{0, 0, 0, 0});
  const Eigen::Matrix3d r = camera_from_lidar.rotation_matrix();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto pixel = project(camera, r * points[i].cast<double>() + camera_from_lidar.translation);
    if (!pixel || !camera.contains(*pixel)) continue;
    const int u = static_cast<int>(std::lround(pixel->x())), v = static_cast<int>(std::lround(pixel->y()));
    if (u < 0 || v < 0 || u >= rgb.cols || v >= rgb.rows) continue;  // an image smaller than its intrinsics
    const cv::Vec3b c = rgb.at<cv::Vec3b>(v, u);
    out[i] = {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f, 1};
  }
  return out;
}

std::vector<Rgba> range_colors(const std::vector<Eigen::Vector3f>& points, const Palette& palette, double min_m, double max_m) {
  const double span = max_m > min_m ? max_m - min_m : 1.0;
  std::vector<Rgba> out;
  out.reserve(points.size());
  for (const Eigen::Vector3f& p : points) out.push_back(palette.at((p.norm() - min_m) / span));
  return out;
}

cv::Mat points_over_image(const cv::Mat& image, const std::vector<Eigen::Vector3f>& points, const Pinhole& camera,
                          const Rigid3& camera_from_lidar, const Palette& palette, double min_m, double max_m,
                          int dot_radius) {
  cv::Mat out = as_rgb8(image);
  struct Dot {
    float range;
    int u, v;
  };
  std::vector<Dot> dots;
  dots.reserve(points.size() / 4);
  const Eigen::Matrix3d r = camera_from_lidar.rotation_matrix();
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3d q = p.cast<double>();
    const auto pixel = project(camera, r * q + camera_from_lidar.translation);
    if (!pixel || !camera.contains(*pixel)) continue;
    dots.push_back({static_cast<float>(q.norm()), static_cast<int>(std::lround(pixel->x())),
                    static_cast<int>(std::lround(pixel->y()))});
  }
  std::sort(dots.begin(), dots.end(), [](const Dot& a, const Dot& b) { return a.range > b.range; });  // far first
  const double span = max_m > min_m ? max_m - min_m : 1.0;
  for (const Dot& d : dots) {
    const cv::Vec3b c = to_rgb8(palette.at((d.range - min_m) / span));
    for (int dv = -dot_radius; dv <= dot_radius; ++dv)
      for (int du = -dot_radius; du <= dot_radius; ++du) {
        const int u = d.u + du, v = d.v + dv;
        if (u >= 0 && v >= 0 && u < out.cols && v < out.rows) out.at<cv::Vec3b>(v, u) = c;
      }
  }
  return out;
}

cv::Mat spherical_picture(const SphericalRangeImage& image, const Palette& palette, double min_m, double max_m) {
  const SpinningLidar& l = image.lidar;
  const int rows = l.rows(), cols = l.cols();
  // Each beam drawn as tall as the beams are apart in azimuth steps, so the picture
  // keeps the sweep's angular proportions.
  const double spacing =
      rows > 1 ? (l.beam_elevation_rad.front() - l.beam_elevation_rad.back()) / (rows - 1) : l.azimuth_step_rad;
  const int tall = std::clamp(static_cast<int>(std::lround(spacing / l.azimuth_step_rad)), 1, 8);
  cv::Mat out(rows * tall, cols, CV_8UC3, cv::Scalar(0, 0, 0));
  const double span = max_m > min_m ? max_m - min_m : 1.0;
  for (int row = 0; row < rows; ++row)
    for (int col = 0; col < cols; ++col) {
      const float r = image.range_at(row, col);
      if (!(r > 0)) continue;
      const cv::Vec3b c = to_rgb8(palette.at((r - min_m) / span));
      for (int k = 0; k < tall; ++k) out.at<cv::Vec3b>(row * tall + k, col) = c;
    }
  return out;
}

ThermalWindow thermal_window(const cv::Mat& thermal, std::optional<double> min_counts, std::optional<double> max_counts) {
  cv::Mat one;
  if (thermal.channels() == 1) one = thermal;
  else cv::cvtColor(thermal, one, cv::COLOR_RGB2GRAY);
  std::vector<double> v;
  if (!min_counts || !max_counts) {
    v.reserve(one.total());
    for (int r = 0; r < one.rows; ++r)
      for (int c = 0; c < one.cols; ++c) v.push_back(one.depth() == CV_16U ? one.at<std::uint16_t>(r, c) : one.at<std::uint8_t>(r, c));
  }
  const auto at = [&](double q) {
    if (v.empty()) return 0.0;
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
  };
  ThermalWindow w{min_counts ? *min_counts : at(0.01), max_counts ? *max_counts : at(0.99)};
  if (!(w.max_counts > w.min_counts)) w.max_counts = w.min_counts + 1;
  return w;
}

cv::Mat thermal_picture(const cv::Mat& thermal, const Palette& palette, const ThermalWindow& w) {
  cv::Mat one;
  if (thermal.channels() == 1) one = thermal;
  else cv::cvtColor(thermal, one, cv::COLOR_RGB2GRAY);
  cv::Mat out(one.rows, one.cols, CV_8UC3);
  const double span = w.max_counts - w.min_counts;
  for (int r = 0; r < one.rows; ++r)
    for (int c = 0; c < one.cols; ++c) {
      const double counts = one.depth() == CV_16U ? one.at<std::uint16_t>(r, c) : one.at<std::uint8_t>(r, c);
      out.at<cv::Vec3b>(r, c) = to_rgb8(palette.at((counts - w.min_counts) / span));
    }
  return out;
}

}  // namespace mv
