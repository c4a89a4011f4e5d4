// python/src/bind_predict.cc: feature prediction for a pose (predict/features.h): the
// visible silhouette and internal edges as image segments, and the range samples.
// Results are numpy views of the C++ result (no copy), so a call costs the prediction
// and little more (docs/python.md has the overhead figures).
#include <mutex>
#include <type_traits>
#include <utility>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "predict/features.h"
#include "py_common.h"

namespace mv::py {
namespace {

static_assert(sizeof(EdgeKind) == sizeof(std::int32_t), "EdgeKind is viewed as int32");

// A predictor with its own workspace, so repeated calls do not allocate scratch
// memory; the mutex lets several Python threads share one (each call takes it).
struct Predictor {
  explicit Predictor(const Model& model) : predictor(model) {}
  Predictor(const Model& model, const Model& surface_model) : predictor(model, surface_model) {}
  FeaturePredictor predictor;
  PredictionWorkspace workspace;
  std::mutex mutex;
  // The last surface sample count: each call's fresh result (Python may keep the previous
  // one) reserves that much, so it is not grown by repeated reallocation (predict_edges
  // reserves its own).
  std::size_t last_samples = 0;
};

// One field of every record as a view: (n, cols), or (n,) for cols 0, with the records'
// stride; `field` gives the field's first scalar in a record.
template <typename Record, typename Field>
pyb::array field_view(const std::vector<Record>& records, Field field, int cols, pyb::handle owner) {
  using T = std::remove_cv_t<std::remove_pointer_t<decltype(field(std::declval<const Record&>()))>>;
  static const Record probe{};
  const auto offset = static_cast<std::size_t>(reinterpret_cast<const char*>(field(probe)) -
                                               reinterpret_cast<const char*>(&probe));
  return record_view<T>(records.data(), records.size(), sizeof(Record), offset, cols, owner);
}

void bind_edges(pyb::module_& m) {
  using EdgesPtr = std::shared_ptr<PredictedEdges>;
  pyb::class_<PredictedEdges, EdgesPtr>(m, "PredictedEdges",
                                        "Visible model edge runs for one sensor and pose. Arrays (one row per run) are\n"
                                        "read-only views of the result.")
      .def("__len__", [](const PredictedEdges& e) { return e.edges.size(); })
      .def_property_readonly("a_pixel", [](const EdgesPtr& e) { return field_view(e->edges, [](const PredictedEdge& r) { return r.a_pixel.data(); }, 2, pyb::cast(e)); },
                             "(n, 2) segment start, pixels (eq 8).")
      .def_property_readonly("b_pixel", [](const EdgesPtr& e) { return field_view(e->edges, [](const PredictedEdge& r) { return r.b_pixel.data(); }, 2, pyb::cast(e)); },
                             "(n, 2) segment end, pixels.")
      .def_property_readonly("a_world", [](const EdgesPtr& e) { return field_view(e->edges, [](const PredictedEdge& r) { return r.a_in_world.data(); }, 3, pyb::cast(e)); },
                             "(n, 3) segment start, world frame, metres.")
      .def_property_readonly("b_world", [](const EdgesPtr& e) { return field_view(e->edges, [](const PredictedEdge& r) { return r.b_in_world.data(); }, 3, pyb::cast(e)); })
      .def_property_readonly("outward_normal", [](const EdgesPtr& e) { return field_view(e->edges, [](const PredictedEdge& r) { return r.outward_normal_pixel.data(); }, 2, pyb::cast(e)); },
                             "(n, 2) unit image normal away from the model's interior side.")
      .def_property_readonly("edge", [](const EdgesPtr& e) { return field_view(e->edges, [](const PredictedEdge& r) { return &r.edge; }, 0, pyb::cast(e)); },
                             "(n,) int32 index into Model.edges.")
      .def_property_readonly("s", [](const EdgesPtr& e) { return field_view(e->edges, [](const PredictedEdge& r) { return &r.s0; }, 2, pyb::cast(e)); },
                             "(n, 2) where the run lies on its model edge, 0 <= s0 <= s1 <= 1.")
      .def_property_readonly("kind",
                             [](const EdgesPtr& e) {
                               return field_view(e->edges, [](const PredictedEdge& r) {
                                 return reinterpret_cast<const std::int32_t*>(&r.kind);
                               }, 0, pyb::cast(e));
                             },
                             "(n,) int32: 0 silhouette, 1 internal.")
      .def_readonly("hidden_edges", &PredictedEdges::hidden_edges)
      .def_readonly("behind_sensor", &PredictedEdges::behind_sensor)
      .def_readonly("rays_cast", &PredictedEdges::rays_cast);

  using SamplesPtr = std::shared_ptr<SampledSurface>;
  pyb::class_<SampledSurface, SamplesPtr>(m, "SampledSurface",
                                          "The model hit through each range pixel centre (one row per hit pixel, row-major);\n"
                                          "read-only views.")
      .def("__len__", [](const SampledSurface& s) { return s.samples.size(); })
      .def_readonly("width", &SampledSurface::width)
      .def_readonly("height", &SampledSurface::height)
      .def_property_readonly("uv", [](const SamplesPtr& s) { return field_view(s->samples, [](const SurfaceSample& r) { return &r.u; }, 2, pyb::cast(s)); },
                             "(n, 2) int32 range pixel (column, row).")
      .def_property_readonly("p_world", [](const SamplesPtr& s) { return field_view(s->samples, [](const SurfaceSample& r) { return r.p_in_world.data(); }, 3, pyb::cast(s)); },
                             "(n, 3) hit points, world frame, metres.")
      .def_property_readonly("p_sensor", [](const SamplesPtr& s) { return field_view(s->samples, [](const SurfaceSample& r) { return r.p_in_sensor.data(); }, 3, pyb::cast(s)); },
                             "(n, 3) the same in the range sensor's frame.")
      .def_property_readonly("range_m", [](const SamplesPtr& s) { return field_view(s->samples, [](const SurfaceSample& r) { return &r.range_m; }, 0, pyb::cast(s)); },
                             "(n,) distance from the sensor centre, metres (eq 13's D).")
      .def_property_readonly("face", [](const SamplesPtr& s) { return field_view(s->samples, [](const SurfaceSample& r) { return &r.face; }, 0, pyb::cast(s)); })
      .def_property_readonly("surface", [](const SamplesPtr& s) { return field_view(s->samples, [](const SurfaceSample& r) { return &r.surface; }, 0, pyb::cast(s)); })
      .def_readonly("rays_cast", &SampledSurface::rays_cast);
}

void bind_predictor(pyb::module_& m) {
  pyb::class_<Predictor, std::shared_ptr<Predictor>>(
      m, "Predictor",
      "Predicts a model's visible features for any pose (paper section 3.3): builds its ray-tracing BVH once.\n"
      "Poses: sensor_from_world (x_in_sensor = sensor_from_world * x_in_world) and world_from_model, metres.")
      .def(pyb::init([](const std::shared_ptr<Model>& model, const std::shared_ptr<Model>& surface_model) {
             if (!model) throw pyb::value_error("model: None is not a model");
             pyb::gil_scoped_release release;
             return surface_model ? std::make_shared<Predictor>(*model, *surface_model) : std::make_shared<Predictor>(*model);
           }),
           pyb::arg("model"), pyb::arg("surface_model") = nullptr,
           "Edges from model; range samples from surface_model when given (the same object, same frame).")
      .def(
          "predict_edges",
          [](Predictor& p, const Pinhole& sensor, const Rigid3& sensor_from_world, const Rigid3& world_from_model) {
            auto out = std::make_shared<PredictedEdges>();
            pyb::gil_scoped_release release;
            std::lock_guard lock(p.mutex);
            p.predictor.predict_edges(sensor, sensor_from_world, world_from_model, EdgePredictionOptions{}, p.workspace, *out);
            return out;
          },
          pyb::arg("sensor"), pyb::arg("sensor_from_world"), pyb::arg("world_from_model") = Rigid3(),
          "The visible silhouette and internal edge runs (clipped by ray casting), projected by eq 8.")
      .def(
          "sample_surface",
          [](Predictor& p, const Pinhole& range_sensor, const Rigid3& range_from_world, const Rigid3& world_from_model) {
            auto out = std::make_shared<SampledSurface>();
            pyb::gil_scoped_release release;
            std::lock_guard lock(p.mutex);
            out->samples.reserve(p.last_samples);
            p.predictor.sample_surface(range_sensor, range_from_world, world_from_model, SurfaceSampleOptions{}, p.workspace, *out);
            p.last_samples = out->samples.size();
            return out;
          },
          pyb::arg("range_sensor"), pyb::arg("range_from_world"), pyb::arg("world_from_model") = Rigid3(),
          "One ray per range pixel centre; the pixels whose ray hits the model.");
}

}  // namespace

void bind_predict(pyb::module_& m) {
  bind_edges(m);
  bind_predictor(m);
}

}  // namespace mv::py
