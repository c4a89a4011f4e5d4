// match/scene_window.h
// What the scene parts of the match error (match/flir_from_scene.h,
// match/ladar_from_scene.h) share: the image window around the object they take their
// points from, and the score of their edge points in the other camera.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"
#include "match/match_error.h"

namespace mv {

// The bounding box (lo, hi: model frame, metres) as seen by a sensor with pinhole k
// (sensor_from_model: model frame into the sensor's), grown by `boxes` of its own size
// on each side and clipped to the image, pixels; empty if a corner is behind the sensor.
inline cv::Rect object_box_window(const Pinhole& k, const Rigid3& sensor_from_model, const Eigen::Vector3d& lo,
                                  const Eigen::Vector3d& hi, double boxes) {
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d x((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
    const std::optional<Eigen::Vector2d> px = project(k, sensor_from_model * x);
    if (!px) return {};
    u0 = std::min(u0, px->x()), v0 = std::min(v0, px->y()), u1 = std::max(u1, px->x()), v1 = std::max(v1, px->y());
  }
  const double w = u1 - u0, h = v1 - v0;
  const cv::Rect r(cv::Point(static_cast<int>(std::floor(u0 - boxes * w)), static_cast<int>(std::floor(v0 - boxes * h))),
                   cv::Point(static_cast<int>(std::ceil(u1 + boxes * w)) + 1, static_cast<int>(std::ceil(v1 + boxes * h)) + 1));
  return r & cv::Rect(0, 0, k.width, k.height);
}

// 1 - mean_i tanh(|g(c_i) . n_i| / g_sat), c_i = project(k, camera_from_points * P_i):
// edge points (P_i = point.*position, metres, in the points' frame; n_i = point.normal,
// the edge's unit normal in the camera's image) scored polarity-free on the camera's
// gradient g; points behind the camera or within a pixel of the border score 0.
// `standard_error`, if given, receives the score's standard error over the points.
// 1 for no points or no gradient.
template <class Point>
double edge_points_error(const std::vector<Point>& points, Eigen::Vector3d Point::*position, const GradientImage& g, const Pinhole& k,
                         const Rigid3& camera_from_points, double* standard_error) {
  if (standard_error) *standard_error = 0;
  if (points.empty() || g.empty()) return 1.0;
  const Eigen::Matrix3d r = camera_from_points.rotation_matrix();
  const Eigen::Vector3d& t = camera_from_points.translation;
  const double inv = 1.0 / std::max(1e-9, g.saturation);
  double sum = 0, sum2 = 0;
  for (const Point& s : points) {
    const std::optional<Eigen::Vector2d> cp = project(k, r * (s.*position) + t);
    if (!cp) continue;
    const Eigen::Vector2d& c = *cp;
    if (c.x() < 1 || c.y() < 1 || c.x() > k.width - 2 || c.y() > k.height - 2) continue;
    const double v = std::tanh(std::abs(sample_gradient(g, c).dot(s.normal)) * inv);
    sum += v, sum2 += v * v;
  }
  const double n = static_cast<double>(points.size()), mean = sum / n;
  if (standard_error) *standard_error = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
  return 1.0 - mean;
}

}  // namespace mv
