// testing/projected_silhouette.h (tests only)
// A model's silhouette in an image, by hand: pixel centres inside any projected
// triangle (edge functions), unoccluded, so tests of the simulator's masks compare
// against something that shares none of its rendering.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>

#include "geometry/rigid3.h"
#include "model/model.h"

namespace mv::testing_rays {

// `project` maps a world point (metres) to its pixel, or nullopt (behind the sensor);
// a triangle with a vertex it cannot project is left out. Returns width x height
// CV_8UC1, 1 inside, 0 outside.
template <class Project>
cv::Mat projected_silhouette(const Model& m, const Rigid3& world_from_model, int width, int height, Project project) {
  cv::Mat mask(height, width, CV_8UC1, cv::Scalar(0));
  for (const auto& f : m.faces)
    for (const auto& t : f.triangles) {
      Eigen::Vector2d p[3];
      bool ok = true;
      for (int i = 0; i < 3; ++i) {
        const std::optional<Eigen::Vector2d> q = project(Eigen::Vector3d(world_from_model * m.vertices[t[i]]));
        if (!q) ok = false;
        else p[i] = *q;
      }
      if (!ok) continue;
      const double area = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
      if (std::abs(area) < 1e-12) continue;
      const int u0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))));
      const int u1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))));
      const int v0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))));
      const int v1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
      for (int v = v0; v <= v1; ++v)
        for (int u = u0; u <= u1; ++u) {
          const Eigen::Vector2d x(u, v);
          double w[3];
          for (int i = 0; i < 3; ++i) {
            const Eigen::Vector2d a = p[i], b = p[(i + 1) % 3];
            w[i] = ((b - a).x() * (x - a).y() - (b - a).y() * (x - a).x()) / area;
          }
          if (w[0] >= 0 && w[1] >= 0 && w[2] >= 0) mask.at<std::uint8_t>(v, u) = 1;
        }
    }
  return mask;
}

}  // namespace mv::testing_rays
