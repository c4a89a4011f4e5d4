// match/scene_window.h
// The image window around an object that the scene parts of the match error
// (match/flir_from_scene.h, match/ladar_from_scene.h) take their points from.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <optional>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"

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

}  // namespace mv
