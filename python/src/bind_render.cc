// python/src/bind_render.cc: any display of the catalog (view/display_catalog.h)
// rendered headless (EGL) to a numpy image, as `modelview render` does.
#include <cmath>
#include <mutex>
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "apps/render_common.h"
#include "geometry/error.h"
#include "gl/renderer.h"
#include "py_common.h"
#include "view/scene_views.h"

namespace mv::py {
namespace {

// One headless GL context; the mutex keeps two Python threads from drawing at once
// (each render makes the context current on the calling thread).
struct PyRenderer {
  explicit PyRenderer(int samples) : renderer(samples) {}
  HeadlessRenderer renderer;
  std::mutex mutex;
};

ViewOptions view_options(const pyb::kwargs& kw) {
  ViewOptions o;
  constexpr double kDeg = M_PI / 180;
  auto finite = [](const pyb::handle& v, const std::string& name) {
    const double x = v.cast<double>();
    if (!std::isfinite(x)) value_error(name, "must be finite");
    return x;
  };
  for (const auto& [key, value] : kw) {
    const std::string k = pyb::str(key).cast<std::string>();
    if (k == "azimuth_deg") o.azimuth = finite(value, k) * kDeg;
    else if (k == "elevation_deg") o.elevation = finite(value, k) * kDeg;
    else if (k == "distance_m") {
      o.distance = finite(value, k);
      if (!(*o.distance > 0)) value_error(k, "must be positive");
    } else if (k == "point_of_interest") {
      const Eigen::VectorXd p = fixed_vector(value, 3, k);
      o.point_of_interest = Eigen::Vector3d(p[0], p[1], p[2]);
    } else if (k == "gamma") {
      o.gamma = finite(value, k);
      if (!(o.gamma >= 0 && o.gamma <= 1)) value_error(k, "must be in [0, 1]");
    } else if (k == "fusion_depth_m") {
      o.fusion_depth_m = finite(value, k);
      if (!(*o.fusion_depth_m > 0)) value_error(k, "must be positive");
    } else if (k == "constant_depth") o.fusion_per_pixel_depth = !value.cast<bool>();
    else if (k == "zoom_to_model") o.zoom_to_model = value.cast<bool>();
    else if (k == "palette") o.range.palette = app::load_palette_argument(value.cast<std::string>());
    else if (k == "thermal_palette") o.thermal_palette = app::load_palette_argument(value.cast<std::string>());
    else
      throw InputError("<argument>", k,
                       "unknown view option (known: azimuth_deg, elevation_deg, distance_m, point_of_interest, gamma, "
                       "fusion_depth_m, constant_depth, zoom_to_model, palette, thermal_palette)");
  }
  return o;
}

pyb::object render_display(PyRenderer& r, const SceneViews& views, const std::string& name, const pyb::object& width,
                           const pyb::object& height, const pyb::kwargs& kw) {
  ViewOptions o = view_options(kw);
  if (!width.is_none()) o.width = width.cast<int>();
  if (!height.is_none()) o.height = height.cast<int>();
  if (o.width < 1 || o.height < 1 || o.width > 8192 || o.height > 8192)
    value_error("width/height", "each must be within [1, 8192] pixels");
  // The display is built with the GIL held (another thread may move the views' rig);
  // the GL drawing, which reads the display alone, without it.
  const Display d = views.build(name, o);
  auto [w, h] = app::output_size(d, o);
  if (!width.is_none() && !height.is_none()) w = o.width, h = o.height;
  cv::Mat image;
  {
    pyb::gil_scoped_release release;
    std::lock_guard lock(r.mutex);
    image = r.renderer.render(d, w, h);
  }
  return mat_view(image);
}

}  // namespace

void bind_render(pyb::module_& m) {
  m.def(
      "displays",
      [] {
        pyb::list out;
        for (const auto& d : SceneViews::catalog()) {
          pyb::dict e;
          e["name"] = d.name, e["title"] = d.title, e["needs"] = d.needs, e["three_d"] = d.three_d();
          out.append(e);
        }
        return out;
      },
      "The display catalog: name, title, needs (the sensor data it needs), three_d.");

  pyb::class_<SceneViews, std::shared_ptr<SceneViews>>(
      m, "Views", "Every display of one scene: loads its data once and predicts the model's features for the rig.")
      .def(pyb::init([](const Scene& scene, const std::shared_ptr<SceneData>& data) {
             Scene scene_copy = scene;
             std::optional<SceneData> data_copy = data ? std::optional<SceneData>(*data) : std::nullopt;
             pyb::gil_scoped_release release;
             return data_copy ? std::make_shared<SceneViews>(std::move(scene_copy), std::move(*data_copy))
                              : std::make_shared<SceneViews>(std::move(scene_copy));
           }),
           pyb::arg("scene"), pyb::arg("data") = nullptr)
      .def("unavailable_reason", &SceneViews::unavailable_reason, pyb::arg("display"),
           "Why a display cannot be built from this scene, or ''.")
      .def_property_readonly("rig", &SceneViews::rig)
      .def(
          "set_rig",
          [](SceneViews& v, const Rig& rig) { v.set_rig(rig); },  // with the GIL: renders build from it
          pyb::arg("rig"), "Moves the rig (pose, offsets) and re-predicts the features.")
      .def_property_readonly("model_depth", &SceneViews::model_depth, "The primary model's depth, colour frame, metres.");

  pyb::class_<PyRenderer, std::shared_ptr<PyRenderer>>(m, "Renderer",
                                                       "A headless OpenGL renderer (EGL; Mesa's llvmpipe without a GPU).")
      .def(pyb::init([](int samples) {
             if (samples < 1 || samples > 16) value_error("samples", "must be within [1, 16]");
             return std::make_shared<PyRenderer>(samples);
           }),
           pyb::arg("samples") = 4)
      .def_property_readonly("description", [](const PyRenderer& r) { return r.renderer.description(); })
      .def("render", &render_display, pyb::arg("views"), pyb::arg("display"), pyb::arg("width") = pyb::none(),
           pyb::arg("height") = pyb::none(),
           "The display as (h, w, 3) uint8 RGB, row 0 at the top. Image displays keep their image's size (the\n"
           "LADAR upscaled) unless width and height are both given; 3-D views default to 1280 x 720. View options\n"
           "as keywords: azimuth_deg, elevation_deg, distance_m, point_of_interest (W, m), gamma, fusion_depth_m,\n"
           "constant_depth, zoom_to_model, palette, thermal_palette.");
}

}  // namespace mv::py
