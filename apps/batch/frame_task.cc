#include "apps/batch/frame_task.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "geometry/error.h"
#include "match/lidar_scene_fit.h"
#include "match/run_match.h"

namespace mv::batch {
namespace {

using json = nlohmann::json;

// A number for JSON: non-finite values (an unmeasured sigma) become null.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json vec(const Eigen::Vector3d& v) { return json::array({number(v.x()), number(v.y()), number(v.z())}); }

json pose(const Rigid3& p) {
  return {{"translation_m", vec(p.translation)}, {"heading_pitch_roll_deg", vec(heading_pitch_roll_from_rotation(p.rotation) * (180 / M_PI))}};
}

json number_map(const std::map<std::string, double>& m) {
  json out = json::object();
  for (const auto& [k, v] : m) out[k] = number(v);
  return out;
}

// The lidar fit's success rule (docs/lidar-fit.md): centre within 0.3 m, heading within 5 degrees.
bool lidar_success(const GroundPoseError& e) { return e.centre_m <= 0.3 && e.heading_deg <= 5; }

json match_record_of(const Scene& scene, const SceneData& data, const MatchOptions& options) {
  json fits = json::array();
  if (has_lidar(scene)) {
    for (const LidarModelFit& f : fit_scene_to_lidar(scene, data, options.init, options.seed)) {
      json r = {{"model", f.model},
                {"verdict", to_string(f.fit.confidence.verdict)},
                {"reason", f.fit.confidence.reason},
                {"error", number(f.fit.error)},
                {"world_from_model", pose(f.fit.world_from_model)},
                {"sigma", {{"x_m", number(f.fit.confidence.sigma[0])}, {"z_m", number(f.fit.confidence.sigma[2])},
                           {"heading_deg", number(f.fit.confidence.sigma[3])}}}};
      if (f.truth) {
        r["errors"] = {{"centre_m", number(f.error.centre_m)}, {"heading_deg", number(f.error.heading_deg)}};
        r["success"] = lidar_success(f.error);
      }
      fits.push_back(std::move(r));
    }
    return fits;
  }
  const MatchResult m = run_match(scene, data, options);
  const MatchRecord rec = match_record(m, scene.models.empty() ? "" : scene.models.front().name);
  json r = {{"model", rec.model},
            {"verdict", rec.verdict},
            {"reason", rec.reason},
            {"terms", number_map(rec.terms)},
            {"sigma", number_map(rec.sigma)},
            {"platform_from_world", pose(m.rig.platform_from_world())},
            {"offsets_px",
             {{"flir", json::array({number(m.offsets_px.flir.x()), number(m.offsets_px.flir.y())})},
              {"ladar", json::array({number(m.offsets_px.ladar.x()), number(m.offsets_px.ladar.y())})}}}};
  if (m.errors) {
    r["errors"] = number_map(rec.errors);
    r["success"] = within_success_rule(*m.errors, true, true);
  }
  fits.push_back(std::move(r));
  return fits;
}

json recognize_record_of(const Scene& scene, const SceneData& data, const BatchOptions& o, const BatchLibrary& lib) {
  const Recognition r = recognize_in_scene(scene, data, lib.entries, lib.models, o.recognize);
  json candidates = json::array();
  for (const RecognizedCandidate& c : r.candidates) {
    json j = {{"centre", vec(c.detection.centre)}, {"points", c.detection.points}, {"verdict", to_string(c.verdict)}};
    if (!c.ranked.empty())
      j["best"] = c.ranked.front().name, j["error"] = number(c.ranked.front().error), j["best_pose"] = pose(c.ranked.front().world_from_model);
    candidates.push_back(std::move(j));
  }
  // Each true model: the candidate nearest it (horizontally) within 2 m.
  json vehicles = json::array();
  if (scene.truth)
    for (std::size_t i = 0; i < scene.models.size() && i < scene.truth->world_from_model.size(); ++i) {
      const Eigen::Vector3d t = scene.truth->world_from_model[i].translation;
      const RecognizedCandidate* near = nullptr;
      double best = 2.0;
      for (const RecognizedCandidate& c : r.candidates) {
        const double d = std::hypot(c.detection.centre.x() - t.x(), c.detection.centre.z() - t.z());
        if (d < best) best = d, near = &c;
      }
      json v = {{"model", scene.models[i].name}, {"detected", near != nullptr}};
      if (near && near->verdict != MatchVerdict::no_match && !near->ranked.empty()) {
        v["named"] = near->ranked.front().name;
        v["right"] = near->ranked.front().name == scene.models[i].name;
        const GroundPoseError e = ground_pose_error(near->ranked.front().world_from_model, scene.truth->world_from_model[i]);
        v["errors"] = {{"centre_m", number(e.centre_m)}, {"heading_deg", number(e.heading_deg)}};
      } else {
        v["named"] = nullptr;
        v["right"] = false;
      }
      vehicles.push_back(std::move(v));
    }
  return {{"verdict", to_string(r.verdict)}, {"candidates", std::move(candidates)}, {"vehicles", std::move(vehicles)}};
}

}  // namespace

const char* to_string(BatchTask t) { return t == BatchTask::match ? "match" : "recognize"; }

void BatchOptions::validate() const {
  mv::validate(match, "<batch>");
  if (task == BatchTask::recognize) {
    recognize.validate();
    if (models.empty()) throw InputError("<batch>", "--models", "a recognize batch needs a library (a folder, a .yaml library or a list)");
  }
}

json BatchOptions::header() const {
  json h = {{"modelview_batch", 1}, {"task", to_string(task)}};
  if (task == BatchTask::match) {
    h["match_options"] = match_options_text(match);
  } else {
    h["models"] = models;
    h["recognize"] = {{"top_k", recognize.top_k},           {"refine", recognize.refine},
                      {"max_range_m", recognize.max_range_m}, {"range_noise_m", recognize.range_noise_m},
                      {"cameras", recognize.cameras},         {"coregister", recognize.coregister}};
  }
  return h;
}

FrameOutcome run_frame(const DatasetFrame& frame, std::size_t index, const BatchOptions& o, const BatchLibrary* library) {
  const auto t0 = std::chrono::steady_clock::now();
  FrameOutcome out;
  json& r = out.record;
  r = {{"id", frame.id}, {"frame", index}, {"meta", frame_metadata(frame.scene)}};
  try {
    const Scene scene = load_scene(frame.scene);
    const SceneData data = load_scene_data(scene);
    if (o.task == BatchTask::match) {
      MatchOptions mo = o.match;
      mo.seed = o.match.seed + index;
      r["fits"] = match_record_of(scene, data, mo);
    } else {
      if (!library) throw InputError("<batch>", "models", "no library loaded");
      r.update(recognize_record_of(scene, data, o, *library));
    }
    r["status"] = "ok";
  } catch (const std::exception& e) {
    r["status"] = "failed";
    r["error"] = e.what();
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace mv::batch
