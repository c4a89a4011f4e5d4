// python/src/bind_scene.cc: the rig (sensor/rig.h: the coupled network of eq 3-7),
// scenes (scene/scene.h: load, build from parts, edit, save) and their data in memory
// (images, range images and lidar sweeps as numpy views, no copy).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "geometry/error.h"
#include "py_common.h"
#include "scene/scene.h"

namespace mv::py {
namespace {

std::size_t sensor_index(const Rig& rig, const pyb::handle& which) {
  if (pyb::isinstance<pyb::str>(which)) {
    const std::string name = which.cast<std::string>();
    if (auto i = rig.find(name)) return *i;
    std::string known;
    for (const auto& s : rig.sensors()) known += (known.empty() ? "" : ", ") + s.name;
    throw InputError("<argument>", "sensor", "no sensor '" + name + "' (the rig has: " + known + ")");
  }
  const auto i = which.cast<long long>();
  if (i < 0 || static_cast<std::size_t>(i) >= rig.sensors().size())
    throw pyb::index_error("sensor index " + std::to_string(i) + " is outside [0, " + std::to_string(rig.sensors().size()) + ")");
  return static_cast<std::size_t>(i);
}

std::size_t model_index(const Scene& scene, const pyb::handle& which) {
  if (pyb::isinstance<pyb::str>(which)) {
    const std::string name = which.cast<std::string>();
    for (std::size_t i = 0; i < scene.models.size(); ++i)
      if (scene.models[i].name == name) return i;
    throw InputError("<argument>", "model", "the scene has no model '" + name + "'");
  }
  const auto i = which.cast<long long>();
  if (i < 0 || static_cast<std::size_t>(i) >= scene.models.size())
    throw pyb::index_error("model index " + std::to_string(i) + " is outside [0, " + std::to_string(scene.models.size()) + ")");
  return static_cast<std::size_t>(i);
}

pyb::object truth_dict(const Scene& scene) {
  if (!scene.truth) return pyb::none();
  pyb::dict d;
  d["platform_from_world"] = scene.truth->platform_from_world;
  d["sensor_from_platform"] = scene.truth->sensor_from_platform;
  d["world_from_model"] = scene.truth->world_from_model;
  return d;
}

pyb::object match_dict(const Scene& scene) {
  if (!scene.match) return pyb::none();
  const MatchRecord& r = *scene.match;
  pyb::dict d;
  d["model"] = r.model, d["verdict"] = r.verdict, d["reason"] = r.reason, d["ambiguous_in"] = r.ambiguous_in;
  d["sigma"] = r.sigma, d["terms"] = r.terms, d["errors"] = r.errors;
  return d;
}

void bind_rig(pyb::module_& m) {
  pyb::enum_<SensorKind>(m, "SensorKind", "What a sensor records: colour, thermal (FLIR) or range.")
      .value("color", SensorKind::color)
      .value("thermal", SensorKind::thermal)
      .value("range", SensorKind::range);
  pyb::enum_<RigMode>(m, "RigMode",
                      "constrained: the paper's rig, every mounting a pure XY translation (eq 4-6); full: any mounting.")
      .value("constrained", RigMode::constrained)
      .value("full", RigMode::full);

  pyb::class_<RigSensor>(m, "RigSensor", "One sensor of a rig: name, kind, imaging model and mounting (sensor_from_platform).")
      .def(pyb::init([](std::string name, SensorKind kind, SensorModel model, const Rigid3& sensor_from_platform) {
             RigSensor s;
             s.name = std::move(name), s.kind = kind, s.model = std::move(model);
             s.sensor_from_platform = checked_pose(sensor_from_platform, "sensor_from_platform");
             validate(s.model, "<argument>", s.name);
             return s;
           }),
           pyb::arg("name"), pyb::arg("kind"), pyb::arg("model"), pyb::arg("sensor_from_platform") = Rigid3())
      .def_readonly("name", &RigSensor::name)
      .def_readonly("kind", &RigSensor::kind)
      .def_readonly("model", &RigSensor::model, "A Pinhole, SpinningLidar or UnorderedPoints.")
      .def_readonly("sensor_from_platform", &RigSensor::sensor_from_platform, "The mounting, metres.");

  pyb::class_<Rig>(m, "Rig",
                   "The coupled transform network of paper section 5.2: x_in_sensor = sensor_from_platform *\n"
                   "platform_from_world * x_in_world (eq 3). Setting one sensor's pose moves the platform so every\n"
                   "sensor-to-sensor transform is kept. Sensors are named by index or name.")
      .def(pyb::init<RigMode>(), pyb::arg("mode") = RigMode::constrained)
      .def_static("fort_carson", &fort_carson_rig, "The paper's rig (Table 1): color, flir, ladar.")
      .def_property_readonly("mode", &Rig::mode)
      .def("add_sensor", &Rig::add_sensor, pyb::arg("sensor"), "Adds a sensor; returns its index.")
      .def_property_readonly("sensors", &Rig::sensors)
      .def_property_readonly("sensor_names",
                             [](const Rig& r) {
                               std::vector<std::string> names;
                               for (const auto& s : r.sensors()) names.push_back(s.name);
                               return names;
                             })
      .def("sensor", [](const Rig& r, const pyb::handle& w) { return r.sensor(sensor_index(r, w)); }, pyb::arg("sensor"))
      .def_property("platform_from_world", &Rig::platform_from_world, &Rig::set_platform_from_world,
                    "R_W, T_W of eq 4: the world (model) frame in the platform frame, metres.")
      .def("sensor_from_world", [](const Rig& r, const pyb::handle& w) { return r.sensor_from_world(sensor_index(r, w)); },
           pyb::arg("sensor"), "M_{W,A} (eq 3-4).")
      .def(
          "set_sensor_from_world",
          [](Rig& r, const pyb::handle& w, const Rigid3& pose) { r.set_sensor_from_world(sensor_index(r, w), pose); },
          pyb::arg("sensor"), pyb::arg("sensor_from_world"),
          "Sets M_{W,A}; the platform moves so every sensor-to-sensor transform stays (the coupled network).")
      .def(
          "sensor_from_sensor",
          [](const Rig& r, const pyb::handle& b, const pyb::handle& a) {
            return r.sensor_from_sensor(sensor_index(r, b), sensor_index(r, a));
          },
          pyb::arg("b"), pyb::arg("a"), "M_{A,B} = b_from_a (eq 5-6).")
      .def("xy_offset", [](const Rig& r, const pyb::handle& w) { return r.xy_offset(sensor_index(r, w)); },
           pyb::arg("sensor"), "The mounting's XY translation T_{A,x}, T_{A,y} (metres; the sensor sits at minus it).")
      .def(
          "set_xy_offset",
          [](Rig& r, const pyb::handle& w, const pyb::object& xy) {
            const Eigen::VectorXd v = fixed_vector(xy, 2, "xy_offset");
            r.set_xy_offset(sensor_index(r, w), Eigen::Vector2d(v[0], v[1]));
          },
          pyb::arg("sensor"), pyb::arg("xy_m"))
      .def(
          "set_sensor_from_platform",
          [](Rig& r, const pyb::handle& w, const Rigid3& p) { r.set_sensor_from_platform(sensor_index(r, w), p); },
          pyb::arg("sensor"), pyb::arg("sensor_from_platform"))
      .def(
          "set_intrinsics", [](Rig& r, const pyb::handle& w, const Pinhole& k) { r.set_intrinsics(sensor_index(r, w), k); },
          pyb::arg("sensor"), pyb::arg("pinhole"));
}

void bind_scene_class(pyb::module_& m) {
  pyb::class_<ModelEntry>(m, "ModelEntry", "A scene's model: name, source (builtin:NAME or a file) and pose in W.")
      .def_readonly("name", &ModelEntry::name)
      .def_readonly("source", &ModelEntry::source)
      .def_readonly("world_from_model", &ModelEntry::world_from_model, "Metres.");

  pyb::class_<Scene>(m, "Scene",
                     "A scene file in memory (docs/scene-format.md): the rig's sensors, their data files, the models\n"
                     "and their poses in the world frame W, and the truth when known. Edit it through set_rig (the\n"
                     "coupled network), set_model_pose, add_sensor and add_model; save writes it atomically.")
      .def(pyb::init([](RigMode mode) {
             Scene s;
             s.rig_mode = mode;
             return s;
           }),
           pyb::arg("rig_mode") = RigMode::constrained, "An empty scene (no sensors, no models).")
      .def_static("load", &load_scene, pyb::arg("path"), "Reads and validates a scene file (InputError naming the key).")
      .def_static("parse", &parse_scene, pyb::arg("yaml_text"), pyb::arg("path_for_messages") = "<yaml>")
      .def_readwrite("path", &Scene::path, "The file it came from; relative data paths resolve against its folder.")
      .def_readonly("rig_mode", &Scene::rig_mode)
      .def_property(
          "platform_from_world", [](const Scene& s) { return s.platform_from_world; },
          [](Scene& s, const Rigid3& p) { s.platform_from_world = checked_pose(p, "platform_from_world"); })
      .def("rig", &Scene::rig, "The rig of the scene's sensors at its platform_from_world (a copy).")
      .def("set_rig", &Scene::set_rig, pyb::arg("rig"),
           "Writes a rig's platform_from_world and sensors (mountings, models) back; same sensors, same order.")
      .def_property_readonly("sensor_names",
                             [](const Scene& s) {
                               std::vector<std::string> names;
                               for (const auto& e : s.sensors) names.push_back(e.sensor.name);
                               return names;
                             })
      .def(
          "data_file",
          [](const Scene& s, const std::string& name) {
            const auto i = s.find_sensor(name);
            if (!i) throw InputError("<argument>", "sensor", "the scene has no sensor '" + name + "'");
            return s.sensors[*i].data_file.empty() ? std::string() : s.resolve(s.sensors[*i].data_file);
          },
          pyb::arg("sensor"), "The sensor's data file, resolved ('' for none).")
      .def(
          "add_sensor",
          [](Scene& s, const RigSensor& sensor, const std::string& data_file) {
            Scene trial = s;
            trial.sensors.push_back(SensorEntry{sensor, data_file, RangeUnits{}});
            (void)trial.rig();  // validates the sensor against the rig (duplicates, constrained mountings)
            s = std::move(trial);
          },
          pyb::arg("sensor"), pyb::arg("data_file") = "",
          "Adds a sensor and its data file (relative to the scene's folder, or absolute; '' for none).")
      .def_property_readonly("models", [](const Scene& s) { return s.models; })
      .def(
          "add_model",
          [](Scene& s, const std::string& name, const std::string& source, const Rigid3& world_from_model) {
            for (const auto& e : s.models)
              if (e.name == name) throw InputError("<argument>", "name", "the scene has a model '" + name + "' already");
            if (name.empty()) throw InputError("<argument>", "name", "must not be empty");
            ModelEntry e;
            e.name = name, e.source = source, e.world_from_model = checked_pose(world_from_model, "world_from_model");
            if (source.rfind("builtin:", 0) != 0) e.import = import_defaults_for(source);
            s.models.push_back(std::move(e));
          },
          pyb::arg("name"), pyb::arg("source"), pyb::arg("world_from_model") = Rigid3(),
          "Adds a model: source 'builtin:NAME' or a model file (relative to the scene's folder or absolute).")
      .def(
          "set_model_pose",
          [](Scene& s, const pyb::handle& which, const Rigid3& pose) {
            s.models[model_index(s, which)].world_from_model = checked_pose(pose, "world_from_model");
          },
          pyb::arg("model"), pyb::arg("world_from_model"))
      .def_property_readonly("truth", &truth_dict,
                             "None, or a dict: platform_from_world, sensor_from_platform {name: Rigid3}, world_from_model [Rigid3].")
      .def_property_readonly("match_record", &match_dict,
                             "What modelview match wrote (verdict, reason, sigma, terms, errors), or None.")
      .def("input_files", &Scene::input_files, "Every file this scene reads, resolved.")
      .def("to_yaml", [](const Scene& s) { return to_yaml(s); })
      .def(
          "save",
          [](const Scene& s, const std::string& path, bool overwrite_scene_file) {
            require_not_an_input(s, path, overwrite_scene_file);
            const Scene copy = s;  // another thread may edit s meanwhile
            pyb::gil_scoped_release release;
            save_scene(copy, path);
          },
          pyb::arg("path"), pyb::arg("overwrite_scene_file") = false,
          "Writes the scene atomically; relative paths are rewritten for the new folder. Refused (InputError):\n"
          "a path that is one of its data or model files, or its own file unless overwrite_scene_file.")
      .def("__repr__", [](const Scene& s) {
        return "Scene('" + s.path + "', " + std::to_string(s.sensors.size()) + " sensors, " + std::to_string(s.models.size()) +
               " models)";
      });
  m.def("default_scene", &default_scene, "The built-in default: the paper's rig and the APC at 100 m (no data).");
  m.def("preset_scene", [](const std::string& name) { return preset_scene(name); }, pyb::arg("name"),
        "A named built-in scene ('fort-carson' is default_scene()).");
  m.def("load_model_library", &load_model_library, pyb::arg("path"), "A model library file's entries.");
}

void bind_scene_data(pyb::module_& m) {
  using DataPtr = std::shared_ptr<SceneData>;
  pyb::class_<SceneData, DataPtr>(m, "SceneData",
                                  "A scene's models and sensor data in memory. images, ranges and clouds are numpy views\n"
                                  "of these buffers (no copy); images are writable, and a write is what a later match or\n"
                                  "render of this data sees.")
      .def(pyb::init<>(), "Empty: fill it with set_image, set_range and set_models (a scene built from arrays).")
      .def_property_readonly(
          "images",
          [](const DataPtr& d) {
            pyb::dict out;
            for (const auto& [name, mat] : d->images) out[pyb::str(name)] = mat_view(mat);
            return out;
          },
          "{sensor name: (h, w, 3) uint8 RGB or (h, w) uint8/uint16 thermal}, views.")
      .def(
          "image_address",
          [](const SceneData& d, const std::string& name) {
            auto it = d.images.find(name);
            if (it == d.images.end()) throw InputError("<argument>", "sensor", "no image for '" + name + "'");
            return reinterpret_cast<std::uintptr_t>(it->second.data);
          },
          pyb::arg("sensor"), "The address of the image's pixel buffer in C++ (to check that views share it).")
      .def_property_readonly(
          "ranges",
          [](const DataPtr& d) {
            pyb::dict out;
            for (const auto& [name, r] : d->ranges) out[pyb::str(name)] = range_view(r, pyb::cast(d));
            return out;
          },
          "{sensor name: (h, w) float32 range in metres, NaN = no return}, views.")
      .def_property_readonly(
          "clouds",
          [](const DataPtr& d) {
            pyb::dict out;
            for (const auto& [name, c] : d->clouds) out[pyb::str(name)] = cloud_views(c, pyb::cast(d));
            return out;
          },
          "{sensor name: {points (n, 3) float32 in the lidar's frame (metres), intensity, ring, time_s}}, read-only views.")
      .def_property_readonly(
          "models",
          [](const SceneData& d) {
            std::vector<std::shared_ptr<Model>> out;
            for (const auto& model : d.models) out.push_back(std::make_shared<Model>(model));
            return out;
          },
          "The scene's models (copies), in Scene.models order.")
      .def(
          "set_image",
          [](SceneData& d, const std::string& name, const pyb::array& image) {
            const int type = image.ndim() == 3 ? CV_8UC3 : image.dtype().is(pyb::dtype("uint16")) ? CV_16UC1 : CV_8UC1;
            d.images[name] = mat_from_array(image, type, "image '" + name + "'");
          },
          pyb::arg("sensor"), pyb::arg("image"), "A colour (h, w, 3) uint8 RGB or thermal (h, w) uint8/uint16 image, copied.")
      .def(
          "set_range",
          [](SceneData& d, const std::string& name, const pyb::array& range_m) {
            const cv::Mat r = mat_from_array(range_m, CV_32FC1, "range '" + name + "'");
            RangeImage img;
            img.width = r.cols, img.height = r.rows;
            img.range_m.assign(r.begin<float>(), r.end<float>());
            for (float& x : img.range_m)
              if (!(x > 0) || !std::isfinite(x)) x = std::numeric_limits<float>::quiet_NaN();
            d.ranges[name] = std::move(img);
          },
          pyb::arg("sensor"), pyb::arg("range_m"), "A (h, w) float32 range image in metres (NaN, <= 0: no return), copied.")
      .def(
          "set_models",
          [](SceneData& d, const std::vector<std::shared_ptr<Model>>& models) {
            d.models.clear();
            for (const auto& p : models) {
              if (!p) throw pyb::value_error("models: None is not a model");
              d.models.push_back(*p);
            }
          },
          pyb::arg("models"), "One model per scene model, in order (copied).");
  m.def(
      "load_scene_data",
      [](const Scene& scene) {
        const Scene copy = scene;
        pyb::gil_scoped_release release;
        return std::make_shared<SceneData>(load_scene_data(copy));
      },
      pyb::arg("scene"), "Loads every model and data file of the scene (InputError naming the file that fails).");
}

}  // namespace

void bind_scene(pyb::module_& m) {
  bind_rig(m);
  bind_scene_class(m);
  bind_scene_data(m);
}

}  // namespace mv::py
