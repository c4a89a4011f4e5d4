// bench/bench_outline_alignment.cc: the lidar-to-camera extrinsic recovered from the
// lidar-fitted vehicles' outlines (issue 15, "alignment" and "simulated rigs with
// truth"; match/outline_alignment.h).
// Simulated: KITTI-format frames (sim/kitti_frame.h) with several vehicles (the shared
// meshes users bring, then the built-ins) 8-35 m ahead within +-30 deg, any heading,
// times of day 07:00-17:00, each frame from its own seeded generator; each vehicle
// fitted to the lidar alone from a start +-1 m / +-15 deg off its truth (with the
// confidence; only "matched" fits anchor, as `match --align-cameras`), then the camera
// turned by up to 1 deg about its centre (axis uniform on the sphere; with --six-dof 1
// also moved by up to 5 cm, and all six searched) and aligned back. Reported per frame:
// vehicles, the fits' worst errors, the recovered extrinsic's error (median, max, share
// within 0.1 deg and 1 cm), the same from the true poses (the alignment's own error),
// time per alignment and for the fits.
// Real (--real 1): the shared KITTI frames and the nuScenes sample, each labelled vehicle
// fitted from its label moved +-1 m / +-15 deg (the library mesh for its class), every
// colour camera that sees a "matched" fit aligned from its given extrinsic (the drift)
// and from rotations of up to 1 deg about its centre; --png DIR writes KITTI 000001's
// lidar and outlines over the image at the given, perturbed and aligned extrinsics.
//   bench_outline_alignment [--frames N] [--seed S] [--vehicles K] [--perturbations P]
//                           [--six-dof 1] [--confidence 0] [--only F] [--diag 1] [--real 1 [--png DIR]]
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "geometry/error.h"
#include "io/kitti_scene.h"
#include "io/nuscenes_scene.h"
#include "match/lidar_scene_fit.h"
#include "scene/scene.h"

#include <filesystem>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include "match/lidar_fit.h"
#include "match/match_error.h"
#include "match/outline_alignment.h"
#include "sim/kitti_frame.h"
#include "testing/shared_meshes.h"

using namespace mv;

namespace {

constexpr double kPi = std::numbers::pi;

struct Args {
  int frames = 6, seed = 1, vehicles = 3, perturbations = 10;
  int only = -1;  // --only F: frame F alone (as in the whole run)
  bool diag = false;
  bool real = false;       // --real 1: the shared KITTI frames and the nuScenes sample against their given extrinsics
  std::string png_dir;     // --png DIR (real): KITTI 000001 before and after, lidar and outlines over the image
  // --confidence 0: the fits without their confidence's rival search, every fit used;
  // 1 (as `match --align-cameras`): with it, the fits that do not anchor_alignment left out.
  bool confidence = true;
  bool verdicts = false;  // --verdicts 1: each fit's verdict printed
  bool joint = false;  // --joint 1: the vehicles refitted with the camera's silhouette term at the aligned extrinsic, then aligned again
  // --six-dof 1: all six searched and the translation perturbed too (up to 5 cm); by
  // default the rotation alone (the camera's centre held at the truth's).
  bool six_dof = false;
  double size = 1;  // --size S: perturbations up to S deg and 5 S cm (0: from the truth)  // --diag 1: the error at the truth beside each result
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const int v = std::atoi(argv[i + 1]);
    if (k == "--png") {
      a.png_dir = argv[i + 1];
      continue;
    }
    if (k == "--frames") a.frames = v;
    else if (k == "--seed") a.seed = v;
    else if (k == "--vehicles") a.vehicles = v;
    else if (k == "--perturbations") a.perturbations = v;
    else if (k == "--diag") a.diag = v != 0;
    else if (k == "--only") a.only = v;
    else if (k == "--six-dof") a.six_dof = v != 0;
    else if (k == "--real") a.real = v != 0;
    else if (k == "--joint") a.joint = v != 0;
    else if (k == "--verdicts") a.verdicts = v != 0;
    else if (k == "--confidence") a.confidence = v != 0;
    else if (k == "--size") a.size = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "bench_outline_alignment: unknown option %s\n", k.c_str());
      std::exit(2);
    }
  }
  return a;
}

std::vector<SimVehicle> vehicle_pool() {
  std::vector<SimVehicle> pool;
  for (const testing_meshes::SharedMesh& m : testing_meshes::shared_vehicle_meshes(MODELVIEW_SHARED_DIR)) {
    if (m.name == "milktruck") continue;  // glTF: its textures are not rendered as a car's paint
    SimVehicle v;
    v.model_path = m.path;
    v.import = m.import;
    pool.push_back(v);
  }
  for (const char* b : {"apc", "truck", "tank"}) {
    SimVehicle v;
    v.builtin = b;
    pool.push_back(v);
  }
  return pool;
}

// A frame of `count` vehicles from the pool, in the camera's view, apart from each other.
KittiSimFrame make_frame(const std::vector<SimVehicle>& pool, int count, std::mt19937_64& rng, int seed) {
  std::uniform_real_distribution<double> u(0, 1);
  for (int attempt = 0;; ++attempt) {
    KittiSimOptions o;
    o.sim.seed = static_cast<std::uint64_t>(seed);
    o.sim.time_hours = 7 + 10 * u(rng);
    o.sim.vehicles.clear();
    o.placements.clear();
    std::vector<Eigen::Vector2d> spots;
    while (static_cast<int>(o.sim.vehicles.size()) < count) {
      const double forward = 8 + 27 * u(rng), bearing = (u(rng) - 0.5) * 60 * kPi / 180;
      const Eigen::Vector2d spot(forward, forward * std::tan(bearing));
      if (std::any_of(spots.begin(), spots.end(), [&](const Eigen::Vector2d& s) { return (s - spot).norm() < 7; })) continue;
      spots.push_back(spot);
      o.sim.vehicles.push_back(pool[static_cast<std::size_t>(rng() % pool.size())]);
      o.placements.push_back({spot.x(), spot.y(), 2 * kPi * u(rng), ""});
    }
    try {
      return simulate_kitti_frame(o, load_vehicle_models(o.sim));
    } catch (const InputError&) {
      if (attempt > 20) throw;
    }
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Vector3d d(n(rng), n(rng), n(rng));
  return d.normalized();
}

// The lidar points (colour by range) and the vehicles' outline samples (green) over the
// camera's image at camera_from_lidar, written to `path`.
void write_overlay(const std::string& path, const cv::Mat& rgb, const Pinhole& camera, const Rigid3& camera_from_lidar,
                   const std::vector<Eigen::Vector3f>& cloud_in_lidar, const std::vector<PosedVehicle>& vehicles) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  for (const Eigen::Vector3f& p : cloud_in_lidar) {
    const Eigen::Vector3d q = camera_from_lidar * p.cast<double>();
    const auto c = project(camera, q);
    if (!c || q.z() < 1 || !camera.contains(*c)) continue;
    const double t = std::clamp((q.z() - 5) / 40, 0.0, 1.0);
    cv::circle(bgr, cv::Point(static_cast<int>(c->x()), static_cast<int>(c->y())), 1,
               cv::Scalar(255 * t, 64, 255 * (1 - t)), cv::FILLED);
  }
  OutlineAlignmentOptions o;
  o.sample_spacing_px = 1;
  for (const OutlineSample& s : outline_samples(vehicles, camera, camera_from_lidar, o))
    if (const auto c = project(camera, camera_from_lidar * s.point); c && camera.contains(*c))
      bgr.at<cv::Vec3b>(static_cast<int>(c->y() + 0.5), static_cast<int>(c->x() + 0.5)) = cv::Vec3b(0, 255, 0);
  cv::imwrite(path, bgr);
}

// The shared real frames: each vehicle fitted to the lidar from its label moved +-1 m /
// +-15 deg (the library mesh for its class), then every colour camera that sees a fitted
// vehicle aligned from its given extrinsic (the drift) and from `perturbations` rotations
// of up to 1 degree about the camera's centre.
int run_real(const Args& a) {
  namespace fs = std::filesystem;
  const fs::path shared = fs::path(MODELVIEW_SHARED_DIR) / "data";
  if (!fs::exists(shared / "kitti-object-vis")) {
    std::printf("shared data absent: nothing to measure\n");
    return 0;
  }
  const fs::path work = fs::temp_directory_path() / ("mv_bench_outline_" + std::to_string(::getpid()));
  fs::create_directories(work);
  const std::vector<ModelEntry> library = load_model_library((fs::path(MODELVIEW_SOURCE_DIR) / "data/model-library.yaml").string());
  std::vector<std::pair<std::string, std::string>> scenes;
  for (const char* frame : {"000001", "000002"}) {
    const std::string path = (work / (std::string("kitti-") + frame + ".yaml")).string();
    import_kitti_frame((shared / "kitti-object-vis").string(), frame, path, nullptr, &library);
    scenes.push_back({std::string("kitti ") + frame, path});
  }
  const std::string nu = (work / "nuscenes.yaml").string();
  import_nuscenes_sample((shared / "nuscenes-sample/sample_info.json").string(), nu, nullptr, &library);
  scenes.push_back({"nuscenes", nu});
  std::mt19937_64 rng(static_cast<std::uint64_t>(a.seed) * 7919u + 5u);
  std::uniform_real_distribution<double> u(0, 1);
  std::printf("| frame | camera | vehicles in view (lidar points on them) | outline samples | drift from the given, deg | "
              "from %d perturbations <= 1 deg: median / max deg | within 0.3 deg | s per alignment |\n|---|---|---|---|---|---|---|---|\n",
              a.perturbations);
  for (const auto& [name, path] : scenes) {
    const Scene scene = load_scene(path);
    const SceneData data = load_scene_data(scene);
    const Rig rig = scene.rig();
    const LidarInWorld lidar = lidar_in_world(scene, data);
    const Rigid3 lidar_from_world = rig.sensor_from_world(*lidar_of(scene));
    std::vector<Eigen::Vector3f> cloud_in_lidar;
    for (const Eigen::Vector3f& p : lidar.points) cloud_in_lidar.push_back((lidar_from_world * p.cast<double>()).cast<float>());
    std::vector<PosedVehicle> fitted;
    std::vector<int> points;
    for (std::size_t m = 0; m < scene.models.size(); ++m) {
      const Rigid3& label = scene.models[m].world_from_model;
      const double dx = 2 * u(rng) - 1, dz = 2 * u(rng) - 1, dh = (2 * u(rng) - 1) * 15 * kPi / 180;
      const Rigid3 start(Eigen::Quaterniond(Eigen::AngleAxisd(dh, Eigen::Vector3d::UnitY())) * label.rotation,
                         label.translation + Eigen::Vector3d(dx, 0, dz));
      const LidarFitResult fit = fit_model_to_lidar(data.models[m], start, lidar.points, lidar.origin, LidarFitOptions{});
      if (a.confidence && !anchors_alignment(fit.confidence)) continue;  // as align_cameras_to_fits
      fitted.push_back({&data.models[m], lidar_from_world * fit.world_from_model});
      points.push_back(fit.counted);
    }
    for (std::size_t c = 0; c < rig.sensors().size(); ++c) {
      if (rig.sensor(c).kind != SensorKind::color || !rig.sensor(c).is_pinhole()) continue;
      const Pinhole& camera = rig.sensor(c).pinhole();
      const Rigid3 given = rig.sensor_from_world(c) * lidar_from_world.inverse();
      std::vector<PosedVehicle> seen;
      std::string counts;
      for (std::size_t m = 0; m < fitted.size(); ++m) {
        const Eigen::Vector3d q = given * fitted[m].lidar_from_model.translation;
        if (const auto px = project(camera, q); px && q.z() > 3 && camera.contains(*px)) {
          seen.push_back(fitted[m]);
          counts += (counts.empty() ? "" : ", ") + std::to_string(points[m]);
        }
      }
      if (seen.empty()) continue;
      const cv::Mat& image = data.images.at(rig.sensor(c).name);
      const OutlineAlignmentOptions o;
      try {
        const OutlineAlignmentResult drift = align_by_outlines(seen, image, camera, given, o, path);
        std::vector<double> errors, secs;
        for (int p = 0; p < a.perturbations; ++p) {
          const Eigen::Quaterniond q(Eigen::AngleAxisd(u(rng) * kPi / 180, random_unit(rng)));
          const Rigid3 start((q * given.rotation).normalized(), q * given.translation);
          const auto t0 = std::chrono::steady_clock::now();
          const OutlineAlignmentResult r = align_by_outlines(seen, image, camera, start, o, path);
          secs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          errors.push_back(extrinsic_error(r.camera_from_lidar, given).rotation_deg);
          if (!a.png_dir.empty() && p == 0 && name == "kitti 000001") {
            fs::create_directories(a.png_dir);
            write_overlay(a.png_dir + "/kitti_000001_before.png", image, camera, start, cloud_in_lidar, seen);
            write_overlay(a.png_dir + "/kitti_000001_after.png", image, camera, r.camera_from_lidar, cloud_in_lidar, seen);
            write_overlay(a.png_dir + "/kitti_000001_given.png", image, camera, given, cloud_in_lidar, seen);
          }
        }
        const int within = static_cast<int>(std::count_if(errors.begin(), errors.end(), [](double e) { return e <= 0.3; }));
        std::printf("| %s | %s | %zu (%s) | %zu | %.3f | %.3f / %.3f | %d/%zu | %.2f |\n", name.c_str(), rig.sensor(c).name.c_str(), seen.size(),
                    counts.c_str(), drift.samples, extrinsic_error(drift.camera_from_lidar, given).rotation_deg, median(errors),
                    *std::max_element(errors.begin(), errors.end()), within, errors.size(), median(secs));
      } catch (const InputError& e) {
        std::printf("| %s | %s | %zu (%s) | - | %s | | | |\n", name.c_str(), rig.sensor(c).name.c_str(), seen.size(), counts.c_str(), e.what());
      }
      std::fflush(stdout);
    }
  }
  fs::remove_all(work);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  if (a.real) return run_real(a);
  const std::vector<SimVehicle> pool = vehicle_pool();
  std::mt19937_64 rng(static_cast<std::uint64_t>(a.seed) * 7919u + 17u);
  std::uniform_real_distribution<double> u(0, 1);
  const Rigid3 velo_from_world = world_from_velo().inverse();
  int total = 0, within = 0, within_truth = 0, skipped = 0;
  std::vector<double> all_rot, all_trans, all_seconds;
  std::printf("frame | vehicles (anchors in the image) | fits: centre max m, heading max deg | from fits: rot median / max deg, trans median / max cm, "
              "within 0.1 deg & 1 cm | from true poses: rot median deg, trans median cm, within | s per alignment | s fitting the vehicles\n");
  for (int f = 0; f < a.frames; ++f) {
    if (a.only >= 0 && f != a.only) continue;
    // Each frame its own generator: a frame is the same whatever else the run does.
    rng.seed(static_cast<std::uint64_t>(a.seed) * 7919u + 17u + static_cast<std::uint64_t>(f) * 104729u);
    const KittiSimFrame frame = make_frame(pool, a.vehicles, rng, a.seed * 1000 + f);
    const Pinhole& camera = frame.world.rig.sensor(frame.cam2).pinhole();
    const Rigid3 truth = frame.world.rig.sensor_from_world(frame.cam2) * world_from_velo();  // camera_from_lidar
    std::vector<Eigen::Vector3f> cloud_w;
    for (const Eigen::Vector3f& p : frame.cloud.points) cloud_w.push_back((world_from_velo() * p.cast<double>()).cast<float>());
    std::vector<PosedVehicle> fitted, exact;
    double worst_centre = 0, worst_heading = 0;
    int seen = 0;
    LidarFitOptions lo;
    if (!a.confidence) lo.rival_headings = {};
    const auto fit_t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < frame.vehicles.size(); ++i) {
      const Rigid3& t = frame.vehicles[i].world_from_model;
      const double dx = (u(rng) * 2 - 1), dz = (u(rng) * 2 - 1), dh = (u(rng) * 2 - 1) * 15 * kPi / 180;
      const Rigid3 start(t.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(dh, Eigen::Vector3d::UnitY())),
                         t.translation + Eigen::Vector3d(dx, 0, dz));
      const LidarFitResult fit = fit_model_to_lidar(frame.models[i], start, cloud_w, Eigen::Vector3d::Zero(), lo);
      const GroundPoseError e = ground_pose_error(fit.world_from_model, t);
      if (a.verdicts)
        std::printf("  fit %zu: %.3f m, %.2f deg, error %.3f, %d points: %s %s\n", i, e.centre_m, e.heading_deg, fit.error, fit.points,
                    to_string(fit.confidence.verdict), fit.confidence.reason.c_str());
      worst_centre = std::max(worst_centre, e.centre_m), worst_heading = std::max(worst_heading, e.heading_deg);
      if (a.confidence && !anchors_alignment(fit.confidence)) continue;  // as align_cameras_to_fits
      fitted.push_back({&frame.models[i], velo_from_world * fit.world_from_model});
      exact.push_back({&frame.models[i], velo_from_world * t});
      seen += frame.vehicles[i].labelled ? 1 : 0;
    }
    if (a.diag) {  // 1-D scans of E about the truth on the finest gradient, as the search sees it
      OutlineAlignmentOptions o;
      OpticalTermOptions go;
      go.blur_px = o.blur_px.back();
      go.gradient_upsample = 4;
      const GradientImage g = make_gradient_image(frame.image.rgb, go);
      const std::vector<OutlineSample> at_truth = outline_samples(exact, camera, truth, o);
      const char* names[6] = {"wx", "wy", "wz", "tx", "ty", "tz"};
      for (int i = 0; i < 6; ++i) {
        std::printf("  scan %s:", names[i]);
        for (int k = -4; k <= 4; ++k) {
          Eigen::Vector3d axis = Eigen::Vector3d::Zero();
          axis[i % 3] = 1;
          const Rigid3 x = i < 3 ? perturbed_extrinsic(truth, axis, 0.1 * k, axis, 0) : perturbed_extrinsic(truth, axis, 0, axis, 0.02 * k);
          std::printf(" %.4f", outline_error(at_truth, g, camera, x));
        }
        std::printf("   (%s per step)\n", i < 3 ? "0.1 deg" : "2 cm");
      }
    }
    const double fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - fit_t0).count();
    std::vector<double> rot, trans, rot_t, trans_t, secs;
    int ok = 0, ok_t = 0;
    for (int p = 0; p < a.perturbations; ++p) {
      Rigid3 start = perturbed_extrinsic(truth, random_unit(rng), a.size * u(rng), random_unit(rng), (a.six_dof ? a.size * 0.05 : 0.0) * u(rng));
      // Rotation alone: turned about the camera's centre, which the search then holds.
      if (!a.six_dof) start.translation = start.rotation * truth.rotation.inverse() * truth.translation;
      OutlineAlignmentOptions o;
      if (a.six_dof) o.free = {true, true, true, true, true, true};
      try {
        const auto t0 = std::chrono::steady_clock::now();
        OutlineAlignmentResult r = align_by_outlines(fitted, frame.image.rgb, camera, start, o);
        if (a.diag) {  // each vehicle's own outline error at the result, beside its fit's error
          OpticalTermOptions go;
          go.blur_px = o.blur_px.back();
          go.gradient_upsample = 1;
          const GradientImage g = make_gradient_image(frame.image.rgb, go);
          std::printf("  vehicles:");
          for (std::size_t i = 0; i < fitted.size(); ++i) {
            const std::vector<OutlineSample> own = outline_samples({fitted[i]}, camera, r.camera_from_lidar, o);
            const GroundPoseError fe = ground_pose_error(world_from_velo() * fitted[i].lidar_from_model, world_from_velo() * exact[i].lidar_from_model);
            std::printf(" [fit %.2f m %.1f deg: E %.3f at result, %.3f at truth, %zu samples]", fe.centre_m, fe.heading_deg,
                        outline_error(own, g, camera, r.camera_from_lidar), outline_error(own, g, camera, truth), own.size());
          }
          std::printf("\n");
          if (!a.png_dir.empty()) {
            std::filesystem::create_directories(a.png_dir);
            std::vector<Eigen::Vector3f> none;
            write_overlay(a.png_dir + "/sim_" + std::to_string(f) + "_truth.png", frame.image.rgb, camera, truth, none, fitted);
            write_overlay(a.png_dir + "/sim_" + std::to_string(f) + "_start.png", frame.image.rgb, camera, start, none, fitted);
            write_overlay(a.png_dir + "/sim_" + std::to_string(f) + "_result.png", frame.image.rgb, camera, r.camera_from_lidar, none, fitted);
          }
        }
        if (a.joint) {
          OpticalTermOptions go;
          go.blur_px = 2;
          go.gradient_upsample = 1;
          const std::vector<FitCamera> cams{{camera, r.camera_from_lidar * velo_from_world, make_gradient_image(frame.image.rgb, go)}};
          std::vector<PosedVehicle> refit = fitted;
          LidarFitOptions lo;
          lo.rival_headings = {};
          lo.camera_weight = 0.5;
          lo.tau_schedule_m = {};
          for (PosedVehicle& v : refit) {
            const Rigid3 w = world_from_velo() * v.lidar_from_model;
            const LidarFitResult fit = fit_model_to_lidar(*v.model, w, cloud_w, Eigen::Vector3d::Zero(), lo, cams);
            v.lidar_from_model = velo_from_world * fit.world_from_model;
          }
          r = align_by_outlines(refit, frame.image.rgb, camera, r.camera_from_lidar, o);
        }
        secs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        const ExtrinsicError e = extrinsic_error(r.camera_from_lidar, truth);
        rot.push_back(e.rotation_deg), trans.push_back(100 * e.translation_m);
        ok += e.rotation_deg <= 0.1 && e.translation_m <= 0.01;
        if (a.diag) {
          OpticalTermOptions go;
          go.blur_px = o.blur_px.back();
          go.gradient_upsample = 4;
          const GradientImage g = make_gradient_image(frame.image.rgb, go);
          const std::vector<OutlineSample> at_truth = outline_samples(fitted, camera, truth, o);
          const std::vector<OutlineSample> at_start = outline_samples(fitted, camera, start, o);
          std::printf("  start %.4f end %.4f (re-evaluated %.4f); truth %.4f (samples from truth %.4f); result rot %.3f trans %.2f cm\n",
                      r.start_error, r.error, outline_error(at_start, g, camera, r.camera_from_lidar), outline_error(at_start, g, camera, truth),
                      outline_error(at_truth, g, camera, truth), e.rotation_deg, 100 * e.translation_m);
        }
        if (a.diag) {  // E on the segment from the truth to the result
          OpticalTermOptions go;
          go.blur_px = o.blur_px.back();
          go.gradient_upsample = 4;
          const GradientImage g = make_gradient_image(frame.image.rgb, go);
          const std::vector<OutlineSample> at_truth = outline_samples(exact, camera, truth, o);
          std::printf("  truth->result:");
          for (int k = 0; k <= 10; ++k) {
            const double t = k / 10.0;
            const Rigid3 x(truth.rotation.slerp(t, r.camera_from_lidar.rotation), (1 - t) * truth.translation + t * r.camera_from_lidar.translation);
            std::printf(" %.4f", outline_error(at_truth, g, camera, x));
          }
          std::printf("  (%zu samples; vehicles at", at_truth.size());
          for (const PosedVehicle& v : exact) std::printf(" %.1f", (truth * v.lidar_from_model.translation).z());
          std::printf(" m)\n");
        }
        const OutlineAlignmentResult rt = align_by_outlines(exact, frame.image.rgb, camera, start, o);
        const ExtrinsicError et = extrinsic_error(rt.camera_from_lidar, truth);
        rot_t.push_back(et.rotation_deg), trans_t.push_back(100 * et.translation_m);
        ok_t += et.rotation_deg <= 0.1 && et.translation_m <= 0.01;
      } catch (const InputError& e) {
        std::printf("frame %d: not aligned: %s\n", f, e.what());
        ++skipped;
        break;
      }
    }
    total += static_cast<int>(rot.size()), within += ok, within_truth += ok_t;
    all_rot.insert(all_rot.end(), rot.begin(), rot.end());
    all_trans.insert(all_trans.end(), trans.begin(), trans.end());
    all_seconds.insert(all_seconds.end(), secs.begin(), secs.end());
    std::printf("%d | %zu (%d) | %.3f, %.2f | %.3f / %.3f, %.2f / %.2f, %d/%zu | %.3f, %.2f, %d/%zu | %.2f | %.2f\n", f, frame.vehicles.size(), seen,
                worst_centre, worst_heading, median(rot), rot.empty() ? 0 : *std::max_element(rot.begin(), rot.end()), median(trans),
                trans.empty() ? 0 : *std::max_element(trans.begin(), trans.end()), ok, rot.size(), median(rot_t), median(trans_t), ok_t,
                rot_t.size(), median(secs), fit_seconds);
    std::fflush(stdout);
  }
  std::printf("frames not aligned (too few matched fits outlined): %d\n", skipped);
  std::printf("all: %d alignments; rotation median %.3f deg, translation median %.2f cm; within 0.1 deg and 1 cm: %d (%.0f%%); "
              "from true poses %d; %.2f s per alignment (median)\n",
              total, median(all_rot), median(all_trans), within, total ? 100.0 * within / total : 0.0, within_truth, median(all_seconds));
  return 0;
}
