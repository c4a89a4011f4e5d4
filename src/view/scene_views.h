// view/scene_views.h
// Every ModelView display of one scene, by name, for `modelview render`, the viewer
// and tests. It loads the scene's data once, predicts the model features for the
// current rig (paper §3.3: edges for each optical sensor, surface samples for the
// range sensor) and builds each display (view/displays.h) on demand.
//
// The primary model is the scene's first model (the paper's world frame W is its
// model frame); its features drive the overlays and the range samples.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fusion/hsv_fusion.h"
#include "predict/features.h"
#include "scene/scene.h"
#include "view/display_catalog.h"
#include "view/displays.h"

namespace mv {

// D for eq 19 in a scene with neither a model nor lidar points in view (MS2's colour
// and thermal alone): a street scene's typical vehicle distance, metres. The thermal
// camera's offset shifts the mapping by su_F T / D pixels, so set the depth of what
// matters (render --fusion-depth, the viewer's slider).
inline constexpr double kFusionDepthWithoutDataM = 20.0;

struct ViewOptions {
  int width = 1280, height = 720;  // output size, pixels (3-D views)
  // Orbit camera overrides (radians, metres, world frame); unset = framed on the model
  // from the color sensor's side (orbit_camera_for).
  std::optional<double> azimuth, elevation, distance;
  std::optional<Eigen::Vector3d> point_of_interest;
  // HSV fusion (eq 19-21).
  double gamma = 0.4;
  // Depth for the eq 19 mapping: per-pixel from the range data when available
  // (falling back to `fusion_depth_m`), or the constant fusion_depth_m throughout.
  bool fusion_per_pixel_depth = true;
  std::optional<double> fusion_depth_m;  // default: SceneViews::fusion_depth()
  RangeDisplayOptions range;             // 3-D range displays; their depth window defaults
  bool range_window_set = false;         // to the model's range +- 15 m unless this is set
  // Overlays (color-overlay, flir-overlay): show only the part of the image around the
  // model (its predicted edges' bounding box grown by zoom_margin times its size on
  // each side), as Figure 1's "enlarged portion with the model overlaid".
  bool zoom_to_model = false;
  double zoom_margin = 0.6;
  // Radiometric thermal (flir-palette): the palette and the counts it spans (unset:
  // the image's 1st to 99th percentile).
  Palette thermal_palette = builtin_palette("ironbow");
  std::optional<double> thermal_min_counts, thermal_max_counts;
};

class SceneViews {
 public:
  // Loads the scene's models and data (InputError from scene/ for bad files). A scene
  // without a model (recordings alone) has the displays that need none: the images
  // and the lidar displays (unavailable_reason says so for the rest).
  explicit SceneViews(Scene scene);
  // The same on data already loaded (load_scene_data(scene), or frames an importer or
  // a batch holds in memory): nothing is read from disk. Throws InputError when `data`
  // does not hold one model per scene model.
  SceneViews(Scene scene, SceneData data);
  ~SceneViews();
  SceneViews(SceneViews&&) noexcept;
  SceneViews& operator=(SceneViews&&) noexcept;

  // Every display (view/display_catalog.h), in `modelview render`'s order: model,
  // color, flir, range, color-overlay, flir-overlay, color-on-model, flir-on-model,
  // range-3d, range-vs-model, range-color, range-color-averaged, range-flir,
  // fusion-value, fusion-saturation, flir-palette, lidar-over-color, lidar-image,
  // lidar-over-cameras, lidar-3d, lidar-color.
  // The one list.
  static const std::vector<DisplayInfo>& catalog();
  static const std::vector<std::string>& names();  // the catalog's names
  // The displays the viewer offers, in its panel order (Figure 7's first).
  static std::vector<std::string> viewer_panels();
  // Why a display cannot be built from this scene ("needs the color sensor's data"),
  // or empty when it can.
  std::string unavailable_reason(const std::string& name) const;
  // Throws InputError("<view>", name, ...) for an unknown or unavailable display.
  Display build(const std::string& name, const ViewOptions& options = {}) const;

  // Moves the rig (pose and sensor offsets) and re-predicts the features.
  void set_rig(const Rig& rig);
  const Rig& rig() const;
  const Scene& scene() const;
  const SceneData& data() const;
  // Range pixels (row-major) the matcher used, drawn yellow/cyan (§6.2).
  void set_matched_pixels(std::vector<int> pixels);

  const PredictedEdges* edges(SensorKind kind) const;  // null without such a sensor
  const SampledSurface* samples() const;               // null without a range sensor
  // The orbit camera 3-D displays use for `options` (overrides applied to the
  // default framing of orbit_camera_for).
  OrbitCamera camera(const ViewOptions& options = {}) const;
  // Depth of the primary model's centre in the color sensor's frame (metres).
  double model_depth() const;
  // The constant depth D (metres, the color sensor's frame) the eq 19 mapping uses when
  // ViewOptions::fusion_depth_m is unset: the model's depth; in a scene without a model
  // the median depth of the lidar points the color sensor sees; else
  // kFusionDepthWithoutDataM.
  double fusion_depth() const;

  struct Impl;  // opaque: what the catalog's builders (scene_views.cc) work on

 private:
  std::unique_ptr<Impl> impl_;
};

// Figure 1's layout: left column color and color with the model overlaid, centre
// column the range image, the model in 3-D, and range textured with optical imagery
// (two views), right column FLIR and FLIR with the model. `tiles` maps names as in
// SceneViews::names() to rendered RGB8 images; missing tiles are left dark. Each tile
// gets its title. Returns an RGB8 image about tile_width x 3 wide.
cv::Mat compose_figure1_mosaic(const std::vector<std::pair<std::string, cv::Mat>>& tiles, int tile_width = 480);

}  // namespace mv
