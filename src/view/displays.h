// view/displays.h
// What each ModelView display shows (paper §6-8), built as GPU-free Displays from
// the model, the rig, the sensor data and the predicted features. The same Display
// renders in the viewer window, in `modelview render` and in tests.
//
// Frames: everything 3-D is drawn in the world frame W (= the model frame, +y up,
// metres); a sensor at sensor_from_world; range data placed in W through
// world_from_range = range_from_world^-1. Colors: linear RGBA in [0, 1].
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "fusion/range_texture.h"
#include "geometry/pinhole.h"
#include "geometry/rigid3.h"
#include "model/model.h"
#include "predict/features.h"
#include "sensor/range_image.h"
#include "sensor/rig.h"
#include "view/drawables.h"
#include "view/palette.h"

namespace mv {

// What builders skipped rather than draw as garbage (paper §6.1.2's degenerate faces,
// points behind a sensor, empty returns, NaN ranges).
struct DisplayStats {
  std::size_t drawn = 0;             // primitives drawn (quads, segments, texels)
  std::size_t degenerate_faces = 0;  // faces whose basis vectors are collinear
  std::size_t behind_sensor = 0;     // points at or behind a sensor's image plane
  std::size_t no_return = 0;         // range pixels without a return (NaN)
  std::size_t outside_depth = 0;     // range pixels outside the de-clutter depth window
};

// 1. Model over image (§6.1.1, eq 8): predicted edges over the sensor's image. Color:
// silhouette red, internal green; thermal (and range): all black. `image` is RGB8 or
// gray8 of the sensor's size; `edges` were predicted for this sensor.
Display model_over_image(const std::string& title, const cv::Mat& image, const PredictedEdges& edges,
                         SensorKind kind, float line_width = 1.5f);

// A sensible orbit camera for looking at a model in the world: point of interest at the
// model's centre, from the side a sensor at `sensor_from_world` sees it, slightly above,
// at a distance that frames the model (about three times its size).
OrbitCamera orbit_camera_for(const Model& model, const Rigid3& world_from_model, const Rigid3& sensor_from_world);

// The model alone (Fig. 7's first window): faces shaded by their surface's albedo under
// a light (world frame, unit, toward the light), edges drawn dark.
Display model_alone(const std::string& title, const Model& model, const Rigid3& world_from_model,
                    const OrbitCamera& camera, const Eigen::Vector3d& light_in_world, int width, int height);

// 2. Image over model (§6.1.2, eq 9-12): every image pixel that sees a visible model
// face (found by ray casting the model from the sensor) becomes a quad on that face:
// its four corners mapped back with eq 12 through the face's basis, colored with the
// pixel. Faces the sensor does not see stay gray. Degenerate faces are skipped and
// counted.
Display image_over_model(const std::string& title, const Model& model, const Rigid3& world_from_model,
                         const Pinhole& sensor, const Rigid3& sensor_from_world, const cv::Mat& image,
                         const OrbitCamera& camera, int width, int height, DisplayStats* stats = nullptr);

// 3. Model and LADAR in 3-D (§6.2).
struct RangeDisplayOptions {
  QuadStyle style = QuadStyle::filled;
  // Data colors: by `palette` over the depth window, or plain blue (model-vs-data view).
  bool color_data_by_depth = true;
  Palette palette = builtin_palette("pseudo");
  // De-clutter: show range pixels whose range (metres from the sensor) lies in
  // [sensor_min_m, sensor_max_m] and whose distance from the viewer's eye lies in
  // [viewer_min_m, viewer_max_m]. The palette spans the sensor window.
  double sensor_min_m = 0, sensor_max_m = 1e9;
  double viewer_min_m = 0, viewer_max_m = 1e9;
  bool show_data = true;
  bool show_model = true;          // the model drawn in the range frame (flat gray faces)
  bool show_samples = true;        // predicted surface samples (red rectangles)
  // Range pixels (row-major indices) used by the matcher: their samples yellow, data cyan.
  std::vector<int> matched_pixels;
};

Display model_and_range(const std::string& title, const RangeImage& range, const Pinhole& range_sensor,
                        const Rigid3& range_from_world, const Model* model, const Rigid3& world_from_model,
                        const SampledSurface* samples, const RangeDisplayOptions& options, const OrbitCamera& camera,
                        int width, int height, DisplayStats* stats = nullptr);

// 4. Range textured with optical imagery (§4.4, §6): every range pixel's rectangle
// (eq 16 corners) painted with `colors` (true back-projection or RangeView's
// averaging, fusion/range_texture.h). Pixels without a color, or whose range lies
// outside [min_range_m, max_range_m] (de-clutter), are skipped.
Display range_textured(const std::string& title, const RangeImage& range, const Pinhole& range_sensor,
                       const Rigid3& range_from_world, const RangeColors& colors, double min_range_m,
                       double max_range_m, const OrbitCamera& camera, int width, int height,
                       DisplayStats* stats = nullptr);

// 6. Points in 3-D (a lidar sweep, world frame, metres), each a screen-aligned square
// of pixel_size pixels in its colour (points with colour alpha 0 are left out), with
// the models (shaded gray faces) at their poses.
struct PlacedModel {
  const Model* model = nullptr;
  Rigid3 world_from_model;
};
Display points_and_models(const std::string& title, const std::vector<Eigen::Vector3f>& points_in_world,
                          const std::vector<Rgba>& colors, const std::vector<PlacedModel>& models, const OrbitCamera& camera,
                          int width, int height, float pixel_size = 2);

// 5. An image shown as it is (sensor images, the range image in gray, HSV fusion).
Display image_display(const std::string& title, const cv::Mat& image);

// The range image as a 2-D picture (Fig. 1 top centre): each pixel colored by `palette`
// over [min_m, max_m]; no return black. RGB8, range.width x range.height.
cv::Mat range_picture(const RangeImage& range, const Palette& palette, double min_m, double max_m);

// Converts 0..1 linear RGBA to an 8-bit RGB cv::Vec3b.
cv::Vec3b to_rgb8(const Rgba& c);

}  // namespace mv
