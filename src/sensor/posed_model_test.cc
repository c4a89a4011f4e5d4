#include "sensor/posed_model.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "geometry/error.h"

namespace mv {
namespace {

// A 4 m x 2 m x 3 m box (vertices only: PosedModel needs nothing else).
Model box() {
  Model m;
  m.name = "box";
  for (double x : {-2.0, 2.0})
    for (double y : {-1.0, 1.0})
      for (double z : {-1.5, 1.5}) m.vertices.emplace_back(x, y, z);
  return m;
}

TEST(PosedModel, VerticesMatchDirectComposition) {
  const Model model = box();
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n;
  for (int trial = 0; trial < 200; ++trial) {
    Rig rig = fort_carson_rig();
    rig.set_platform_from_world(Rigid3(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized(),
                                       Eigen::Vector3d(n(rng), n(rng), 100 + 10 * n(rng))));
    const Rigid3 world_from_model(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized(),
                                  Eigen::Vector3d(n(rng), n(rng), n(rng)));
    PosedModel posed(model, world_from_model);
    posed.update(rig);
    ASSERT_EQ(posed.sensor_count(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      const Eigen::Matrix4d m = rig.sensor_from_world(i).matrix() * world_from_model.matrix();
      const auto& got = posed.vertices_in_sensor(i);
      ASSERT_EQ(got.size(), model.vertices.size());
      for (std::size_t j = 0; j < got.size(); ++j) {
        const Eigen::Vector3d expected = (m * model.vertices[j].homogeneous()).head<3>();
        ASSERT_LT((got[j] - expected).norm(), 1e-9);
      }
    }
    for (std::size_t j = 0; j < model.vertices.size(); ++j)
      ASSERT_LT((posed.vertices_in_world()[j] - world_from_model * model.vertices[j]).norm(), 1e-12);
  }
}

TEST(PosedModel, UpdateFollowsTheRigAndTheCoupledNetwork) {
  const Model model = box();
  Rig rig = fort_carson_rig();
  rig.set_platform_from_world(standoff_platform_from_world(100.0, 0.0));
  PosedModel posed(model);
  EXPECT_EQ(posed.sensor_count(), 0u);
  EXPECT_THROW(posed.vertices_in_sensor(0), std::out_of_range);
  posed.update(rig);
  // Nose-right level view at 100 m: vertex (2, 1, 1.5) is at (2, -1, 98.5) for the
  // color camera and 0.25 m further left, (1.75, -1, 98.5), for the FLIR (0.25 m right).
  EXPECT_LT((posed.vertices_in_sensor(0)[7] - Eigen::Vector3d(2, -1, 98.5)).norm(), 1e-12);
  EXPECT_LT((posed.vertices_in_sensor(1)[7] - Eigen::Vector3d(1.75, -1, 98.5)).norm(), 1e-12);

  // Moving the model 10 m closer through the LADAR's transform moves it for every sensor.
  Rigid3 ladar = rig.sensor_from_world(2);
  ladar.translation.z() -= 10;
  rig.set_sensor_from_world(2, ladar);
  posed.update(rig);
  EXPECT_LT((posed.vertices_in_sensor(0)[7] - Eigen::Vector3d(2, -1, 88.5)).norm(), 1e-12);
  EXPECT_LT((posed.vertices_in_sensor(1)[7] - Eigen::Vector3d(1.75, -1, 88.5)).norm(), 1e-12);
  EXPECT_EQ(&posed.model(), &model);
}

TEST(PosedModel, MovingTheModelInTheWorld) {
  const Model model = box();
  Rig rig = fort_carson_rig();
  PosedModel posed(model);
  posed.set_world_from_model(Rigid3::from_translation({0, 0, 30}));
  EXPECT_LT((posed.vertices_in_world()[0] - Eigen::Vector3d(-2, -1, 28.5)).norm(), 1e-12);
  posed.update(rig);
  // Identity platform: the color frame is the world frame.
  EXPECT_LT((posed.vertices_in_sensor(0)[0] - Eigen::Vector3d(-2, -1, 28.5)).norm(), 1e-12);
  EXPECT_THROW(posed.set_world_from_model(Rigid3::from_translation({std::numeric_limits<double>::quiet_NaN(), 0, 0})),
               InputError);
  EXPECT_THROW(PosedModel(model, Rigid3::from_translation({0, std::numeric_limits<double>::infinity(), 0})), InputError);
}

}  // namespace
}  // namespace mv
