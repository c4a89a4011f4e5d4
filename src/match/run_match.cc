#include "match/run_match.h"
#include "match/recognize.h"

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <tbb/parallel_for.h>

#include "geometry/error.h"
#include "geometry/pinhole.h"
#include "match/match_stages.h"

namespace mv {

const char* to_string(MatchInit i) {
  switch (i) {
    case MatchInit::pose: return "pose";
    case MatchInit::truth: return "truth";
    case MatchInit::perturb: return "perturb";
    case MatchInit::headings: return "headings";
    case MatchInit::detect: return "detect";
  }
  return "?";
}

std::optional<MatchInit> match_init_from_string(const std::string& s) {
  for (MatchInit i : {MatchInit::pose, MatchInit::truth, MatchInit::perturb, MatchInit::headings, MatchInit::detect})
    if (s == to_string(i)) return i;
  return std::nullopt;
}

MatchParams sample_perturbation(const Hypothesis& h, const PerturbationRanges& r, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  // Drawn by hand from the raw 64-bit stream rather than with
  // std::uniform_real_distribution, whose algorithm the standard leaves open: the
  // same seed gives the same perturbation with any standard library.
  auto uniform = [&](double half) {
    const double unit = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);  // [0, 1)
    return (2 * unit - 1) * half;
  };
  constexpr double deg = std::numbers::pi / 180.0;
  const double z = h.depth_m();
  MatchParams p{};
  p[kDx] = uniform(r.across_m);
  p[kDy] = uniform(r.across_m);
  p[kDz] = uniform(r.depth_m);
  p[kDheading] = uniform(r.heading_deg * deg);
  p[kDpitch] = uniform(r.pitch_roll_deg * deg);
  p[kDroll] = uniform(r.pitch_roll_deg * deg);
  if (h.thermal) {
    const Pinhole& k = h.rig.sensor(*h.thermal).pinhole();
    p[kFlirDx] = uniform(r.flir_px) * z / k.su;
    p[kFlirDy] = uniform(r.flir_px) * z / k.sv;
  }
  if (h.range) {
    const Pinhole& k = h.rig.sensor(*h.range).pinhole();
    p[kLadarDx] = uniform(r.ladar_px) * z / k.su;
    p[kLadarDy] = uniform(r.ladar_px) * z / k.sv;
  }
  return p;
}

namespace {

// matched_model with the reduction's report (report->reduced false: the model as given).
Model matched_model_reported(const Model& model, const Hypothesis& start, const MatchOptions& options, ReductionReport* report) {
  const std::optional<std::size_t> sensor = start.color ? start.color : start.thermal ? start.thermal : start.range;
  if (!options.reduce_model || !sensor) return model;
  const Pinhole& k = start.rig.sensor(*sensor).pinhole();
  ReductionOptions r = options.reduction;
  r.footprint_m = pixel_footprint_m(start.depth_m(), k.su, k.sv);
  return reduce_model(model, r, report);
}

}  // namespace

Model matched_model(const Model& model, const Hypothesis& start, const MatchOptions& options) {
  return matched_model_reported(model, start, options, nullptr);
}

FeaturePredictor matched_predictor(const Model& model, const Hypothesis& start, const MatchOptions& options) {
  ReductionReport report;
  Model reduced = matched_model_reported(model, start, options, &report);
  if (options.range_from_full_model && report.reduced) return FeaturePredictor(reduced, model);
  return FeaturePredictor(reduced);
}

namespace {

// MatchInit::detect on the paper's rig: the LADAR image back-projected (eq 16's
// D(u, v, D)) to W, vehicle candidates detected there with the LADAR's pixel spacing,
// and the model screened at each (match/recognize.h); the start is the base hypothesis
// with its platform moved so that the model sits where the best screen put it (the
// hypothesis keeps the scene's world_from_model, as the truth's does).
Hypothesis detected_start(const Model& model, const MatchInputs& in, const Hypothesis& base) {
  if (!base.range || !in.data.range) throw InputError(in.source, "sensors", "--init detect needs range data (a LADAR image) to detect in");
  const RigSensor& ladar = in.rig.sensor(*base.range);
  const Rigid3 world_from_ladar = in.rig.sensor_from_world(*base.range).inverse();
  const std::vector<Eigen::Vector3f> cloud = range_image_points(ladar.model, world_from_ladar, *in.data.range);
  RecognizeOptions ro = paper_rig_recognize_options();
  ro.detect.angular_spacing_rad = angular_spacing_of(ladar.model);
  const std::vector<LidarDetection> candidates = detect_vehicles_in_lidar(cloud, world_from_ladar.translation, ro.detect);
  const LidarFitModel prepared(model);
  const std::optional<LocatedModel> found = locate_model(prepared, candidates, cloud, world_from_ladar.translation, ro);
  if (!found)
    throw InputError(in.source, "sensors.range", "--init detect found no vehicle-sized object above the ground in the LADAR image");
  Rig rig = in.rig;
  rig.set_platform_from_world(in.rig.platform_from_world() * found->world_from_model * in.world_from_model.inverse());
  return Hypothesis::from_rig(rig, base.world_from_model);
}

}  // namespace

MatchResult match_frame(const Model& model, const MatchInputs& in, const MatchOptions& o, const TraceSink& sink,
                        const std::atomic<bool>* cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string& src = in.source;
  if (model.faces.empty()) throw InputError(src, "models", "the model to match has no faces");
  const bool has_color = !in.data.color.empty(), has_thermal = !in.data.thermal.empty(), has_range = in.data.range.has_value();
  if (!has_color && !has_thermal && !has_range) throw InputError(src, "sensors", "no sensor has data to match against");
  if (has_range && in.data.range->return_count() == 0)
    throw InputError(src, "sensors.range", "the range data has no returns (every pixel is empty)");

  Hypothesis base = Hypothesis::from_rig(in.rig, in.world_from_model);
  std::optional<Hypothesis> truth;
  if (in.truth) truth = Hypothesis::from_rig(*in.truth, in.world_from_model);
  Hypothesis start = base;
  switch (o.init) {
    case MatchInit::pose:
    case MatchInit::headings: break;
    case MatchInit::truth:
    case MatchInit::perturb:
      if (!truth) throw InputError(src, "truth", std::string("--init ") + to_string(o.init) + " needs ground truth in the scene");
      start = *truth;
      if (o.init == MatchInit::perturb) start = truth->moved_to(sample_perturbation(*truth, o.perturbation, o.seed));
      break;
    case MatchInit::detect: start = detected_start(model, in, base); break;
  }
  if (!start.color && !start.thermal && !start.range) throw InputError(src, "sensors", "the rig has no sensor");

  MatchStages stages(matched_predictor(model, start, o), in, o, start, cancel);
  const MatchError& error = stages.match_error();
  if (!error.uses_range() && !error.uses_color() && !error.uses_flir())
    throw InputError(src, "weights", "every sensor with data has weight 0");
  const ErrorTerms at_start = error.evaluate(MatchParams{});
  if (at_start.color_samples == 0 && at_start.flir_samples == 0 && at_start.range_pixels == 0)
    throw InputError(src, "models", "model '" + model.name + "' is outside every sensor's view at the start pose");

  // The pipeline (match/match_stages.h): stages 1-4 and 6 in search_with_restarts, then 5.
  MatchResult r;
  r.start = start;
  if (o.init != MatchInit::headings) {
    r.search = stages.search_with_restarts(sink);
    stages.offset_scan(r.search, sink);
    stages.calibration_return(r.search, sink);
    stages.heading_return(r.search, sink);
  } else {
    r.search = stages.search_headings(sink, at_start);
  }
  // A cancel that cut an earlier stage (one restart of the coarse pass) can leave the last
  // stage's result uncancelled: the run as a whole was cancelled all the same.
  if (cancel && cancel->load()) r.search.cancelled = true;
  if (!r.search.cancelled)
    r.confidence = assess_match(error, r.search, stages.local_search_options().free, stages.local_search_options().floor_steps,
                                stages.rivals(), o.confidence);
  r.ground = stages.ground();
  r.ground_taken = stages.ground_taken();
  if (!r.search.cancelled && r.ground && o.ground.hold_tilt && (r.ground_taken[0] || r.ground_taken[1]))
    add_ground_tilt(r.confidence, *r.ground, r.ground_taken, o.confidence);
  r.rig = start.rig_at(r.search.params);
  const double depth = (r.rig.platform_from_world() * start.world_from_model).translation.z();
  r.offsets_px = offsets_in_pixels(start, r.rig, depth);
  if (truth) {
    r.start_errors = pose_errors(*truth, start.rig);
    r.errors = pose_errors(*truth, r.rig);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (const VisibilityCache* cells = error.visibility_cache())
    r.visibility_hits = cells->hits(), r.visibility_misses = cells->misses();
  return r;
}

namespace {

// The first sensor of a kind with data, as the matcher uses it.
std::optional<std::size_t> first_of(const Scene& s, SensorKind k) {
  for (std::size_t i = 0; i < s.sensors.size(); ++i)
    if (s.sensors[i].sensor.kind == k) return i;
  return std::nullopt;
}

}  // namespace

MatchRecord match_record(const MatchResult& r, const std::string& model_name) {
  MatchRecord m;
  m.model = model_name;
  m.verdict = to_string(r.confidence.verdict);
  m.reason = r.confidence.reason;
  m.ambiguous_in = r.confidence.ambiguous_in;
  for (int i = 0; i < kMatchParamCount; ++i)
    if (std::isfinite(r.confidence.sigma[i])) m.sigma[match_param_name(i)] = r.confidence.sigma[i];
  const auto term = [&](const char* name, double v) {
    if (std::isfinite(v)) m.terms[name] = v;
  };
  term("total", r.search.terms.total), term("range", r.search.terms.range), term("color", r.search.terms.color);
  term("flir", r.search.terms.flir);
  if (r.errors) {
    const PoseErrors& e = *r.errors;
    m.errors = {{"position_m", e.position_m}, {"heading_deg", e.heading_deg}, {"tilt_deg", e.tilt_deg}};
    if (r.start.thermal) m.errors["flir_px"] = e.flir_px;
    if (r.start.range) m.errors["ladar_px"] = e.ladar_px;
  }
  return m;
}

MatchResult run_match(const Scene& scene, const SceneData& data, const MatchOptions& o, const TraceSink& sink,
                      const std::atomic<bool>* cancel) {
  const std::string src = scene.path.empty() ? "<scene>" : scene.path;
  if (scene.models.empty() || data.models.empty()) throw InputError(src, "models", "the scene has no model to match");
  if (o.model >= scene.models.size() || o.model >= data.models.size())
    throw InputError(src, "models", "no model " + std::to_string(o.model) + " (the scene has " +
                                        std::to_string(scene.models.size()) + ")");
  MatchResult r = match_frame(data.models[o.model], match_inputs(scene, data, o.model), o, sink, cancel);
  r.scene = scene;
  // A record the input scene carried is this run's no longer: replaced, or dropped when cancelled.
  r.scene.match.reset();
  if (!r.search.cancelled) r.scene.match = match_record(r, scene.models[o.model].name);
  r.scene.set_rig(r.rig);
  return r;
}

MatchInputs match_inputs(const Scene& scene, const SceneData& data, std::size_t model) {
  MatchInputs in;
  in.source = scene.path.empty() ? "<scene>" : scene.path;
  in.rig = scene.rig();
  in.world_from_model = model < scene.models.size() ? scene.models[model].world_from_model : Rigid3();
  if (scene.truth && model < scene.models.size()) {
    // Express the true object pose with the scene's world_from_model, so one hypothesis
    // frame serves both: platform_from_model_true = truth.pfw * truth.wfm.
    Rig t = in.rig;
    const Rigid3 wfm_true = model < scene.truth->world_from_model.size() ? scene.truth->world_from_model[model] : in.world_from_model;
    t.set_platform_from_world(scene.truth->platform_from_world * wfm_true * in.world_from_model.inverse());
    for (const auto& [name, sfp] : scene.truth->sensor_from_platform)
      if (auto i = t.find(name)) t.set_sensor_from_platform(*i, sfp);
    in.truth = t;
  }
  if (auto i = first_of(scene, SensorKind::color))
    if (auto it = data.images.find(scene.sensors[*i].sensor.name); it != data.images.end()) in.data.color = it->second;
  if (auto i = first_of(scene, SensorKind::thermal))
    if (auto it = data.images.find(scene.sensors[*i].sensor.name); it != data.images.end()) in.data.thermal = it->second;
  if (auto i = first_of(scene, SensorKind::range))
    if (auto it = data.ranges.find(scene.sensors[*i].sensor.name); it != data.ranges.end()) in.data.range = it->second;
  return in;
}

MatchResult run_match(const Scene& scene, const MatchOptions& options, const TraceSink& sink,
                      const std::atomic<bool>* cancel) {
  if (scene.models.empty())
    throw InputError(scene.path.empty() ? "<scene>" : scene.path, "models", "the scene has no model to match");
  return run_match(scene, load_scene_data(scene), options, sink, cancel);
}

void save_match_result(const MatchResult& result, const std::string& path) { save_scene(result.scene, path); }

MatchJob::MatchJob(Scene scene, SceneData data, MatchOptions options, TraceSink sink)
    : cancel_(std::make_shared<std::atomic<bool>>(false)) {
  std::packaged_task<MatchResult()> task(
      [scene = std::move(scene), data = std::move(data), options, sink = std::move(sink), flag = cancel_]() {
        return run_match(scene, data, options, sink, flag.get());
      });
  result_ = task.get_future();
  thread_ = std::thread(std::move(task));
}

MatchJob::~MatchJob() {
  cancel();
  if (thread_.joinable()) thread_.join();
}

bool MatchJob::done() const {
  return result_.valid() && result_.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
}

MatchResult MatchJob::wait() {
  MatchResult r = result_.get();
  if (thread_.joinable()) thread_.join();
  return r;
}

}  // namespace mv
