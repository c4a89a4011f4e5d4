// python/src/py_common.h
// What the binding files share: numpy conversions with their checks, and one
// function per file that adds its part to the module (module.cc calls them in order).
//
// Arrays out: images and per-point data are numpy views of ModelView's own buffers
// where the layout allows (no copy; the array keeps its owner alive); small
// results (a pose, a 3x3 matrix) are copies. Arrays in: shapes and dtypes are
// checked and a wrong one is a ValueError naming the argument, never a crash.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "geometry/rigid3.h"
#include "model/import.h"
#include "scene/scene.h"
#include "sensor/point_cloud.h"
#include "sensor/range_image.h"

namespace mv::py {
namespace pyb = pybind11;

// Binders, in the order module.cc calls them (later ones use earlier ones' classes).
void bind_geometry(pyb::module_& m);
void bind_model(pyb::module_& m);
void bind_scene(pyb::module_& m);
void bind_sim(pyb::module_& m);
void bind_predict(pyb::module_& m);
void bind_match(pyb::module_& m);
void bind_recognize(pyb::module_& m);
void bind_render(pyb::module_& m);
void bind_io(pyb::module_& m);

// A cv::Mat as a numpy array sharing its pixels (no copy): shape (rows, cols) or
// (rows, cols, channels), dtype from the depth. The array holds a reference to the
// Mat's buffer, so it stays valid after the Mat's owner is gone. An empty Mat gives None.
pyb::object mat_view(const cv::Mat& mat);

// A numpy image as a cv::Mat of `cv_type` (CV_8UC3, CV_8UC1, CV_16UC1, ...), copied.
// Throws ValueError naming `what` for another dtype, shape or channel count.
cv::Mat mat_from_array(const pyb::array& array, int cv_type, const std::string& what);

// A strided (n, cols) view of `cols` contiguous scalars at byte `offset` inside each of
// `n` records `stride` bytes apart starting at `base_ptr`; `owner` is kept alive. Read-only.
template <typename T>
pyb::array_t<T> record_view(const void* base_ptr, std::size_t n, std::size_t stride, std::size_t offset, int cols,
                            pyb::handle owner) {
  const auto* p = reinterpret_cast<const T*>(static_cast<const char*>(base_ptr) + offset);
  std::vector<pyb::ssize_t> shape{static_cast<pyb::ssize_t>(n)}, strides{static_cast<pyb::ssize_t>(stride)};
  if (cols > 0) {
    shape.push_back(cols);
    strides.push_back(sizeof(T));
  }
  pyb::array_t<T> a(shape, strides, n == 0 ? nullptr : p, owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

// A range image as an (h, w) float32 view (metres, NaN = no return), `owner` kept alive; writable.
pyb::array range_view(const RangeImage& image, pyb::handle owner);
// A cloud's per-point fields as read-only views, `owner` kept alive: points (n, 3)
// float32 (metres, the cloud's frame), intensity (n,), ring (n,) and time_s (n,), each
// empty when the cloud has none.
pyb::dict cloud_views(const PointCloud& cloud, pyb::handle owner);

// (n, 3) float64 points from any array-like of that shape; ValueError naming `what`
// otherwise (NaN entries are passed on: the callee says what they give).
std::vector<Eigen::Vector3d> points3(const pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>& a,
                                     const std::string& what);
// (n, 2) float64 pixels; ValueError as points3.
std::vector<Eigen::Vector2d> points2(const pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>& a,
                                     const std::string& what);
// (n,) float64 values; ValueError unless it has `n` entries.
std::vector<double> values1(const pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>& a,
                            std::size_t n, const std::string& what);
// A fixed-size vector from a sequence or array of `size` finite numbers; ValueError naming `what`.
Eigen::VectorXd fixed_vector(const pyb::handle& value, int size, const std::string& what);

// A Python scalar or str as the text a ModelView option parser reads ("true", "0.5").
std::string option_text(const pyb::handle& value);
// A nested dict of options flattened to dotted keys ({"coarse": {"blur_px": 2}} gives
// "coarse.blur_px"), values as option_text; TypeError for a key that is not a str.
std::vector<std::pair<std::string, std::string>> flatten_options(const pyb::dict& d, const std::string& prefix = "");

// An axis from text ("+z"); ValueError naming `what` otherwise.
Axis axis_argument(const std::string& text, const std::string& what);

// `pose` when pose_problem finds nothing (finite, within 10 km); InputError("<argument>",
// what, problem) otherwise.
Rigid3 checked_pose(const Rigid3& pose, const std::string& what);

// Refuses (InputError naming `path`) an output that is one of `scene`'s data or model
// files, or its own scene file unless `overwrite_scene_file`: nothing a scene reads is
// replaced by accident.
void require_not_an_input(const Scene& scene, const std::string& path, bool overwrite_scene_file);

// An (n, K) float64 array whose row i is row(i), an Eigen K-vector.
template <int K, typename Row>
pyb::array_t<double> rows_array(std::size_t n, Row&& row) {
  pyb::array_t<double> out({static_cast<pyb::ssize_t>(n), static_cast<pyb::ssize_t>(K)});
  auto o = out.template mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix<double, K, 1> r = row(i);
    for (int k = 0; k < K; ++k) o(i, k) = r[k];
  }
  return out;
}

// Raises ValueError(what + ": " + problem).
[[noreturn]] void value_error(const std::string& what, const std::string& problem);

}  // namespace mv::py
