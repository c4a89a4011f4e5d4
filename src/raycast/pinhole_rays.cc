#include "raycast/pinhole_rays.h"

#include <tbb/parallel_for.h>

namespace mv {

PinholeRays::PinholeRays(const Pinhole& k, const Rigid3& sensor_from_world)
    : k_(k),
      world_from_sensor_(sensor_from_world.inverse()),
      world_from_sensor_rotation_(world_from_sensor_.rotation_matrix()),
      origin_(world_from_sensor_.translation),
      undistorted_(k.distortion.is_zero()) {
  validate(k_);
  const Eigen::Matrix3d& r = world_from_sensor_rotation_;
  axis_ = r * Eigen::Vector3d(-k_.tu / k_.su, -k_.tv / k_.sv, 1.0);
  per_u_ = r.col(0) / k_.su;
  per_v_ = r.col(1) / k_.sv;
}

Ray PinholeRays::ray_distorted(const Eigen::Vector2d& pixel) const {
  Ray r;
  r.origin = origin_;
  r.direction = world_from_sensor_rotation_ * pixel_to_ray(k_, pixel);
  return r;
}

std::vector<Ray> PinholeRays::centre_rays() const {
  std::vector<Ray> rays(static_cast<std::size_t>(k_.width) * k_.height);
  tbb::parallel_for(0, k_.height, [&](int v) {
    for (int u = 0; u < k_.width; ++u) rays[static_cast<std::size_t>(v) * k_.width + u] = ray(u, v);
  });
  return rays;
}

std::vector<std::optional<Hit>> cast_pixel_centres(const RayScene& scene, const Pinhole& k,
                                                   const Rigid3& sensor_from_world) {
  const std::vector<Ray> rays = PinholeRays(k, sensor_from_world).centre_rays();
  return scene.intersect(rays);
}

}  // namespace mv
