// python/src/bind_model.cc: models (model/model.h) from files (meshes, BRL-CAD .asc),
// the built-ins, their parts, and the reduced feature model (model/reduce.h).
// Model frame: +x nose, +y up, +z right, metres.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "cad/brlcad_model.h"
#include "geometry/error.h"
#include "model/builtin.h"
#include "model/import.h"
#include "model/model.h"
#include "model/reduce.h"
#include "py_common.h"

namespace mv::py {
namespace {

const char* role_name(ThermalRole r) {
  switch (r) {
    case ThermalRole::passive: return "passive";
    case ThermalRole::engine: return "engine";
    case ThermalRole::exhaust: return "exhaust";
    case ThermalRole::running_gear: return "running_gear";
    case ThermalRole::glass: return "glass";
  }
  return "passive";
}


}  // namespace

void bind_model(pyb::module_& m) {
  using ModelPtr = std::shared_ptr<Model>;
  pyb::class_<Model, ModelPtr>(m, "Model",
                               "A CAD model as a boundary representation: vertices, planar faces (triangulated), edges\n"
                               "between faces, and surfaces (parts) with materials. Model frame: +x nose, +y up, +z right;\n"
                               "metres. Arrays are read-only views of the model (no copy) where noted.")
      .def_readonly("name", &Model::name)
      .def_property_readonly(
          "vertices",
          [](const ModelPtr& model) {
            return record_view<double>(model->vertices.data(), model->vertices.size(), sizeof(Eigen::Vector3d), 0, 3,
                                       pyb::cast(model));
          },
          "(n, 3) float64 vertex positions, metres (a view).")
      .def_property_readonly(
          "edges",
          [](const ModelPtr& model) {
            return record_view<int>(model->edges.data(), model->edges.size(), sizeof(Edge), 0, 2, pyb::cast(model));
          },
          "(e, 2) int32 vertex indices of each edge (a view).")
      .def_property_readonly(
          "edge_faces",
          [](const ModelPtr& model) {
            return record_view<int>(model->edges.data(), model->edges.size(), sizeof(Edge), offsetof(Edge, face_a), 2,
                                    pyb::cast(model));
          },
          "(e, 2) int32 faces on either side of each edge; -1 for a boundary edge (a view).")
      .def_property_readonly(
          "triangles",
          [](const Model& model) {
            pyb::array_t<int> out({static_cast<pyb::ssize_t>(model.triangle_count()), pyb::ssize_t(4)});
            auto o = out.mutable_unchecked<2>();
            pyb::ssize_t row = 0;
            for (std::size_t f = 0; f < model.faces.size(); ++f)
              for (const auto& t : model.faces[f].triangles) {
                o(row, 0) = t[0], o(row, 1) = t[1], o(row, 2) = t[2], o(row, 3) = static_cast<int>(f);
                ++row;
              }
            return out;
          },
          "(t, 4) int32: each triangle's three vertex indices (counter-clockwise seen from outside) and its face.")
      .def_property_readonly(
          "face_normals",
          [](const Model& model) {
            pyb::array_t<double> out({static_cast<pyb::ssize_t>(model.faces.size()), pyb::ssize_t(3)});
            auto o = out.mutable_unchecked<2>();
            for (std::size_t f = 0; f < model.faces.size(); ++f)
              for (int k = 0; k < 3; ++k) o(f, k) = model.faces[f].normal[k];
            return out;
          },
          "(f, 3) unit outward face normals, model frame.")
      .def_property_readonly(
          "face_surfaces",
          [](const Model& model) {
            pyb::array_t<int> out(static_cast<pyb::ssize_t>(model.faces.size()));
            for (std::size_t f = 0; f < model.faces.size(); ++f) out.mutable_data()[f] = model.faces[f].surface;
            return out;
          },
          "(f,) int32: each face's surface (part) index.")
      .def_property_readonly(
          "surfaces",
          [](const Model& model) {
            pyb::list parts;
            for (const auto& s : model.surfaces) {
              pyb::dict d;
              d["name"] = s.name;
              d["thermal_role"] = role_name(s.material.thermal_role);
              d["albedo"] = s.material.albedo;
              d["emissivity"] = s.material.emissivity;
              d["solar_absorptivity"] = s.material.solar_absorptivity;
              d["internal_heat_k"] = s.material.internal_heat_k;
              parts.append(d);
            }
            return parts;
          },
          "The parts: a list of dicts (name, thermal_role, albedo (linear RGB), emissivity, solar_absorptivity,\n"
          "internal_heat_k kelvin above ambient).")
      .def_property_readonly("bbox_min", &Model::bbox_min, "Axis-aligned bounds, model frame, metres.")
      .def_property_readonly("bbox_max", &Model::bbox_max)
      .def_property_readonly("size", &Model::size, "bbox_max - bbox_min, metres.")
      .def_property_readonly("face_count", [](const Model& model) { return model.faces.size(); })
      .def_property_readonly("triangle_count", &Model::triangle_count)
      .def("__repr__", [](const Model& model) {
        const Eigen::Vector3d s = model.size();
        return "Model('" + model.name + "', " + std::to_string(model.faces.size()) + " faces, " +
               std::to_string(model.edges.size()) + " edges, " + std::to_string(s.x()) + " x " + std::to_string(s.y()) +
               " x " + std::to_string(s.z()) + " m)";
      });

  m.def("builtin_model_names", &builtin_model_names, "Names of the built-in models (builtin_model).");
  m.def(
      "builtin_model", [](const std::string& name) { return std::make_shared<Model>(builtin_model(name)); },
      pyb::arg("name"), "A built-in vehicle model by name (InputError naming the known ones otherwise).");
  m.def(
      "load_model",
      [](const std::string& path, const pyb::object& up, const pyb::object& forward, const pyb::object& metres_per_unit,
         bool recentre, const std::string& object, const pyb::object& cache_dir) {
        ImportOptions o = import_defaults_for(path);
        if (!up.is_none()) o.up = axis_argument(up.cast<std::string>(), "up");
        if (!forward.is_none()) o.forward = axis_argument(forward.cast<std::string>(), "forward");
        if (!metres_per_unit.is_none()) {
          o.metres_per_unit = metres_per_unit.cast<double>();
          if (!(o.metres_per_unit > 0 && std::isfinite(o.metres_per_unit)))
            value_error("metres_per_unit", "must be positive and finite");
        }
        o.recentre = recentre;
        o.object = object;
        if (!cache_dir.is_none()) o.brlcad_cache_dir = cache_dir.cast<std::string>();
        pyb::gil_scoped_release release;
        return std::make_shared<Model>(load_model_file(path, o));
      },
      pyb::arg("path"), pyb::arg("up") = pyb::none(), pyb::arg("forward") = pyb::none(),
      pyb::arg("metres_per_unit") = pyb::none(), pyb::arg("recentre") = false, pyb::arg("object") = "",
      pyb::arg("cache_dir") = pyb::none(),
      "A model from a mesh file (OBJ, PLY, STL, glTF, ... through assimp) or a BRL-CAD .asc database\n"
      "(object: the top object to evaluate). up/forward: the file's axes ('+z', ...; the format's defaults\n"
      "otherwise); metres_per_unit: 0.0254 for inches; cache_dir: where evaluated BRL-CAD booleans are kept\n"
      "(default ~/.cache/modelview/brlcad; '' for none). InputError naming the file for anything unreadable.");
  m.def(
      "reduce_model",
      [](const Model& model, double footprint_m, double tolerance_footprints, double min_part_footprints) {
        ReductionOptions o;
        o.footprint_m = footprint_m;
        o.tolerance_footprints = tolerance_footprints;
        o.min_part_footprints = min_part_footprints;
        o.validate();
        ReductionReport report;
        std::shared_ptr<Model> reduced;
        {
          pyb::gil_scoped_release release;
          reduced = std::make_shared<Model>(reduce_model(model, o, &report));
        }
        pyb::dict r;
        r["triangles_before"] = report.triangles_before, r["triangles_after"] = report.triangles_after;
        r["faces_before"] = report.faces_before, r["faces_after"] = report.faces_after;
        r["edges_before"] = report.edges_before, r["edges_after"] = report.edges_after;
        r["parts_dropped"] = report.parts_dropped, r["reduced"] = report.reduced;
        return pyb::make_tuple(reduced, r);
      },
      pyb::arg("model"), pyb::arg("footprint_m"), pyb::arg("tolerance_footprints") = 0.25,
      pyb::arg("min_part_footprints") = 2.0,
      "The feature model for a sensor whose pixel covers footprint_m metres (model/reduce.h): simplified to\n"
      "tolerance_footprints of surface deviation, parts smaller than min_part_footprints dropped. Returns\n"
      "(model, report dict).");
}

}  // namespace mv::py
