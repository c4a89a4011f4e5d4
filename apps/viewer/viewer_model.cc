#include "apps/viewer/viewer_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>

#include "geometry/error.h"
#include "match/trace.h"

namespace mv::viewer {
namespace {
namespace fs = std::filesystem;

// "fusion" is the viewer's one fusion panel; its HSV mode picks eq 20 or eq 21.
std::string resolve_name(const std::string& display, bool saturation) {
  if (display == "fusion") return saturation ? "fusion-saturation" : "fusion-value";
  return display;
}

}  // namespace

unsigned inputs_of(const std::string& d) {
  const std::string name = d == "fusion" ? "fusion-value" : d;
  for (const DisplayInfo& info : SceneViews::catalog())
    if (info.name == name) return info.inputs;
  return kSceneInput | kRigInput | kRangeInput | kFusionInput | kCameraInput | kMatchedInput;
}

bool is_3d(const std::string& d) { return (inputs_of(d) & kCameraInput) != 0; }

std::vector<std::string> default_panels() {
  std::vector<std::string> out = SceneViews::viewer_panels();
  for (std::string& n : out)
    if (n == "fusion-value") n = "fusion";
  return out;
}
std::vector<std::string> default_visible_panels() {
  std::vector<std::string> out;
  for (const std::string& n : default_panels()) {
    const std::string name = n == "fusion" ? "fusion-value" : n;
    for (const DisplayInfo& info : SceneViews::catalog())
      if (info.name == name && info.viewer_visible) out.push_back(n);
  }
  return out;
}

ViewerModel::ViewerModel() = default;
ViewerModel::~ViewerModel() = default;

bool ViewerModel::open(const std::string& path) {
  try {
    Scene s = load_scene(path);
    if (!open(std::move(s), path)) return false;
    path_ = path;
    return true;
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
}

void ViewerModel::install(std::unique_ptr<SceneViews> views) {
  match_.reset();  // a search on the old scene (or models) makes no sense on the new one
  views_ = std::move(views);
  opened_rig_ = views_->rig();
  shown_step_ = -1;
  shown_matched_ = {};
  finished_applied_ = false;
}

bool ViewerModel::open(Scene scene, const std::string& label) {
  try {
    auto views = std::make_unique<SceneViews>(std::move(scene));
    recognize_.reset();
    install(std::move(views));
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
  opened_scene_ = views_->scene();
  opened_data_ = views_->data();
  leading_.clear();
  shown_hypotheses_.clear();
  recognition_applied_ = false;
  label_ = label;
  path_ = views_->scene().path;
  point_.reset();
  options_.range_window_set = false;
  options_.fusion_depth_m.reset();
  error_.clear();
  status_ = "opened " + label;
  // A match result scene says what the match found (scene/scene.h MatchRecord).
  if (const auto& m = views_->scene().match) {
    status_ += "; match of " + m->model + ": " + m->verdict;
    if (!m->reason.empty()) status_ += " (" + m->reason + ")";
  }
  reset_camera();
  touch(~0u);
  return true;
}

std::string ViewerModel::unavailable_reason(const std::string& display) const {
  if (!views_) return "no scene";
  return views_->unavailable_reason(resolve_name(display, fusion_saturation));
}

Display ViewerModel::build(const std::string& display, int width, int height) const {
  ViewOptions o = options_;
  o.width = std::max(1, width);
  o.height = std::max(1, height);
  o.azimuth = camera_.azimuth;
  o.elevation = camera_.elevation;
  o.distance = camera_.distance;
  o.point_of_interest = camera_.point_of_interest;
  const std::string name = resolve_name(display, fusion_saturation);
  Display d = views_->build(name, o);
  if (show_matched_edges && shown_step_ >= 0 && (name == "color-overlay" || name == "flir-overlay")) {
    const auto& edges = name == "color-overlay" ? shown_matched_.color : shown_matched_.flir;
    const Rgba yellow{1, 1, 0, 1}, cyan{0, 1, 1, 1};
    const Eigen::Vector2f origin = d.image_origin.cast<float>();  // a zoomed overlay's crop
    for (const MatchedEdge& e : edges) {
      d.overlay.lines.add(e.data_a.cast<float>() - origin, e.data_b.cast<float>() - origin, cyan, 1);
      d.overlay.lines.add(e.model_a.cast<float>() - origin, e.model_b.cast<float>() - origin, yellow, 1);
    }
  }
  return d;
}

std::uint64_t ViewerModel::signature(unsigned mask) const {
  std::uint64_t s = 0;
  for (int i = 0; i < kInputCount; ++i)
    if (mask & (1u << i)) s += counters_[i] << (i * 8);  // distinct per input, monotone
  return s;
}

void ViewerModel::touch(unsigned mask) {
  for (int i = 0; i < kInputCount; ++i)
    if (mask & (1u << i)) ++counters_[i];
}

void ViewerModel::set_camera(const OrbitCamera& c) {
  OrbitCamera n = c;
  if (!(n.distance > 1e-3) || !std::isfinite(n.distance)) n.distance = std::max(1e-3, camera_.distance);
  n.elevation = std::clamp(n.elevation, -1.55, 1.55);
  n.azimuth = std::remainder(n.azimuth, 2 * M_PI);
  if (!n.point_of_interest.allFinite()) n.point_of_interest = camera_.point_of_interest;
  camera_ = n;
  touch(kCameraInput);
}

void ViewerModel::reset_camera() {
  if (!views_) return;
  const Rig& r = views_->rig();
  const auto ref = r.find_kind(SensorKind::color) ? r.find_kind(SensorKind::color) : r.find_kind(SensorKind::thermal);
  camera_ = views_->data().models.empty()  // recordings alone: the catalog's default camera
                ? views_->camera()
                : orbit_camera_for(views_->data().models.front(), views_->scene().models.front().world_from_model,
                                   r.sensor_from_world(ref.value_or(0)));
  touch(kCameraInput);
}

bool ViewerModel::set_palette(const std::string& name_or_file) {
  try {
    const auto names = builtin_palette_names();
    options_.range.palette = std::find(names.begin(), names.end(), name_or_file) != names.end()
                                 ? builtin_palette(name_or_file)
                                 : load_palette(name_or_file);
    touch(kRangeInput);
    return true;
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
}

void ViewerModel::set_range_style(QuadStyle s) {
  options_.range.style = s;
  touch(kRangeInput);
}
void ViewerModel::set_gamma(double g) {
  options_.gamma = std::clamp(std::isfinite(g) ? g : 0.4, 0.0, 1.0);
  touch(kFusionInput);
}
void ViewerModel::set_fusion_depth(std::optional<double> d) {
  if (d && !(*d > 0 && std::isfinite(*d))) {
    error_ = "<viewer>: fusion depth D must be positive";
    return;
  }
  options_.fusion_depth_m = d;
  touch(kFusionInput);
}
void ViewerModel::set_zoom_to_model(bool on) {
  options_.zoom_to_model = on;
  touch(kRigInput);  // the overlays' frame
}
void ViewerModel::set_per_pixel_depth(bool on) {
  options_.fusion_per_pixel_depth = on;
  touch(kFusionInput);
}
void ViewerModel::set_sensor_window(double lo, double hi) {
  if (!(lo >= 0 && hi > lo)) {
    error_ = "<viewer>: the sensor depth window needs 0 <= min < max";
    return;
  }
  options_.range.sensor_min_m = lo;
  options_.range.sensor_max_m = hi;
  options_.range_window_set = true;
  touch(kRangeInput);
}
void ViewerModel::set_viewer_window(double lo, double hi) {
  if (!(lo >= 0 && hi > lo)) {
    error_ = "<viewer>: the viewer depth window needs 0 <= min < max";
    return;
  }
  options_.range.viewer_min_m = lo;
  options_.range.viewer_max_m = hi;
  touch(kRangeInput);
}

Eigen::Vector3d ViewerModel::pose_heading_pitch_roll() const {
  const Eigen::Quaterniond rel = opened_rig_.platform_from_world().rotation.conjugate() * rig().platform_from_world().rotation;
  return heading_pitch_roll_from_rotation(rel.normalized());
}

bool ViewerModel::set_pose_heading_pitch_roll(const Eigen::Vector3d& hpr) {
  Rig r = rig();
  Rigid3 p = r.platform_from_world();
  p.rotation = (opened_rig_.platform_from_world().rotation * rotation_from_heading_pitch_roll(hpr[0], hpr[1], hpr[2])).normalized();
  try {
    r.set_platform_from_world(p);
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
  return set_rig(r);
}

double ViewerModel::pose_depth() const { return rig().platform_from_world().translation.z(); }

bool ViewerModel::set_pose_depth(double z) {
  if (!(z > 0.5 && std::isfinite(z))) {
    error_ = "<viewer>: depth must be more than 0.5 m in front of the sensors";
    return false;
  }
  Rig r = rig();
  Rigid3 p = r.platform_from_world();
  p.translation.z() = z;
  try {
    r.set_platform_from_world(p);
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
  return set_rig(r);
}

bool ViewerModel::set_xy_offset(std::size_t i, const Eigen::Vector2d& xy) {
  try {
    Rig r = rig();
    if (!xy.allFinite()) throw InputError("<viewer>", "xy offset", "not finite");
    r.set_xy_offset(i, xy);
    return set_rig(r);
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
}

bool ViewerModel::set_intrinsics(std::size_t i, const Pinhole& k) {
  try {
    Rig r = rig();
    r.set_intrinsics(i, k);
    return set_rig(r);
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
}

bool ViewerModel::set_rig(const Rig& r) {
  if (!views_) return false;
  try {
    views_->set_rig(r);
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
  if (point_) point_ = describe(point_->p_in_world);
  touch(kRigInput);
  return true;
}

void ViewerModel::set_point_of_interest(const Eigen::Vector3d& p) {
  if (!p.allFinite()) return;
  OrbitCamera c = camera_;
  c.point_of_interest = p;
  set_camera(c);
  if (views_) point_ = describe(p);
}

PointReport ViewerModel::describe(const Eigen::Vector3d& p) const {
  PointReport r;
  r.p_in_world = p;
  if (!views_) return r;
  if (!views_->scene().models.empty()) r.p_in_model = views_->scene().models.front().world_from_model.inverse() * p;
  const Rig& rig = views_->rig();
  for (std::size_t i = 0; i < rig.sensors().size(); ++i) {
    PointReport::InSensor s;
    s.name = rig.sensor(i).name;
    s.p_in_sensor = rig.sensor_from_world(i) * p;
    s.pixel = project(rig.sensor(i).model, s.p_in_sensor);  // a lidar's: (azimuth step, beam)
    const Eigen::Vector2i size = image_size(rig.sensor(i).model);
    s.on_image = s.pixel && s.pixel->x() >= -0.5 && s.pixel->y() >= -0.5 && s.pixel->x() < size.x() - 0.5 &&
                 s.pixel->y() < size.y() - 0.5;
    r.sensors.push_back(std::move(s));
  }
  return r;
}

Scene ViewerModel::current_scene() const {
  Scene s = views_->scene();
  s.set_rig(views_->rig());
  return s;
}

std::string ViewerModel::default_save_path() const {
  if (path_.empty()) return "refined.yaml";
  const fs::path p(path_);
  return (p.parent_path() / (p.stem().string() + ".refined.yaml")).string();
}

bool ViewerModel::save(const std::string& path, bool allow_overwrite_input) {
  if (!views_) {
    error_ = "<viewer>: no scene to save";
    return false;
  }
  if (path.empty()) {
    error_ = "<viewer>: give a file name to save to";
    return false;
  }
  std::error_code ec;
  if (!path_.empty() && fs::exists(path, ec) && fs::equivalent(path, path_, ec) && !allow_overwrite_input) {
    error_ = path + ": this is the scene that was opened; tick 'overwrite input' to replace it";
    return false;
  }
  try {
    save_scene(current_scene(), path);
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
  status_ = "saved " + path;
  return true;
}

bool ViewerModel::run_match(bool start_paused) {
  if (!views_) {
    error_ = "<viewer>: no scene to match";
    return false;
  }
  try {
    match_.start(current_scene(), views_->data(), match_options, start_paused);
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
  shown_step_ = -1;
  finished_applied_ = false;
  follow_latest = true;
  status_ = "search running";
  return true;
}

void ViewerModel::apply_step(const TraceStep& step) {
  try {
    const Scene s = scene_at_trace_step(match_.scene(), step);
    set_rig(s.rig());
  } catch (const std::exception& e) {
    error_ = e.what();
    return;
  }
  shown_matched_ = step.matched;
  std::vector<int> pixels;
  if (const auto l = rig().find_kind(SensorKind::range)) {
    const auto it = views_->data().ranges.find(rig().sensor(*l).name);
    const int w = it == views_->data().ranges.end() ? 0 : it->second.width;
    const int h = it == views_->data().ranges.end() ? 0 : it->second.height;
    for (const MatchedRangePixel& m : step.matched.range)  // a trace from a file may name pixels off the image
      if (m.kind == RangeMatchKind::fit && m.u < w && m.v < h) pixels.push_back(m.v * w + m.u);
  }
  views_->set_matched_pixels(std::move(pixels));
  touch(kMatchedInput | kRangeInput);
}

void ViewerModel::update() {
  if (!views_) return;
  follow_recognition();
  const std::size_t arrived = match_.poll();
  const auto& trace = match_.trace();
  if (follow_latest && arrived > 0 && !trace.empty()) {
    shown_step_ = static_cast<int>(trace.size()) - 1;
    apply_step(trace.back());
  }
  const MatchState st = match_.state();
  if (!finished_applied_ && (st == MatchState::done || st == MatchState::cancelled || st == MatchState::failed)) {
    finished_applied_ = true;
    if (st == MatchState::failed) {
      error_ = match_.error();
      status_ = "search failed";
    } else {
      const MatchResult& r = *match_.result();
      if (follow_latest) set_rig(r.rig);  // the refined rig (after the polish, if any)
      char buf[160];
      std::snprintf(buf, sizeof buf, "search %s: %d steps, %d evaluations, E %.4f -> %.4f, %.2f s", to_string(st),
                    r.search.accepted_steps, r.search.evaluations, r.search.start_terms.total, r.search.terms.total,
                    r.seconds);
      status_ = buf;
      if (st == MatchState::done) status_ += std::string("; verdict: ") + to_string(r.confidence.verdict) + " (" + r.confidence.reason + ")";
    }
  }
}

void ViewerModel::show_step(int k) {
  const auto& trace = match_.trace();
  if (trace.empty()) return;
  k = std::clamp(k, 0, static_cast<int>(trace.size()) - 1);
  follow_latest = false;
  shown_step_ = k;
  apply_step(trace[k]);
}

std::vector<float> ViewerModel::term_series(const std::string& term) const {
  std::vector<float> out;
  for (const TraceStep& s : match_.trace()) {
    const double v = term == "range" ? s.terms.range : term == "color" ? s.terms.color : term == "flir" ? s.terms.flir : s.terms.total;
    out.push_back(static_cast<float>(v));
  }
  return out;
}

// ---- Recognition -------------------------------------------------------------------

namespace {

double steady_seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// How far along a hypothesis is: a coregistration says more than a refined fit, which
// says more than a screen.
int stage_rank(RecognitionEvent::Stage s) {
  return s == RecognitionEvent::Stage::coregistered ? 3 : s == RecognitionEvent::Stage::refined ? 2 : 1;
}

// Whether hypothesis `a` leads `b` (none: a leads): the later stage, then the lower error.
bool leads(const RecognitionEvent& a, const std::optional<RecognitionEvent>& b) {
  if (!b) return true;
  const int ra = stage_rank(a.stage), rb = stage_rank(b->stage);
  return ra > rb || (ra == rb && a.error < b->error);
}

// The candidate a finished recognition is shown about: the first matched, else the
// first ambiguous, else none.
std::optional<std::size_t> first_named(const Recognition& r) {
  for (const MatchVerdict v : {MatchVerdict::matched, MatchVerdict::ambiguous})
    for (std::size_t k = 0; k < r.candidates.size(); ++k)
      if (r.candidates[k].verdict == v) return k;
  return std::nullopt;
}

}  // namespace

bool ViewerModel::run_recognize() {
  if (!views_) {
    error_ = "<viewer>: no scene to recognise in";
    return false;
  }
  if (recognition_library.empty()) {
    error_ = "<viewer>: name a model library first (a folder, a .yaml library, or a list: a.obj,builtin:apc)";
    return false;
  }
  try {
    recognize_options.validate();
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
  match_.reset();
  recognize_.start(opened_scene_, opened_data_, recognition_library, recognize_options);
  leading_.clear();
  shown_hypotheses_.clear();
  leading_changed_ = recognition_applied_ = false;
  live_focus_.reset();
  show_recognised(Recognition{}, {}, std::nullopt, false);  // the data alone until the first fits
  status_ = "recognition running (library " + recognition_library + ")";
  return true;
}

bool ViewerModel::show_recognised(const Recognition& r, const std::vector<int>& choice, std::optional<std::size_t> focus,
                                  bool frame_camera) {
  try {
    std::vector<ShownHypothesis> shown;
    Scene scene = scene_with_hypotheses(opened_scene_, recognize_.entries(), r, choice, &shown);
    SceneData data = opened_data_;
    data.models.clear();
    for (const ShownHypothesis& h : shown) data.models.push_back(recognize_.models().at(h.model));
    const auto to_front = [](auto& v, std::size_t i) { std::rotate(v.begin(), v.begin() + i, v.begin() + i + 1); };
    for (std::size_t i = 1; i < shown.size(); ++i)
      if (focus && shown[i].candidate == *focus) to_front(scene.models, i), to_front(data.models, i);
    install(std::make_unique<SceneViews>(std::move(scene), std::move(data)));
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
  touch(~0u);
  if (frame_camera && !views_->scene().models.empty()) reset_camera();
  return true;
}

void ViewerModel::follow_recognition() {
  const std::size_t arrived = recognize_.poll();
  const auto& events = recognize_.events();
  for (std::size_t i = events.size() - arrived; i < events.size(); ++i) {
    const RecognitionEvent& e = events[i];
    if (e.stage == RecognitionEvent::Stage::detected) {
      leading_.assign(e.detections.size(), std::nullopt);
      continue;
    }
    if (e.candidate >= leading_.size()) continue;
    std::optional<RecognitionEvent>& lead = leading_[e.candidate];
    if (leads(e, lead)) lead = e, leading_changed_ = true;
  }
  const MatchState st = recognize_.state();
  if (st == MatchState::running && leading_changed_ && steady_seconds() - last_live_show_s_ >= 1.0) show_leaders();
  if (recognition_applied_ || (st != MatchState::done && st != MatchState::cancelled && st != MatchState::failed)) return;
  recognition_applied_ = true;
  if (st == MatchState::failed) {
    error_ = recognize_.error();
    status_ = "recognition failed";
    return;
  }
  const Recognition& r = *recognize_.result();
  shown_hypotheses_.clear();
  for (const RecognizedCandidate& c : r.candidates) shown_hypotheses_.push_back(c.verdict == MatchVerdict::no_match ? -1 : 0);
  show_recognised(r, shown_hypotheses_, first_named(r));
  char buf[200];
  std::snprintf(buf, sizeof buf, "recognition %s: %zu candidate(s), %zu model(s), %d fits, %.1f s; verdict %s", to_string(st),
                r.candidates.size(), recognize_.entries().size(), r.fits,
                r.seconds_prepare + r.seconds_detect + r.seconds_screen + r.seconds_refine, to_string(r.verdict));
  status_ = buf;
}

void ViewerModel::show_leaders() {
  Recognition live;
  std::optional<std::size_t> focus;  // the candidate whose leader leads the others'
  for (std::size_t k = 0; k < leading_.size(); ++k) {
    const auto& lead = leading_[k];
    if (lead && (!focus || leads(*lead, leading_[*focus]))) focus = k;
    RecognizedCandidate c;
    if (lead && lead->model < recognize_.entries().size()) {
      RecognitionHypothesis h;
      h.model = lead->model;
      h.name = recognize_.entries()[lead->model].name;
      h.world_from_model = lead->world_from_model;
      h.error = lead->error;
      c.ranked.push_back(h);
    }
    live.candidates.push_back(std::move(c));
  }
  show_recognised(live, std::vector<int>(live.candidates.size(), 0), focus, focus != live_focus_);
  live_focus_ = focus;
  leading_changed_ = false;
  last_live_show_s_ = steady_seconds();
}

bool ViewerModel::show_hypothesis(std::size_t candidate, int rank) {
  const auto& r = recognize_.result();
  if (!r || candidate >= r->candidates.size()) {
    error_ = "<viewer>: no candidate " + std::to_string(candidate) + " (run recognize first)";
    return false;
  }
  if (rank < -1 || rank >= static_cast<int>(r->candidates[candidate].ranked.size())) {
    error_ = "<viewer>: candidate " + std::to_string(candidate) + " has " + std::to_string(r->candidates[candidate].ranked.size()) +
             " hypotheses: rank " + std::to_string(rank) + " is none of 0 (best) to " +
             std::to_string(static_cast<int>(r->candidates[candidate].ranked.size()) - 1) + ", or -1 (none)";
    return false;
  }
  shown_hypotheses_.resize(r->candidates.size(), -1);
  shown_hypotheses_[candidate] = rank;
  return show_recognised(*r, shown_hypotheses_, rank >= 0 ? std::optional<std::size_t>(candidate) : first_named(*r));
}

}  // namespace mv::viewer
