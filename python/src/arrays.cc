// python/src/arrays.cc: numpy conversions (py_common.h).
#include <cmath>
#include <sstream>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "py_common.h"

namespace mv::py {

void value_error(const std::string& what, const std::string& problem) {
  throw pyb::value_error(what + ": " + problem);
}

Rigid3 checked_pose(const Rigid3& pose, const std::string& what) {
  if (auto problem = pose_problem(pose)) throw InputError("<argument>", what, *problem);
  return pose;
}

void require_not_an_input(const Scene& scene, const std::string& path, bool overwrite_scene_file) {
  std::vector<std::string> inputs = scene.input_files();
  if (overwrite_scene_file && !scene.path.empty())
    std::erase(inputs, scene.path);  // input_files() lists the scene file as its path
  require_output_distinct(path, inputs, "path");
}

Axis axis_argument(const std::string& text, const std::string& what) {
  const auto a = axis_from_string(text);
  if (!a) value_error(what, "expected +x, -x, +y, -y, +z or -z, got '" + text + "'");
  return *a;
}

namespace {
std::string shape_text(const pyb::array& a) {
  std::ostringstream s;
  s << "(";
  for (pyb::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

std::string dtype_of_depth(int depth) {
  switch (depth) {
    case CV_8U: return "uint8";
    case CV_8S: return "int8";
    case CV_16U: return "uint16";
    case CV_16S: return "int16";
    case CV_32S: return "int32";
    case CV_32F: return "float32";
    case CV_64F: return "float64";
  }
  return "";
}
}  // namespace

pyb::object mat_view(const cv::Mat& mat) {
  if (mat.empty()) return pyb::none();
  const std::string dtype = dtype_of_depth(mat.depth());
  if (dtype.empty()) throw std::logic_error("mat_view: unsupported OpenCV depth");
  // The capsule owns a Mat header sharing the buffer (OpenCV's reference count), so
  // the pixels live as long as the array, whoever else lets go of them.
  auto* keep = new cv::Mat(mat);
  pyb::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  std::vector<pyb::ssize_t> shape{mat.rows, mat.cols};
  std::vector<pyb::ssize_t> strides{static_cast<pyb::ssize_t>(mat.step[0]), static_cast<pyb::ssize_t>(mat.elemSize())};
  if (mat.channels() > 1) {
    shape.push_back(mat.channels());
    strides.push_back(static_cast<pyb::ssize_t>(mat.elemSize1()));
  }
  return pyb::array(pyb::dtype(dtype), shape, strides, keep->data, owner);
}

cv::Mat mat_from_array(const pyb::array& array, int cv_type, const std::string& what) {
  const int channels = CV_MAT_CN(cv_type);
  const std::string want_dtype = dtype_of_depth(CV_MAT_DEPTH(cv_type));
  if (!array.dtype().is(pyb::dtype(want_dtype)))
    value_error(what, "expected dtype " + want_dtype + ", got " + std::string(pyb::str(array.dtype())));
  const bool shape_ok = channels == 1 ? array.ndim() == 2 : array.ndim() == 3 && array.shape(2) == channels;
  if (!shape_ok)
    value_error(what, "expected shape (height, width" + (channels == 1 ? std::string(")") : ", " + std::to_string(channels) + ")") +
                          ", got " + shape_text(array));
  if (array.shape(0) < 1 || array.shape(1) < 1 || array.shape(0) > 16384 || array.shape(1) > 16384)
    value_error(what, "each side must be within [1, 16384] pixels, got " + shape_text(array));
  auto contiguous = pyb::array::ensure(array, pyb::array::c_style);
  cv::Mat view(static_cast<int>(array.shape(0)), static_cast<int>(array.shape(1)), cv_type,
               const_cast<void*>(contiguous.data()));
  return view.clone();
}

pyb::array range_view(const RangeImage& r, pyb::handle owner) {
  return pyb::array_t<float>({r.height, r.width},
                             {static_cast<pyb::ssize_t>(r.width * sizeof(float)), static_cast<pyb::ssize_t>(sizeof(float))},
                             r.range_m.data(), owner);
}

pyb::dict cloud_views(const PointCloud& c, pyb::handle owner) {
  pyb::dict d;
  d["points"] = record_view<float>(c.points.data(), c.points.size(), sizeof(Eigen::Vector3f), 0, 3, owner);
  d["intensity"] = record_view<float>(c.intensity.data(), c.intensity.size(), sizeof(float), 0, 0, owner);
  d["ring"] = record_view<int>(c.ring.data(), c.ring.size(), sizeof(int), 0, 0, owner);
  d["time_s"] = record_view<double>(c.time_s.data(), c.time_s.size(), sizeof(double), 0, 0, owner);
  return d;
}

namespace {
template <int Cols>
std::vector<Eigen::Matrix<double, Cols, 1>> rows_of(
    const pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>& a, const std::string& what) {
  const bool single = a.ndim() == 1 && a.shape(0) == Cols;
  if (!single && !(a.ndim() == 2 && a.shape(1) == Cols))
    value_error(what, "expected shape (n, " + std::to_string(Cols) + ") or (" + std::to_string(Cols) + ",), got " + shape_text(a));
  const std::size_t n = single ? 1 : static_cast<std::size_t>(a.shape(0));
  std::vector<Eigen::Matrix<double, Cols, 1>> out(n);
  const double* p = a.data();
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < Cols; ++c) out[i][c] = p[i * Cols + c];
  return out;
}
}  // namespace

std::vector<Eigen::Vector3d> points3(const pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>& a,
                                     const std::string& what) {
  return rows_of<3>(a, what);
}

std::vector<Eigen::Vector2d> points2(const pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>& a,
                                     const std::string& what) {
  return rows_of<2>(a, what);
}

std::vector<double> values1(const pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>& a, std::size_t n,
                            const std::string& what) {
  if (a.ndim() > 1 || static_cast<std::size_t>(a.size()) != n)
    value_error(what, "expected " + std::to_string(n) + " values, got shape " + shape_text(a));
  return std::vector<double>(a.data(), a.data() + n);
}

Eigen::VectorXd fixed_vector(const pyb::handle& value, int size, const std::string& what) {
  // ensure() gives an empty array (and clears Python's error) for what cannot convert.
  const auto a = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>::ensure(value);
  if (!a || a.ndim() != 1 || a.shape(0) != size)
    value_error(what, "expected " + std::to_string(size) + " numbers");
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) {
    v[i] = a.data()[i];
    if (!std::isfinite(v[i])) value_error(what, "entry " + std::to_string(i) + " is not finite");
  }
  return v;
}

std::string option_text(const pyb::handle& value) {
  if (pyb::isinstance<pyb::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (pyb::isinstance<pyb::int_>(value) || pyb::isinstance<pyb::float_>(value) || pyb::isinstance<pyb::str>(value))
    return pyb::str(value).cast<std::string>();
  throw pyb::type_error("option values must be bool, int, float or str, got " +
                        pyb::str(value.get_type().attr("__name__")).cast<std::string>());
}

std::vector<std::pair<std::string, std::string>> flatten_options(const pyb::dict& d, const std::string& prefix) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [k, v] : d) {
    if (!pyb::isinstance<pyb::str>(k)) throw pyb::type_error("option names must be str");
    const std::string key = prefix + k.cast<std::string>();
    if (pyb::isinstance<pyb::dict>(v)) {
      auto inner = flatten_options(v.cast<pyb::dict>(), key + ".");
      out.insert(out.end(), inner.begin(), inner.end());
    } else {
      out.emplace_back(key, option_text(v));
    }
  }
  return out;
}

}  // namespace mv::py
