#include "view/orbit_camera.h"

#include <cmath>

namespace mv {

Eigen::Vector3d OrbitCamera::eye() const {
  const double ce = std::cos(elevation);
  return point_of_interest +
         distance * Eigen::Vector3d(std::sin(azimuth) * ce, std::sin(elevation), std::cos(azimuth) * ce);
}

Rigid3 OrbitCamera::camera_from_world() const {
  const double sa = std::sin(azimuth), ca = std::cos(azimuth);
  const double se = std::sin(elevation), ce = std::cos(elevation);
  // Built from the angles rather than a look-at with a fixed up vector, so looking
  // straight down (elevation = pi/2) still has a defined "right".
  const Eigen::Vector3d x_right(ca, 0, -sa);
  const Eigen::Vector3d z_forward(-sa * ce, -se, -ca * ce);
  const Eigen::Vector3d y_down(sa * se, -ce, ca * se);
  Eigen::Matrix3d camera_rot_world;
  camera_rot_world.row(0) = x_right;
  camera_rot_world.row(1) = y_down;
  camera_rot_world.row(2) = z_forward;
  return Rigid3(camera_rot_world, -(camera_rot_world * eye()));
}

Pinhole OrbitCamera::pinhole(int width, int height) const {
  Pinhole k;
  k.width = width;
  k.height = height;
  k.sv = 0.5 * height / std::tan(0.5 * vertical_fov);
  k.su = k.sv;
  k.tu = 0.5 * (width - 1);
  k.tv = 0.5 * (height - 1);
  return k;
}

Eigen::Matrix4d OrbitCamera::gl_view() const {
  // Sensor frame (+Y down, +Z forward) to OpenGL eye frame (+y up, -z forward).
  const Eigen::Vector4d flip(1, -1, -1, 1);
  return flip.asDiagonal() * camera_from_world().matrix();
}

Eigen::Matrix4d OrbitCamera::gl_projection(double aspect) const {
  const double f = 1.0 / std::tan(0.5 * vertical_fov);
  const double n = near_plane(), fa = far_plane();
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = (fa + n) / (n - fa);
  p(2, 3) = 2 * fa * n / (n - fa);
  p(3, 2) = -1;
  return p;
}

Eigen::Matrix4d clip_from_sensor(const Pinhole& k, double n, double f) {
  // u = su X/Z + tu must land at NDC x = 2(u + 0.5)/w - 1, and v at NDC y = 1 - 2(v + 0.5)/h
  // (OpenGL's window y grows upward, image v downward); clip.w = Z performs the divide.
  const double w = k.width, h = k.height;
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 2 * k.su / w;
  m(0, 2) = 2 * (k.tu + 0.5) / w - 1;
  m(1, 1) = -2 * k.sv / h;
  m(1, 2) = 1 - 2 * (k.tv + 0.5) / h;
  m(2, 2) = (f + n) / (f - n);
  m(2, 3) = -2 * f * n / (f - n);
  m(3, 2) = 1;
  return m;
}

Eigen::Matrix4d clip_from_world(const Camera& camera, int viewport_width, int viewport_height) {
  if (const auto* orbit = std::get_if<OrbitCamera>(&camera)) {
    return clip_from_sensor(orbit->pinhole(viewport_width, viewport_height), orbit->near_plane(),
                            orbit->far_plane()) *
           orbit->camera_from_world().matrix();
  }
  const auto& sensor = std::get<SensorCamera>(camera);
  return clip_from_sensor(sensor.intrinsics, sensor.near_plane, sensor.far_plane) *
         sensor.sensor_from_world.matrix();
}

Eigen::Matrix4d clip_from_image(int width, int height) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 2.0 / width;
  m(0, 3) = 1.0 / width - 1;
  m(1, 1) = -2.0 / height;
  m(1, 3) = 1 - 1.0 / height;
  m(2, 2) = 0;
  return m;
}

PickRay ray_through_pixel(const Camera& camera, const Eigen::Vector2d& pixel, int viewport_width, int viewport_height) {
  Pinhole k;
  Rigid3 camera_from_world;
  Eigen::Vector2d image_pixel = pixel;
  if (const auto* orbit = std::get_if<OrbitCamera>(&camera)) {
    k = orbit->pinhole(viewport_width, viewport_height);
    camera_from_world = orbit->camera_from_world();
  } else {
    const auto& sensor = std::get<SensorCamera>(camera);
    k = sensor.intrinsics;
    k.distortion = {};
    camera_from_world = sensor.sensor_from_world;
    // The sensor image is stretched over the viewport; go back to the image's pixels.
    image_pixel.x() = (pixel.x() + 0.5) * k.width / viewport_width - 0.5;
    image_pixel.y() = (pixel.y() + 0.5) * k.height / viewport_height - 0.5;
  }
  const Rigid3 world_from_camera = camera_from_world.inverse();
  return {world_from_camera.translation, world_from_camera.rotate(pixel_to_ray(k, image_pixel)).normalized()};
}

}  // namespace mv
