#include "fusion/face_texture.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace mv {
namespace {

double collinearity(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  const double n = u.norm() * v.norm();
  return n > 0 ? u.cross(v).norm() / n : 0.0;
}

}  // namespace

std::optional<FaceBasis> make_face_basis(const std::vector<Eigen::Vector3d>& vs, const Rigid3& sensor_from_world,
                                         const Pinhole& sensor) {
  if (vs.size() < 3) return std::nullopt;
  // P_o = vs[0]; P_1 the farthest vertex from it; P_2 the one making the largest
  // triangle with them: a well-conditioned basis whatever order the loop is in.
  std::size_t i1 = 1;
  for (std::size_t i = 1; i < vs.size(); ++i)
    if ((vs[i] - vs[0]).squaredNorm() > (vs[i1] - vs[0]).squaredNorm()) i1 = i;
  std::size_t i2 = 0;
  double best = -1;
  for (std::size_t i = 1; i < vs.size(); ++i) {
    const double area = (vs[i1] - vs[0]).cross(vs[i] - vs[0]).norm();
    if (i != i1 && area > best) best = area, i2 = i;
  }
  FaceBasis b;
  b.p_o = vs[0];
  b.u_m = vs[i1] - vs[0];
  b.v_m = vs[i2] - vs[0];
  if (i2 == 0 || collinearity(b.u_m, b.v_m) < 1e-9) return std::nullopt;
  const auto q_o = project(sensor, sensor_from_world * vs[0]);
  const auto q_1 = project(sensor, sensor_from_world * vs[i1]);
  const auto q_2 = project(sensor, sensor_from_world * vs[i2]);
  if (!q_o || !q_1 || !q_2) return std::nullopt;
  b.q_o = *q_o;
  b.u_c = *q_1 - *q_o;
  b.v_c = *q_2 - *q_o;
  // A face seen edge-on projects to a line: its image basis is collinear.
  const double image_area = std::abs(b.u_c.x() * b.v_c.y() - b.u_c.y() * b.v_c.x());
  if (image_area < 1e-9 * b.u_c.norm() * b.v_c.norm() || image_area == 0) return std::nullopt;
  return b;
}

Eigen::Vector2d face_to_image(const FaceBasis& b, const Eigen::Vector3d& p) {
  // (a, b) from the dual basis: solve the 2x2 Gram system [U.U U.V; U.V V.V] (a, b) = (U.d, V.d).
  const Eigen::Vector3d d = p - b.p_o;
  Eigen::Matrix2d gram;
  gram << b.u_m.dot(b.u_m), b.u_m.dot(b.v_m), b.u_m.dot(b.v_m), b.v_m.dot(b.v_m);
  const Eigen::Vector2d ab = gram.inverse() * Eigen::Vector2d(b.u_m.dot(d), b.v_m.dot(d));
  return b.q_o + ab.x() * b.u_c + ab.y() * b.v_c;
}

Eigen::Vector3d image_to_face(const FaceBasis& b, const Eigen::Vector2d& pixel) {
  Eigen::Matrix2d m;
  m.col(0) = b.u_c;
  m.col(1) = b.v_c;
  const Eigen::Vector2d ab = m.inverse() * (pixel - b.q_o);
  return b.p_o + ab.x() * b.u_m + ab.y() * b.v_m;
}

}  // namespace mv
