// python/src/bind_geometry.cc: poses (Rigid3), the sensor models (pinhole, spinning
// lidar, unordered points) with projection, pixel rays and range back-projection
// (eq 1, eq 16), the eq 19 pixel mapping and HSV fusion (eq 20-21) on arrays.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "fusion/hsv_fusion.h"
#include "fusion/pixel_mapping.h"
#include "geometry/error.h"
#include "geometry/pinhole.h"
#include "geometry/range_projection.h"
#include "geometry/rigid3.h"
#include "geometry/sensor_model.h"
#include "py_common.h"
#include "sensor/rig.h"

namespace mv::py {
namespace {
using Points = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A rotation from a 3x3 matrix (orthonormal, det +1, within 1e-6) or a quaternion
// (w, x, y, z), normalised.
Eigen::Quaterniond rotation_argument(const pyb::handle& value) {
  const auto a = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>::ensure(value);
  if (a && a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3) {
    Eigen::Matrix3d r;
    for (int i = 0; i < 9; ++i) r(i / 3, i % 3) = a.data()[i];
    if (!r.allFinite()) value_error("rotation", "is not finite");
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || std::abs(r.determinant() - 1) > 1e-6)
      value_error("rotation", "a 3x3 rotation must be orthonormal with determinant +1");
    return Eigen::Quaterniond(r);
  }
  const Eigen::VectorXd q = fixed_vector(value, 4, "rotation (a 3x3 matrix or a quaternion w, x, y, z)");
  if (q.norm() < 1e-12) value_error("rotation", "the quaternion is zero");
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

// Sensor-model methods shared by the three models (geometry/sensor_model.h).
template <typename Sensor, typename Class>
void add_sensor_methods(Class& c) {
  // Each call makes the variant once: a SpinningLidar's copy holds its beam table.
  c.def(
       "project",
       [](const Sensor& s, const Points& points) {
         const auto p = points3(points, "points");
         const SensorModel model(s);
         return rows_array<2>(p.size(), [&](std::size_t i) {
           return project(model, p[i]).value_or(Eigen::Vector2d::Constant(kNaN));
         });
       },
       pyb::arg("points_in_sensor"),
       "Pixels (n, 2) (u column, v row) of points (n, 3) in the sensor frame (metres); NaN rows for points\n"
       "the sensor cannot image (behind a pinhole, beyond a lidar's range, not finite).")
      .def(
          "pixel_ray",
          [](const Sensor& s, const Points& pixels) {
            const auto p = points2(pixels, "pixels");
            const SensorModel model(s);
            return rows_array<3>(p.size(), [&](std::size_t i) {
              return p[i].allFinite() ? pixel_ray(model, p[i]) : Eigen::Vector3d::Constant(kNaN);
            });
          },
          pyb::arg("pixels"), "Unit ray directions (n, 3), sensor frame, through pixels (n, 2); NaN rows for NaN pixels.")
      .def(
          "back_project",
          [](const Sensor& s, const Points& pixels, const Points& ranges) {
            const auto p = points2(pixels, "pixels");
            const auto r = values1(ranges, p.size(), "ranges_m");
            const SensorModel model(s);
            return rows_array<3>(p.size(), [&](std::size_t i) {
              return p[i].allFinite() && std::isfinite(r[i]) ? back_project(model, p[i], r[i])
                                                             : Eigen::Vector3d::Constant(kNaN);
            });
          },
          pyb::arg("pixels"), pyb::arg("ranges_m"),
          "Eq 16's D(u, v, D): the points (n, 3), sensor frame, metres, at distance ranges_m (n,) from the\n"
          "sensor centre along each pixel's ray (NaN rows for NaN input).")
      .def_property_readonly("image_size", [](const Sensor& s) { return image_size(SensorModel(s)); },
                             "(columns, rows) of the sensor's image.")
      .def("footprint_m", [](const Sensor& s, double range_m) { return footprint_m(SensorModel(s), range_m); },
           pyb::arg("range_m"), "The pixel's footprint (metres) at range_m.");
}

std::string pose_repr(const Rigid3& p) {
  const Eigen::Vector3d hpr = heading_pitch_roll_from_rotation(p.rotation) * 180 / M_PI;
  std::ostringstream s;
  s << "Rigid3(t=[" << p.translation.x() << ", " << p.translation.y() << ", " << p.translation.z() << "] m, hpr=[" << hpr.x()
    << ", " << hpr.y() << ", " << hpr.z() << "] deg)";
  return s.str();
}

void bind_pose(pyb::module_& m) {
  pyb::class_<Rigid3>(m, "Rigid3",
                      "A rigid motion b_from_a carrying points from frame a into frame b: x_in_b = R x_in_a + t (metres).\n"
                      "Compose right to left: c_from_a = c_from_b * b_from_a.")
      .def(pyb::init([](const pyb::object& rotation, const pyb::object& translation) {
             Rigid3 p;
             if (!rotation.is_none()) p.rotation = rotation_argument(rotation);
             if (!translation.is_none()) p.translation = fixed_vector(translation, 3, "translation");
             return checked_pose(p, "Rigid3");
           }),
           pyb::arg("rotation") = pyb::none(), pyb::arg("translation") = pyb::none(),
           "rotation: a 3x3 rotation matrix or a quaternion (w, x, y, z); translation: 3 metres. Identity by default.")
      .def_static(
          "from_heading_pitch_roll",
          [](double heading, double pitch, double roll, const pyb::object& translation) {
            if (!std::isfinite(heading) || !std::isfinite(pitch) || !std::isfinite(roll))
              value_error("from_heading_pitch_roll", "angles must be finite");
            Rigid3 p(rotation_from_heading_pitch_roll(heading, pitch, roll), Eigen::Vector3d::Zero());
            if (!translation.is_none()) p.translation = fixed_vector(translation, 3, "translation");
            return checked_pose(p, "from_heading_pitch_roll");
          },
          pyb::arg("heading"), pyb::arg("pitch") = 0.0, pyb::arg("roll") = 0.0, pyb::arg("translation") = pyb::none(),
          "Vehicle attitude R = Ry(heading) Rz(pitch) Rx(roll), radians (model frame: +x nose, +y up, +z right).")
      .def_static(
          "from_matrix",
          [](const Eigen::Matrix4d& m4) {
            if (!m4.allFinite()) value_error("from_matrix", "is not finite");
            return checked_pose(Rigid3(rotation_argument(pyb::cast(Eigen::Matrix3d(m4.topLeftCorner<3, 3>()))),
                                       m4.topRightCorner<3, 1>()),
                                "from_matrix");
          },
          pyb::arg("matrix"), "From a 4x4 homogeneous matrix (the paper's M, eq 3-4).")
      .def_property_readonly("translation", [](const Rigid3& p) { return p.translation; }, "t, metres (3,).")
      .def_property_readonly(
          "quaternion_wxyz",
          [](const Rigid3& p) { return Eigen::Vector4d(p.rotation.w(), p.rotation.x(), p.rotation.y(), p.rotation.z()); },
          "The rotation as a unit quaternion (w, x, y, z).")
      .def_property_readonly("rotation_matrix", &Rigid3::rotation_matrix, "R (3, 3).")
      .def_property_readonly("matrix", &Rigid3::matrix, "The 4x4 homogeneous matrix.")
      .def_property_readonly(
          "heading_pitch_roll", [](const Rigid3& p) { return heading_pitch_roll_from_rotation(p.rotation); },
          "(heading, pitch, roll) radians, the inverse of from_heading_pitch_roll.")
      .def("inverse", &Rigid3::inverse, "a_from_b.")
      .def("__mul__", [](const Rigid3& a, const Rigid3& b) { return a * b; }, pyb::is_operator())
      .def(
          "apply",
          [](const Rigid3& p, const Points& points) {
            const auto x = points3(points, "points");
            return rows_array<3>(x.size(), [&](std::size_t i) { return Eigen::Vector3d(p * x[i]); });
          },
          pyb::arg("points"), "x_in_b (n, 3) for points x_in_a (n, 3), metres.")
      .def("is_approx", &Rigid3::is_approx, pyb::arg("other"), pyb::arg("tol") = 1e-12,
           "Within tol metres per translation component and tol radians of rotation.")
      .def("__repr__", &pose_repr);
  m.def(
      "standoff_platform_from_world",
      [](double range_m, double heading, double depression, double pitch, double roll) {
        return standoff_platform_from_world(range_m, heading, depression, pitch, roll);
      },
      pyb::arg("range_m"), pyb::arg("heading"), pyb::arg("depression") = 0.0, pyb::arg("pitch") = 0.0,
      pyb::arg("roll") = 0.0,
      "The platform pose viewing the model from range_m metres straight ahead (sensor/rig.h): heading turns the\n"
      "model about its +y, depression (>= 0 looks down) tilts the platform; radians.");
}

void bind_sensors(pyb::module_& m) {
  auto pinhole =
      pyb::class_<Pinhole>(m, "Pinhole",
                           "A pinhole camera (eq 1): u = su X/Z + tu, v = sv Y/Z + tv (pixels; sensor frame +Z forward, +X\n"
                           "right, +Y down), with optional Brown-Conrady distortion (k1, k2, p1, p2, k3).")
          .def(pyb::init([](double su, double sv, double tu, double tv, int width, int height, const pyb::object& d) {
                 Pinhole k{su, sv, tu, tv, width, height, {}};
                 if (!d.is_none()) {
                   const Eigen::VectorXd v = fixed_vector(d, 5, "distortion (k1, k2, p1, p2, k3)");
                   k.distortion = {v[0], v[1], v[2], v[3], v[4]};
                 }
                 validate(k, "<argument>", "Pinhole");
                 return k;
               }),
               pyb::arg("su"), pyb::arg("sv"), pyb::arg("tu"), pyb::arg("tv"), pyb::arg("width"), pyb::arg("height"),
               pyb::arg("distortion") = pyb::none())
          .def_readonly("su", &Pinhole::su, "Horizontal scale factor, pixels.")
          .def_readonly("sv", &Pinhole::sv, "Vertical scale factor, pixels.")
          .def_readonly("tu", &Pinhole::tu, "Principal point column, pixels.")
          .def_readonly("tv", &Pinhole::tv, "Principal point row, pixels.")
          .def_readonly("width", &Pinhole::width)
          .def_readonly("height", &Pinhole::height)
          .def_property_readonly("distortion",
                                 [](const Pinhole& k) {
                                   const auto& d = k.distortion;
                                   return std::vector<double>{d.k1, d.k2, d.p1, d.p2, d.k3};
                                 })
          .def_property_readonly("matrix", &Pinhole::matrix, "The 3x3 matrix O of eq 1.")
          .def_property_readonly("horizontal_fov", [](const Pinhole& k) { return horizontal_fov(k); }, "Radians.")
          .def_property_readonly("vertical_fov", [](const Pinhole& k) { return vertical_fov(k); }, "Radians.")
          .def("__eq__", [](const Pinhole& a, const Pinhole& b) { return a == b; })
          .def("__repr__", [](const Pinhole& k) {
            std::ostringstream s;
            s << "Pinhole(su=" << k.su << ", sv=" << k.sv << ", tu=" << k.tu << ", tv=" << k.tv << ", " << k.width << "x"
              << k.height << ")";
            return s.str();
          });
  add_sensor_methods<Pinhole>(pinhole);

  auto lidar = pyb::class_<SpinningLidar>(m, "SpinningLidar",
                                          "A spinning lidar: one row per beam (elevation), one column per azimuth step.")
                   .def(pyb::init([](const std::vector<double>& beam_elevation_deg, int azimuth_count, double max_range_m) {
                          std::vector<double> rad;
                          for (double d : beam_elevation_deg) rad.push_back(d * M_PI / 180);
                          SpinningLidar l = SpinningLidar::full_turn(rad, azimuth_count, max_range_m);
                          l.validate();
                          return l;
                        }),
                        pyb::arg("beam_elevation_deg"), pyb::arg("azimuth_count"), pyb::arg("max_range_m") = 120.0,
                        "A full turn of azimuth_count columns; beams top first, degrees.")
                   .def_property_readonly("rows", &SpinningLidar::rows)
                   .def_property_readonly("cols", &SpinningLidar::cols)
                   .def_readonly("max_range_m", &SpinningLidar::max_range_m)
                   .def_readonly("beam_elevation_rad", &SpinningLidar::beam_elevation_rad);
  add_sensor_methods<SpinningLidar>(lidar);

  auto points = pyb::class_<UnorderedPoints>(m, "UnorderedPoints",
                                             "A range sensor of unordered points, imaged on a sphere of "
                                             "resolution_deg pixels.")
                    .def(pyb::init([](double resolution_deg, double max_range_m) {
                           UnorderedPoints u;
                           u.resolution_rad = resolution_deg * M_PI / 180;
                           u.max_range_m = max_range_m;
                           u.validate();
                           return u;
                         }),
                         pyb::arg("resolution_deg") = 0.2, pyb::arg("max_range_m") = 200.0)
                    .def_readonly("max_range_m", &UnorderedPoints::max_range_m);
  add_sensor_methods<UnorderedPoints>(points);
}

void bind_fusion(pyb::module_& m) {
  m.def(
      "map_pixels",
      [](const Pinhole& a, const Pinhole& b, const Rigid3& b_from_a, const Points& pixels, const Points& depth_m) {
        const auto p = points2(pixels, "pixels");
        std::vector<double> z = depth_m.ndim() == 0 ? std::vector<double>(p.size(), depth_m.data()[0])
                                                    : values1(depth_m, p.size(), "depth_m");
        return rows_array<2>(p.size(), [&](std::size_t i) {
          std::optional<Eigen::Vector2d> q;
          if (p[i].allFinite() && std::isfinite(z[i]) && z[i] > 0) q = map_pixel(a, b, b_from_a, p[i], z[i]);
          return q.value_or(Eigen::Vector2d::Constant(kNaN));
        });
      },
      pyb::arg("a"), pyb::arg("b"), pyb::arg("b_from_a"), pyb::arg("pixels"), pyb::arg("depth_m"),
      "Eq 19: where pixels (n, 2) of sensor a, seen at depth_m (metres along a's axis; one value or (n,)),\n"
      "fall in sensor b (pixels, (n, 2)); NaN rows behind b or for a depth that is not positive.");
  m.def(
      "pixel_map",
      [](const Pinhole& a, const Pinhole& b, const Rigid3& b_from_a, double depth_m) {
        if (!(std::isfinite(depth_m) && depth_m > 0)) value_error("depth_m", "must be positive and finite");
        const PixelMap map = constant_depth_map(a, b, b_from_a, depth_m);
        const std::vector<std::int32_t> index = map.indices();
        pyb::array_t<std::int32_t> out({map.height, map.width});
        std::copy(index.begin(), index.end(), out.mutable_data());
        return out;
      },
      pyb::arg("a"), pyb::arg("b"), pyb::arg("b_from_a"), pyb::arg("depth_m"),
      "For every pixel of a (an (a.height, a.width) int32 array), the row-major index v_b * b.width + u_b of\n"
      "the nearest pixel of b at constant depth depth_m (eq 19), or -1 outside b.");
  m.def(
      "fuse_hsv",
      [](const pyb::array& color_rgb, const pyb::array& flir, const Pinhole& color, const Pinhole& flir_sensor,
         const Rigid3& flir_from_color, const pyb::object& depth_m, const std::string& mode, double gamma) {
        if (!(gamma >= 0 && gamma <= 1)) value_error("gamma", "must be in [0, 1]");
        if (mode != "value" && mode != "saturation") value_error("mode", "must be 'value' or 'saturation'");
        const cv::Mat rgb = mat_from_array(color_rgb, CV_8UC3, "color_rgb");
        const bool sixteen = flir.dtype().is(pyb::dtype("uint16"));
        const cv::Mat f = mat_from_array(flir, sixteen ? CV_16UC1 : CV_8UC1, "flir");
        if (rgb.cols != color.width || rgb.rows != color.height)
          value_error("color_rgb", "is " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                                       ", the colour sensor " + std::to_string(color.width) + "x" + std::to_string(color.height));
        if (f.cols != flir_sensor.width || f.rows != flir_sensor.height)
          value_error("flir", "is " + std::to_string(f.cols) + "x" + std::to_string(f.rows) + ", the FLIR sensor " +
                                  std::to_string(flir_sensor.width) + "x" + std::to_string(flir_sensor.height));
        PixelMap map;
        if (pyb::isinstance<pyb::float_>(depth_m) || pyb::isinstance<pyb::int_>(depth_m)) {
          const double z = depth_m.cast<double>();
          if (!(std::isfinite(z) && z > 0)) value_error("depth_m", "must be positive and finite");
          map = constant_depth_map(color, flir_sensor, flir_from_color, z);
        } else {
          const cv::Mat depth = mat_from_array(depth_m.cast<pyb::array>(), CV_32FC1, "depth_m (per colour pixel)");
          if (depth.cols != color.width || depth.rows != color.height)
            value_error("depth_m", "a per-pixel depth must have the colour image's size");
          std::vector<float> d(depth.begin<float>(), depth.end<float>());
          map = per_pixel_depth_map(color, flir_sensor, flir_from_color, d, 100.0);
        }
        cv::Mat fused;
        {
          pyb::gil_scoped_release release;
          fused = fuse_hsv(rgb, f, map, mode == "value" ? HsvMode::value : HsvMode::saturation, gamma);
        }
        return mat_view(fused);
      },
      pyb::arg("color_rgb"), pyb::arg("flir"), pyb::arg("color"), pyb::arg("flir_sensor"), pyb::arg("flir_from_color"),
      pyb::arg("depth_m"), pyb::arg("mode") = "value", pyb::arg("gamma") = 0.4,
      "HSV fusion (eq 20-21): each colour pixel takes the FLIR pixel eq 19 maps it to at depth_m (metres: one\n"
      "value, or a float32 (height, width) map per colour pixel; NaN or <= 0 there falls back to 100 m).\n"
      "color_rgb (h, w, 3) uint8 RGB, flir (h', w') uint8 or uint16; returns (h, w, 3) uint8 RGB.");
}
}  // namespace

void bind_geometry(pyb::module_& m) {
  bind_pose(m);
  bind_sensors(m);
  bind_fusion(m);
}

}  // namespace mv::py
