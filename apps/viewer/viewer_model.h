// apps/viewer/viewer_model.h
// Everything the interactive viewer knows and does, without OpenGL or ImGui: the last
// good scene and its displays (view/scene_views.h), the linked orbit camera of every
// 3-D display, de-clutter and fusion options, pose, rig and calibration edits through
// the coupled network (sensor/rig.h, paper §5.2-5.3), the point of interest in every
// frame, the recognition run and its trace (paper §8), and saving the refined scene.
// The window (viewer_app.h) and the scripted mode call the same functions, and tests
// drive it directly.
//
// Frames and units: world W = the primary model's frame (+y up, metres); pose angles
// are radians (heading about the model's +y, then pitch, roll: geometry/rigid3.h);
// the pose rotation is shown relative to the rotation the scene was opened with,
// R_W = R_W,opened * R(heading, pitch, roll), so heading turns the vehicle about its
// own up axis. Depth is T_z of eq 4 (platform_from_world.translation.z, metres).
//
// Bad input never throws out of here: every action that can fail returns false and
// leaves its message in error(), keeping the last good scene and rig.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/viewer/match_controller.h"
#include "apps/viewer/recognize_controller.h"
#include "match/run_match.h"
#include "view/scene_views.h"

namespace mv::viewer {

// What a display depends on (view/display_catalog.h's DisplayInput): a panel
// re-renders only when one of its inputs changed.
constexpr int kInputCount = kDisplayInputCount;
// The inputs of a display named as in SceneViews::names(), or the viewer's "fusion"
// panel (fusion-value and fusion-saturation in one, its HSV mode picking which).
unsigned inputs_of(const std::string& display);
// True for the displays seen through the orbit camera.
bool is_3d(const std::string& display);

// The catalog's viewer panels in its order (Figure 7's layout first: the model alone,
// model over color, over FLIR, model and LADAR in 3-D shown; the rest hidden until
// asked for), "fusion" standing for both fusion displays.
std::vector<std::string> default_panels();
std::vector<std::string> default_visible_panels();

// A picked or typed point of interest in every frame.
struct PointReport {
  Eigen::Vector3d p_in_world = Eigen::Vector3d::Zero();  // metres
  Eigen::Vector3d p_in_model = Eigen::Vector3d::Zero();  // primary model frame, metres
  struct InSensor {
    std::string name;
    Eigen::Vector3d p_in_sensor;            // metres
    std::optional<Eigen::Vector2d> pixel;   // eq 2; empty when behind the sensor
    bool on_image = false;                  // pixel inside the image
  };
  std::vector<InSensor> sensors;
};

class ViewerModel {
 public:
  ViewerModel();
  ~ViewerModel();

  // Opens a scene file (load_scene + its data). On failure keeps the last good scene,
  // sets error() to "<file>: <key>: <problem>" and returns false.
  bool open(const std::string& path);
  bool open(Scene scene, const std::string& label);
  bool has_scene() const { return views_ != nullptr; }
  const SceneViews& views() const { return *views_; }  // has_scene() only
  const std::string& label() const { return label_; }
  const std::string& path() const { return path_; }  // the opened file ("" for built-in)

  const std::string& error() const { return error_; }
  void set_error(std::string e) { error_ = std::move(e); }
  void clear_error() { error_.clear(); }
  const std::string& status() const { return status_; }

  // Which display names can be built from this scene (empty reason).
  std::string unavailable_reason(const std::string& display) const;
  // The display for a panel: SceneViews::build with the current options and camera,
  // plus the matched color/FLIR edges (yellow model, cyan data segments) of the shown
  // trace step on the overlays when show_matched_edges. 3-D displays get width x height
  // (their aspect). Throws InputError as SceneViews::build.
  Display build(const std::string& display, int width, int height) const;
  bool show_matched_edges = true;

  // Change counters, one per DisplayInput; signature(mask) changes whenever one of the masked
  // inputs changed.
  std::uint64_t signature(unsigned mask) const;
  void touch(unsigned mask);

  // Orbit camera shared by every 3-D display.
  const OrbitCamera& camera() const { return camera_; }
  void set_camera(const OrbitCamera& c);
  void reset_camera();  // framed on the model from the color sensor's side

  // De-clutter and fusion; call touch(kRangeInput / kFusionInput) after editing, or use
  // the setters.
  ViewOptions& options() { return options_; }
  const ViewOptions& options() const { return options_; }
  bool set_palette(const std::string& builtin_name_or_file);  // false + error() if bad
  void set_range_style(QuadStyle s);
  void set_gamma(double g);  // clamped to [0, 1]
  void set_fusion_depth(std::optional<double> d);
  void set_per_pixel_depth(bool on);
  // Overlay panels show the part of the image around the model (Figure 7; the
  // default), or the whole image.
  void set_zoom_to_model(bool on);
  // Sensor window [min, max] metres from the LADAR; viewer window from the eye.
  void set_sensor_window(double min_m, double max_m);
  void set_viewer_window(double min_m, double max_m);
  // Which HSV combination the "fusion" panel shows (eq 20 value or eq 21 saturation).
  bool fusion_saturation = false;

  // Pose, rig, calibration (§5.2-5.3). Each keeps the rig valid or returns false.
  const Rig& rig() const { return views_->rig(); }
  const Rig& opened_rig() const { return opened_rig_; }
  Eigen::Vector3d pose_heading_pitch_roll() const;  // radians, relative to the opened rotation
  bool set_pose_heading_pitch_roll(const Eigen::Vector3d& hpr);
  double pose_depth() const;  // T_z, metres
  bool set_pose_depth(double z_m);
  bool set_xy_offset(std::size_t sensor, const Eigen::Vector2d& xy_m);
  bool set_intrinsics(std::size_t sensor, const Pinhole& k);
  bool set_rig(const Rig& rig);
  void reset_rig() { set_rig(opened_rig_); }

  // The point of interest: the orbit centre of every 3-D display, described in every frame.
  void set_point_of_interest(const Eigen::Vector3d& p_in_world);
  const std::optional<PointReport>& point() const { return point_; }
  PointReport describe(const Eigen::Vector3d& p_in_world) const;

  // The opened scene with the current rig (platform_from_world, mountings, intrinsics).
  Scene current_scene() const;
  // Saves current_scene() atomically (save_scene). Refuses the opened file itself unless
  // allow_overwrite_input. False + error() on failure.
  bool save(const std::string& path, bool allow_overwrite_input);
  // Where Save proposes to write: "<folder>/<stem>.refined.yaml" beside the input.
  std::string default_save_path() const;

  // Recognition.
  MatchOptions match_options;
  MatchController& match() { return match_; }
  const MatchController& match() const { return match_; }
  bool run_match(bool start_paused = false);  // from the current scene; false + error()
  // Call once per frame: collects the worker's steps and, when following, shows the latest.
  void update();
  // Shows trace step k (clamped): its rig and matched features; stops following.
  void show_step(int k);
  int shown_step() const { return shown_step_; }  // -1 = none shown
  bool follow_latest = true;
  // The error terms of every step so far, in trace order (NaN when a term is unused).
  std::vector<float> term_series(const std::string& term) const;

  // Recognition from the range data (match/recognize_scene.h, `modelview recognize`):
  // which model of `recognition_library` stands at each candidate, where, how sure. It
  // runs on the scene as opened, whose models the hypotheses replace in every display:
  // while it runs, each candidate's leading hypothesis so far (a coregistered fit before
  // a refined one before a screened one, then the least error), at most once a second;
  // once it ends, each candidate's best unless it is "no match". update() follows it.
  std::string recognition_library;  // a folder, a .yaml library or a list (a.obj,builtin:apc)
  SceneRecognitionOptions recognize_options;
  RecognizeController& recognition() { return recognize_; }
  const RecognizeController& recognition() const { return recognize_; }
  bool run_recognize();  // false + error() (no scene, no library named, bad options)
  // Shows hypothesis `rank` (0 = best) of the finished run's candidate `candidate`, or
  // none there (rank -1); the other candidates keep theirs. False + error() when there is
  // no such candidate or rank.
  bool show_hypothesis(std::size_t candidate, int rank);
  // Per candidate of the finished run, the rank shown (-1: none).
  const std::vector<int>& shown_hypotheses() const { return shown_hypotheses_; }
  // Per candidate detected so far, its leading hypothesis's event (empty before its first fit).
  const std::vector<std::optional<RecognitionEvent>>& leading_hypotheses() const { return leading_; }

 private:
  void apply_step(const TraceStep& step);
  // Shows `views` (a scene opened, or the opened one with other models): the search and
  // its shown step are forgotten, the rig becomes the one Reset returns to.
  void install(std::unique_ptr<SceneViews> views);
  std::uint64_t counters_[kInputCount] = {};
  std::unique_ptr<SceneViews> views_;
  std::string label_, path_, error_, status_;
  Rig opened_rig_;
  OrbitCamera camera_;
  ViewOptions options_ = [] {
    ViewOptions o;
    o.zoom_to_model = true;  // overlays around the model, as Figure 7
    return o;
  }();
  std::optional<PointReport> point_;
  MatchController match_;
  // The scene and data as opened: what recognition runs on.
  Scene opened_scene_;
  SceneData opened_data_;
  RecognizeController recognize_;
  std::vector<std::optional<RecognitionEvent>> leading_;
  bool leading_changed_ = false, recognition_applied_ = false;
  double last_live_show_s_ = -1e9;  // steady clock, seconds
  std::optional<std::size_t> live_focus_;
  std::vector<int> shown_hypotheses_;
  void follow_recognition();
  void show_leaders();  // every candidate's leading hypothesis in the displays (the live view)
  // The displays of the opened scene with `r`'s hypotheses (scene_with_hypotheses) in
  // place of its models, the `focus` candidate's first: the primary model, which the
  // overlays zoom to and the camera is framed on (when `frame_camera`).
  bool show_recognised(const Recognition& r, const std::vector<int>& choice, std::optional<std::size_t> focus = std::nullopt,
                       bool frame_camera = true);
  int shown_step_ = -1;
  bool finished_applied_ = false;
  MatchDetails shown_matched_;
};

}  // namespace mv::viewer
