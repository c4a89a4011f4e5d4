// python/src/bind_recognize.cc: recognition (match/recognize_scene.h, `modelview
// recognize`): which library model is where in a scene, ranked, with verdicts.
// Frames: W, metres; headings radians.
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "geometry/error.h"
#include "match/recognize_scene.h"
#include "py_common.h"
#include "py_progress.h"

namespace mv::py {
namespace {

SceneRecognitionOptions recognition_options(const pyb::object& options) {
  SceneRecognitionOptions o;
  if (options.is_none()) return o;
  if (!pyb::isinstance<pyb::dict>(options)) throw pyb::type_error("options: a dict or None");
  for (const auto& [key, value] : options.cast<pyb::dict>()) {
    const std::string k = pyb::str(key).cast<std::string>();
    if (k == "top_k") o.top_k = value.cast<int>();
    else if (k == "refine") o.refine = value.cast<int>();
    else if (k == "threads") o.threads = value.cast<int>();
    else if (k == "max_range_m") o.max_range_m = value.cast<double>();
    else if (k == "range_noise_m") o.range_noise_m = value.cast<double>();
    else if (k == "cameras") o.cameras = value.cast<bool>();
    else if (k == "coregister") o.coregister = value.cast<int>();
    else
      throw InputError("<options>", k,
                       "unknown recognize option (known: top_k, refine, threads, max_range_m, range_noise_m, cameras, coregister)");
  }
  o.validate();
  return o;
}

std::string library_spec(const pyb::object& library) {
  if (pyb::isinstance<pyb::str>(library)) return library.cast<std::string>();
  std::string spec;
  for (const auto& item : library) spec += (spec.empty() ? "" : ",") + pyb::str(item).cast<std::string>();
  return spec;
}

struct PyRecognition {
  Scene scene;
  std::vector<ModelEntry> entries;
  Recognition recognition;
};

pyb::dict candidate_dict(const RecognizedCandidate& c) {
  pyb::dict det;
  det["centre"] = c.detection.centre, det["length_m"] = c.detection.length_m, det["width_m"] = c.detection.width_m;
  det["height_m"] = c.detection.height_m, det["heading_rad"] = c.detection.heading_rad, det["points"] = c.detection.points;
  pyb::list ranked;
  for (const auto& h : c.ranked) {
    pyb::dict d;
    d["model"] = h.name, d["library_index"] = h.model, d["world_from_model"] = h.world_from_model, d["error"] = h.error;
    d["refined"] = h.refined, d["coregistered"] = h.coregistered, d["see_through"] = h.see_through;
    ranked.append(d);
  }
  pyb::dict d;
  d["detection"] = det, d["ranked"] = ranked, d["verdict"] = to_string(c.verdict), d["reason"] = c.reason;
  d["identity_margin"] = c.identity_margin, d["region_points"] = c.region_points;
  return d;
}

}  // namespace

void bind_recognize(pyb::module_& m) {
  pyb::class_<PyRecognition, std::shared_ptr<PyRecognition>>(m, "Recognition", "Which model is where: the ranked candidates.")
      .def_property_readonly("verdict", [](const PyRecognition& r) { return std::string(to_string(r.recognition.verdict)); },
                             "'matched' when any candidate is, else 'ambiguous' when any is, else 'no match'.")
      .def_property_readonly("candidates",
                             [](const PyRecognition& r) {
                               pyb::list out;
                               for (const auto& c : r.recognition.candidates) out.append(candidate_dict(c));
                               return out;
                             },
                             "Nearest first: {detection, ranked [{model, world_from_model, error, ...}], verdict, reason,\n"
                             "identity_margin}.")
      .def_property_readonly("cancelled", [](const PyRecognition& r) { return r.recognition.cancelled; })
      .def_property_readonly("fits", [](const PyRecognition& r) { return r.recognition.fits; })
      .def_property_readonly("seconds",
                             [](const PyRecognition& r) {
                               pyb::dict d;
                               d["prepare"] = r.recognition.seconds_prepare, d["detect"] = r.recognition.seconds_detect;
                               d["screen"] = r.recognition.seconds_screen, d["refine"] = r.recognition.seconds_refine;
                               return d;
                             })
      .def(
          "scene",
          [](const PyRecognition& r, const std::vector<int>& choice) {
            return scene_with_hypotheses(r.scene, r.entries, r.recognition, choice);
          },
          pyb::arg("choice") = std::vector<int>{},
          "The scene with its models replaced by one hypothesis per candidate: choice[k] the rank shown at\n"
          "candidate k (-1 none); empty: each matched or ambiguous candidate's best.");

  m.def(
      "recognize",
      [](const Scene& scene, const pyb::object& library, const pyb::object& options, const std::shared_ptr<SceneData>& data,
         const pyb::object& progress, const std::shared_ptr<CancelToken>& cancel) {
        const SceneRecognitionOptions o = recognition_options(options);
        const std::string spec = library_spec(library);
        auto out = std::make_shared<PyRecognition>();
        out->scene = scene;
        ProgressRelay relay(progress, cancel);
        RecognitionMonitor monitor;
        monitor.cancel = relay.flag();
        if (!progress.is_none())
          monitor.on_event = [&relay](const RecognitionEvent& e) {
            relay.report([&] {
              pyb::dict d;
              d["stage"] = to_string(e.stage), d["candidate"] = e.candidate, d["model"] = e.model;
              d["error"] = e.error, d["done"] = e.done, d["total"] = e.total;
              return d;
            });
          };
        const std::optional<SceneData> data_copy = data ? std::optional<SceneData>(*data) : std::nullopt;  // see match
        {
          pyb::gil_scoped_release release;
          out->entries = model_library_entries(spec);
          const std::vector<Model> models = load_library_models(out->entries, spec);
          const SceneData loaded = data_copy ? SceneData{} : load_scene_data(out->scene);
          out->recognition = recognize_in_scene(out->scene, data_copy ? *data_copy : loaded, out->entries, models, o, monitor);
        }
        relay.rethrow();
        return out;
      },
      pyb::arg("scene"), pyb::arg("library"), pyb::arg("options") = pyb::none(), pyb::arg("data") = nullptr,
      pyb::arg("progress") = pyb::none(), pyb::arg("cancel") = nullptr,
      "Recognition (modelview recognize): library a folder, a library file, or a list of model files and\n"
      "'builtin:NAME's; options {top_k, refine, threads, max_range_m, range_noise_m, cameras, coregister};\n"
      "progress(event dict: stage, candidate, model, error, done, total) from the worker threads; cancel a\n"
      "CancelToken. The GIL is released while it runs.");
}

}  // namespace mv::py
