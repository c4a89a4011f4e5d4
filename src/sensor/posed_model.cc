#include "sensor/posed_model.h"

#include "geometry/error.h"

namespace mv {

PosedModel::PosedModel(const Model& model, const Rigid3& world_from_model) : model_(&model) {
  set_world_from_model(world_from_model);
}

void PosedModel::set_world_from_model(const Rigid3& world_from_model) {
  if (!world_from_model.is_finite())
    throw InputError("<posed model>", "world_from_model", "transform is not finite");
  world_from_model_ = world_from_model;
  recompute_world();
}

void PosedModel::recompute_world() {
  in_world_.resize(model_->vertices.size());
  for (std::size_t j = 0; j < in_world_.size(); ++j) in_world_[j] = world_from_model_ * model_->vertices[j];
}

void PosedModel::update(const Rig& rig) {
  recompute_world();
  in_sensor_.resize(rig.sensors().size());
  for (std::size_t i = 0; i < in_sensor_.size(); ++i) {
    const Rigid3 sensor_from_world = rig.sensor_from_world(i);
    std::vector<Eigen::Vector3d>& out = in_sensor_[i];
    out.resize(in_world_.size());
    for (std::size_t j = 0; j < out.size(); ++j) out[j] = sensor_from_world * in_world_[j];
  }
}

const std::vector<Eigen::Vector3d>& PosedModel::vertices_in_sensor(std::size_t sensor) const {
  return in_sensor_.at(sensor);
}

}  // namespace mv
