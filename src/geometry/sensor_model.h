// geometry/sensor_model.h
// The one seam between ModelView and how a sensor images the world: a pinhole camera
// (geometry/pinhole.h, with distortion), a spinning lidar (geometry/spinning_lidar.h)
// or unordered points seen from one origin (geometry/unordered_points.h). Everything above works through these functions, so a
// new sensor model is added here (and in the scene reader) and nowhere else.
//
// Each model has its own sensor frame: a pinhole's is +Z along the optical axis, +X
// right, +Y down; a lidar's (spinning, or unordered points) is +x forward, +y left, +z
// up. Pixels are (u, v) = (column, row), centres at integers: for a spinning lidar,
// row = beam, column = azimuth step (its spherical range image); for unordered points,
// the spherical image at their resolution.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <variant>

#include "geometry/pinhole.h"
#include "geometry/spinning_lidar.h"
#include "geometry/unordered_points.h"

namespace mv {

using SensorModel = std::variant<Pinhole, SpinningLidar, UnorderedPoints>;

// "pinhole", "spinning_lidar", "unordered_points".
const char* model_name(const SensorModel& model);
// Throws InputError(file, key, ...) as the model's own validate().
void validate(const SensorModel& model, const std::string& file, const std::string& key);
// Columns and rows of the sensor's image (for a lidar, azimuth steps and beams).
Eigen::Vector2i image_size(const SensorModel& model);
// The pixel of a point in the sensor frame (metres); nullopt when the sensor cannot
// see it (behind a pinhole; outside a lidar's fan or sweep, or at its origin). The
// pixel may lie outside a pinhole's image.
std::optional<Eigen::Vector2d> project(const SensorModel& model, const Eigen::Vector3d& p_in_sensor);
// The unit ray, in the sensor frame, through a pixel (for a lidar, a fractional row
// interpolates between beams).
Eigen::Vector3d pixel_ray(const SensorModel& model, const Eigen::Vector2d& pixel);
// The point at `range_m` along a pixel's ray: the back-projection D(u, v, D) of a
// range pixel (metres, sensor frame). A pinhole's range is along the ray, not Z.
Eigen::Vector3d back_project(const SensorModel& model, const Eigen::Vector2d& pixel, double range_m);
// How wide one pixel is at range_m, metres, across the image (a pinhole's 1/su, a
// lidar's azimuth step, unordered points' resolution, times the range): what a sensor
// can resolve there.
double footprint_m(const SensorModel& model, double range_m);

}  // namespace mv
