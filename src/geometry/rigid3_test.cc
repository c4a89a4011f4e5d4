#include "geometry/rigid3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mv {
namespace {

TEST(Rigid3, AppliesRotationThenTranslation) {
  // 90 degrees about +z carries +x to +y; then shift by (1, 2, 3).
  const Rigid3 b_from_a(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                        Eigen::Vector3d(1, 2, 3));
  const Eigen::Vector3d x_in_b = b_from_a * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR(x_in_b.x(), 1.0, 1e-12);
  EXPECT_NEAR(x_in_b.y(), 3.0, 1e-12);
  EXPECT_NEAR(x_in_b.z(), 3.0, 1e-12);
}

TEST(Rigid3, ComposesRightToLeftAndInverts) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 200; ++i) {
    const Rigid3 b_from_a(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)), Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const Rigid3 c_from_b(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)), Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const Eigen::Vector3d x(n(rng), n(rng), n(rng));
    EXPECT_LT(((c_from_b * b_from_a) * x - c_from_b * (b_from_a * x)).norm(), 1e-12);
    EXPECT_LT((b_from_a.inverse() * (b_from_a * x) - x).norm(), 1e-12);
    EXPECT_LT((Rigid3::from_matrix(b_from_a.matrix()) * x - b_from_a * x).norm(), 1e-12);
  }
}

TEST(Rigid3, HeadingPitchRollRoundTrips) {
  const Eigen::Vector3d hpr(0.7, -0.2, 0.1);
  const Eigen::Vector3d back = heading_pitch_roll_from_rotation(rotation_from_heading_pitch_roll(hpr[0], hpr[1], hpr[2]));
  EXPECT_LT((back - hpr).norm(), 1e-12);
  // Heading alone turns the model's forward +x toward -z (right-handed about +y up).
  const Eigen::Vector3d fwd = rotation_from_heading_pitch_roll(M_PI / 2, 0, 0) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(fwd.z(), -1.0, 1e-12);
}

TEST(Rigid3, PitchRaisesTheNoseAndRollLowersTheRightSide) {
  // +x is the nose, +z the vehicle's right side.
  const Eigen::Vector3d nose = rotation_from_heading_pitch_roll(0, 0.1, 0) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(nose.y(), std::sin(0.1), 1e-12);
  const Eigen::Vector3d right = rotation_from_heading_pitch_roll(0, 0, 0.1) * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(right.y(), -std::sin(0.1), 1e-12);
}

TEST(Rigid3, TinyRotationsAreResolved) {
  const Eigen::Quaterniond a(Eigen::AngleAxisd(1e-10, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(rotation_angle_between(a, Eigen::Quaterniond::Identity()), 1e-10, 1e-16);
  EXPECT_TRUE(Rigid3(a, Eigen::Vector3d::Zero()).is_approx(Rigid3(a, Eigen::Vector3d::Zero()), 1e-15));
}

TEST(Rigid3, RotationAngleBetween) {
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond b(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(rotation_angle_between(a, b), 0.2, 1e-12);
}

}  // namespace
}  // namespace mv

namespace mv {
namespace {

TEST(PoseProblem, PosesWithinTenKilometresPassAndFartherOrNonFiniteOnesAreNamed) {
  EXPECT_FALSE(pose_problem(Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1e4, -1e4, 0))).has_value());
  EXPECT_EQ(pose_problem(Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, -1.5e4))).value(),
            "translation 1.5e+04 m is beyond the 10 km limit");
  Rigid3 nan;
  nan.translation.x() = std::nan("");
  EXPECT_EQ(pose_problem(nan).value(), "translation is not finite");
}

}  // namespace
}  // namespace mv
