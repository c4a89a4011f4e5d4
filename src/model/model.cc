#include "model/model.h"

#include <limits>

namespace mv {

// An empty model has no extent; both corners are the origin so size() is zero
// rather than an inverted infinite box.
Eigen::Vector3d Model::bbox_min() const {
  if (vertices.empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector3d m = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  for (const auto& v : vertices) m = m.cwiseMin(v);
  return m;
}

Eigen::Vector3d Model::bbox_max() const {
  if (vertices.empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector3d m = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  for (const auto& v : vertices) m = m.cwiseMax(v);
  return m;
}

std::size_t Model::triangle_count() const {
  std::size_t n = 0;
  for (const auto& f : faces) n += f.triangles.size();
  return n;
}

}  // namespace mv
