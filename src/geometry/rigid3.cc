#include "geometry/rigid3.h"

#include <cstdio>

#include <algorithm>
#include <cmath>

namespace mv {

Eigen::Matrix4d Rigid3::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation_matrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Rigid3 Rigid3::from_matrix(const Eigen::Matrix4d& m) {
  return {Eigen::Matrix3d(m.topLeftCorner<3, 3>()), Eigen::Vector3d(m.topRightCorner<3, 1>())};
}

bool Rigid3::is_finite() const {
  return rotation.coeffs().allFinite() && translation.allFinite();
}

std::optional<std::string> pose_problem(const Rigid3& pose) {
  if (!pose.rotation.coeffs().allFinite()) return "rotation is not finite";
  if (!pose.translation.allFinite()) return "translation is not finite";
  const double far = pose.translation.cwiseAbs().maxCoeff();
  if (far > kMaxPoseTranslationM) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "translation %.3g m is beyond the %.0f km limit", far, kMaxPoseTranslationM / 1000);
    return std::string(buf);
  }
  return std::nullopt;
}

bool Rigid3::is_approx(const Rigid3& other, double tol) const {
  return (translation - other.translation).cwiseAbs().maxCoeff() <= tol &&
         rotation_angle_between(rotation, other.rotation) <= tol;
}

Eigen::Quaterniond rotation_from_heading_pitch_roll(double heading, double pitch, double roll) {
  return (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .normalized();
}

Eigen::Vector3d heading_pitch_roll_from_rotation(const Eigen::Quaterniond& r) {
  // R = Ry(h) Rz(p) Rx(r): R(1,0) = sin p, R(0,0) = cos h cos p, R(2,0) = -sin h cos p,
  // R(1,1) = cos p cos r, R(1,2) = -cos p sin r.
  const Eigen::Matrix3d m = r.normalized().toRotationMatrix();
  const double pitch = std::asin(std::clamp(m(1, 0), -1.0, 1.0));
  const double heading = std::atan2(-m(2, 0), m(0, 0));
  const double roll = std::atan2(-m(1, 2), m(1, 1));
  return {heading, pitch, roll};
}

double rotation_angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // atan2 of the relative rotation keeps full precision for tiny angles (acos does not).
  const Eigen::Quaterniond rel = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(rel.vec().norm(), std::abs(rel.w()));
}

}  // namespace mv
