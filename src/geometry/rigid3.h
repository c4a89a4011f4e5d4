// geometry/rigid3.h
// A rigid motion that carries points from frame a into frame b:
//   x_in_b = rotation * x_in_a + translation            (metres)
// Name every value b_from_a; compose right to left: c_from_a = c_from_b * b_from_a.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Geometry>

namespace mv {

struct Rigid3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3() = default;
  Rigid3(const Eigen::Quaterniond& r, const Eigen::Vector3d& t) : rotation(r.normalized()), translation(t) {}
  Rigid3(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : rotation(Eigen::Quaterniond(r).normalized()), translation(t) {}

  static Rigid3 identity() { return {}; }
  static Rigid3 from_translation(const Eigen::Vector3d& t) { return {Eigen::Quaterniond::Identity(), t}; }

  // x_in_b for x_in_a.
  Eigen::Vector3d operator*(const Eigen::Vector3d& x_in_a) const { return rotation * x_in_a + translation; }
  // b_from_z = (*this = b_from_a) * a_from_z.
  Rigid3 operator*(const Rigid3& a_from_z) const {
    return {rotation * a_from_z.rotation, rotation * a_from_z.translation + translation};
  }
  // a_from_b.
  Rigid3 inverse() const {
    const Eigen::Quaterniond inv = rotation.conjugate();
    return {inv, -(inv * translation)};
  }
  // Rotates a direction (no translation).
  Eigen::Vector3d rotate(const Eigen::Vector3d& d_in_a) const { return rotation * d_in_a; }

  Eigen::Matrix3d rotation_matrix() const { return rotation.toRotationMatrix(); }
  // The 4x4 homogeneous matrix of the paper's M (eq 3-4).
  Eigen::Matrix4d matrix() const;
  static Rigid3 from_matrix(const Eigen::Matrix4d& m);

  bool is_finite() const;
  // True when both differ by at most `tol` in every translation component (metres)
  // and `tol` in rotation angle (radians).
  bool is_approx(const Rigid3& other, double tol = 1e-12) const;
};

// The farthest any pose read from a file may place a frame from its reference
// (metres, per translation component): sensors, platforms and models of one scene
// stand within a few kilometres, and farther values overflow the float BVH and the
// pixel arithmetic downstream. Readers refuse larger values, naming the key.
inline constexpr double kMaxPoseTranslationM = 1e4;
// Empty when `pose` is finite and within kMaxPoseTranslationM; otherwise what is
// wrong ("translation 1e+19 m is beyond the 10 km limit").
std::optional<std::string> pose_problem(const Rigid3& pose);

// Vehicle attitude in the model frame (+x forward, +y up, +z right):
// R = Ry(heading) Rz(pitch) Rx(roll), radians. Heading turns about +y (up), pitch
// about the vehicle's lateral +z axis (positive = nose up), roll about its
// longitudinal +x axis (positive = right side down).
Eigen::Quaterniond rotation_from_heading_pitch_roll(double heading, double pitch, double roll);
// Inverse of the above: (heading, pitch, roll) in radians.
Eigen::Vector3d heading_pitch_roll_from_rotation(const Eigen::Quaterniond& r);

// Angle of the relative rotation between a and b, radians in [0, pi].
double rotation_angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace mv
