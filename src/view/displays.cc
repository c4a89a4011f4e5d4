#include "view/displays.h"

#include "geometry/error.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "fusion/face_texture.h"
#include "geometry/range_projection.h"
#include "raycast/pinhole_rays.h"
#include "raycast/ray_scene.h"

namespace mv {
namespace {

constexpr Rgba kRed{1, 0, 0, 1}, kGreen{0, 1, 0, 1}, kBlack{0, 0, 0, 1}, kBlue{0.15f, 0.35f, 1, 1};
constexpr Rgba kYellow{1, 1, 0, 1}, kCyan{0, 1, 1, 1}, kModelGray{0.55f, 0.55f, 0.55f, 1};
constexpr Rgba kBackground{0.08f, 0.09f, 0.11f, 1};

Eigen::Vector3f f3(const Eigen::Vector3d& v) { return v.cast<float>(); }

Rgba shade(const Eigen::Vector3d& albedo, const Eigen::Vector3d& normal, const Eigen::Vector3d& light) {
  // Lambert plus ambient, scaled so a dark olive albedo still reads on screen.
  const double k = 0.35 + 0.65 * std::max(0.0, normal.dot(light));
  const Eigen::Vector3d c = (albedo * (1.6 * k)).cwiseMin(1.0);
  return {static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()), 1};
}

void add_model_faces(Layer3D& layer, const Model& model, const Rigid3& world_from_model,
                     const Eigen::Vector3d& light_in_world, bool use_albedo) {
  for (const Face& face : model.faces) {
    const Eigen::Vector3d n = world_from_model.rotate(face.normal);
    const Eigen::Vector3d albedo = use_albedo ? model.surfaces.at(face.surface).material.albedo : Eigen::Vector3d(0.45, 0.45, 0.45);
    const Rgba color = shade(albedo, n, light_in_world);
    for (const auto& t : face.triangles)
      layer.triangles.add(f3(world_from_model * model.vertices[t[0]]), f3(world_from_model * model.vertices[t[1]]),
                          f3(world_from_model * model.vertices[t[2]]), color);
  }
}

void add_model_edges(Layer3D& layer, const Model& model, const Rigid3& world_from_model, const Rgba& color) {
  layer.lines.reserve(model.edges.size());
  for (const Edge& e : model.edges)
    layer.lines.add(f3(world_from_model * model.vertices[e.v0]), f3(world_from_model * model.vertices[e.v1]), color, 1);
}

Display empty_3d(const std::string& title, const OrbitCamera& camera, int width, int height) {
  Display d;
  d.title = title;
  d.width = width;
  d.height = height;
  d.clear_color = kBackground;
  d.camera = camera;
  return d;
}

Rgba pixel_color(const cv::Mat& image, int u, int v) {
  if (image.channels() == 3) {
    const cv::Vec3b p = image.at<cv::Vec3b>(v, u);
    return {p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f, 1};
  }
  const float g = image.at<std::uint8_t>(v, u) / 255.0f;
  return {g, g, g, 1};
}

}  // namespace

cv::Vec3b to_rgb8(const Rgba& c) {
  auto b = [](float x) { return static_cast<uchar>(std::lround(std::clamp(x, 0.0f, 1.0f) * 255.0f)); };
  return {b(c.r), b(c.g), b(c.b)};
}

Display model_over_image(const std::string& title, const cv::Mat& image, const PredictedEdges& edges, SensorKind kind,
                         float line_width) {
  Display d = image_display(title, image);
  d.overlay.lines.reserve(edges.edges.size());
  for (const PredictedEdge& e : edges.edges) {
    const Rgba color = kind != SensorKind::color ? kBlack : (e.kind == EdgeKind::silhouette ? kRed : kGreen);
    d.overlay.lines.add(e.a_pixel.cast<float>(), e.b_pixel.cast<float>(), color, line_width);
  }
  return d;
}

OrbitCamera orbit_camera_for(const Model& model, const Rigid3& world_from_model, const Rigid3& sensor_from_world) {
  OrbitCamera cam;
  cam.point_of_interest = world_from_model * (0.5 * (model.bbox_min() + model.bbox_max()));
  const Eigen::Vector3d sensor_in_world = sensor_from_world.inverse().translation;
  const Eigen::Vector3d d = (sensor_in_world - cam.point_of_interest).normalized();
  cam.azimuth = std::atan2(d.x(), d.z());
  // A little above the sensor's line of sight, so the top of the model shows.
  cam.elevation = std::asin(std::clamp(d.y(), -1.0, 1.0)) + 0.35;
  cam.distance = 2.2 * std::max(1.0, model.size().norm());
  return cam;
}

Display points_and_models(const std::string& title, const std::vector<Eigen::Vector3f>& points_in_world,
                          const std::vector<Rgba>& colors, const std::vector<PlacedModel>& models, const OrbitCamera& camera,
                          int width, int height, float pixel_size) {
  if (colors.size() != points_in_world.size())
    throw InputError("<display " + title + ">", "colors", "one colour per point: " + std::to_string(colors.size()) + " for " +
                                                              std::to_string(points_in_world.size()) + " points");
  Display d = empty_3d(title, camera, width, height);
  for (const PlacedModel& m : models)
    if (m.model) add_model_faces(d.scene, *m.model, m.world_from_model, Eigen::Vector3d(0.3, 0.9, 0.3).normalized(), false);
  d.scene.points.pixel_size = pixel_size;
  d.scene.points.positions.reserve(points_in_world.size());
  d.scene.points.colors.reserve(points_in_world.size());
  for (std::size_t i = 0; i < points_in_world.size(); ++i)
    if (colors[i].a > 0) d.scene.points.add(points_in_world[i], colors[i]);
  return d;
}

Display model_alone(const std::string& title, const Model& model, const Rigid3& world_from_model,
                    const OrbitCamera& camera, const Eigen::Vector3d& light_in_world, int width, int height) {
  Display d = empty_3d(title, camera, width, height);
  add_model_faces(d.scene, model, world_from_model, light_in_world.normalized(), true);
  add_model_edges(d.scene, model, world_from_model, {0.05f, 0.05f, 0.05f, 1});
  return d;
}

Display image_over_model(const std::string& title, const Model& model, const Rigid3& world_from_model,
                         const Pinhole& sensor, const Rigid3& sensor_from_world, const cv::Mat& image,
                         const OrbitCamera& camera, int width, int height, DisplayStats* stats) {
  DisplayStats local;
  DisplayStats& st = stats ? *stats : local;
  st = {};
  Display d = empty_3d(title, camera, width, height);
  add_model_faces(d.scene, model, world_from_model, Eigen::Vector3d(0.3, 0.9, 0.3).normalized(), false);

  // One basis per face (eq 9-10), from its outer loop (or its triangles' vertices).
  std::vector<std::optional<FaceBasis>> bases(model.faces.size());
  for (std::size_t f = 0; f < model.faces.size(); ++f) {
    std::vector<Eigen::Vector3d> loop;
    const Face& face = model.faces[f];
    if (face.boundary_vertices.size() >= 3)
      for (int vi : face.boundary_vertices) loop.push_back(world_from_model * model.vertices[vi]);
    else
      for (const auto& t : face.triangles)
        for (int vi : t) loop.push_back(world_from_model * model.vertices[vi]);
    bases[f] = make_face_basis(loop, sensor_from_world, sensor);
  }

  // The pixels the model can cover: the bounding box of its projected vertices.
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (const auto& v : model.vertices) {
    const auto p = project(sensor, sensor_from_world * (world_from_model * v));
    if (!p) {
      ++st.behind_sensor;
      continue;
    }
    umin = std::min(umin, p->x()), umax = std::max(umax, p->x());
    vmin = std::min(vmin, p->y()), vmax = std::max(vmax, p->y());
  }
  const int u0 = std::max(0, static_cast<int>(std::floor(umin))), u1 = std::min(sensor.width - 1, static_cast<int>(std::ceil(umax)));
  const int v0 = std::max(0, static_cast<int>(std::floor(vmin))), v1 = std::min(sensor.height - 1, static_cast<int>(std::ceil(vmax)));
  if (u0 > u1 || v0 > v1) return d;

  const RayScene scene({mesh_from_model(model, world_from_model, 1)});
  const PinholeRays rays(sensor, sensor_from_world);
  std::vector<Ray> batch;
  batch.reserve(static_cast<std::size_t>(u1 - u0 + 1) * (v1 - v0 + 1));
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) batch.push_back(rays.ray(u, v));
  const auto hits = scene.intersect(batch);

  Quads texels;
  texels.style = QuadStyle::filled;
  std::unordered_set<int> degenerate_seen;
  std::size_t k = 0;
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u, ++k) {
      const auto& hit = hits[k];
      if (!hit || hit->normal.dot(batch[k].direction) >= 0) continue;  // miss, or the inside of a face
      const auto& basis = bases.at(hit->face_id);
      if (!basis) {
        if (degenerate_seen.insert(hit->face_id).second) ++st.degenerate_faces;
        continue;
      }
      // Eq 12 for the pixel's four corners, lifted 5 mm off the face so the texel shows over it.
      const Eigen::Vector3d lift = 0.005 * world_from_model.rotate(model.faces[hit->face_id].normal);
      std::array<Eigen::Vector3f, 4> c;
      const double du[4] = {-0.5, 0.5, 0.5, -0.5}, dv[4] = {-0.5, -0.5, 0.5, 0.5};
      for (int i = 0; i < 4; ++i) c[i] = f3(image_to_face(*basis, Eigen::Vector2d(u + du[i], v + dv[i])) + lift);
      texels.add(c[0], c[1], c[2], c[3], pixel_color(image, u, v));
    }
  st.drawn = texels.size();
  d.scene.quads.push_back(std::move(texels));
  return d;
}

Display model_and_range(const std::string& title, const RangeImage& range, const Pinhole& range_sensor,
                        const Rigid3& range_from_world, const Model* model, const Rigid3& world_from_model,
                        const SampledSurface* samples, const RangeDisplayOptions& o, const OrbitCamera& camera,
                        int width, int height, DisplayStats* stats) {
  DisplayStats local;
  DisplayStats& st = stats ? *stats : local;
  st = {};
  Display d = empty_3d(title, camera, width, height);
  const Rigid3 world_from_range = range_from_world.inverse();
  const Eigen::Vector3d eye = camera.eye();
  const std::unordered_set<int> matched(o.matched_pixels.begin(), o.matched_pixels.end());

  // The palette spans the returns inside the sensor window.
  double lo = 1e300, hi = -1e300;
  for (float r : range.range_m)
    if (std::isfinite(r) && r >= o.sensor_min_m && r <= o.sensor_max_m) lo = std::min(lo, double(r)), hi = std::max(hi, double(r));
  const double span = hi > lo ? hi - lo : 1.0;

  auto in_viewer_window = [&](const Eigen::Vector3d& p_in_world) {
    const double dist = (p_in_world - eye).norm();
    return dist >= o.viewer_min_m && dist <= o.viewer_max_m;
  };
  auto add_pixel = [&](Quads& quads, int u, int v, double r, const Rgba& color) {
    const auto corners = range_pixel_corners(range_sensor, u, v, r);
    quads.add(f3(world_from_range * corners[0]), f3(world_from_range * corners[1]), f3(world_from_range * corners[2]),
              f3(world_from_range * corners[3]), color);
  };

  if (model && o.show_model) add_model_faces(d.scene, *model, world_from_model, Eigen::Vector3d(0.3, 0.9, 0.3).normalized(), false);

  if (o.show_data) {
    Quads data;
    data.style = o.style;
    data.reserve(range.range_m.size());
    for (int v = 0; v < range.height; ++v)
      for (int u = 0; u < range.width; ++u) {
        const int i = v * range.width + u;
        const float r = range.range_m[i];
        if (!std::isfinite(r)) {
          ++st.no_return;
          continue;
        }
        if (r < o.sensor_min_m || r > o.sensor_max_m || !in_viewer_window(world_from_range * back_project_range(range_sensor, u, v, r))) {
          ++st.outside_depth;
          continue;
        }
        const Rgba color = matched.count(i) ? kCyan : (o.color_data_by_depth ? o.palette.at((r - lo) / span) : kBlue);
        add_pixel(data, u, v, r, color);
      }
    st.drawn += data.size();
    d.scene.quads.push_back(std::move(data));
  }
  if (samples && o.show_samples) {
    Quads model_samples;
    model_samples.style = o.style;
    for (const SurfaceSample& s : samples->samples) {
      if (!in_viewer_window(s.p_in_world)) continue;
      add_pixel(model_samples, s.u, s.v, s.range_m, matched.count(s.v * range.width + s.u) ? kYellow : kRed);
    }
    st.drawn += model_samples.size();
    d.scene.quads.push_back(std::move(model_samples));
  }
  return d;
}

Display range_textured(const std::string& title, const RangeImage& range, const Pinhole& range_sensor,
                       const Rigid3& range_from_world, const RangeColors& colors, double min_range_m,
                       double max_range_m, const OrbitCamera& camera, int width, int height, DisplayStats* stats) {
  DisplayStats local;
  DisplayStats& st = stats ? *stats : local;
  st = {};
  Display d = empty_3d(title, camera, width, height);
  const Rigid3 world_from_range = range_from_world.inverse();
  Quads quads;
  quads.reserve(range.range_m.size());
  for (int v = 0; v < range.height; ++v)
    for (int u = 0; u < range.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * range.width + u;
      const float r = range.range_m[i];
      if (!std::isfinite(r)) {
        ++st.no_return;
        continue;
      }
      if (i >= colors.valid.size() || !colors.valid[i]) continue;
      if (r < min_range_m || r > max_range_m) {
        ++st.outside_depth;
        continue;
      }
      const auto c = range_pixel_corners(range_sensor, u, v, r);
      const Eigen::Vector3f& rgb = colors.rgb[i];
      quads.add(f3(world_from_range * c[0]), f3(world_from_range * c[1]), f3(world_from_range * c[2]),
                f3(world_from_range * c[3]), {rgb.x(), rgb.y(), rgb.z(), 1});
    }
  st.drawn = quads.size();
  d.scene.quads.push_back(std::move(quads));
  return d;
}

Display image_display(const std::string& title, const cv::Mat& image) {
  Display d;
  d.title = title;
  d.width = image.cols;
  d.height = image.rows;
  d.images.push_back(image);
  d.overlay.background_image = 0;
  return d;
}

cv::Mat range_picture(const RangeImage& range, const Palette& palette, double min_m, double max_m) {
  cv::Mat out(range.height, range.width, CV_8UC3, cv::Scalar(0, 0, 0));
  const double span = max_m > min_m ? max_m - min_m : 1.0;
  for (int v = 0; v < range.height; ++v)
    for (int u = 0; u < range.width; ++u) {
      const float r = range.range_m[static_cast<std::size_t>(v) * range.width + u];
      if (std::isfinite(r)) out.at<cv::Vec3b>(v, u) = to_rgb8(palette.at((r - min_m) / span));
    }
  return out;
}

}  // namespace mv
