#include "fusion/face_texture.h"

#include <gtest/gtest.h>

#include "geometry/fort_carson.h"

namespace mv {
namespace {

// A 3 m x 2 m rectangular face (a vehicle side) 100 m in front of the color camera,
// turned 30 degrees so its image basis is not axis-aligned.
struct Fixture {
  Pinhole k = fort_carson::color();
  Rigid3 sensor_from_world{Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.5, -0.2, 100)};
  std::vector<Eigen::Vector3d> square{{0, 0, 0}, {3, 0, 0}, {3, 2, 0}, {0, 2, 0}};
};

TEST(FaceTexture, Equation11Then12RoundTripsAPointOnTheFace) {
  Fixture f;
  const auto basis = make_face_basis(f.square, f.sensor_from_world, f.k);
  ASSERT_TRUE(basis);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(1.2, 0.7, 0), Eigen::Vector3d(2.9, 1.9, 0), Eigen::Vector3d(0, 0, 0)}) {
    const Eigen::Vector3d back = image_to_face(*basis, face_to_image(*basis, p));
    EXPECT_LT((back - p).norm(), 1e-9);
  }
  // And image -> face -> image.
  const Eigen::Vector2d q(basis->q_o + Eigen::Vector2d(3.3, -1.1));
  EXPECT_LT((face_to_image(*basis, image_to_face(*basis, q)) - q).norm(), 1e-9);
}

TEST(FaceTexture, Equation11IsExactAtTheBasisVerticesAndCloseElsewhere) {
  Fixture f;
  const auto basis = make_face_basis(f.square, f.sensor_from_world, f.k);
  ASSERT_TRUE(basis);
  for (const auto& v : f.square) {
    const auto truth = project(f.k, f.sensor_from_world * v);
    ASSERT_TRUE(truth);
    // The fourth corner is not a basis vertex: affine vs perspective differ by < 0.5 px at 100 m.
    EXPECT_LT((face_to_image(*basis, v) - *truth).norm(), 0.5);
  }
  const auto p0 = project(f.k, f.sensor_from_world * basis->p_o);
  EXPECT_LT((basis->q_o - *p0).norm(), 1e-12);
}

TEST(FaceTexture, DegenerateFacesHaveNoBasis) {
  Fixture f;
  // Collinear vertices (a sliver), too few vertices, a face behind the camera, a face seen edge-on.
  EXPECT_FALSE(make_face_basis({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, f.sensor_from_world, f.k));
  EXPECT_FALSE(make_face_basis({{0, 0, 0}, {1, 0, 0}}, f.sensor_from_world, f.k));
  const Rigid3 behind = Rigid3::from_translation({0, 0, -10});
  EXPECT_FALSE(make_face_basis(f.square, behind, f.k));
  // A face whose plane contains the optical centre projects to a line.
  const std::vector<Eigen::Vector3d> through_centre{{0, 0, 0}, {0, 0, 3}, {0, 2, 3}, {0, 2, 0}};  // plane x = 0
  const Rigid3 looking_along_plane = Rigid3::from_translation({0, 0, 100});
  EXPECT_FALSE(make_face_basis(through_centre, looking_along_plane, f.k));
}

}  // namespace
}  // namespace mv
