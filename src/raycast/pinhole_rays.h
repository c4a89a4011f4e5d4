// raycast/pinhole_rays.h
// Rays through the pixels of a pinhole sensor (geometry/pinhole.h) placed in the
// scene by its pose sensor_from_world (x_in_sensor = sensor_from_world * x_in_world):
//   origin    = the sensor centre in the world = sensor_from_world.inverse().translation
//   direction = world_from_sensor.rotate(pixel_to_ray(k, pixel))      (unit, world frame)
// Pixels are (u, v) with centres at integers (sensor frame +Z forward, +X right, +Y down).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"
#include "raycast/ray_scene.h"

namespace mv {

class PinholeRays {
 public:
  // Throws InputError as validate(k).
  PinholeRays(const Pinhole& k, const Rigid3& sensor_from_world);

  // The ray through a (sub-)pixel position; t along it is metres from the sensor centre.
  // Inline for the common undistorted lens: the same arithmetic as pixel_to_ray.
  Ray ray(const Eigen::Vector2d& pixel) const {
    if (!undistorted_) return ray_distorted(pixel);
    Ray r;
    r.origin = origin_;
    r.direction = world_from_sensor_rotation_ *
                  Eigen::Vector3d((pixel.x() - k_.tu) / k_.su, (pixel.y() - k_.tv) / k_.sv, 1.0).normalized();
    return r;
  }
  Ray ray(double u, double v) const { return ray(Eigen::Vector2d(u, v)); }
  // ray(u, v).direction (unit, world frame) for per-pixel loops: for the undistorted
  // lens the direction is affine in (u, v) before normalising, so no divisions by the
  // scale factors; equal to ray()'s up to rounding (~1e-16).
  Eigen::Vector3d unit_direction(double u, double v) const {
    if (!undistorted_) return ray_distorted(Eigen::Vector2d(u, v)).direction;
    const Eigen::Vector3d d = axis_ + u * per_u_ + v * per_v_;
    return d * (1.0 / std::sqrt(d.squaredNorm()));
  }
  // The rays through every pixel centre, row-major (index v * width + u), so that
  // 16 consecutive rays are 16 neighbouring pixels of a row (coherent packets).
  std::vector<Ray> centre_rays() const;

  const Pinhole& intrinsics() const { return k_; }
  const Eigen::Vector3d& origin_in_world() const { return origin_; }
  const Rigid3& world_from_sensor() const { return world_from_sensor_; }

 private:
  Pinhole k_;
  Rigid3 world_from_sensor_;
  Eigen::Matrix3d world_from_sensor_rotation_;  // the rotation as a matrix: cheaper per ray
  Eigen::Vector3d origin_;
  // World direction (unnormalised) through pixel (u, v) = axis_ + u per_u_ + v per_v_.
  Eigen::Vector3d axis_, per_u_, per_v_;
  bool undistorted_ = true;  // k_.distortion.is_zero()

  Ray ray_distorted(const Eigen::Vector2d& pixel) const;
};

// The closest hit through every pixel centre, row-major; empty where the ray misses.
std::vector<std::optional<Hit>> cast_pixel_centres(const RayScene& scene, const Pinhole& k,
                                                   const Rigid3& sensor_from_world);

}  // namespace mv
