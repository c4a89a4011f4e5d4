// bench/bench_lidar_fit.cc: cars against their labels (issue 15). Every labelled vehicle
// of the shared KITTI frames and the nuScenes sample is fitted to the lidar points alone
// (match/lidar_fit.h) from 5 seeded starts +-1 m and +-15 deg off its label, with its
// model a box of the label's size or the library mesh for its class fitted to that box
// (data/model-library.yaml). Reported per vehicle: points on it, centre and heading
// error against the label, error, time; and the success rate (centre <= 0.3 m and
// heading <= 5 deg) by how many points the vehicle has. Baselines in the same run: the
// start itself, and the start moved to the centroid of the region's points.
//   bench_lidar_fit [--seed S] [--starts N]
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "io/kitti_scene.h"
#include "io/nuscenes_scene.h"
#include "match/lidar_fit.h"
#include "match/lidar_scene_fit.h"
#include "scene/scene.h"

namespace fs = std::filesystem;
using namespace mv;

namespace {

struct Vehicle {
  std::string frame, name;
  Model model;
  Rigid3 truth;
  std::vector<Eigen::Vector3f> cloud;  // the frame's sweep, world frame
  Eigen::Vector3d lidar = Eigen::Vector3d::Zero();
  std::shared_ptr<std::vector<FitCamera>> cameras;  // every colour camera of the frame
  int points_in_box = 0;
};

std::vector<Vehicle> vehicles_of(const std::string& frame, const std::string& scene_path) {
  const Scene s = load_scene(scene_path);
  const SceneData data = load_scene_data(s);
  const Rig rig = s.rig();
  std::vector<Vehicle> out;
  const LidarInWorld lidar = lidar_in_world(s, data);
  const std::vector<Eigen::Vector3f>& cloud = lidar.points;
  auto cameras = std::make_shared<std::vector<FitCamera>>();
  OpticalTermOptions optical;
  optical.gradient_upsample = 1;  // whole 1600 x 900 images: no 4x window
  for (std::size_t i = 0; i < rig.sensors().size(); ++i)
    if (rig.sensor(i).kind == SensorKind::color && rig.sensor(i).is_pinhole())
      cameras->push_back({rig.sensor(i).pinhole(), rig.sensor_from_world(i),
                          make_gradient_image(data.images.at(rig.sensor(i).name), optical)});
  for (std::size_t m = 0; m < s.models.size(); ++m) {
    Vehicle v;
    v.frame = frame;
    v.name = s.models[m].name;
    v.model = data.models[m];
    v.truth = s.models[m].world_from_model;
    v.cloud = cloud;
    v.lidar = lidar.origin;
    v.cameras = cameras;
    const Rigid3 inv = v.truth.inverse();
    for (const Eigen::Vector3f& p : cloud) {
      const Eigen::Vector3d q = inv * p.cast<double>();
      if ((q.array() >= v.model.bbox_min().array()).all() && (q.array() <= v.model.bbox_max().array()).all()) ++v.points_in_box;
    }
    out.push_back(std::move(v));
  }
  return out;
}

struct Outcome {
  double centre_m = 0, heading_deg = 0, error = 0, ms = 0;
};

Outcome judge(const Vehicle& v, const Rigid3& pose) {
  const GroundPoseError e = ground_pose_error(pose, v.truth);
  return {e.centre_m, e.heading_deg, 0, 0};
}

}  // namespace

int main(int argc, char** argv) {
  unsigned seed = 1;
  int starts = 5;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--seed") seed = static_cast<unsigned>(std::atoi(argv[i + 1]));
    if (std::string(argv[i]) == "--starts") starts = std::atoi(argv[i + 1]);
  }
  const fs::path shared = fs::path(MODELVIEW_SHARED_DIR) / "data";
  if (!fs::exists(shared / "kitti-object-vis")) {
    std::printf("shared data absent: nothing to measure\n");
    return 0;
  }
  const fs::path work = fs::temp_directory_path() / ("mv_bench_lidar_fit_" + std::to_string(::getpid()));
  fs::create_directories(work);
  const std::string library_file = (fs::path(MODELVIEW_SOURCE_DIR) / "data/model-library.yaml").string();
  const std::vector<ModelEntry> library = load_model_library(library_file);
  for (const int mode : {0, 1, 2}) {  // boxes; library meshes; library meshes and the cameras
    const bool use_library = mode > 0;
    LidarFitOptions fit_options;
    if (mode == 2) fit_options.camera_weight = 0.5;
    std::vector<Vehicle> all;
    for (const char* frame : {"000000", "000001", "000002"}) {
      const std::string path = (work / (std::string("kitti-") + frame + (use_library ? "-lib" : "") + ".yaml")).string();
      import_kitti_frame((shared / "kitti-object-vis").string(), frame, path, nullptr, use_library ? &library : nullptr);
      for (Vehicle& v : vehicles_of(std::string("kitti ") + frame, path)) all.push_back(std::move(v));
    }
    const std::string nu = (work / (use_library ? "nuscenes-lib.yaml" : "nuscenes.yaml")).string();
    import_nuscenes_sample((shared / "nuscenes-sample/sample_info.json").string(), nu, nullptr, use_library ? &library : nullptr);
    for (Vehicle& v : vehicles_of("nuscenes", nu)) all.push_back(std::move(v));

    std::printf("\n## models: %s (seed %u, %d starts per vehicle, +-1 m, +-15 deg)\n\n",
                mode == 0 ? "boxes of the label's size" : mode == 1 ? "library meshes fitted to the box" : "library meshes, lidar and every camera's silhouettes (camera weight 0.5)",
                seed, starts);
    std::printf("| frame | vehicle | points in box | fit: centre m (median) | heading deg (median) | success | \"matched\" | error (median) | 1-sigma centre m / heading deg (median) | start: centre m | centroid: centre m | ms per fit |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    struct Verdicts {
      int matched = 0, matched_right = 0, failures = 0, flagged = 0;
    } verdicts;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    struct Band {
      int lo, hi, n = 0, ok = 0, ok_start = 0, ok_centroid = 0;
    };
    std::vector<Band> bands = {{0, 49}, {50, 149}, {150, 499}, {500, 1 << 30}};
    for (const Vehicle& v : all) {
      // The cameras that see the vehicle's centre (nuScenes: one or two of six).
      const std::vector<FitCamera> none;
      std::vector<FitCamera> seeing;
      for (const FitCamera& c : *v.cameras) {
        const Eigen::Vector3d p = c.camera_from_world * v.truth.translation;
        if (const auto px = project(c.camera, p); px && p.z() > 0 && c.camera.contains(*px)) seeing.push_back(c);
      }
      std::vector<double> centre, heading, start_c, centroid_c, ms;
      int ok = 0, ok_start = 0, ok_centroid = 0, matched_here = 0;
      std::vector<double> errors, sigma_xz, sigma_h;
      for (int k = 0; k < starts; ++k) {
        const double dx = u(rng), dz = u(rng), dh = u(rng) * 15 * M_PI / 180;
        const Rigid3 start(Eigen::Quaterniond(Eigen::AngleAxisd(dh, Eigen::Vector3d::UnitY())) * v.truth.rotation,
                           v.truth.translation + Eigen::Vector3d(dx, 0, dz));
        const auto t0 = std::chrono::steady_clock::now();
        const LidarFitResult r = fit_model_to_lidar(v.model, start, v.cloud, v.lidar, fit_options, mode == 2 ? seeing : none);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        const Outcome f = judge(v, r.world_from_model), s0 = judge(v, start);
        // Centroid baseline: the start's centre moved to the region's points' centroid
        // (horizontally), heading kept.
        const std::vector<Eigen::Vector3d> region = lidar_region(v.model, start, v.cloud, LidarFitOptions{});
        Rigid3 c = start;
        if (!region.empty()) {
          Eigen::Vector3d mean = Eigen::Vector3d::Zero();
          for (const auto& p : region) mean += p;
          mean /= static_cast<double>(region.size());
          c.translation.x() = mean.x(), c.translation.z() = mean.z();
        }
        const Outcome cb = judge(v, c);
        centre.push_back(f.centre_m), heading.push_back(f.heading_deg), start_c.push_back(s0.centre_m), centroid_c.push_back(cb.centre_m);
        const bool right = f.centre_m <= 0.3 && f.heading_deg <= 5;
        ok += right;
        const bool matched = r.confidence.verdict == MatchVerdict::matched;
        verdicts.matched += matched, verdicts.matched_right += matched && right;
        verdicts.failures += !right, verdicts.flagged += !right && !matched;
        matched_here += matched;
        errors.push_back(r.error), sigma_xz.push_back(std::max(r.confidence.sigma[0], r.confidence.sigma[2])), sigma_h.push_back(r.confidence.sigma[3]);
        ok_start += s0.centre_m <= 0.3 && s0.heading_deg <= 5;
        ok_centroid += cb.centre_m <= 0.3 && cb.heading_deg <= 5;
      }
      const auto median = [](std::vector<double> x) {
        std::sort(x.begin(), x.end());
        return x[x.size() / 2];
      };
      std::printf("| %s | %s | %d | %.3f | %.2f | %d/%d | %d/%d | %.3f | %.3f / %.2f | %.2f | %.2f | %.0f |\n", v.frame.c_str(), v.name.c_str(), v.points_in_box,
                  median(centre), median(heading), ok, starts, matched_here, starts, median(errors), median(sigma_xz), median(sigma_h),
                  median(start_c), median(centroid_c), median(ms));
      for (Band& b : bands)
        if (v.points_in_box >= b.lo && v.points_in_box <= b.hi) b.n += starts, b.ok += ok, b.ok_start += ok_start, b.ok_centroid += ok_centroid;
    }
    std::printf("\nconfidence: \"matched\" %d of %d fits, right on %d; %d of %d failures not \"matched\" (flagged)\n",
                verdicts.matched, static_cast<int>(all.size()) * starts, verdicts.matched_right, verdicts.flagged, verdicts.failures);
    std::printf("\n| points in box | fits | success (fit) | success (start) | success (centroid) |\n|---|---|---|---|---|\n");
    for (const Band& b : bands)
      if (b.n)
        std::printf("| %d-%s | %d | %.0f%% | %.0f%% | %.0f%% |\n", b.lo, b.hi > 100000 ? "" : std::to_string(b.hi).c_str(), b.n,
                    100.0 * b.ok / b.n, 100.0 * b.ok_start / b.n, 100.0 * b.ok_centroid / b.n);
  }
  fs::remove_all(work);
  return 0;
}
