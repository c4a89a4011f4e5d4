// `modelview recognize`: which of a library's models stands in the scene's range data,
// where, and how sure (match/recognize.h): candidates from the range returns, every
// candidate fitted with every model, the hypotheses ranked. The result file keeps each
// candidate's ranked list (docs/recognition.md, "The result file").
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>

#include "apps/cli_checks.h"
#include "apps/commands.h"
#include "geometry/error.h"
#include "geometry/file_io.h"
#include "match/recognize_scene.h"

namespace mv::app {
namespace {

struct RecognizeArgs {
  std::string scene, models, out, scene_out;
  SceneRecognitionOptions options;
};

void emit_vector(YAML::Emitter& y, const Eigen::Vector3d& v) {
  y << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

void emit_pose(YAML::Emitter& y, const Rigid3& p) {
  const Eigen::Vector3d hpr = heading_pitch_roll_from_rotation(p.rotation) * (180 / M_PI);
  y << YAML::BeginMap << YAML::Key << "translation" << YAML::Value;
  emit_vector(y, p.translation);
  y << YAML::Key << "heading_pitch_roll_deg" << YAML::Value;
  emit_vector(y, hpr);
  y << YAML::EndMap;
}

// A finite number, or the string "inf" (YAML's .inf is not read by every tool).
void emit_number(YAML::Emitter& y, double v) {
  if (std::isfinite(v)) y << v;
  else y << (v > 0 ? ".inf" : v < 0 ? "-.inf" : ".nan");
}

std::string result_yaml(const std::string& scene_path, const std::string& library, const std::vector<ModelEntry>& entries,
                        const Recognition& r) {
  YAML::Emitter y;
  y.SetDoublePrecision(6);
  y << YAML::BeginMap << YAML::Key << "modelview_recognition" << YAML::Value << 1;
  y << YAML::Key << "scene" << YAML::Value << scene_path << YAML::Key << "library" << YAML::Value << library;
  y << YAML::Key << "verdict" << YAML::Value << to_string(r.verdict);
  y << YAML::Key << "seconds" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "prepare" << YAML::Value << r.seconds_prepare
    << YAML::Key << "detect" << YAML::Value << r.seconds_detect << YAML::Key << "screen" << YAML::Value << r.seconds_screen
    << YAML::Key << "refine" << YAML::Value << r.seconds_refine << YAML::EndMap;
  y << YAML::Key << "candidates" << YAML::Value << YAML::BeginSeq;
  for (const RecognizedCandidate& c : r.candidates) {
    const LidarDetection& d = c.detection;
    y << YAML::BeginMap << YAML::Key << "centre" << YAML::Value;
    emit_vector(y, d.centre);
    y << YAML::Key << "size_m" << YAML::Value << YAML::Flow << YAML::BeginSeq << d.length_m << d.width_m << d.height_m << YAML::EndSeq;
    y << YAML::Key << "points" << YAML::Value << d.points << YAML::Key << "region_points" << YAML::Value << c.region_points;
    y << YAML::Key << "verdict" << YAML::Value << to_string(c.verdict);
    if (!c.reason.empty()) y << YAML::Key << "reason" << YAML::Value << c.reason;
    y << YAML::Key << "identity_margin" << YAML::Value;
    emit_number(y, c.identity_margin);
    y << YAML::Key << "hypotheses" << YAML::Value << YAML::BeginSeq;
    for (const RecognitionHypothesis& h : c.ranked) {
      y << YAML::BeginMap << YAML::Key << "model" << YAML::Value << h.name << YAML::Key << "source" << YAML::Value
        << entries[h.model].source;
      y << YAML::Key << "world_from_model" << YAML::Value;
      emit_pose(y, h.world_from_model);
      y << YAML::Key << "error" << YAML::Value << h.error << YAML::Key << "refined" << YAML::Value << h.refined;
      if (h.coregistered) y << YAML::Key << "coregistered" << YAML::Value << true;
      if (h.refined && !h.coregistered) {
        const LidarFitConfidence& k = h.fit.confidence;
        y << YAML::Key << "fit_verdict" << YAML::Value << to_string(k.verdict);
        y << YAML::Key << "see_through" << YAML::Value << h.see_through;
        if (!std::isnan(h.camera_term)) y << YAML::Key << "camera_term" << YAML::Value << h.camera_term;
        y << YAML::Key << "sigma" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x_m" << YAML::Value;
        emit_number(y, k.sigma[0]);
        y << YAML::Key << "z_m" << YAML::Value;
        emit_number(y, k.sigma[2]);
        y << YAML::Key << "heading_deg" << YAML::Value;
        emit_number(y, k.sigma[3]);
        y << YAML::EndMap;
      }
      y << YAML::EndMap;
    }
    y << YAML::EndSeq << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

int run(const RecognizeArgs& a) {
  if (a.scene.empty()) throw InputError("<command line>", "scene", "is required");
  if (a.models.empty()) throw InputError("<command line>", "--models", "is required (a library: .yaml, a folder, or a list)");
  if (a.out.empty()) throw InputError("<command line>", "--out", "is required");
  require_output_extension(a.out, {".yaml", ".yml"}, "--out");
  if (!a.scene_out.empty()) require_output_extension(a.scene_out, {".yaml", ".yml"}, "--scene-out");
  const Scene scene = load_scene(a.scene);
  recognize_options_for(scene, a.options);  // validates before anything else is read
  const std::vector<ModelEntry> entries = model_library_entries(a.models);
  std::vector<std::string> inputs = scene.input_files();
  inputs.push_back(a.scene);
  for (const ModelEntry& e : entries)
    if (!e.source.starts_with("builtin:")) inputs.push_back(e.source);
  if (!a.models.empty()) inputs.push_back(a.models);
  require_output_distinct(a.out, inputs, "--out");
  if (!a.scene_out.empty()) {
    require_output_distinct(a.scene_out, inputs, "--scene-out");
    if (std::filesystem::absolute(a.scene_out).lexically_normal() == std::filesystem::absolute(a.out).lexically_normal())
      throw InputError("<command line>", "--scene-out", "names the same file as --out");
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Model> models = load_library_models(entries, a.models);
  const SceneData data = load_scene_data(scene);
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Recognition r = recognize_in_scene(scene, data, entries, models, a.options);
  write_file_atomically(a.out, result_yaml(a.scene, a.models, entries, r));
  if (!a.scene_out.empty()) save_scene(scene_with_hypotheses(scene, entries, r), a.scene_out);

  std::cout << "recognition: " << r.candidates.size() << " candidate(s), " << entries.size() << " model(s); verdict "
            << to_string(r.verdict) << "\n";
  for (std::size_t k = 0; k < r.candidates.size(); ++k) {
    const RecognizedCandidate& c = r.candidates[k];
    const Eigen::Vector3d& p = c.detection.centre;
    std::cout << std::fixed << std::setprecision(2) << "  candidate " << k << " at (" << p.x() << ", " << p.y() << ", " << p.z()
              << "), " << c.detection.length_m << " x " << c.detection.width_m << " x " << c.detection.height_m << " m, "
              << c.detection.points << " returns: " << to_string(c.verdict);
    if (!c.reason.empty()) std::cout << " (" << c.reason << ")";
    std::cout << "\n";
    for (std::size_t i = 0; i < c.ranked.size(); ++i) {
      const RecognitionHypothesis& h = c.ranked[i];
      std::cout << "    " << i + 1 << ". " << h.name << std::setprecision(3) << ": error " << h.error
                << (h.coregistered ? " (colour, FLIR and LADAR coregistered)" : h.refined ? "" : " (screened)");
      if (h.coregistered) {
        std::cout << "\n";
        continue;
      }
      if (h.refined) std::cout << ", sensor sees through " << std::setprecision(0) << 100 * h.see_through << "%";
      if (h.refined && !std::isnan(h.camera_term)) std::cout << std::setprecision(2) << ", camera term " << h.camera_term;
      if (h.refined)
        std::cout << std::setprecision(2) << ", 1-sigma x " << h.fit.confidence.sigma[0] << " m, z " << h.fit.confidence.sigma[2]
                  << " m, heading " << h.fit.confidence.sigma[3] << " deg, fit " << to_string(h.fit.confidence.verdict);
      std::cout << "\n";
    }
  }
  std::cout << std::setprecision(2) << "time: load " << load_s << " s, prepare " << r.seconds_prepare << " s, detect " << r.seconds_detect
            << " s, screen " << r.seconds_screen << " s, refine " << r.seconds_refine << " s (" << r.fits << " fits); wrote " << a.out
            << (a.scene_out.empty() ? "" : " and " + a.scene_out) << "\n";
  return 0;
}

}  // namespace

Command add_recognize_command(CLI::App& modelview) {
  auto a = std::make_shared<RecognizeArgs>();
  CLI::App* c = modelview.add_subcommand(
      "recognize", "Find the vehicles in a scene's range data and say which library model each is, its pose, and how sure");
  c->add_option("scene", a->scene, "scene file with range data (a lidar sweep or a LADAR image)");
  c->add_option("--models", a->models, "the library: a .yaml model library, a folder of model files, or a list (a.obj,builtin:apc)");
  c->add_option("--out", a->out, "result file (YAML: every candidate's ranked hypotheses; written atomically)");
  c->add_option("--scene-out", a->scene_out, "also write the scene with each recognised candidate's best model in place of its models");
  c->add_option("--top", a->options.top_k, "hypotheses kept per candidate")->capture_default_str()->check(CLI::Range(1, 1000));
  c->add_option("--refine", a->options.refine, "models per candidate fitted fully after the screen")->capture_default_str()->check(CLI::Range(1, 1000));
  c->add_option("--threads", a->options.threads, "threads (0: all cores)")->capture_default_str()->check(CLI::Range(0, 1024));
  c->add_option("--max-range", a->options.max_range_m,
                "candidates farther than this from the sensor (horizontally, metres) are left out (default: 60 for a lidar, 1000 for a LADAR)")
      ->check(CLI::Range(1.0, 1000.0));
  c->add_option("--coregister", a->options.coregister,
                "a LADAR scene: each candidate's K best range hypotheses coregistered with colour, FLIR and LADAR and ranked by the "
                "match's error (0: range only)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  c->add_flag("--cameras", a->options.cameras,
              "confirm each candidate with the colour cameras: no match when their edges do not follow the best model's outline");
  c->add_option("--range-noise", a->options.range_noise_m,
                "the range sensor's 1-sigma noise, metres: the fit's tau becomes max(0.2, 1.5 sigma) (default: 0.3048 for a LADAR "
                "image, as the paper's; a lidar's few cm leave the defaults)")
      ->check(CLI::Range(0.0, 5.0));
  return {c, [a] { return run(*a); }};
}

}  // namespace mv::app
