// python/src/bind_match.cc: coregistration (match/run_match.h) from Python: options
// as a dict or options file (the names `modelview match --print-options` lists), a
// progress callback, cancel from another thread, the GIL released while it runs; and
// one match-error evaluation (eq 9-15) for scripts that probe the objective.
#include <atomic>
#include <optional>
#include <mutex>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "apps/match_options_file.h"
#include "geometry/error.h"
#include "match/hypothesis.h"
#include "match/match_options.h"
#include "match/run_match.h"
#include "py_common.h"
#include "py_progress.h"

namespace mv::py {

void bind_cancel(pyb::module_& m) {
  pyb::class_<CancelToken, std::shared_ptr<CancelToken>>(
      m, "CancelToken", "Cancels a running match or recognize from another thread: token.cancel().")
      .def(pyb::init<>())
      .def("cancel", [](CancelToken& t) { t.flag.store(true); })
      .def_property_readonly("cancelled", [](const CancelToken& t) { return t.flag.load(); });
}

MatchOptions match_options_argument(const pyb::object& options) {
  MatchOptions o;
  if (options.is_none()) return o;
  if (pyb::isinstance<MatchOptions>(options)) return options.cast<MatchOptions>();
  if (pyb::isinstance<pyb::str>(options)) {
    app::apply_match_options_file(o, options.cast<std::string>());
    return o;
  }
  if (pyb::isinstance<pyb::dict>(options)) {
    for (const auto& [key, value] : flatten_options(options.cast<pyb::dict>())) set_match_option(o, key, value, "<options>");
    validate(o, "<options>");
    return o;
  }
  throw pyb::type_error("options: a dict, an options file path, a MatchOptions or None");
}

namespace {

pyb::dict terms_dict(const ErrorTerms& t) {
  pyb::dict d;
  d["total"] = t.total, d["range"] = t.range, d["color"] = t.color, d["flir"] = t.flir;
  d["range_pixels"] = t.range_pixels, d["range_unexplained"] = t.range_unexplained;
  d["color_samples"] = t.color_samples, d["flir_samples"] = t.flir_samples;
  return d;
}

pyb::object errors_dict(const std::optional<PoseErrors>& e) {
  if (!e) return pyb::none();
  pyb::dict d;
  d["position_m"] = e->position_m, d["heading_deg"] = e->heading_deg, d["rotation_deg"] = e->rotation_deg;
  d["tilt_deg"] = e->tilt_deg, d["flir_px"] = e->flir_px, d["ladar_px"] = e->ladar_px;
  return d;
}

pyb::dict params_dict(const MatchParams& p) {
  pyb::dict d;
  for (int i = 0; i < kMatchParamCount; ++i) d[match_param_name(i)] = p[i];
  return d;
}

MatchParams params_argument(const pyb::handle& value) {
  MatchParams p{};
  if (pyb::isinstance<pyb::dict>(value)) {
    for (const auto& [k, v] : value.cast<pyb::dict>()) {
      const auto i = match_param_from_name(pyb::str(k).cast<std::string>());
      if (!i) throw InputError("<argument>", "params", "unknown parameter '" + pyb::str(k).cast<std::string>() + "'");
      p[*i] = v.cast<double>();
      if (!std::isfinite(p[*i])) value_error("params", "'" + pyb::str(k).cast<std::string>() + "' is not finite");
    }
    return p;
  }
  const Eigen::VectorXd v = fixed_vector(value, kMatchParamCount, "params (12 numbers: dx .. color_sv_scale)");
  for (int i = 0; i < kMatchParamCount; ++i) p[i] = v[i];
  return p;
}

struct PyMatchResult {
  MatchResult result;
  std::string model_name;
};

// One match-error function at a scene's pose: what the search minimises.
struct ErrorFunction {
  ErrorFunction(const Scene& scene, const SceneData& data, const MatchOptions& options)
      : inputs(match_inputs(scene, data, options.model)),
        start(Hypothesis::from_rig(inputs.rig, inputs.world_from_model)),
        predictor(matched_predictor(data.models.at(options.model), start, options)),
        error(predictor, start, inputs.data, options.error) {}
  MatchInputs inputs;
  Hypothesis start;
  FeaturePredictor predictor;
  MatchError error;
};

void bind_options(pyb::module_& m) {
  pyb::class_<MatchOptions>(m, "MatchOptions",
                            "Every tunable of a match by name (docs/matching.md); modelview.match_options builds one.")
      .def("get",
           [](const MatchOptions& o, const std::string& key) {
             for (const auto& f : match_option_fields())
               if (f.key == key) return f.get(o);
             throw InputError("<argument>", key, "unknown match option");
           },
           pyb::arg("key"), "The value as text.")
      .def("set",
           [](MatchOptions& o, const std::string& key, const pyb::handle& value) {
             set_match_option(o, key, option_text(value), "<argument>");
             validate(o, "<argument>");
           },
           pyb::arg("key"), pyb::arg("value"))
      .def("to_dict",
           [](const MatchOptions& o) {
             pyb::dict d;
             for (const auto& f : match_option_fields()) d[pyb::str(f.key)] = f.get(o);
             return d;
           },
           "{dotted key: value as text}, every field.")
      .def_property_readonly("text", [](const MatchOptions& o) { return match_options_text(o); },
                             "A complete options file of these options.");
  m.def("match_options", &match_options_argument, pyb::arg("options") = pyb::none(),
        "MatchOptions from a dict (dotted or nested keys: {'init': 'perturb', 'coarse': {'blur_px': 2}}), an options\n"
        "file path, or None (the defaults). Unknown keys and values out of range raise InputError naming them.");
  m.def(
      "match_option_fields",
      [] {
        pyb::list out;
        for (const auto& f : match_option_fields()) {
          pyb::dict d;
          d["key"] = f.key, d["doc"] = f.doc, d["default"] = f.get(MatchOptions{});
          out.append(d);
        }
        return out;
      },
      "Every option: key, doc (with its unit), default.");
}

void bind_result(pyb::module_& m) {
  pyb::class_<PyMatchResult, std::shared_ptr<PyMatchResult>>(m, "MatchResult", "What a match found.")
      .def_property_readonly("scene", [](const PyMatchResult& r) { return r.result.scene; },
                             "The input scene with the refined rig and the match record.")
      .def_property_readonly("rig", [](const PyMatchResult& r) { return r.result.rig; }, "The refined rig.")
      .def_property_readonly("verdict", [](const PyMatchResult& r) { return std::string(to_string(r.result.confidence.verdict)); },
                             "'matched', 'ambiguous' or 'no match'.")
      .def_property_readonly("reason", [](const PyMatchResult& r) { return r.result.confidence.reason; })
      .def_property_readonly("record", [](const PyMatchResult& r) {
             const MatchRecord rec = match_record(r.result, r.model_name);
             pyb::dict d;
             d["model"] = rec.model, d["verdict"] = rec.verdict, d["reason"] = rec.reason, d["ambiguous_in"] = rec.ambiguous_in;
             d["sigma"] = rec.sigma, d["terms"] = rec.terms, d["errors"] = rec.errors;
             return d;
           },
           "The result scene's match record: sigma per parameter in the success rule's units (m, deg, px), terms, errors.")
      .def_property_readonly("errors", [](const PyMatchResult& r) { return errors_dict(r.result.errors); },
                             "Against the scene's truth (position_m, heading_deg, rotation_deg, tilt_deg, flir_px, ladar_px), or None.")
      .def_property_readonly("start_errors", [](const PyMatchResult& r) { return errors_dict(r.result.start_errors); })
      .def_property_readonly("terms", [](const PyMatchResult& r) { return terms_dict(r.result.search.terms); },
                             "The match error's terms at the result, [0, 1].")
      .def_property_readonly("start_terms", [](const PyMatchResult& r) { return terms_dict(r.result.search.start_terms); })
      .def_property_readonly("params", [](const PyMatchResult& r) { return params_dict(r.result.search.params); },
                             "The result relative to the start (metres, radians, fractions).")
      .def_property_readonly("offsets_px",
                             [](const PyMatchResult& r) {
                               pyb::dict d;
                               d["flir"] = r.result.offsets_px.flir, d["ladar"] = r.result.offsets_px.ladar;
                               return d;
                             },
                             "FLIR and LADAR offsets relative to colour, pixels at the object's depth (NaN when absent).")
      .def_property_readonly("success", [](const PyMatchResult& r) -> pyb::object {
             if (!r.result.errors) return pyb::none();
             const bool flir = std::isfinite(r.result.offsets_px.flir.x()), ladar = std::isfinite(r.result.offsets_px.ladar.x());
             return pyb::bool_(within_success_rule(*r.result.errors, flir, ladar));
           },
           "The coregistration success rule against the truth (docs/matching.md), or None without truth.")
      .def_property_readonly("evaluations", [](const PyMatchResult& r) { return r.result.search.evaluations; })
      .def_property_readonly("cancelled", [](const PyMatchResult& r) { return r.result.search.cancelled; },
                             "A cancel reached the match before it returned: the result is the best found by then.")
      .def_property_readonly("seconds", [](const PyMatchResult& r) { return r.result.seconds; })
      .def("save",
           [](const PyMatchResult& r, const std::string& path) {
             require_not_an_input(r.result.scene, path, false);
             save_match_result(r.result, path);
           },
           pyb::arg("path"), "Writes the result scene atomically; refused when path is a file the scene reads.");
}

void bind_run(pyb::module_& m) {
  m.def(
      "match",
      [](const Scene& scene, const pyb::object& options, const std::shared_ptr<SceneData>& data, const pyb::object& progress,
         const std::shared_ptr<CancelToken>& cancel) {
        const MatchOptions o = match_options_argument(options);
        auto out = std::make_shared<PyMatchResult>();
        if (o.model < scene.models.size()) out->model_name = scene.models[o.model].name;
        ProgressRelay relay(progress, cancel);
        TraceSink sink;
        if (!progress.is_none())
          sink = [&relay](const TraceStep& s) {
            relay.report([&] {
              pyb::dict d;
              d["step"] = s.step, d["phase"] = s.phase, d["evaluations"] = s.evaluations, d["total"] = s.terms.total;
              return d;
            });
          };
        // Copies, so another Python thread may change the originals while this runs.
        const Scene scene_copy = scene;
        const std::optional<SceneData> data_copy = data ? std::optional<SceneData>(*data) : std::nullopt;
        {
          pyb::gil_scoped_release release;
          out->result = data_copy ? run_match(scene_copy, *data_copy, o, sink, relay.flag())
                                  : run_match(scene_copy, o, sink, relay.flag());
        }
        relay.rethrow();
        return out;
      },
      pyb::arg("scene"), pyb::arg("options") = pyb::none(), pyb::arg("data") = nullptr, pyb::arg("progress") = pyb::none(),
      pyb::arg("cancel") = nullptr,
      "Coregisters the scene's model with its data (modelview match): options a dict, an options file or\n"
      "MatchOptions; data the scene's SceneData (loaded from its files when None); progress(step dict) on each\n"
      "accepted step (step, phase, evaluations, total); cancel a CancelToken another thread may set. The GIL is\n"
      "released while it runs; an exception raised by progress cancels the match and is raised here.");

  pyb::class_<ErrorFunction, std::shared_ptr<ErrorFunction>>(
      m, "MatchErrorFunction",
      "The match error (eq 9-15) around the scene's pose: what the search minimises. params are relative to\n"
      "that pose: dx, dy, dz (m, platform frame), dheading, dpitch, droll (rad), flir_dx, flir_dy, ladar_dx,\n"
      "ladar_dy (m), color_su_scale, color_sv_scale.")
      .def(pyb::init([](const Scene& scene, const std::shared_ptr<SceneData>& data, const pyb::object& options) {
             const MatchOptions o = match_options_argument(options);
             const Scene scene_copy = scene;
             const std::optional<SceneData> data_copy = data ? std::optional<SceneData>(*data) : std::nullopt;
             pyb::gil_scoped_release release;
             return std::make_shared<ErrorFunction>(scene_copy, data_copy ? *data_copy : load_scene_data(scene_copy), o);
           }),
           pyb::arg("scene"), pyb::arg("data") = nullptr, pyb::arg("options") = pyb::none())
      .def(
          "__call__",
          [](const ErrorFunction& f, const pyb::handle& params) {
            const MatchParams p = params_argument(params);
            pyb::gil_scoped_release release;
            return f.error.evaluate(p).total;
          },
          pyb::arg("params"), "The total error at params (12 numbers, or a dict of names).")
      .def(
          "terms",
          [](const ErrorFunction& f, const pyb::handle& params) { return terms_dict(f.error.evaluate(params_argument(params))); },
          pyb::arg("params"), "Every term at params.");
  m.def(
      "match_param_names",
      [] {
        std::vector<std::string> names;
        for (int i = 0; i < kMatchParamCount; ++i) names.push_back(match_param_name(i));
        return names;
      },
      "The 12 match parameters in order.");
}

}  // namespace

void bind_match(pyb::module_& m) {
  bind_cancel(m);
  bind_options(m);
  bind_result(m);
  bind_run(m);
}

}  // namespace mv::py
