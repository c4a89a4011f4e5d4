#include "io/frames.h"

#include <Eigen/Geometry>
#include <cstdio>

#include "geometry/error.h"
#include "model/import.h"

namespace mv {

Rigid3 world_from_forward_left_up() {
  ImportOptions axes;
  axes.up = Axis::pos_z;
  axes.forward = Axis::pos_x;
  axes.metres_per_unit = 1;
  return Rigid3(model_from_source("<frames>", axes), Eigen::Vector3d::Zero());
}

Rigid3 checked_rigid(const Eigen::Matrix3d& r, const Eigen::Vector3d& t, double tolerance, const std::string& file,
                     const std::string& key) {
  if (!((r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= tolerance) || r.determinant() < 0) {
    char tol[32];
    std::snprintf(tol, sizeof tol, "%g", tolerance);
    throw InputError(file, key, std::string("is not a rotation and translation (R R^T differs from I by more than ") + tol +
                                    ", or it mirrors)");
  }
  const Rigid3 out(Eigen::Quaterniond(r).normalized(), t);
  if (const auto problem = pose_problem(out)) throw InputError(file, key, *problem);
  return out;
}

void require_frame_id(const std::string& frame) {
  if (frame.empty() || frame.size() > 32 ||
      frame.find_first_not_of("0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_-") != std::string::npos)
    throw InputError("<command line>", "--frame", "a frame id is letters, digits, '-' or '_' (e.g. 000001), got '" + frame + "'");
}

}  // namespace mv
