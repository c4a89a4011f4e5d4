// geometry/pinhole.h
// The paper's sensor model (eq 1-2) with optional Brown-Conrady lens distortion.
//
// Sensor frame: +Z along the optical axis, +X right, +Y down (metres).
// Image: u to the right, v down, in pixels; pixel centres at integer coordinates,
// so a w-pixel-wide image spans u in [-0.5, w - 0.5].
//
//   undistorted:  u = su X/Z + tu,  v = sv Y/Z + tv                    (eq 2)
//   distorted:    x = X/Z, y = Y/Z, r2 = x^2 + y^2,
//                 radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3
//                 xd = x radial + 2 p1 x y + p2 (r2 + 2 x^2)
//                 yd = y radial + p1 (r2 + 2 y^2) + 2 p2 x y
//                 u = su xd + tu,  v = sv yd + tv                       (OpenCV's convention)
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

namespace mv {

struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool is_zero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
  bool operator==(const Distortion&) const = default;
};

struct Pinhole {
  double su = 0;  // horizontal scale factor, pixels (focal length / pixel width)
  double sv = 0;  // vertical scale factor, pixels
  double tu = 0;  // column where the optical axis meets the image plane, pixels
  double tv = 0;  // row where the optical axis meets the image plane, pixels
  int width = 0;  // columns
  int height = 0; // rows
  Distortion distortion;

  bool operator==(const Pinhole&) const = default;
  // The 3x3 matrix O of eq 1.
  Eigen::Matrix3d matrix() const;
  // True when (u, v) lies on the image: u in [-0.5, width - 0.5), v likewise.
  bool contains(const Eigen::Vector2d& pixel) const;
};

// Throws InputError(file, key, ...) unless every value is finite, su and sv are
// positive, the size is positive and the centre is finite. `file`/`key` name where
// the intrinsics came from, for the message.
// Also refuses image sides above kMaxSensorSide and distortion coefficients beyond
// +-kMaxDistortionCoefficient (real lenses, fisheyes included, stay within a few units;
// 1e308 makes the iterative undistortion crawl).
void validate(const Pinhole& k, const std::string& file = "<intrinsics>", const std::string& key = "intrinsics");
inline constexpr int kMaxSensorSide = 16384;                 // pixels
inline constexpr double kMaxDistortionCoefficient = 1000;    // unitless

// Eq 2 (with distortion when set). Empty when the point is at or behind the image
// plane (Z <= 1e-9 m) or not finite. The pixel may lie outside the image.
std::optional<Eigen::Vector2d> project(const Pinhole& k, const Eigen::Vector3d& p_in_sensor);

// Normalised image coordinates (X/Z, Y/Z) of a pixel: inverts the scale, centre and
// (iteratively, to 1e-12) the distortion.
Eigen::Vector2d pixel_to_normalized(const Pinhole& k, const Eigen::Vector2d& pixel);
// Unit direction, in the sensor frame, of the ray through a pixel (Z > 0).
Eigen::Vector3d pixel_to_ray(const Pinhole& k, const Eigen::Vector2d& pixel);

// Full field of view across the image, radians: 2 atan((width/2) / su) (Table 1).
double horizontal_fov(const Pinhole& k);
// Full field of view down the image, radians: 2 atan((height/2) / sv).
double vertical_fov(const Pinhole& k);

// k sampled n times finer (n >= 1): sub-pixel (n u + a, n v + b) looks along the ray of
// k's pixel (u + (a + 0.5)/n - 0.5, v + (b + 0.5)/n - 0.5), so each pixel's footprint is
// covered by n x n evenly spaced rays (the simulated first-pulse LADAR's pattern).
// The distortion, in normalised coordinates, is k's.
Pinhole finer_pinhole(const Pinhole& k, int n);

}  // namespace mv
