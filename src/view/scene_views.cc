#include "view/scene_views.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "fusion/pixel_mapping.h"
#include "geometry/error.h"
#include "model/reduce.h"
#include "sensor/point_cloud.h"
#include "view/lidar_displays.h"

namespace mv {

struct SceneViews::Impl {
  Scene scene;
  SceneData data;
  Rig rig;
  std::optional<std::size_t> color, thermal, range;  // range: a pinhole range sensor
  std::optional<std::size_t> lidar;                   // a spinning lidar
  std::unique_ptr<FeaturePredictor> predictor;
  Rigid3 world_from_model;
  PredictedEdges color_edges, thermal_edges;
  SampledSurface samples;
  std::vector<int> matched;

  const Model& model() const { return data.models.front(); }

  // The model reduced as the matcher reduces it (match/run_match.h matched_model): to
  // one pixel of the colour camera (else the FLIR, else the LADAR) at the object's
  // depth. Made once per footprint: the reduction of a detailed mesh takes a few
  // hundred milliseconds, too long for every redraw.
  struct Reduced {
    double footprint_m = 0;
    Model model;
  };
  const Reduced& reduced_model() const {
    const std::optional<std::size_t> k = color ? color : thermal ? thermal : range;
    double fp = 0;
    if (k) {
      const Pinhole& p = rig.sensor(*k).pinhole();
      fp = pixel_footprint_m((rig.platform_from_world() * world_from_model).translation.z(), p.su, p.sv);
    }
    std::lock_guard<std::mutex> lock(reduced_mutex);
    if (!reduced || reduced->footprint_m != fp) {
      Reduced r;
      r.footprint_m = fp;
      if (fp > 0) {
        ReductionOptions o;
        o.footprint_m = fp;
        r.model = reduce_model(model(), o);
      } else {
        r.model = model();
      }
      reduced = std::move(r);
    }
    return *reduced;
  }
  mutable std::mutex reduced_mutex;
  mutable std::optional<Reduced> reduced;

  const cv::Mat* image_of(const std::optional<std::size_t>& sensor) const {
    if (!sensor) return nullptr;
    const auto it = data.images.find(rig.sensor(*sensor).name);
    return it == data.images.end() ? nullptr : &it->second;
  }
  const PointCloud* lidar_data() const {
    if (!lidar) return nullptr;
    const auto it = data.clouds.find(rig.sensor(*lidar).name);
    return it == data.clouds.end() ? nullptr : &it->second;
  }
  const RangeImage* range_data() const {
    if (!range) return nullptr;
    const auto it = data.ranges.find(rig.sensor(*range).name);
    return it == data.ranges.end() ? nullptr : &it->second;
  }

  void predict() {
    if (!predictor) return;  // no model
    if (color)
      color_edges = predictor->predict_edges(rig.sensor(*color).pinhole(), rig.sensor_from_world(*color), world_from_model);
    if (thermal)
      thermal_edges =
          predictor->predict_edges(rig.sensor(*thermal).pinhole(), rig.sensor_from_world(*thermal), world_from_model);
    if (range)
      samples = predictor->sample_surface(rig.sensor(*range).pinhole(), rig.sensor_from_world(*range), world_from_model);
  }

  std::size_t reference_sensor() const { return color ? *color : (thermal ? *thermal : 0); }

  OrbitCamera camera(const ViewOptions& o) const {
    OrbitCamera cam = data.models.empty() ? lidar_camera()
                                          : orbit_camera_for(model(), world_from_model, rig.sensor_from_world(reference_sensor()));
    if (o.azimuth) cam.azimuth = *o.azimuth;
    if (o.elevation) cam.elevation = *o.elevation;
    if (o.distance) cam.distance = *o.distance;
    if (o.point_of_interest) cam.point_of_interest = *o.point_of_interest;
    return cam;
  }

  // Recordings without a model: from behind and above the lidar, looking at the road
  // 15 m ahead of it (OrbitCamera{} without a lidar).
  OrbitCamera lidar_camera() const {
    OrbitCamera cam;
    if (!lidar) return cam;
    const Rigid3 world_from_lidar = rig.sensor_from_world(*lidar).inverse();
    cam.point_of_interest = world_from_lidar * Eigen::Vector3d(15, 0, 0);
    const Eigen::Vector3d back = world_from_lidar.rotate(Eigen::Vector3d(-1, 0, 0));
    cam.azimuth = std::atan2(back.x(), back.z());
    cam.elevation = 0.45;
    cam.distance = 40;
    return cam;
  }

  double depth_in(std::size_t sensor) const {
    if (data.models.empty()) return 0;
    return (rig.sensor_from_world(sensor) * (world_from_model * (0.5 * (model().bbox_min() + model().bbox_max())))).z();
  }

  // The constant depth D of eq 19 when none is set: the model's depth in `sensor`; with
  // no model, the median depth of the lidar points `sensor` sees; else
  // kFusionDepthWithoutDataM.
  double default_depth_in(std::size_t sensor) const {
    if (!data.models.empty()) return depth_in(sensor);
    if (const PointCloud* cloud = lidar_data()) {
      const Rigid3 sensor_from_lidar = rig.sensor_from_sensor(sensor, *lidar);
      const RigSensor& s = rig.sensor(sensor);
      std::vector<double> z;
      for (const Eigen::Vector3f& p : cloud->points) {
        const Eigen::Vector3d q = sensor_from_lidar * p.cast<double>();
        if (q.z() <= 0.5 || !s.is_pinhole()) continue;
        if (const auto px = project(s.pinhole(), q); px && s.pinhole().contains(*px)) z.push_back(q.z());
      }
      if (!z.empty()) {
        std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
        return z[z.size() / 2];
      }
    }
    return kFusionDepthWithoutDataM;
  }

  RangeDisplayOptions range_options(const ViewOptions& o) const {
    RangeDisplayOptions r = o.range;
    if (!o.range_window_set && range) {
      const double centre_range =
          (rig.sensor_from_world(*range) * (world_from_model * (0.5 * (model().bbox_min() + model().bbox_max())))).norm();
      r.sensor_min_m = std::max(0.0, centre_range - 15.0);
      r.sensor_max_m = centre_range + 15.0;
    }
    r.matched_pixels = matched;
    return r;
  }
};

namespace {

// The overlay cut down to the model's surroundings: the image cropped and the lines
// shifted by the crop's origin, so pixel coordinates stay exact within the crop.
Display zoomed_overlay(const Display& full, const PredictedEdges& edges, double margin) {
  if (edges.edges.empty()) return full;
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (const auto& e : edges.edges)
    for (const Eigen::Vector2d& p : {e.a_pixel, e.b_pixel})
      umin = std::min(umin, p.x()), umax = std::max(umax, p.x()), vmin = std::min(vmin, p.y()), vmax = std::max(vmax, p.y());
  const double size = std::max({umax - umin, vmax - vmin, 8.0});
  const cv::Mat& image = full.images.at(0);
  // A 3:2 window around the model, inside the image.
  const double half_w = 0.5 * size * (1 + 2 * margin) * 1.5, half_h = half_w / 1.5;
  const double cu = 0.5 * (umin + umax), cv_ = 0.5 * (vmin + vmax);
  const int x0 = std::clamp(static_cast<int>(std::floor(cu - half_w)), 0, image.cols - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(cv_ - half_h)), 0, image.rows - 1);
  const int x1 = std::clamp(static_cast<int>(std::ceil(cu + half_w)), x0 + 1, image.cols);
  const int y1 = std::clamp(static_cast<int>(std::ceil(cv_ + half_h)), y0 + 1, image.rows);
  Display d = full;
  d.images[0] = image(cv::Rect(x0, y0, x1 - x0, y1 - y0)).clone();
  d.width = x1 - x0;
  d.height = y1 - y0;
  d.image_origin = Eigen::Vector2i(x0, y0);
  for (auto& p : d.overlay.lines.endpoints) p -= Eigen::Vector2f(static_cast<float>(x0), static_cast<float>(y0));
  return d;
}

}  // namespace

SceneViews::SceneViews(Scene scene) : SceneViews(scene, load_scene_data(scene)) {}

SceneViews::SceneViews(Scene scene, SceneData data) : impl_(std::make_unique<Impl>()) {
  impl_->data = std::move(data);
  if (impl_->data.models.size() != scene.models.size())
    throw InputError(scene.path.empty() ? "<scene>" : scene.path, "models",
                     "the loaded data holds " + std::to_string(impl_->data.models.size()) + " models for the scene's " +
                         std::to_string(scene.models.size()));
  impl_->rig = scene.rig();
  if (!scene.models.empty()) impl_->world_from_model = scene.models.front().world_from_model;
  impl_->scene = std::move(scene);
  impl_->color = impl_->rig.find_kind(SensorKind::color);
  impl_->thermal = impl_->rig.find_kind(SensorKind::thermal);
  for (std::size_t i = 0; i < impl_->rig.sensors().size(); ++i) {  // the first of each model
    const RigSensor& r = impl_->rig.sensor(i);
    if (r.kind != SensorKind::range) continue;
    if (r.is_pinhole() && !impl_->range) impl_->range = i;
    if (!r.is_pinhole() && !impl_->lidar) impl_->lidar = i;
  }
  if (!impl_->data.models.empty()) {  // a scene of recordings alone has no model to predict
    impl_->predictor = std::make_unique<FeaturePredictor>(impl_->data.models.front());
    impl_->predict();
  }
}

SceneViews::~SceneViews() = default;
SceneViews::SceneViews(SceneViews&&) noexcept = default;
SceneViews& SceneViews::operator=(SceneViews&&) noexcept = default;

namespace {

using Builder = std::function<Display(const SceneViews::Impl&, const ViewOptions&, const OrbitCamera&)>;
struct CatalogEntry {
  DisplayInfo info;
  int viewer_rank = -1;  // the viewer's panel order; -1: not offered
  Builder build;
};

constexpr unsigned S = kSceneInput, R = kRigInput, G = kRangeInput, F = kFusionInput, C = kCameraInput,
                   M = kMatchedInput;

Display overlay(const SceneViews::Impl& m, const ViewOptions& o, bool color) {
  const PredictedEdges& edges = color ? m.color_edges : m.thermal_edges;
  const Display full = model_over_image(color ? "model over color" : "model over flir",
                                        *m.image_of(color ? m.color : m.thermal), edges,
                                        color ? SensorKind::color : SensorKind::thermal);
  return o.zoom_to_model ? zoomed_overlay(full, edges, o.zoom_margin) : full;
}

Display image_on_model(const SceneViews::Impl& m, const ViewOptions& o, const OrbitCamera& cam, const std::string& name,
                       std::size_t s) {
  return image_over_model(name, m.model(), m.world_from_model, m.rig.sensor(s).pinhole(), m.rig.sensor_from_world(s),
                          *m.image_of(std::optional<std::size_t>(s)), cam, o.width, o.height);
}

Display range_and_model(const SceneViews::Impl& m, const ViewOptions& o, const OrbitCamera& cam, const std::string& name) {
  const std::size_t l = *m.range;
  RangeDisplayOptions r = m.range_options(o);
  if (name == "range-vs-model") {
    r.color_data_by_depth = false;
    r.style = QuadStyle::outline;
    r.show_model = false;
  } else {
    r.show_samples = false;
  }
  return model_and_range(name, *m.range_data(), m.rig.sensor(l).pinhole(), m.rig.sensor_from_world(l), &m.model(),
                         m.world_from_model, &m.samples, r, cam, o.width, o.height);
}

Display range_painted(const SceneViews::Impl& m, const ViewOptions& o, const OrbitCamera& cam, const std::string& name) {
  const std::size_t l = *m.range;
  const std::size_t s = name == "range-flir" ? *m.thermal : *m.color;
  const Rigid3 optical_from_range = m.rig.sensor_from_sensor(s, l);
  const Pinhole& lk = m.rig.sensor(l).pinhole();
  const cv::Mat& img = *m.image_of(std::optional<std::size_t>(s));
  const RangeColors colors =
      name == "range-color-averaged"
          ? color_range_by_pixel_averaging(*m.range_data(), lk, optical_from_range, m.rig.sensor(s).pinhole(), img,
                                           o.fusion_depth_m.value_or(m.depth_in(s)))
          : color_range_by_back_projection(*m.range_data(), lk, optical_from_range, m.rig.sensor(s).pinhole(), img);
  const RangeDisplayOptions window = m.range_options(o);
  return range_textured(name, *m.range_data(), lk, m.rig.sensor_from_world(l), colors, window.sensor_min_m,
                        window.sensor_max_m, cam, o.width, o.height);
}

// eq 19-21.
Display fusion(const SceneViews::Impl& m, const ViewOptions& o, HsvMode mode, const std::string& name) {
  const std::size_t c = *m.color, f = *m.thermal;
  const Pinhole& ck = m.rig.sensor(c).pinhole();
  const Pinhole& fk = m.rig.sensor(f).pinhole();
  const Rigid3 flir_from_color = m.rig.sensor_from_sensor(f, c);
  const double depth = o.fusion_depth_m.value_or(m.default_depth_in(c));
  PixelMap map;
  if (o.fusion_per_pixel_depth && m.range_data())
    map = per_pixel_depth_map(
        ck, fk, flir_from_color,
        optical_depth_from_range(*m.range_data(), m.rig.sensor(*m.range).pinhole(), m.rig.sensor_from_sensor(c, *m.range), ck),
        depth);
  else
    map = constant_depth_map(ck, fk, flir_from_color, depth);
  // 16-bit radiometric counts: F is normalised over the display window (the 1st-99th
  // percentile unless set), as flir-palette shows them; the min-max of eq 20 over raw
  // counts would let a few hot pixels (headlights, exhausts) flatten the rest.
  cv::Mat flir = *m.image_of(m.thermal);
  if (flir.depth() == CV_16U) {
    const ThermalWindow w = thermal_window(flir, o.thermal_min_counts, o.thermal_max_counts);
    flir.convertTo(flir, CV_8U, 255.0 / (w.max_counts - w.min_counts), -255.0 * w.min_counts / (w.max_counts - w.min_counts));
  }
  return image_display(name, fuse_hsv(*m.image_of(m.color), flir, map, mode, o.gamma));
}

Display lidar_over_color(const SceneViews::Impl& m, const ViewOptions& o) {
  const LidarWindow w = lidar_window(o.range_window_set, o.range.sensor_min_m, o.range.sensor_max_m, m.lidar_data()->points);
  return image_display("lidar over color",
                       points_over_image(*m.image_of(m.color), m.lidar_data()->points, m.rig.sensor(*m.color).pinhole(),
                                         m.rig.sensor_from_sensor(*m.color, *m.lidar), o.range.palette, w.min_m, w.max_m));
}

// Every color camera with its image, the sweep over each, three to a row in the
// scene's sensor order (nuScenes': front left, front, front right; then the back row).
Display lidar_over_cameras(const SceneViews::Impl& m, const ViewOptions& o) {
  const LidarWindow w = lidar_window(o.range_window_set, o.range.sensor_min_m, o.range.sensor_max_m, m.lidar_data()->points);
  std::vector<cv::Mat> tiles;
  for (std::size_t i = 0; i < m.rig.sensors().size(); ++i) {
    const RigSensor& s = m.rig.sensor(i);
    if (s.kind != SensorKind::color || !s.is_pinhole()) continue;
    const cv::Mat* image = m.image_of(std::optional<std::size_t>(i));
    if (!image) continue;
    // Dots sized to stay 3 pixels wide once the tile is scaled down to 640 columns.
    const int radius = std::max(1, static_cast<int>(std::lround(1.5 * image->cols / 640.0)));
    cv::Mat tile = points_over_image(*image, m.lidar_data()->points, s.pinhole(), m.rig.sensor_from_sensor(i, *m.lidar),
                                     o.range.palette, w.min_m, w.max_m, radius);
    const int tile_w = 640, tile_h = std::max(1, tile.rows * tile_w / std::max(1, tile.cols));
    cv::resize(tile, tile, cv::Size(tile_w, tile_h), 0, 0, cv::INTER_AREA);
    cv::putText(tile, s.name, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(tile, s.name, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(240, 240, 240), 1, cv::LINE_AA);
    tiles.push_back(tile);
  }
  const int per_row = std::min<int>(3, static_cast<int>(tiles.size()));
  const int rows = (static_cast<int>(tiles.size()) + per_row - 1) / per_row;
  int tile_h = 0;
  for (const cv::Mat& t : tiles) tile_h = std::max(tile_h, t.rows);
  cv::Mat out(rows * tile_h, per_row * 640, CV_8UC3, cv::Scalar(20, 22, 28));
  for (std::size_t k = 0; k < tiles.size(); ++k)
    tiles[k].copyTo(out(cv::Rect(static_cast<int>(k % per_row) * 640, static_cast<int>(k / per_row) * tile_h, 640, tiles[k].rows)));
  return image_display("lidar over every camera", out);
}

// The sweep in 3-D with the models: coloured by range, or painted with the first
// colour camera's image by true back-projection (points it does not see left out).
Display lidar_3d(const SceneViews::Impl& m, const ViewOptions& o, const OrbitCamera& cam, bool painted) {
  const PointCloud& cloud = *m.lidar_data();
  const Rigid3 world_from_lidar = m.rig.sensor_from_world(*m.lidar).inverse();
  std::vector<Eigen::Vector3f> in_world;
  in_world.reserve(cloud.size());
  const Eigen::Matrix3f r = world_from_lidar.rotation_matrix().cast<float>();
  const Eigen::Vector3f t = world_from_lidar.translation.cast<float>();
  for (const Eigen::Vector3f& p : cloud.points) in_world.push_back(r * p + t);
  std::vector<Rgba> colors;
  if (painted) {
    colors = camera_colors(cloud.points, m.rig.sensor(*m.color).pinhole(), m.rig.sensor_from_sensor(*m.color, *m.lidar),
                           *m.image_of(m.color));
  } else {
    const LidarWindow w = lidar_window(o.range_window_set, o.range.sensor_min_m, o.range.sensor_max_m, cloud.points);
    colors = range_colors(cloud.points, o.range.palette, w.min_m, w.max_m);
  }
  std::vector<PlacedModel> models;
  for (std::size_t i = 0; i < m.data.models.size(); ++i)
    models.push_back({&m.data.models[i], i == 0 ? m.world_from_model : m.scene.models[i].world_from_model});
  return points_and_models(painted ? "lidar painted with color" : "lidar and models in 3-D", in_world, colors, models, cam,
                           o.width, o.height);
}

Display lidar_image(const SceneViews::Impl& m, const ViewOptions& o) {
  // Unordered points have no beams: their spherical image at their resolution.
  const SensorModel& model = m.rig.sensor(*m.lidar).model;
  const auto* spinning = std::get_if<SpinningLidar>(&model);
  const SpinningLidar l = spinning ? *spinning : spherical_grid(std::get<UnorderedPoints>(model));
  const PointCloud& cloud = *m.lidar_data();
  const LidarWindow w = lidar_window(o.range_window_set, o.range.sensor_min_m, o.range.sensor_max_m, cloud.points);
  return image_display("lidar range image", spherical_picture(to_spherical_image(cloud, l, spinning && !cloud.ring.empty()),
                                                              o.range.palette, w.min_m, w.max_m));
}

Display reduced_model_view(const SceneViews::Impl& m, const ViewOptions& o, const OrbitCamera& cam) {
  const SceneViews::Impl::Reduced& r = m.reduced_model();
  char title[160];
  if (r.footprint_m > 0)
    std::snprintf(title, sizeof title, "model reduced to %.3f m (%zu triangles, %zu edges; the mesh has %zu)", r.footprint_m,
                  r.model.triangle_count(), r.model.edges.size(), m.model().triangle_count());
  else
    std::snprintf(title, sizeof title, "model (no camera to reduce to)");
  return model_alone(title, r.model, m.world_from_model, cam, Eigen::Vector3d(0.3, 0.9, 0.3), o.width, o.height);
}

// Every display, in `modelview render`'s order.
const std::vector<CatalogEntry>& catalog_entries() {
  using I = const SceneViews::Impl&;
  using O = const ViewOptions&;
  using Cam = const OrbitCamera&;
  static const std::vector<CatalogEntry> k = {
      {{"model", "model", "model", S | R | C, true, true}, 0,
       [](I m, O o, Cam cam) {
         return model_alone("model", m.model(), m.world_from_model, cam, Eigen::Vector3d(0.3, 0.9, 0.3), o.width, o.height);
       }},
      {{"model-reduced", "model as the matcher reduces it", "model", S | R | C, true, false}, 20,
       [](I m, O o, Cam cam) { return reduced_model_view(m, o, cam); }},
      {{"color", "color", "color", S}, 7, [](I m, O, Cam) { return image_display("color", *m.image_of(m.color)); }},
      {{"flir", "FLIR", "thermal", S}, 8,
       [](I m, O, Cam) {
         // 16-bit counts (radiometric thermal) shown white-hot over their 1st-99th percentile.
         const cv::Mat& t = *m.image_of(m.thermal);
         if (t.depth() == CV_8U) return image_display("flir", t);
         return image_display("flir", thermal_picture(t, builtin_palette("white-hot"), thermal_window(t, {}, {})));
       }},
      {{"range", "LADAR range image", "model+range", S | G}, 9,
       [](I m, O o, Cam) {
         const RangeDisplayOptions r = m.range_options(o);
         return image_display("range", range_picture(*m.range_data(), r.palette, r.sensor_min_m, r.sensor_max_m));
       }},
      {{"color-overlay", "model over color", "model+color", S | R | M, true, true}, 1, [](I m, O o, Cam) { return overlay(m, o, true); }},
      {{"flir-overlay", "model over FLIR", "model+thermal", S | R | M, true, true}, 2, [](I m, O o, Cam) { return overlay(m, o, false); }},
      {{"color-on-model", "color on the model", "model+color", S | R | C}, 10,
       [](I m, O o, Cam cam) { return image_on_model(m, o, cam, "color-on-model", *m.color); }},
      {{"flir-on-model", "FLIR on the model", "model+thermal", S | R | C}, 11,
       [](I m, O o, Cam cam) { return image_on_model(m, o, cam, "flir-on-model", *m.thermal); }},
      {{"range-3d", "model and LADAR in 3-D", "model+range", S | R | G | C | M}, 6,
       [](I m, O o, Cam cam) { return range_and_model(m, o, cam, "range-3d"); }},
      {{"range-vs-model", "LADAR against the model", "model+range", S | R | G | C | M, true, true}, 3,
       [](I m, O o, Cam cam) { return range_and_model(m, o, cam, "range-vs-model"); }},
      {{"range-color", "LADAR textured with color", "model+range+color", S | R | F | C}, 5,
       [](I m, O o, Cam cam) { return range_painted(m, o, cam, "range-color"); }},
      {{"range-color-averaged", "LADAR with color averaged", "model+range+color", S | R | F | C}, 12,
       [](I m, O o, Cam cam) { return range_painted(m, o, cam, "range-color-averaged"); }},
      {{"range-flir", "LADAR textured with FLIR", "model+range+thermal", S | R | F | C}, 13,
       [](I m, O o, Cam cam) { return range_painted(m, o, cam, "range-flir"); }},
      // The viewer shows these two as one panel, "fusion", whose HSV mode picks one.
      {{"fusion-value", "FLIR fused into color (value)", "color+thermal", S | R | F | G}, 4,
       [](I m, O o, Cam) { return fusion(m, o, HsvMode::value, "fusion-value"); }},
      {{"fusion-saturation", "FLIR fused into color (saturation)", "color+thermal", S | R | F | G, false}, -1,
       [](I m, O o, Cam) { return fusion(m, o, HsvMode::saturation, "fusion-saturation"); }},
      {{"flir-palette", "FLIR through a thermal palette", "thermal", S | G}, 17,
       [](I m, O o, Cam) {
         const cv::Mat& t = *m.image_of(m.thermal);
         return image_display("flir (palette)",
                              thermal_picture(t, o.thermal_palette, thermal_window(t, o.thermal_min_counts, o.thermal_max_counts)));
       }},
      {{"lidar-over-color", "lidar over color", "lidar+color", S | R | G, true, true}, 14, [](I m, O o, Cam) { return lidar_over_color(m, o); }},
      {{"lidar-image", "lidar range image", "lidar", S | G}, 15, [](I m, O o, Cam) { return lidar_image(m, o); }},
      {{"lidar-3d", "lidar and models in 3-D", "lidar", S | R | G | C, true, true}, 18,
       [](I m, O o, Cam cam) { return lidar_3d(m, o, cam, false); }},
      {{"lidar-color", "lidar painted with color", "lidar+color", S | R | C}, 19,
       [](I m, O o, Cam cam) { return lidar_3d(m, o, cam, true); }},
      {{"lidar-over-cameras", "lidar over every camera", "lidar+color", S | R | G}, 16,
       [](I m, O o, Cam) { return lidar_over_cameras(m, o); }},
  };
  return k;
}

const CatalogEntry* find_entry(const std::string& name) {
  for (const CatalogEntry& e : catalog_entries())
    if (e.info.name == name) return &e;
  return nullptr;
}

}  // namespace

const std::vector<DisplayInfo>& SceneViews::catalog() {
  static const std::vector<DisplayInfo> k = [] {
    std::vector<DisplayInfo> out;
    for (const CatalogEntry& e : catalog_entries()) out.push_back(e.info);
    return out;
  }();
  return k;
}

std::vector<std::string> SceneViews::viewer_panels() {
  std::vector<std::pair<int, std::string>> ranked;
  for (const CatalogEntry& e : catalog_entries())
    if (e.info.in_viewer && e.viewer_rank >= 0) ranked.push_back({e.viewer_rank, e.info.name});
  std::sort(ranked.begin(), ranked.end());
  std::vector<std::string> out;
  for (const auto& [rank, name] : ranked) out.push_back(name);
  return out;
}

const std::vector<std::string>& SceneViews::names() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> out;
    for (const CatalogEntry& e : catalog_entries()) out.push_back(e.info.name);
    return out;
  }();
  return k;
}

std::string SceneViews::unavailable_reason(const std::string& name) const {
  const CatalogEntry* entry = find_entry(name);
  if (!entry) return "unknown display";
  const Impl& m = *impl_;
  const std::string& need = entry->info.needs;
  std::size_t at = 0;
  while (at < need.size()) {
    const std::size_t plus = need.find('+', at);
    const std::string k = need.substr(at, plus == std::string::npos ? std::string::npos : plus - at);
    at = plus == std::string::npos ? need.size() : plus + 1;
    if (k == "model" && m.data.models.empty()) return "needs a model in the scene";
    if (k == "color" && !m.image_of(m.color)) return "needs the color sensor's data";
    if (k == "thermal" && !m.image_of(m.thermal)) return "needs the thermal sensor's data";
    if (k == "range" && !m.range_data()) return "needs the range sensor's data (a pinhole range image)";
    if (k == "lidar" && !m.lidar_data()) return "needs a lidar's points";
  }
  return "";
}

Display SceneViews::build(const std::string& name, const ViewOptions& o) const {
  if (const std::string why = unavailable_reason(name); !why.empty()) {
    std::string known;
    for (const auto& n : names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("<view>", name, why == "unknown display" ? why + "; known: " + known : why);
  }
  const OrbitCamera cam = impl_->camera(o);  // on the model, or the lidar's road without one
  return find_entry(name)->build(*impl_, o, cam);
}

void SceneViews::set_rig(const Rig& rig) {
  impl_->rig = rig;
  impl_->predict();
}
const Rig& SceneViews::rig() const { return impl_->rig; }
const Scene& SceneViews::scene() const { return impl_->scene; }
const SceneData& SceneViews::data() const { return impl_->data; }
void SceneViews::set_matched_pixels(std::vector<int> pixels) { impl_->matched = std::move(pixels); }
const PredictedEdges* SceneViews::edges(SensorKind kind) const {
  if (kind == SensorKind::color) return impl_->color ? &impl_->color_edges : nullptr;
  if (kind == SensorKind::thermal) return impl_->thermal ? &impl_->thermal_edges : nullptr;
  return nullptr;
}
const SampledSurface* SceneViews::samples() const { return impl_->range ? &impl_->samples : nullptr; }
OrbitCamera SceneViews::camera(const ViewOptions& options) const { return impl_->camera(options); }
double SceneViews::model_depth() const { return impl_->depth_in(impl_->reference_sensor()); }
double SceneViews::fusion_depth() const { return impl_->default_depth_in(impl_->reference_sensor()); }

cv::Mat compose_figure1_mosaic(const std::vector<std::pair<std::string, cv::Mat>>& tiles, int tile_width) {
  const int w = tile_width, h = tile_width * 9 / 16;  // centre-column slot; side slots are 2h tall
  cv::Mat out(4 * h, 3 * w, CV_8UC3, cv::Scalar(20, 22, 28));
  auto find = [&](const std::string& name) -> const cv::Mat* {
    for (const auto& [n, img] : tiles)
      if (n == name && !img.empty()) return &img;
    return nullptr;
  };
  auto place = [&](const std::string& name, const std::string& title, cv::Rect slot) {
    if (const cv::Mat* img = find(name)) {
      cv::Mat rgb = *img;
      if (rgb.channels() == 1) cv::cvtColor(rgb, rgb, cv::COLOR_GRAY2RGB);
      const double s = std::min(double(slot.width - 4) / rgb.cols, double(slot.height - 4) / rgb.rows);
      cv::Mat scaled;
      cv::resize(rgb, scaled, cv::Size(std::max(1, int(rgb.cols * s)), std::max(1, int(rgb.rows * s))), 0, 0,
                 s > 2 ? cv::INTER_NEAREST : cv::INTER_AREA);
      const cv::Rect dst(slot.x + (slot.width - scaled.cols) / 2, slot.y + (slot.height - scaled.rows) / 2, scaled.cols, scaled.rows);
      scaled.copyTo(out(dst));
    }
    cv::rectangle(out, slot, cv::Scalar(60, 64, 72), 1);
    cv::putText(out, title, {slot.x + 8, slot.y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(out, title, {slot.x + 8, slot.y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  };
  place("color", "color", {0, 0, w, 2 * h});
  place("color-overlay", "model over color", {0, 2 * h, w, 2 * h});
  place("range", "LADAR range image", {w, 0, w, h});
  place("range-3d", "model and LADAR in 3-D", {w, h, w, h});
  place("range-color", "LADAR textured with color", {w, 2 * h, w, h});
  place("range-color-2", "LADAR textured with color (other view)", {w, 3 * h, w, h});
  place("flir", "FLIR", {2 * w, 0, w, 2 * h});
  place("flir-overlay", "model over FLIR", {2 * w, 2 * h, w, 2 * h});
  return out;
}

}  // namespace mv
