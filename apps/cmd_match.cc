// `modelview match`: coregistration of the scene's model with its color, FLIR and
// LADAR data (paper §4.3, §8): the local search over pose and sensor offsets.
// The result is a scene file with the refined pose and rig, loadable everywhere;
// --trace writes every accepted step as a JSON line (match/trace.h).
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include "apps/cli_checks.h"
#include "apps/commands.h"
#include "apps/match_options_file.h"
#include "geometry/file_io.h"
#include "geometry/error.h"
#include "match/lidar_scene_fit.h"
#include "match/run_match.h"
#include "match/trace.h"

namespace mv::app {
namespace {

struct MatchArgs {
  std::string scene, out, trace, init = "pose", options_file;
  std::string align_cameras;  // lidar scenes: "", "rotation" or "all" (match/outline_alignment.h)
  int align_min_vehicles = OutlineAlignmentOptions{}.min_vehicles;
  std::vector<std::string> assignments;  // --set key=value
  std::uint64_t seed = 1;
  bool polish = false, print_options = false;
  CLI::Option *init_flag = nullptr, *seed_flag = nullptr;
};

// Defaults, then the options file, then --set, then the flags given explicitly.
MatchOptions match_options(const MatchArgs& a) {
  MatchOptions options;
  if (!a.options_file.empty()) apply_match_options_file(options, a.options_file);
  apply_match_option_assignments(options, a.assignments);
  if (a.init_flag->count() > 0) {
    const auto init = match_init_from_string(a.init);
    if (!init) throw InputError("<command line>", "--init", "expected truth, perturb, pose, headings or detect; got '" + a.init + "'");
    options.init = *init;
  }
  if (a.seed_flag->count() > 0) options.seed = a.seed;
  if (a.polish) options.polish = true;
  validate(options, "<command line>");
  return options;
}

void print_terms(const char* label, const ErrorTerms& t) {
  auto term = [](double x) {
    std::ostringstream s;
    if (std::isnan(x)) s << "  -  ";
    else s << std::fixed << std::setprecision(4) << x;
    return s.str();
  };
  std::cout << label << " error: total " << term(t.total) << "  range " << term(t.range) << "  color " << term(t.color)
            << "  flir " << term(t.flir) << "\n";
}

// The verdict and the 1-sigma uncertainties (match/confidence.h), in the success rule's units.
void print_confidence(const MatchConfidence& c) {
  const auto v = [&](int i) {
    std::ostringstream s;
    if (std::isnan(c.sigma[i])) s << "-";
    else if (std::isinf(c.sigma[i])) s << "flat";
    else s << std::setprecision(2) << std::fixed << c.sigma[i];
    return s.str();
  };
  std::cout << "verdict: " << to_string(c.verdict) << " (" << c.reason << ")\n";
  std::cout << "uncertainty (1 sigma): position " << v(kDx) << ", " << v(kDy) << ", " << v(kDz) << " m; heading " << v(kDheading)
            << ", pitch " << v(kDpitch) << ", roll " << v(kDroll) << " deg; FLIR " << v(kFlirDx) << ", " << v(kFlirDy)
            << " px; LADAR " << v(kLadarDx) << ", " << v(kLadarDy) << " px\n";
}

// The ground the model was rested on (match/ground_contact.h), if any.
void print_ground(const MatchResult& r) {
  if (!r.ground) {
    std::cout << "ground: not fitted (too few range returns around the model, or ground.enabled false)\n";
    return;
  }
  const GroundPlane& g = *r.ground;
  std::ostringstream s;
  s << std::setprecision(2) << std::fixed << "ground: slope 1-sigma " << g.sigma_along_deg << " deg along the line of sight ("
    << (r.ground_taken[0] ? "taken" : "not measured") << ", within " << std::setprecision(0) << g.annulus_along_m
    << " m), " << std::setprecision(2) << g.sigma_across_deg << " deg across (" << (r.ground_taken[1] ? "taken" : "not measured")
    << ", within " << std::setprecision(0) << g.annulus_across_m << " m); " << g.points << " range returns\n";
  std::cout << s.str();
}

// Each camera's alignment to the fitted vehicles' outlines (--align-cameras).
void print_alignments(const std::vector<CameraAlignment>& alignments, const std::string& mode) {
  if (mode.empty()) return;
  if (alignments.empty()) std::cout << "camera alignment: no colour camera sees a fit whose verdict is matched\n";
  for (const CameraAlignment& c : alignments) {
    if (!c.skipped.empty()) {
      std::cout << "camera " << c.camera << " not aligned (" << c.vehicles.size() << " matched fit(s) in view; kept as it was): "
                << c.skipped << "\n";
      continue;
    }
    std::cout << "camera " << c.camera << " aligned (" << mode << ") to " << c.vehicles.size() << " vehicle(s)";
    std::cout << std::fixed << std::setprecision(3) << ", " << c.result.samples << " outline samples: outline error "
              << c.result.start_error << " -> " << c.result.error << "; turned " << c.change.rotation_deg << " deg, moved "
              << c.change.translation_m << " m";
    if (c.error)
      std::cout << "; against the truth: " << c.start_error->rotation_deg << " -> " << c.error->rotation_deg << " deg, "
                << c.start_error->translation_m << " -> " << c.error->translation_m << " m";
    std::cout << "\n";
  }
}

// A lidar scene: every model fitted to the lidar's points (match/lidar_scene_fit.h).
int run_lidar(const MatchArgs& a, const Scene& scene, const MatchOptions& options) {
  // (--align-cameras is checked in run: it is for lidar scenes only.)
  if (!a.trace.empty()) throw InputError("<command line>", "--trace", "is not written for a lidar fit yet");
  const auto t0 = std::chrono::steady_clock::now();
  // The sweep and images are read once when the cameras are aligned too.
  const std::optional<SceneData> data = a.align_cameras.empty() ? std::nullopt : std::optional<SceneData>(load_scene_data(scene));
  const std::vector<LidarModelFit> fits =
      data ? fit_scene_to_lidar(scene, *data, options.init, options.seed) : fit_scene_to_lidar(scene, options.init, options.seed);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<CameraAlignment> alignments;
  if (data) {
    OutlineAlignmentOptions ao;
    if (a.align_cameras == "all") ao.free = {true, true, true, true, true, true};
    ao.min_vehicles = a.align_min_vehicles;
    alignments = align_cameras_to_fits(scene, *data, fits, ao);
  }
  const double s_all = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  save_scene(with_aligned_cameras(with_fitted_poses(scene, fits), alignments), a.out);
  std::cout << "lidar fit (points to the model's surface), start " << to_string(options.init) << "\n";
  for (const LidarModelFit& f : fits) {
    std::cout << std::fixed << std::setprecision(3) << "  " << f.model << ": " << f.fit.points << " points, error "
              << f.fit.start_error << " -> " << f.fit.error << ", " << f.fit.evaluations << " evaluations";
    if (f.truth)
      std::cout << "; against the truth: centre " << f.error.centre_m << " m, heading " << std::setprecision(2) << f.error.heading_deg
                << " deg";
    const LidarFitConfidence& c = f.fit.confidence;
    std::cout << "\n    confidence: " << to_string(c.verdict) << std::setprecision(3) << " (1-sigma x " << c.sigma[0] << " m, z "
              << c.sigma[2] << " m, heading " << std::setprecision(2) << c.sigma[3] << " deg)";
    if (!c.reason.empty()) std::cout << ": " << c.reason;
    std::cout << "\n";
  }
  print_alignments(alignments, a.align_cameras);
  std::cout << std::setprecision(2) << s << " s fitting";
  if (!a.align_cameras.empty()) std::cout << ", " << s_all - s << " s aligning";
  std::cout << "; wrote " << a.out << "\n";
  return 0;
}

int run(const MatchArgs& a) {
  const MatchOptions options = match_options(a);
  if (a.print_options) {
    std::cout << match_options_text(options);
    return 0;
  }
  if (a.scene.empty()) throw InputError("<command line>", "scene", "is required");
  if (a.out.empty()) throw InputError("<command line>", "--out", "is required");
  require_output_extension(a.out, {".yaml", ".yml"}, "--out");
  if (!a.trace.empty()) require_output_extension(a.trace, {".jsonl"}, "--trace");
  // Outputs are checked against every input before anything is read further.
  require_output_distinct(a.out, {a.scene}, "--out");
  const Scene scene = load_scene(a.scene);
  const std::vector<std::string> inputs = scene.input_files();
  require_output_distinct(a.out, inputs, "--out");
  if (has_lidar(scene)) return run_lidar(a, scene, options);
  if (!a.align_cameras.empty())
    throw InputError("<command line>", "--align-cameras", "is for scenes whose range sensor is a lidar (the paper's rig aligns its sensors itself)");
  if (!a.trace.empty()) {
    require_output_distinct(a.trace, inputs, "--trace");
    if (std::filesystem::absolute(a.trace).lexically_normal() == std::filesystem::absolute(a.out).lexically_normal())
      throw InputError("<command line>", "--trace", "names the same file as --out");
  }
  std::unique_ptr<TraceWriter> trace;
  if (!a.trace.empty()) trace = std::make_unique<TraceWriter>(a.trace);
  const MatchResult result = run_match(scene, options, trace ? trace->sink() : TraceSink{});
  // The trace first and the result last: a result on disk always has its trace beside it.
  if (trace) trace->close();
  save_match_result(result, a.out);

  const auto& steps = result.search;
  print_terms("start", steps.start_terms);
  print_terms("final", steps.terms);
  std::cout << std::fixed << std::setprecision(2) << "offsets relative to color: FLIR (" << result.offsets_px.flir.x()
            << ", " << result.offsets_px.flir.y() << ") px, LADAR (" << result.offsets_px.ladar.x() << ", "
            << result.offsets_px.ladar.y() << ") px\n";
  if (result.errors) {
    const PoseErrors& e = *result.errors;
    std::cout << std::setprecision(3) << "against the truth: position " << e.position_m << " m, heading " << e.heading_deg
              << " deg, tilt " << e.tilt_deg << " deg, FLIR " << e.flir_px << " px, LADAR " << e.ladar_px << " px\n";
  }
  print_confidence(result.confidence);
  print_ground(result);
  std::cout << "accepted steps " << steps.accepted_steps << ", evaluations " << steps.evaluations << ", " << std::setprecision(2)
            << result.seconds << " s\n";
  std::cout << "wrote " << a.out << (trace ? " and " + a.trace : std::string()) << "\n";
  return 0;
}

}  // namespace

Command add_match_command(CLI::App& modelview) {
  auto a = std::make_shared<MatchArgs>();
  CLI::App* c = modelview.add_subcommand("match", "Recover the model's pose and the sensor offsets from color, FLIR and LADAR together");
  c->add_option("scene", a->scene, "scene file with data files (docs/scene-format.md)");
  a->init_flag = c->add_option("--init", a->init, "start: pose (the scene's), truth, perturb (truth moved at random, --seed), headings, or detect (no pose given: found in the range data)")
                     ->capture_default_str();
  a->seed_flag = c->add_option("--seed", a->seed, "seed for --init perturb")->capture_default_str()->check(whole_number_check());
  c->add_option("--out", a->out, "result scene file (written atomically)");
  c->add_option("--options", a->options_file, "match options file (YAML; keys in docs/matching.md)");
  c->add_option("--set", a->assignments, "set one match option: --set coarse.blur_px=2 (repeatable; after --options)");
  c->add_flag("--print-options", a->print_options, "print every match option with its value (a complete options file) and exit");
  c->add_option("--trace", a->trace, "write every accepted search step as a JSON line");
  c->add_flag("--polish", a->polish, "finish with a Ceres least-squares polish");
  c->add_option("--align-cameras", a->align_cameras,
                "lidar scenes: after the fits, align each colour camera's extrinsic to the fitted vehicles' outlines: "
                "rotation (the camera's centre held) or all (six degrees of freedom; barely observable from one frame)")
      ->check(CLI::IsMember({"rotation", "all"}));
  c->add_option("--align-min-vehicles", a->align_min_vehicles,
                "--align-cameras: a camera is aligned only when it outlines at least this many matched fits (one leaves the roll "
                "about its line of sight nearly free)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  return {c, [a] { return run(*a); }};
}

}  // namespace mv::app
