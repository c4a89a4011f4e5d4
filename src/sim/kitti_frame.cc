#include "sim/kitti_frame.h"

#include <Eigen/Geometry>
#include <chrono>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "io/kitti_scene.h"
#include "model/builtin.h"
#include "raycast/pinhole_rays.h"
#include "sensor/image.h"
#include "sensor/point_cloud_io.h"
#include "sim/clutter.h"
#include "sim/random.h"
#include "sim/sun.h"

namespace mv {
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kImageWidth = 1242, kImageHeight = 375;  // KITTI's camera 2
constexpr double kEgoRadiusM = 2.5;                     // the ego vehicle's footprint, kept clear

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double footprint_radius(const Model& m) { return 0.5 * std::hypot(m.size().x(), m.size().z()); }

Eigen::Vector2d xz(const Eigen::Vector3d& p) { return {p.x(), p.z()}; }

bool is_kitti_vehicle_type(const std::string& t) { return t == "Car" || t == "Van" || t == "Truck" || t == "Tram"; }

}  // namespace

SimOptions KittiSimOptions::default_sim() {
  SimOptions o;
  o.range_m = 20;  // unused here but validated
  o.terrain.half_size_m = 200;
  o.terrain.spacing_m = 2.5;
  o.terrain.relief_m = 0;  // flat: a road-like plane under the ego vehicle
  o.clutter.trees = 25;
  o.clutter.bushes = 60;
  o.clutter.rocks = 40;
  o.clutter.tree_line = true;
  o.clutter.tree_line_distance_m = 60;
  o.color_edge_samples = 4;
  return o;
}

void KittiSimOptions::validate(const std::string& source) const {
  mv::validate(sim, source);
  lidar.validate(source);
  if (placements.size() != sim.vehicles.size())
    throw InputError(source, "placements", std::to_string(placements.size()) + " placements for " +
                                               std::to_string(sim.vehicles.size()) + " vehicles");
  if (!(std::isfinite(lidar_height_m) && lidar_height_m >= 0.5 && lidar_height_m <= 5))
    throw InputError(source, "lidar_height", "the lidar's height must be in [0.5, 5] m");
  for (std::size_t i = 0; i < placements.size(); ++i) {
    const KittiPlacement& p = placements[i];
    const std::string key = "placements[" + std::to_string(i) + "]";
    if (!(std::isfinite(p.forward_m) && std::isfinite(p.left_m) && std::isfinite(p.yaw_rad)))
      throw InputError(source, key, "position and yaw must be finite");
    const double r = std::hypot(p.forward_m, p.left_m);
    if (r < 4 || r > 60)
      throw InputError(source, key + ".range", "a vehicle must stand 4-60 m from the lidar (is " + std::to_string(r) + " m)");
    if (!p.type.empty() && !is_kitti_vehicle_type(p.type))
      throw InputError(source, key + ".type", "'" + p.type + "' is not a KITTI vehicle type (Car, Van, Truck, Tram)");
  }
}

std::string kitti_type_for(const Model& model) {
  std::string token;
  const auto check = [&]() -> std::string {
    const std::string t = token;
    token.clear();
    if (t == "car") return "Car";
    if (t == "van") return "Van";
    if (t == "truck") return "Truck";
    if (t == "tram") return "Tram";
    return "";
  };
  for (const char ch : model.name + " ") {
    if (std::isalnum(static_cast<unsigned char>(ch))) {
      token += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    } else if (const std::string t = check(); !t.empty()) {
      return t;
    }
  }
  const Eigen::Vector3d s = model.size();  // length x, height y, width z
  if (s.x() <= 5.5 && s.y() <= 1.8) return "Car";
  if (s.x() <= 6.0) return "Van";
  return "Truck";
}

KittiCalib simulated_kitti_calib() {
  KittiCalib c;
  // KITTI's 2011_09_26 rectified intrinsics (f 721.5377 px, principal point
  // 609.5593, 172.854) and camera offsets.
  const double f = 721.5377, cu = 609.5593, cv = 172.854;
  const double tx[4][3] = {{0, 0, 0}, {-387.5744, 0, 0}, {44.85728, 0.2163791, 0.002745884}, {-337.2877, 2.369057, 0.004915215}};
  for (int i = 0; i < 4; ++i) {
    Eigen::Matrix<double, 3, 4> p;
    p << f, 0, cu, tx[i][0], 0, f, cv, tx[i][1], 0, 0, 1, tx[i][2];
    c.P[static_cast<std::size_t>(i)] = p;
  }
  // KITTI's R0_rect of that day, orthonormalised.
  Eigen::Matrix3d r0;
  r0 << 9.999239e-01, 9.837760e-03, -7.445048e-03, -9.869795e-03, 9.999421e-01, -4.278459e-03, 7.402527e-03,
      4.351614e-03, 9.999631e-01;
  c.R0_rect = Eigen::Quaterniond(r0).normalized().toRotationMatrix();
  // rect from velo is exactly the axis permutation (rect level): cam0 from velo =
  // R0_rect^T perm; the lidar 0.27 m behind and 0.08 m above cam0.
  Eigen::Matrix3d perm;
  perm << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  c.cam0_from_velo = Rigid3(Eigen::Matrix3d(c.R0_rect.transpose() * perm), Eigen::Vector3d(0, -0.08, -0.27));
  c.velo_from_imu = Rigid3::from_translation(Eigen::Vector3d(-0.81, 0.32, -0.80));
  return c;
}

namespace {

SimWorld build_kitti_world(const KittiSimOptions& o, const std::vector<Model>& models, const KittiCalib& calib,
                           const std::string& source) {
  SimWorld w;
  // Velo +x points along the compass bearing: site direction (sin b, 0, -cos b).
  const double psi = kPi / 2 - o.sim.bearing_rad;
  w.site_from_world = Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitY())),
                             Eigen::Vector3d(0, o.lidar_height_m, 0));
  const Rigid3 world_from_site = w.site_from_world.inverse();
  w.terrain = std::make_unique<Terrain>(o.sim.seed, o.sim.terrain, std::vector<FlatPatch>{});
  std::vector<Eigen::Vector2d> vehicle_xz;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const KittiPlacement& p = o.placements[i];
    const std::string key = "placements[" + std::to_string(i) + "]";
    const double y = -o.lidar_height_m - models[i].bbox_min().y() + o.sim.vehicles[i].height_above_ground_m;
    const Eigen::Vector3d centre(p.forward_m, y, -p.left_m);
    const double r = footprint_radius(models[i]);
    if (std::hypot(p.forward_m, p.left_m) < r + kEgoRadiusM)
      throw InputError(source, key, "'" + models[i].name + "' at " + std::to_string(std::hypot(p.forward_m, p.left_m)) +
                                        " m overlaps the ego vehicle (needs " + std::to_string(r + kEgoRadiusM) + " m)");
    for (std::size_t j = 0; j < i; ++j)
      if ((xz(centre) - vehicle_xz[j]).norm() < r + footprint_radius(models[j]))
        throw InputError(source, key, "vehicle overlaps vehicle " + std::to_string(j));
    vehicle_xz.push_back(xz(centre));
    w.world_from_model.emplace_back(Eigen::Quaterniond(Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitY())), centre);
    w.vehicle_surfaces.push_back(models[i].surfaces);
  }
  w.rig = Rig(RigMode::full);
  RigSensor cam;
  cam.name = "cam2";
  cam.kind = SensorKind::color;
  cam.model = camera_pinhole(calib, 2, kImageWidth, kImageHeight);
  cam.sensor_from_platform = camera_from_velo(calib, 2);
  w.rig.add_sensor(cam);
  RigSensor velo;
  velo.name = "velo";
  velo.kind = SensorKind::range;
  velo.model = o.lidar.lidar();
  w.rig.add_sensor(velo);
  w.rig.set_platform_from_world(world_from_velo().inverse());

  // Clutter (site frame) in the sector ahead, clear of the ego vehicle, each target and
  // the line of sight to it.
  const Eigen::Vector2d sensor_xz = xz(w.site_from_world * Eigen::Vector3d::Zero());
  std::vector<KeepOut> keep_outs{{sensor_xz, sensor_xz, 8.0}};
  std::vector<Eigen::Vector2d> site_xz;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const Eigen::Vector2d v = xz(w.site_from_world * w.world_from_model[i].translation);
    site_xz.push_back(v);
    keep_outs.push_back({v, v, footprint_radius(models[i]) + 3.0});
    keep_outs.push_back({sensor_xz, v, footprint_radius(models[i]) + 2.0});
  }
  std::vector<TriangleMesh> meshes;
  meshes.push_back(w.terrain->mesh(world_from_site));
  meshes.push_back(transformed(make_clutter(o.sim.seed, *w.terrain, sensor_xz, site_xz.front(), keep_outs, o.sim.clutter),
                               world_from_site));
  for (std::size_t i = 0; i < models.size(); ++i)
    meshes.push_back(mesh_from_model(models[i], w.world_from_model[i], static_cast<int>(i) + 1));
  w.scene = std::make_unique<RayScene>(std::move(meshes));
  w.sun = sun_position(o.sim.time_hours, o.sim.day_of_year, o.sim.latitude_rad);
  w.sun_in_world = world_from_site.rotate(w.sun.direction_in_site);
  w.air_temperature_k = air_temperature_k(o.sim.time_hours);
  return w;
}

// Share of the box's image (its 8 corners, clipped to 0.1 m in front of the camera,
// projected by P and hulled) outside the image: KITTI's truncation.
double box_truncation(const KittiObject& box, const Eigen::Matrix<double, 3, 4>& p, int width, int height,
                      cv::Rect* bounds) {
  const auto c = box.corners_in_rect();
  std::vector<Eigen::Vector3d> pts;
  constexpr double kNear = 0.1;
  for (const auto& q : c)
    if (q.z() >= kNear) pts.push_back(q);
  const int edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (const auto& e : edges) {
    const Eigen::Vector3d& a = c[static_cast<std::size_t>(e[0])];
    const Eigen::Vector3d& b = c[static_cast<std::size_t>(e[1])];
    if ((a.z() - kNear) * (b.z() - kNear) < 0) pts.push_back(a + (kNear - a.z()) / (b.z() - a.z()) * (b - a));
  }
  *bounds = cv::Rect();
  if (pts.size() < 3) return 1.0;
  std::vector<cv::Point2f> image_pts, hull, clipped;
  for (const auto& q : pts) {
    const Eigen::Vector3d x = p * q.homogeneous();
    image_pts.emplace_back(static_cast<float>(x.x() / x.z()), static_cast<float>(x.y() / x.z()));
  }
  cv::convexHull(image_pts, hull);
  const double area = cv::contourArea(hull);
  const std::vector<cv::Point2f> frame = {{-0.5f, -0.5f}, {width - 0.5f, -0.5f}, {width - 0.5f, height - 0.5f}, {-0.5f, height - 0.5f}};
  const double inside = area > 0 ? cv::intersectConvexConvex(hull, frame, clipped, true) : 0.0;
  if (!clipped.empty()) *bounds = cv::boundingRect(clipped) & cv::Rect(0, 0, width, height);
  if (!(area > 0)) return 1.0;
  const double outside = std::clamp(1.0 - inside / area, 0.0, 1.0);
  return outside < 1e-6 ? 0.0 : outside;  // float round-off of the clipping, not truncation
}

// Pixels of `bounds` whose centre ray hits vehicle `i` alone (no occluders).
std::size_t unoccluded_pixels(const KittiSimFrame& f, std::size_t i, const cv::Rect& bounds) {
  if (bounds.area() == 0) return 0;
  std::vector<TriangleMesh> meshes{mesh_from_model(f.models[i], f.world.world_from_model[i], 1)};
  const RayScene alone(std::move(meshes));
  const PinholeRays bundle(f.world.rig.sensor(f.cam2).pinhole(), f.world.rig.sensor_from_world(f.cam2));
  std::vector<Ray> rays;
  rays.reserve(static_cast<std::size_t>(bounds.area()));
  for (int v = bounds.y; v < bounds.y + bounds.height; ++v)
    for (int u = bounds.x; u < bounds.x + bounds.width; ++u) {
      Ray r;
      r.origin = bundle.origin_in_world();
      r.direction = bundle.unit_direction(u, v);
      rays.push_back(r);
    }
  std::vector<HitRecord> hits(rays.size());
  alone.intersect_records(rays, hits);
  return static_cast<std::size_t>(std::count_if(hits.begin(), hits.end(), [](const HitRecord& h) { return h.hit(); }));
}

void label_vehicles(KittiSimFrame& f) {
  const Rigid3 rect_from_world = f.calib.rect_from_velo() * world_from_velo().inverse();
  const cv::Mat& mask = f.image.mask;
  for (std::size_t i = 0; i < f.models.size(); ++i) {
    KittiVehicleTruth t;
    const Model& m = f.models[i];
    t.name = m.name;
    t.type = f.options.placements[i].type.empty() ? kitti_type_for(m) : f.options.placements[i].type;
    t.size = m.size();
    t.world_from_model = f.world.world_from_model[i];
    KittiObject& o = t.label;
    o.type = t.type;
    o.size_hwl = {t.size.y(), t.size.z(), t.size.x()};
    const Rigid3 rect_from_model = rect_from_world * t.world_from_model;
    const Eigen::Vector3d nose = rect_from_model.rotate(Eigen::Vector3d::UnitX());
    o.rotation_y = std::atan2(-nose.z(), nose.x());
    o.location = rect_from_model.translation + Eigen::Vector3d(0, 0.5 * t.size.y(), 0);  // rect +y is down
    o.alpha = kitti_alpha(o.rotation_y, o.location);
    int umin = mask.cols, vmin = mask.rows, umax = -1, vmax = -1;
    const auto id = static_cast<std::uint8_t>(i + 1);
    for (int v = 0; v < mask.rows; ++v)
      for (int u = 0; u < mask.cols; ++u)
        if (mask.at<std::uint8_t>(v, u) == id) {
          ++t.image_pixels;
          umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
        }
    cv::Rect bounds;
    o.truncated = box_truncation(o, f.calib.P[2], mask.cols, mask.rows, &bounds);
    t.labelled = t.image_pixels > 0;
    if (t.labelled) {
      o.box_2d = {static_cast<double>(umin), static_cast<double>(vmin), static_cast<double>(umax), static_cast<double>(vmax)};
      const std::size_t alone = std::max(unoccluded_pixels(f, i, bounds), t.image_pixels);
      t.occluded_fraction = 1.0 - static_cast<double>(t.image_pixels) / static_cast<double>(alone);
      o.occluded = t.occluded_fraction < 0.05 ? 0 : t.occluded_fraction < 0.5 ? 1 : 2;
    } else {
      o.occluded = 3;
    }
    t.lidar_points = static_cast<std::size_t>(std::count(f.cloud_object_ids.begin(), f.cloud_object_ids.end(), static_cast<int>(i + 1)));
    f.vehicles.push_back(std::move(t));
  }
}

}  // namespace

KittiSimFrame simulate_kitti_frame(const KittiSimOptions& options, std::vector<Model> models, const std::string& source) {
  KittiSimFrame f;
  f.options = options;
  f.options.sim.terrain.relief_m = 0;
  f.options.validate(source);
  if (models.size() != f.options.sim.vehicles.size())
    throw InputError(source, "vehicles", "got " + std::to_string(models.size()) + " models for " +
                                             std::to_string(f.options.sim.vehicles.size()) + " vehicles");
  f.models = std::move(models);
  f.calib = simulated_kitti_calib();
  auto t0 = std::chrono::steady_clock::now();
  f.world = build_kitti_world(f.options, f.models, f.calib, source);
  f.seconds_world = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  f.lidar = render_spinning_lidar(f.world, world_from_velo(), f.options.lidar, f.options.sim.seed);
  f.cloud = lidar_cloud(f.lidar, f.options.written_return, false, &f.cloud_object_ids);
  f.seconds_lidar = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  f.image = render_color(f.world, f.cam2, f.options.sim);
  f.seconds_image = seconds_since(t0);
  label_vehicles(f);
  return f;
}

KittiSimOptions kitti_dataset_frame_options(const KittiSimOptions& base, int index) {
  if (index < 0) throw InputError("<dataset>", "index", "frame index must be >= 0");
  KittiSimOptions o = base;
  sim::CounterRng rng(base.sim.seed, sim::Stream::kitti_dataset, static_cast<std::uint64_t>(index));
  o.sim.seed = sim::hash_key(base.sim.seed, sim::Stream::kitti_dataset, static_cast<std::uint64_t>(index), 0xf00d);
  const auto names = builtin_model_names();
  SimVehicle primary = base.sim.vehicles.empty() ? SimVehicle{} : base.sim.vehicles.front();
  if (primary.model_path.empty()) primary.builtin = names[static_cast<std::size_t>(index) % names.size()];
  o.sim.vehicles = {primary};
  KittiPlacement p;
  const double range = rng.uniform(8, 50), azimuth = rng.uniform(-30, 30) * kPi / 180;
  p.forward_m = range * std::cos(azimuth);
  p.left_m = range * std::sin(azimuth);
  p.yaw_rad = rng.uniform(-kPi, kPi);
  p.type = base.placements.empty() ? "" : base.placements.front().type;
  o.placements = {p};
  // 0-2 more built-in vehicles anywhere around, 11 m apart (twice the largest
  // built-in's footprint radius) and clear of the ego vehicle.
  const int others = static_cast<int>(rng.uniform() * 3);
  for (int k = 0; k < others; ++k)
    for (int attempt = 0; attempt < 20; ++attempt) {
      const double r = rng.uniform(8, 50), a = rng.uniform(-kPi, kPi), yaw = rng.uniform(-kPi, kPi);
      const std::string name = names[static_cast<std::size_t>(rng.uniform() * names.size()) % names.size()];
      const Eigen::Vector2d at(r * std::cos(a), r * std::sin(a));
      bool clear = true;
      for (const KittiPlacement& q : o.placements) clear = clear && (at - Eigen::Vector2d(q.forward_m, q.left_m)).norm() > 11;
      if (!clear) continue;
      SimVehicle v;
      v.builtin = name;
      o.sim.vehicles.push_back(v);
      o.placements.push_back({at.x(), at.y(), yaw, ""});
      break;
    }
  o.sim.time_hours = rng.uniform(7, 17);
  o.sim.bearing_rad = rng.uniform(0, 2 * kPi);
  return o;
}

std::string kitti_frame_id(int index) {
  if (index < 0 || index > 999999) throw InputError("<command line>", "--count", "KITTI frame ids are 000000-999999");
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", index);
  return buf;
}

namespace {

nlohmann::json rigid_json(const Rigid3& t) {
  const Eigen::Matrix4d m = t.matrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return {{"matrix", rows},
          {"rotation_wxyz", {t.rotation.w(), t.rotation.x(), t.rotation.y(), t.rotation.z()}},
          {"translation_m", {t.translation.x(), t.translation.y(), t.translation.z()}}};
}

nlohmann::json lidar_json(const KittiSimOptions& o) {
  const LidarOptions& l = o.lidar;
  return {{"beams", l.beams},
          {"top_deg", l.top_deg},
          {"bottom_deg", l.bottom_deg},
          {"azimuth_step_deg", l.azimuth_step_deg},
          {"columns", l.lidar().cols()},
          {"min_range_m", l.min_range_m},
          {"max_range_m", l.max_range_m},
          {"divergence_mrad", l.divergence_mrad},
          {"footprint_rays", l.footprint_rays},
          {"echo_separation_m", l.echo_separation_m},
          {"sigma_m", l.sigma_m},
          {"sigma_range_fraction", l.sigma_range_fraction},
          {"min_cos_incidence", l.min_cos_incidence},
          {"max_incidence_deg", l.max_incidence_deg},
          {"dropout", l.dropout},
          {"written_return", to_string(o.written_return)},
          {"height_m", o.lidar_height_m}};
}

std::string truth_json(const KittiSimFrame& f, const std::string& id, const std::vector<std::string>& sources) {
  nlohmann::json vehicles = nlohmann::json::array();
  const Rigid3 velo_from_world = world_from_velo().inverse();
  for (std::size_t i = 0; i < f.vehicles.size(); ++i) {
    const KittiVehicleTruth& t = f.vehicles[i];
    vehicles.push_back({{"name", t.name},
                        {"source", sources[i]},
                        {"object_id", i + 1},
                        {"type", t.type},
                        {"size_lhw_m", {t.size.x(), t.size.y(), t.size.z()}},
                        {"world_from_model", rigid_json(t.world_from_model)},
                        {"velo_from_model", rigid_json(velo_from_world * t.world_from_model)},
                        {"labelled", t.labelled},
                        {"label", format_kitti_labels({t.label}, 9)},
                        {"image_pixels", t.image_pixels},
                        {"occluded_fraction", t.occluded_fraction},
                        {"lidar_points", t.lidar_points}});
  }
  const nlohmann::json j = {
      {"frame", id},
      {"frames",
       "W: the lidar's origin with model axes (+x forward = velo +x, +y up = velo +z, +z right = velo -y), metres; "
       "models: +x nose, +y up, +z right, origin the bounding-box centre; x_in_W = world_from_model x_in_model"},
      {"seed", f.options.sim.seed},
      {"time_hours", f.options.sim.time_hours},
      {"bearing_rad", f.options.sim.bearing_rad},
      {"world_from_velo", rigid_json(world_from_velo())},
      {"rect_from_velo", rigid_json(f.calib.rect_from_velo())},
      {"cam2_from_velo", rigid_json(camera_from_velo(f.calib, 2))},
      {"ground_y_in_world_m", -f.options.lidar_height_m},
      {"lidar", lidar_json(f.options)},
      {"points", f.cloud.size()},
      {"rays", f.lidar.rays},
      {"dropped_beams", f.lidar.dropped},
      {"vehicles", vehicles}};
  return j.dump(2) + "\n";
}

}  // namespace

void write_kitti_frame(const KittiSimFrame& f, const std::string& dir, const std::string& id,
                       const std::vector<std::string>& inputs) {
  const fs::path root(dir);
  const std::vector<std::pair<std::string, std::string>> files = {
      {"velodyne", ".bin"}, {"image_2", ".png"}, {"calib", ".txt"}, {"label_2", ".txt"}, {"truth", ".json"}};
  std::vector<std::string> paths;
  for (const auto& [folder, ext] : files) {
    const fs::path p = root / folder / (id + ext);
    require_output_distinct(p.string(), inputs, "--out");
    paths.push_back(p.string());
  }
  for (const auto& [folder, ext] : files) {
    std::error_code ec;
    fs::create_directories(root / folder, ec);
    if (ec) throw InputError((root / folder).string(), "cannot create the folder: " + ec.message());
  }
  std::vector<KittiObject> labels;
  for (const KittiVehicleTruth& t : f.vehicles)
    if (t.labelled) labels.push_back(t.label);
  std::vector<std::string> sources;
  for (const SimVehicle& v : f.options.sim.vehicles)
    sources.push_back(v.model_path.empty() ? "builtin:" + v.builtin : fs::absolute(v.model_path).lexically_normal().string());
  write_kitti_bin(paths[0], f.cloud);
  save_image(paths[1], f.image.rgb);
  write_file_atomically(paths[2], format_kitti_calib(f.calib));
  write_file_atomically(paths[3], format_kitti_labels(labels, 6));
  write_file_atomically(paths[4], truth_json(f, id, sources));
}

}  // namespace mv
