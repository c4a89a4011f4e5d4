// sensor/posed_model.h
// A model placed in the world with every vertex available in every sensor frame for
// the current pose (paper §5.2, last paragraph: "the vertex structure contains the
// 3-D model point in each of the various coordinate systems").
//
//   v_in_world  = world_from_model * v_in_model
//   v_in_sensor = rig.sensor_from_world(i) * v_in_world          (eq 3)
// All points in metres; sensor frames +Z forward, +X right, +Y down.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "geometry/rigid3.h"
#include "model/model.h"
#include "sensor/rig.h"

namespace mv {

class PosedModel {
 public:
  // Keeps a reference to `model` (not a copy): the model must outlive this object and
  // its vertices must not change while it is in use (call set_world_from_model or
  // update again if they do). world_from_model is the model's pose in the world frame
  // W; the paper's W is the model frame, hence the identity default. Throws
  // InputError("<posed model>", "world_from_model", ...) if it is not finite.
  explicit PosedModel(const Model& model, const Rigid3& world_from_model = {});

  // Recomputes every vertex in the world and in every sensor frame of `rig` (after any
  // change to the rig's platform, mountings, or the number of sensors).
  void update(const Rig& rig);

  // Moves the model in the world; recomputes vertices_in_world() now and the sensor
  // frames at the next update(). Throws InputError as the constructor.
  void set_world_from_model(const Rigid3& world_from_model);
  const Rigid3& world_from_model() const { return world_from_model_; }

  // Model vertex j in sensor i's frame at index j, as of the last update(). Throws
  // std::out_of_range for a sensor index the last update() did not have.
  const std::vector<Eigen::Vector3d>& vertices_in_sensor(std::size_t sensor) const;
  // Number of sensors the last update() computed (0 before the first).
  std::size_t sensor_count() const { return in_sensor_.size(); }
  const std::vector<Eigen::Vector3d>& vertices_in_world() const { return in_world_; }
  const Model& model() const { return *model_; }

 private:
  void recompute_world();

  const Model* model_;  // not owned; see the constructor
  Rigid3 world_from_model_;
  std::vector<Eigen::Vector3d> in_world_;
  std::vector<std::vector<Eigen::Vector3d>> in_sensor_;
};

}  // namespace mv
