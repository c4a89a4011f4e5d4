#include "apps/viewer/picking.h"

namespace mv::viewer {

std::optional<double> ray_triangle(const PickRay& ray, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d p = ray.direction.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14 * e1.norm() * e2.norm()) return std::nullopt;  // parallel or degenerate
  const double inv = 1.0 / det;
  const Eigen::Vector3d t = ray.origin - a;
  const double u = t.dot(p) * inv;
  if (u < 0 || u > 1) return std::nullopt;
  const Eigen::Vector3d q = t.cross(e1);
  const double v = ray.direction.dot(q) * inv;
  if (v < 0 || u + v > 1) return std::nullopt;
  const double s = e2.dot(q) * inv;
  if (s < 0) return std::nullopt;
  return s;
}

std::optional<PickHit> pick(const Layer3D& layer, const PickRay& ray) {
  std::optional<PickHit> best;
  auto consider = [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, const char* what) {
    if (const auto s = ray_triangle(ray, a.cast<double>(), b.cast<double>(), c.cast<double>()))
      if (!best || *s < best->distance) best = PickHit{ray.origin + *s * ray.direction, *s, what};
  };
  const auto& tv = layer.triangles.vertices;
  for (std::size_t i = 0; i + 2 < tv.size(); i += 3) consider(tv[i], tv[i + 1], tv[i + 2], "model face");
  for (const TexturedTriangles& t : layer.textured)
    for (std::size_t i = 0; i + 2 < t.vertices.size(); i += 3)
      consider(t.vertices[i], t.vertices[i + 1], t.vertices[i + 2], "textured face");
  for (const Quads& q : layer.quads)
    for (std::size_t i = 0; i + 3 < q.corners.size(); i += 4) {
      consider(q.corners[i], q.corners[i + 1], q.corners[i + 2], "rectangle");
      consider(q.corners[i], q.corners[i + 2], q.corners[i + 3], "rectangle");
    }
  return best;
}

}  // namespace mv::viewer
