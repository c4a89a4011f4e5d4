#include "io/kitti.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

#include "geometry/error.h"
#include "io/frames.h"
#include "geometry/text_words.h"

namespace mv {
namespace {

bool to_double(std::string_view s, double& out) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(out);
}

// Calls f(line_number, line) for every line of text.
template <typename F>
void for_each_line(std::string_view text, F&& f) {
  std::size_t pos = 0;
  int n = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    f(++n, text.substr(pos, end - pos));
    pos = end + 1;
  }
}

// KITTI prints 7 digits: its rotations are orthonormal to 1e-4.
constexpr double kRotationTolerance = 1e-4;

}  // namespace

Rigid3 KittiCalib::rect_from_velo() const { return Rigid3(R0_rect, Eigen::Vector3d::Zero()) * cam0_from_velo; }

std::optional<Eigen::Vector2d> KittiCalib::project_velo(int camera, const Eigen::Vector3d& p_in_velo) const {
  const Eigen::Vector3d x = P.at(static_cast<std::size_t>(camera)) * (rect_from_velo() * p_in_velo).homogeneous();
  if (!(x.z() > 0)) return std::nullopt;
  return Eigen::Vector2d(x.x() / x.z(), x.y() / x.z());
}

KittiCalib parse_kitti_calib(std::string_view text, const std::string& name) {
  std::map<std::string, std::pair<int, std::vector<double>>> values;  // key -> (line, numbers)
  for_each_line(text, [&](int line_no, std::string_view line) {
    const std::vector<std::string_view> w = words_of(line);
    if (w.empty()) return;
    const std::string where = "line " + std::to_string(line_no);
    std::string key(w[0]);
    if (key.empty() || key.back() != ':') throw InputError(name, where, "expected 'KEY: numbers', got '" + key + "'");
    key.pop_back();
    if (values.count(key)) throw InputError(name, where, "'" + key + "' given twice");
    std::vector<double> v;
    for (std::size_t i = 1; i < w.size(); ++i) {
      double d;
      if (!to_double(w[i], d)) throw InputError(name, where, "'" + std::string(w[i]) + "' is not a finite number");
      v.push_back(d);
    }
    values[key] = {line_no, std::move(v)};
  });
  const auto numbers = [&](const std::string& key, std::size_t count, bool required) -> const std::vector<double>* {
    const auto it = values.find(key);
    if (it == values.end()) {
      if (required) throw InputError(name, key, "missing (a KITTI calibration has P0-P3, R0_rect, Tr_velo_to_cam)");
      return nullptr;
    }
    if (it->second.second.size() != count)
      throw InputError(name, "line " + std::to_string(it->second.first),
                       key + " needs " + std::to_string(count) + " numbers, has " + std::to_string(it->second.second.size()));
    return &it->second.second;
  };
  const auto matrix34 = [](const std::vector<double>& v) {
    Eigen::Matrix<double, 3, 4> m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<std::size_t>(r * 4 + c)];
    return m;
  };
  const auto rigid = [&](const std::string& key, const std::vector<double>& v) {
    const Eigen::Matrix<double, 3, 4> m = matrix34(v);
    return checked_rigid(m.leftCols<3>(), m.col(3), kRotationTolerance, name, key);
  };
  KittiCalib c;
  for (int i = 0; i < 4; ++i) {
    const std::string key = "P" + std::to_string(i);
    c.P[static_cast<std::size_t>(i)] = matrix34(*numbers(key, 12, true));
    const Eigen::Matrix3d k = c.P[static_cast<std::size_t>(i)].leftCols<3>();
    if (!(k(0, 0) > 0 && k(1, 1) > 0 && std::abs(k(2, 2) - 1) < 1e-6))
      throw InputError(name, key, "is not a camera projection (fx, fy > 0 and P[2][2] = 1 expected)");
  }
  const std::vector<double>& r0 = *numbers("R0_rect", 9, true);
  c.R0_rect = checked_rigid(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r0.data()),
                            Eigen::Vector3d::Zero(), kRotationTolerance, name, "R0_rect")
                  .rotation_matrix();
  c.cam0_from_velo = rigid("Tr_velo_to_cam", *numbers("Tr_velo_to_cam", 12, true));
  if (const std::vector<double>* imu = numbers("Tr_imu_to_velo", 12, false)) c.velo_from_imu = rigid("Tr_imu_to_velo", *imu);
  return c;
}

std::array<Eigen::Vector3d, 8> KittiObject::corners_in_rect() const {
  const double h = size_hwl[0], w = size_hwl[1], l = size_hwl[2];
  const double c = std::cos(rotation_y), s = std::sin(rotation_y);
  std::array<Eigen::Vector3d, 8> out;
  const double xs[4] = {l / 2, l / 2, -l / 2, -l / 2}, zs[4] = {w / 2, -w / 2, -w / 2, w / 2};
  for (int k = 0; k < 8; ++k) {
    const double x = xs[k % 4], z = zs[k % 4], y = k < 4 ? 0.0 : -h;  // rect +y is down: the top is at -h
    // Rotation about +y by rotation_y: x' = c x + s z, z' = -s x + c z.
    out[static_cast<std::size_t>(k)] = location + Eigen::Vector3d(c * x + s * z, y, -s * x + c * z);
  }
  return out;
}

std::vector<KittiObject> parse_kitti_labels(std::string_view text, const std::string& name) {
  std::vector<KittiObject> out;
  for_each_line(text, [&](int line_no, std::string_view line) {
    const std::vector<std::string_view> w = words_of(line);
    if (w.empty()) return;
    const std::string where = "line " + std::to_string(line_no);
    if (w.size() != 15 && w.size() != 16)
      throw InputError(name, where, std::to_string(w.size()) + " fields; a KITTI label has 15 (16 with a score)");
    double v[16];
    for (std::size_t i = 1; i < w.size(); ++i)
      if (!to_double(w[i], v[i])) throw InputError(name, where, "field " + std::to_string(i + 1) + " '" + std::string(w[i]) + "' is not a finite number");
    KittiObject o;
    o.type = std::string(w[0]);
    o.truncated = v[1];
    if (!(v[2] >= -1 && v[2] <= 3 && v[2] == std::floor(v[2])))
      throw InputError(name, where, "occlusion (field 3) must be -1 (DontCare), 0, 1, 2 or 3");
    o.occluded = static_cast<int>(v[2]);
    o.alpha = v[3];
    o.box_2d = {v[4], v[5], v[6], v[7]};
    o.size_hwl = {v[8], v[9], v[10]};
    o.location = {v[11], v[12], v[13]};
    o.rotation_y = v[14];
    if (w.size() == 16) o.score = v[15];
    if (!o.is_dont_care()) {
      if (!(o.size_hwl.minCoeff() > 0 && o.size_hwl.maxCoeff() < 100))
        throw InputError(name, where, "the box's height, width and length must be in (0, 100) m");
      if (o.location.cwiseAbs().maxCoeff() > kMaxPoseTranslationM)
        throw InputError(name, where, "the box's location is beyond the 10 km limit");
    }
    out.push_back(std::move(o));
  });
  return out;
}

}  // namespace mv

namespace mv {
namespace {

void append_numbers(std::string& out, const char* key, const double* v, int n) {
  out += key;
  out += ':';
  char buf[40];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, " %.12e", v[i]);
    out += buf;
  }
  out += '\n';
}

void append_rigid(std::string& out, const char* key, const Rigid3& t) {
  const Eigen::Matrix3d r = t.rotation_matrix();
  double v[12];
  for (int row = 0; row < 3; ++row) {
    for (int c = 0; c < 3; ++c) v[row * 4 + c] = r(row, c);
    v[row * 4 + 3] = t.translation[row];
  }
  append_numbers(out, key, v, 12);
}

}  // namespace

std::string format_kitti_calib(const KittiCalib& calib) {
  std::string out;
  for (int i = 0; i < 4; ++i) {
    double v[12];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) v[r * 4 + c] = calib.P[static_cast<std::size_t>(i)](r, c);
    const std::string key = "P" + std::to_string(i);
    append_numbers(out, key.c_str(), v, 12);
  }
  double r0[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) r0[r * 3 + c] = calib.R0_rect(r, c);
  append_numbers(out, "R0_rect", r0, 9);
  append_rigid(out, "Tr_velo_to_cam", calib.cam0_from_velo);
  append_rigid(out, "Tr_imu_to_velo", calib.velo_from_imu);
  out += '\n';
  return out;
}

std::string format_kitti_labels(const std::vector<KittiObject>& objects, int decimals) {
  std::string out;
  const int d = std::clamp(decimals, 0, 12);
  char buf[64];
  const auto num = [&](double x) {
    std::snprintf(buf, sizeof buf, " %.*f", d, x);
    out += buf;
  };
  for (const KittiObject& o : objects) {
    out += o.type;
    num(o.truncated);
    out += ' ' + std::to_string(o.occluded);
    num(o.alpha);
    for (int i = 0; i < 4; ++i) num(o.box_2d[i]);
    for (int i = 0; i < 3; ++i) num(o.size_hwl[i]);
    for (int i = 0; i < 3; ++i) num(o.location[i]);
    num(o.rotation_y);
    if (o.score) num(*o.score);
    out += '\n';
  }
  return out;
}

double kitti_alpha(double rotation_y, const Eigen::Vector3d& location_in_rect) {
  double a = rotation_y - std::atan2(location_in_rect.x(), location_in_rect.z());
  a = std::remainder(a, 2 * std::numbers::pi);  // [-pi, pi]
  return a <= -std::numbers::pi ? a + 2 * std::numbers::pi : a;
}

}  // namespace mv
