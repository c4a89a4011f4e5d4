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

Material typical_material(ThermalRole role) {
  switch (role) {
    case ThermalRole::passive: return {{0.20, 0.22, 0.13}, ThermalRole::passive, 0.90, 0.75, 0.0};
    case ThermalRole::engine: return {{0.18, 0.20, 0.12}, ThermalRole::engine, 0.90, 0.75, 30.0};
    case ThermalRole::exhaust: return {{0.10, 0.09, 0.08}, ThermalRole::exhaust, 0.95, 0.85, 80.0};
    case ThermalRole::running_gear: return {{0.08, 0.08, 0.08}, ThermalRole::running_gear, 0.92, 0.85, 10.0};
    case ThermalRole::glass: return {{0.04, 0.06, 0.12}, ThermalRole::glass, 0.40, 0.30, 0.0};
  }
  return {};
}

std::size_t Model::triangle_count() const {
  std::size_t n = 0;
  for (const auto& f : faces) n += f.triangles.size();
  return n;
}

}  // namespace mv
