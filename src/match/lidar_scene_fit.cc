#include "match/lidar_scene_fit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "geometry/error.h"
#include "match/recognize.h"

namespace mv {

std::optional<std::size_t> lidar_of(const Scene& scene) {
  for (std::size_t i = 0; i < scene.sensors.size(); ++i)
    if (scene.sensors[i].sensor.kind == SensorKind::range) {
      if (scene.sensors[i].sensor.is_pinhole()) return std::nullopt;  // the paper's LADAR: run_match's
      return i;
    }
  return std::nullopt;
}

bool has_lidar(const Scene& scene) { return lidar_of(scene).has_value(); }

LidarInWorld lidar_in_world(const Scene& scene, const SceneData& data) {
  const std::string file = scene.path.empty() ? "<scene>" : scene.path;
  const auto l = lidar_of(scene);
  if (!l) throw InputError(file, "sensors", "has no lidar (a range sensor with lidar: or points:)");
  const Rig rig = scene.rig();
  const auto cloud = data.clouds.find(rig.sensor(*l).name);
  if (cloud == data.clouds.end()) throw InputError(file, "sensors", "the lidar '" + rig.sensor(*l).name + "' has no data");
  const Rigid3 world_from_lidar = rig.sensor_from_world(*l).inverse();
  LidarInWorld out;
  out.origin = world_from_lidar.translation;
  out.points.reserve(cloud->second.size());
  for (const Eigen::Vector3f& p : cloud->second.points) out.points.push_back((world_from_lidar * p.cast<double>()).cast<float>());
  return out;
}

namespace {

// The request's own checks, before any data is read.
void check_lidar_fit(const Scene& scene, MatchInit init, const LidarFitOptions& options) {
  options.validate();
  const std::string file = scene.path.empty() ? "<scene>" : scene.path;
  if (!lidar_of(scene)) throw InputError(file, "sensors", "has no lidar (a range sensor with lidar: or points:)");
  if (scene.models.empty()) throw InputError(file, "models", "has no model to fit");
  if (init == MatchInit::headings)
    throw InputError("<command line>", "--init", "headings is for the paper's rig; a lidar fit starts from pose, truth, perturb or detect");
  const bool has_truth = scene.truth && scene.truth->world_from_model.size() == scene.models.size();
  if ((init == MatchInit::truth || init == MatchInit::perturb) && !has_truth)
    throw InputError(file, "truth", std::string("--init ") + to_string(init) + " needs the models' true poses in the scene");
}

}  // namespace

std::vector<LidarModelFit> fit_scene_to_lidar(const Scene& scene, MatchInit init, std::uint64_t seed, const LidarFitOptions& options) {
  check_lidar_fit(scene, init, options);
  return fit_scene_to_lidar(scene, load_scene_data(scene), init, seed, options);
}

std::vector<LidarModelFit> fit_scene_to_lidar(const Scene& scene, const SceneData& data, MatchInit init, std::uint64_t seed,
                                              const LidarFitOptions& options) {
  check_lidar_fit(scene, init, options);
  const bool has_truth = scene.truth && scene.truth->world_from_model.size() == scene.models.size();
  const LidarInWorld lidar = lidar_in_world(scene, data);
  // --init detect: the lidar's vehicle candidates, each given to one model (in the
  // scene's order), the one its screen fits best (match/recognize.h).
  std::vector<LidarDetection> candidates;
  std::vector<std::size_t> taken;
  RecognizeOptions detect_options;
  if (init == MatchInit::detect) {
    const Rig rig = scene.rig();
    detect_options.detect.angular_spacing_rad = angular_spacing_of(rig.sensor(*lidar_of(scene)).model);
    candidates = detect_vehicles_in_lidar(lidar.points, lidar.origin, detect_options.detect);
  }
  std::vector<LidarModelFit> out;
  for (std::size_t m = 0; m < scene.models.size(); ++m) {
    LidarModelFit f;
    f.model = scene.models[m].name;
    if (has_truth) f.truth = scene.truth->world_from_model[m];
    f.start = init == MatchInit::pose || init == MatchInit::detect ? scene.models[m].world_from_model : *f.truth;
    if (init == MatchInit::detect) {
      // A model left without a candidate starts from its scene pose (its verdict says
      // how that went).
      if (const auto found = locate_model(LidarFitModel(data.models[m]), candidates, lidar.points, lidar.origin, detect_options, taken)) {
        f.start = found->world_from_model;
        taken.push_back(found->candidate);
      }
    }
    if (init == MatchInit::perturb) {
      std::mt19937_64 rng(seed * 1000003ull + m);
      std::uniform_real_distribution<double> u(-1, 1);
      const double dx = u(rng), dz = u(rng), dh = u(rng) * 15 * M_PI / 180;
      f.start = Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(dh, Eigen::Vector3d::UnitY())) * f.start.rotation,
                       f.start.translation + Eigen::Vector3d(dx, 0, dz));
    }
    f.fit = fit_model_to_lidar(data.models[m], f.start, lidar.points, lidar.origin, options);
    if (f.truth) f.error = ground_pose_error(f.fit.world_from_model, *f.truth);
    out.push_back(std::move(f));
  }
  return out;
}

Scene with_fitted_poses(Scene scene, const std::vector<LidarModelFit>& fits) {
  for (std::size_t m = 0; m < scene.models.size() && m < fits.size(); ++m) scene.models[m].world_from_model = fits[m].fit.world_from_model;
  return scene;
}

bool anchors_alignment(const LidarFitConfidence& c) { return c.verdict == MatchVerdict::matched; }

std::vector<CameraAlignment> align_cameras_to_fits(const Scene& scene, const SceneData& data, const std::vector<LidarModelFit>& fits,
                                                   const OutlineAlignmentOptions& options) {
  options.validate();
  const std::string file = scene.path.empty() ? "<scene>" : scene.path;
  const auto l = lidar_of(scene);
  if (!l) throw InputError(file, "sensors", "has no lidar (a range sensor with lidar: or points:)");
  const Rig rig = scene.rig();
  const Rigid3 lidar_from_world = rig.sensor_from_world(*l);
  // The truth's extrinsic, when the scene has both sensors' true mountings.
  auto true_camera_from_lidar = [&](std::size_t c) -> std::optional<Rigid3> {
    if (!scene.truth) return std::nullopt;
    const auto& m = scene.truth->sensor_from_platform;
    const auto cam = m.find(rig.sensor(c).name), lid = m.find(rig.sensor(*l).name);
    if (cam == m.end() || lid == m.end()) return std::nullopt;
    return cam->second * lid->second.inverse();
  };
  std::vector<CameraAlignment> out;
  for (std::size_t c = 0; c < rig.sensors().size(); ++c) {
    const RigSensor& sensor = rig.sensor(c);
    if (sensor.kind != SensorKind::color || !sensor.is_pinhole() || !data.images.contains(sensor.name)) continue;
    CameraAlignment a;
    a.camera = sensor.name;
    a.sensor = c;
    a.start = rig.sensor_from_world(c) * lidar_from_world.inverse();
    std::vector<PosedVehicle> seen;
    for (std::size_t m = 0; m < fits.size() && m < data.models.size(); ++m) {
      if (!anchors_alignment(fits[m].fit.confidence)) continue;
      const PosedVehicle v{&data.models[m], lidar_from_world * fits[m].fit.world_from_model};
      const Eigen::Vector3d q = a.start * v.lidar_from_model.translation;
      if (const auto px = project(sensor.pinhole(), q); px && q.z() > 3 && sensor.pinhole().contains(*px)) {
        seen.push_back(v);
        a.vehicles.push_back(fits[m].model);
      }
    }
    if (seen.empty()) continue;
    try {
      a.result = align_by_outlines(seen, data.images.at(sensor.name), sensor.pinhole(), a.start, options, file);
    } catch (const InputError& e) {
      a.skipped = e.what();
      out.push_back(std::move(a));
      continue;
    }
    a.change = extrinsic_error(a.result.camera_from_lidar, a.start);
    if (const auto truth = true_camera_from_lidar(c)) {
      a.error = extrinsic_error(a.result.camera_from_lidar, *truth);
      a.start_error = extrinsic_error(a.start, *truth);
    }
    out.push_back(std::move(a));
  }
  return out;
}

Scene with_aligned_cameras(Scene scene, const std::vector<CameraAlignment>& alignments) {
  const auto l = lidar_of(scene);
  if (!l) return scene;
  const Rigid3 lidar_from_platform = scene.sensors[*l].sensor.sensor_from_platform;
  for (const CameraAlignment& a : alignments)
    if (a.skipped.empty() && a.sensor < scene.sensors.size())
      scene.sensors[a.sensor].sensor.sensor_from_platform = a.result.camera_from_lidar * lidar_from_platform;
  return scene;
}

}  // namespace mv
