// python/src/bind_sim.cc: the simulator (sim/): options, one frame in memory (images
// as numpy views, the truth), written as a frame folder, and data sets.
// Frames: W = the primary vehicle's model frame (+y up, metres); angles radians.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "geometry/error.h"
#include "model/import.h"
#include "py_common.h"
#include "scene/scene.h"
#include "sim/frame_directory.h"
#include "sim/simulate.h"

namespace mv::py {
namespace {


// A simulated frame with the models it was made of, so it can also be matched in memory.
struct PyFrame {
  SimFrame frame;
  std::vector<Model> models;
};

// Options from keyword arguments: each a field name of the class.
template <typename T>
std::unique_ptr<T> from_kwargs(const pyb::kwargs& kw) {
  auto o = std::make_unique<T>();
  pyb::object self = pyb::cast(o.get(), pyb::return_value_policy::reference);
  for (const auto& [k, v] : kw) {
    if (!pyb::hasattr(self, k)) throw pyb::type_error("unknown option '" + pyb::str(k).template cast<std::string>() + "'");
    pyb::setattr(self, k, v);
  }
  return o;
}

void bind_options(pyb::module_& m) {
  pyb::class_<SimVehicle>(m, "SimVehicle",
                          "A vehicle to simulate: a built-in (builtin) or a model file (model_path); after the first,\n"
                          "where it stands (x_m, z_m in W, heading_rad).")
      .def(pyb::init(&from_kwargs<SimVehicle>))
      .def_readwrite("builtin", &SimVehicle::builtin)
      .def_readwrite("model_path", &SimVehicle::model_path)
      .def_readwrite("x_m", &SimVehicle::x_m)
      .def_readwrite("z_m", &SimVehicle::z_m)
      .def_readwrite("heading_rad", &SimVehicle::heading_rad)
      .def_readwrite("height_above_ground_m", &SimVehicle::height_above_ground_m)
      .def_property(
          "up", [](const SimVehicle& v) { return std::string(to_string(v.import.up)); },
          [](SimVehicle& v, const std::string& a) { v.import.up = axis_argument(a, "up"); },
          "model_path's up axis ('+y' by default; Chrono meshes '+z').")
      .def_property(
          "forward", [](const SimVehicle& v) { return std::string(to_string(v.import.forward)); },
          [](SimVehicle& v, const std::string& a) { v.import.forward = axis_argument(a, "forward"); },
          "model_path's forward (nose) axis, '+x' by default.")
      .def_property(
          "metres_per_unit", [](const SimVehicle& v) { return v.import.metres_per_unit; },
          [](SimVehicle& v, double m) {
            if (!(m > 0 && std::isfinite(m))) value_error("metres_per_unit", "must be positive and finite");
            v.import.metres_per_unit = m;
          },
          "model_path's unit in metres (0.0254 for inches).");
  pyb::class_<SimOptions>(m, "SimOptions",
                          "What to simulate (sim/options.h); keyword arguments set fields by name. Assign vehicles as\n"
                          "a whole list (items are copies). validate() raises InputError naming the field.")
      .def(pyb::init(&from_kwargs<SimOptions>))
      .def_readwrite("seed", &SimOptions::seed)
      .def_readwrite("vehicles", &SimOptions::vehicles)
      .def_readwrite("range_m", &SimOptions::range_m, "Colour camera to primary vehicle, metres.")
      .def_readwrite("heading_rad", &SimOptions::heading_rad, "0: the vehicle's right side faces the sensor.")
      .def_readwrite("mast_height_m", &SimOptions::mast_height_m)
      .def_readwrite("bearing_rad", &SimOptions::bearing_rad, "Compass bearing of the line of sight (0 north).")
      .def_readwrite("time_hours", &SimOptions::time_hours, "Local solar time, [0, 24).")
      .def_readwrite("day_of_year", &SimOptions::day_of_year)
      .def_readwrite("latitude_rad", &SimOptions::latitude_rad)
      .def_property(
          "clutter", [](const SimOptions& o) { return o.clutter.trees + o.clutter.bushes + o.clutter.rocks > 0 || o.clutter.tree_line; },
          [](SimOptions& o, bool on) {
            if (!on) o.clutter = {0, 0, 0, false, o.clutter.tree_line_distance_m};
            else o.clutter = ClutterOptions{};
          },
          "Trees, bushes, rocks and a tree line (True: the defaults; False: none).")
      .def_property(
          "terrain_relief_m", [](const SimOptions& o) { return o.terrain.relief_m; },
          [](SimOptions& o, double r) { o.terrain.relief_m = r; }, "Scale of the rolling ground, metres (0: flat).")
      .def_readwrite("color_noise_dn", &SimOptions::color_noise_dn)
      .def_readwrite("thermal_bits", &SimOptions::thermal_bits)
      .def_readwrite("thermal_netd_k", &SimOptions::thermal_netd_k)
      .def_readwrite("ladar_sigma_m", &SimOptions::ladar_sigma_m)
      .def_readwrite("ladar_dropout", &SimOptions::ladar_dropout)
      .def("validate", [](const SimOptions& o) { validate(o, "<argument>"); })
      .def("dataset_frame", &dataset_frame_options, pyb::arg("index"),
           "The options of frame `index` of a data set from these: seed, vehicle, heading, range (80-150 m),\n"
           "bearing and time vary by hash of (seed, index).");
}

SceneData frame_data(const PyFrame& f) {
  SceneData d;
  d.models = f.models;
  const auto& sensors = f.frame.rig.sensors();
  d.images[sensors.at(f.frame.color_sensor).name] = f.frame.color.rgb;
  d.images[sensors.at(f.frame.thermal_sensor).name] = f.frame.thermal.image;
  d.ranges[sensors.at(f.frame.range_sensor).name] = f.frame.range.measured;
  return d;
}

void bind_frame(pyb::module_& m) {
  using FramePtr = std::shared_ptr<PyFrame>;
  pyb::class_<PyFrame, FramePtr>(m, "SimFrame",
                                 "One simulated frame in memory. Image arrays are views of the frame's buffers (no copy).")
      .def_property_readonly("color", [](const PyFrame& f) { return mat_view(f.frame.color.rgb); },
                             "(480, 720, 3) uint8 RGB.")
      .def_property_readonly("color_mask", [](const PyFrame& f) { return mat_view(f.frame.color.mask); },
                             "uint8 object ids: 0 background, i + 1 vehicle i.")
      .def_property_readonly("thermal", [](const PyFrame& f) { return mat_view(f.frame.thermal.image); },
                             "(256, 256) uint8 or uint16 FLIR counts.")
      .def_property_readonly("thermal_kelvin", [](const PyFrame& f) { return mat_view(f.frame.thermal.kelvin); },
                             "float32 apparent temperature before blur, noise and gain (truth).")
      .def_property_readonly("thermal_mask", [](const PyFrame& f) { return mat_view(f.frame.thermal.mask); })
      .def_property_readonly("range_m", [](const FramePtr& f) { return range_view(f->frame.range.measured, pyb::cast(f)); },
                             "(24, 120) float32 measured LADAR range, metres (NaN = no return).")
      .def_property_readonly("range_truth_m", [](const FramePtr& f) { return range_view(f->frame.range.truth, pyb::cast(f)); },
                             "Noise-free first-return range, metres.")
      .def_property_readonly("range_mask", [](const PyFrame& f) { return mat_view(f.frame.range.mask); })
      .def_property_readonly("range_raw", [](const PyFrame& f) { return mat_view(f.frame.range.raw); },
                             "uint16 raw counts as the sensor writes them (0 = no return).")
      .def("image_address",
           [](const PyFrame& f, const std::string& which) {
             const cv::Mat* m = which == "color" ? &f.frame.color.rgb : which == "thermal" ? &f.frame.thermal.image : nullptr;
             if (!m) throw pyb::value_error("which: 'color' or 'thermal'");
             return reinterpret_cast<std::uintptr_t>(m->data);
           },
           pyb::arg("which"), "The C++ pixel buffer's address (to check that the views share it).")
      .def_property_readonly("rig", [](const PyFrame& f) { return f.frame.rig; }, "The true rig.")
      .def_property_readonly("model_names", [](const PyFrame& f) { return f.frame.model_names; })
      .def_property_readonly("world_from_model", [](const PyFrame& f) { return f.frame.world_from_model; },
                             "True pose of each vehicle in W.")
      .def_property_readonly("model_size", [](const PyFrame& f) { return f.frame.model_size; }, "Bounding-box sizes, metres.")
      .def_property_readonly("options", [](const PyFrame& f) { return f.frame.options; })
      .def_property_readonly("depression_rad", [](const PyFrame& f) { return f.frame.depression_rad; })
      .def_property_readonly("sun_in_world", [](const PyFrame& f) { return f.frame.sun_in_world; }, "Unit, toward the sun.")
      .def_property_readonly("air_temperature_k", [](const PyFrame& f) { return f.frame.air_temperature_k; })
      .def("scene", [](const PyFrame& f, const std::string& path) { return frame_scene(f.frame, path); },
           pyb::arg("scene_path") = "scene.yaml",
           "The frame's scene (with truth) as if saved at scene_path; match it with data().")
      .def("data", [](const PyFrame& f) { return std::make_shared<SceneData>(frame_data(f)); },
           "The frame's images, range and models as SceneData (the images share the frame's buffers).")
      .def(
          "write",
          [](const PyFrame& f, const std::string& dir) {
            pyb::gil_scoped_release release;
            write_frame_directory(f.frame, dir);
          },
          pyb::arg("dir"), "Writes the frame folder (scene.yaml, images, truth); refuses a folder holding other files.");

  m.def(
      "simulate",
      [](SimOptions options) {  // by value: another thread may change the caller's meanwhile
        auto f = std::make_shared<PyFrame>();
        pyb::gil_scoped_release release;
        f->models = load_vehicle_models(options, "<argument>");
        f->frame = simulate_frame(options, f->models, "<argument>");
        return f;
      },
      pyb::arg("options") = SimOptions{}, "Simulates one frame of the paper's rig (colour, FLIR, LADAR) with its truth.");
  m.def(
      "simulate_dataset",
      [](SimOptions base, int count, const std::string& root, const pyb::object& progress) {
        validate(base, "<argument>");
        std::function<void(int)> on_frame;
        if (!progress.is_none())
          on_frame = [&progress, count](int i) {
            pyb::gil_scoped_acquire gil;
            progress(i + 1, count);
          };
        pyb::gil_scoped_release release;
        write_simulated_dataset(base, count, root, on_frame);
      },
      pyb::arg("options"), pyb::arg("count"), pyb::arg("root"), pyb::arg("progress") = pyb::none(),
      "Writes count varied frames (SimOptions.dataset_frame) as root/frame-NNNN, two in memory at a time;\n"
      "progress(done, count) after each. modelview.batch runs over the result.");
}

}  // namespace

void bind_sim(pyb::module_& m) {
  bind_options(m);
  bind_frame(m);
}

}  // namespace mv::py
