#include "geometry/pinhole.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "geometry/error.h"

namespace mv {

Eigen::Matrix3d Pinhole::matrix() const {
  Eigen::Matrix3d o;
  o << su, 0, tu, 0, sv, tv, 0, 0, 1;
  return o;
}

bool Pinhole::contains(const Eigen::Vector2d& p) const {
  return p.x() >= -0.5 && p.x() < width - 0.5 && p.y() >= -0.5 && p.y() < height - 0.5;
}

void validate(const Pinhole& k, const std::string& file, const std::string& key) {
  auto bad = [&](const std::string& field, const std::string& what) {
    throw InputError(file, key.empty() ? field : key + "." + field, what);
  };
  auto check_scale = [&](double s, const char* name) {
    if (!std::isfinite(s)) bad(name, "must be a finite number (got " + std::to_string(s) + ")");
    if (s <= 0) bad(name, "scale factor must be positive (got " + std::to_string(s) + ")");
  };
  check_scale(k.su, "su");
  check_scale(k.sv, "sv");
  if (!std::isfinite(k.tu)) bad("tu", "must be a finite number");
  if (!std::isfinite(k.tv)) bad("tv", "must be a finite number");
  if (k.width <= 0) bad("width", "image width must be positive (got " + std::to_string(k.width) + ")");
  if (k.height <= 0) bad("height", "image height must be positive (got " + std::to_string(k.height) + ")");
  if (k.width > kMaxSensorSide || k.height > kMaxSensorSide)
    bad(k.width > kMaxSensorSide ? "width" : "height",
        "image side must be at most " + std::to_string(kMaxSensorSide) + " pixels (got " +
            std::to_string(std::max(k.width, k.height)) + ")");
  const Distortion& d = k.distortion;
  for (double c : {d.k1, d.k2, d.p1, d.p2, d.k3})
    if (!std::isfinite(c)) bad("distortion", "coefficients must be finite numbers");
  for (double c : {d.k1, d.k2, d.p1, d.p2, d.k3}) {
    if (std::abs(c) <= kMaxDistortionCoefficient) continue;
    char got[32];
    std::snprintf(got, sizeof got, "%g", c);
    bad("distortion", "coefficients must be within +-" + std::to_string(int(kMaxDistortionCoefficient)) + " (got " + got + ")");
  }
}

namespace {
Eigen::Vector2d distort(const Distortion& d, const Eigen::Vector2d& n) {
  const double x = n.x(), y = n.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
          y * radial + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y};
}
}  // namespace

std::optional<Eigen::Vector2d> project(const Pinhole& k, const Eigen::Vector3d& p) {
  if (!(p.z() > 1e-9) || !p.allFinite()) return std::nullopt;
  Eigen::Vector2d n(p.x() / p.z(), p.y() / p.z());
  if (!k.distortion.is_zero()) n = distort(k.distortion, n);
  return Eigen::Vector2d(k.su * n.x() + k.tu, k.sv * n.y() + k.tv);
}

Eigen::Vector2d pixel_to_normalized(const Pinhole& k, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d target((pixel.x() - k.tu) / k.su, (pixel.y() - k.tv) / k.sv);
  if (k.distortion.is_zero()) return target;
  // Newton's method on distort(n) = target, with a numeric Jacobian; converges in a
  // few steps for the mild distortion of real lenses.
  Eigen::Vector2d n = target;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d r = distort(k.distortion, n) - target;
    if (r.norm() < 1e-14) break;
    const double h = 1e-7;
    Eigen::Matrix2d j;
    j.col(0) = (distort(k.distortion, n + Eigen::Vector2d(h, 0)) - distort(k.distortion, n - Eigen::Vector2d(h, 0))) / (2 * h);
    j.col(1) = (distort(k.distortion, n + Eigen::Vector2d(0, h)) - distort(k.distortion, n - Eigen::Vector2d(0, h))) / (2 * h);
    n -= j.partialPivLu().solve(r);
  }
  return n;
}

Eigen::Vector3d pixel_to_ray(const Pinhole& k, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d n = pixel_to_normalized(k, pixel);
  return Eigen::Vector3d(n.x(), n.y(), 1.0).normalized();
}

double horizontal_fov(const Pinhole& k) { return 2.0 * std::atan(0.5 * k.width / k.su); }
double vertical_fov(const Pinhole& k) { return 2.0 * std::atan(0.5 * k.height / k.sv); }

Pinhole finer_pinhole(const Pinhole& k, int n) {
  Pinhole s = k;
  s.su = k.su * n;
  s.sv = k.sv * n;
  s.tu = k.tu * n + 0.5 * (n - 1);
  s.tv = k.tv * n + 0.5 * (n - 1);
  s.width = k.width * n;
  s.height = k.height * n;
  return s;
}

}  // namespace mv
