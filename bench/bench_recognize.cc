// bench/bench_recognize.cc: recognition from raw range data (issue 16; match/recognize.h):
// detection, identification among a library, pose, verdicts on empty frames, time.
//   --rig paper: the paper's rig (Fort Carson LADAR, 120 x 24 px), one vehicle per frame
//       from the in-frame set in turn, 60-200 m, any heading, 08:00 / 12:00 / 16:00 in
//       turn, terrain and clutter as simulated; every --empty-every'th frame has its
//       vehicle's returns taken out (a frame with no vehicle; where it stood, no return).
//   --rig kitti: KITTI-format frames (HDL-64E-like lidar), 1-3 vehicles from the in-frame
//       set 8-45 m ahead within +-35 deg, any heading, 07:00-17:00, trees and rocks; every
//       --empty-every'th frame has its vehicles' returns taken out.
// The in-frame set: 8 models (five shared Chrono meshes and the three built-ins' two
// here: apc, tank), the library those 8 and 4 distractors no frame holds (gclass, man,
// milk truck, built-in truck); --library 8 uses the 8 alone. Each frame has its own
// seeded generator (seed * 1000 + frame).
// Reported: detection rate over the vehicles with at least --min-returns returns (50
// for the lidar, 20 for the LADAR; the others are counted apart) (a vehicle is found when a candidate's best fitted pose lies
// within 1 m of it, or its cluster's centre within 2.5 m), false alarms per frame (a
// candidate not "no match" that is no vehicle), top-1 identification and the confusion
// matrix (--confusion FILE.png), pose success of the identified model (0.3 m and 5 deg,
// 180 deg turns counted apart), "no match" on empty frames, and time per frame by stage.
//       --coregister K: each candidate's K best hypotheses then coregistered with colour,
//       FLIR and LADAR and ranked by the match's total error (match/recognize_frame.h).
//   --rig real: the shared KITTI frames and nuScenes sample, every labelled vehicle: found
//       or not, the best model's class (car / van / truck) against the label's.
//   bench_recognize [--rig paper|kitti|real] [--frames N] [--seed S] [--empty-every K]
//                   [--library 8|12] [--only F] [--diag 1] [--confusion FILE.png] [--threads T]
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <unistd.h>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "apps/batch/plots.h"
#include "geometry/error.h"
#include "sensor/rig.h"
#include "geometry/sensor_model.h"
#include "io/kitti_scene.h"
#include "io/nuscenes_scene.h"
#include "match/lidar_scene_fit.h"
#include "scene/scene.h"
#include "match/recognize.h"
#include "match/recognize_frame.h"
#include "testing/sim_match_inputs.h"
#include "model/builtin.h"
#include "sim/kitti_frame.h"
#include "sim/simulate.h"
#include "testing/shared_meshes.h"

using namespace mv;

namespace {

constexpr double kPi = std::numbers::pi;

struct Args {
  std::string rig = "paper", confusion;
  int frames = 24, seed = 1, empty_every = 6, library = 12, only = -1, threads = 0;
  bool diag = false;
  double max_screen_error = -1, max_see_through = -1, max_error = -1;  // < 0: RecognizeOptions' own
  bool free_space = true;
  bool cameras = false;  // --cameras 1: the paper rig's colour camera confirms
  int min_returns = -1;  // vehicles with fewer returns are not counted (-1: 50 lidar, 20 LADAR)
  int coregister = 0;    // --rig paper: each candidate's K best coregistered with every sensor (0: range only)
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--rig") a.rig = v;
    else if (k == "--frames") a.frames = std::stoi(v);
    else if (k == "--seed") a.seed = std::stoi(v);
    else if (k == "--empty-every") a.empty_every = std::stoi(v);
    else if (k == "--library") a.library = std::stoi(v);
    else if (k == "--only") a.only = std::stoi(v);
    else if (k == "--diag") a.diag = v == "1";
    else if (k == "--confusion") a.confusion = v;
    else if (k == "--threads") a.threads = std::stoi(v);
    else if (k == "--max-screen-error") a.max_screen_error = std::stod(v);
    else if (k == "--max-see-through") a.max_see_through = std::stod(v);
    else if (k == "--max-error") a.max_error = std::stod(v);
    else if (k == "--free-space") a.free_space = v == "1";
    else if (k == "--cameras") a.cameras = v == "1";
    else if (k == "--min-returns") a.min_returns = std::stoi(v);
    else if (k == "--coregister") a.coregister = std::stoi(v);
    else {
      std::fprintf(stderr, "bench_recognize: unknown option %s\n", k.c_str());
      std::exit(2);
    }
  }
  if (a.rig != "paper" && a.rig != "kitti" && a.rig != "real") std::fprintf(stderr, "bench_recognize: --rig paper|kitti|real\n"), std::exit(2);
  return a;
}

struct LibraryEntry {
  std::string name;
  SimVehicle vehicle;
  bool in_frames = false;
};

// The 8 in-frame models first, then the distractors.
std::vector<LibraryEntry> library_entries(int size) {
  std::map<std::string, testing_meshes::SharedMesh> shared;
  for (const auto& m : testing_meshes::shared_vehicle_meshes(MODELVIEW_SHARED_DIR)) shared[m.name] = m;
  std::vector<LibraryEntry> out;
  const auto add = [&](const std::string& name, bool in_frames) {
    LibraryEntry e{name, {}, in_frames};
    if (name == "apc" || name == "tank" || name == "truck") e.vehicle.builtin = name;
    else if (shared.contains(name)) e.vehicle.model_path = shared[name].path, e.vehicle.import = shared[name].import;
    else return;
    out.push_back(e);
  };
  for (const char* n : {"m113", "hmmwv", "mtv", "sedan", "van", "suv", "apc", "tank"}) add(n, true);
  if (size > 8)
    for (const char* n : {"gclass", "man", "milktruck", "truck"}) add(n, false);
  return out;
}

struct TrueVehicle {
  std::size_t model = 0;  // library index
  Rigid3 world_from_model;
  double range_m = 0;
  int returns = 0;
};

struct BenchFrame {
  std::optional<MatchInputs> inputs;   // the paper rig's frame for the coregistration (--coregister K)
  std::vector<FitCamera> cameras;      // the paper rig's colour camera (--cameras 1)
  std::vector<Eigen::Vector3f> cloud;  // W
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<TrueVehicle> vehicles;
  bool empty = false;
  double hours = 12;
};

BenchFrame paper_frame(const std::vector<LibraryEntry>& lib, const std::vector<std::size_t>& in_frames, int i, const Args& a) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(a.seed) * 1000 + static_cast<std::uint64_t>(i));
  std::uniform_real_distribution<double> u(0, 1);
  SimOptions o;
  o.seed = rng();
  const std::size_t m = in_frames[static_cast<std::size_t>(i) % in_frames.size()];
  o.vehicles = {lib[m].vehicle};
  o.range_m = 60 + 140 * u(rng);
  o.heading_rad = 2 * kPi * u(rng);
  o.bearing_rad = 2 * kPi * u(rng);
  const double hours[3] = {8.0, 12.0, 16.0};
  o.time_hours = hours[(static_cast<std::size_t>(i) / in_frames.size()) % 3];
  BenchFrame f;
  f.empty = a.empty_every > 0 && i % a.empty_every == a.empty_every - 1;
  f.hours = o.time_hours;
  const SimFrame s = simulate_frame(o);
  const Rigid3 world_from_ladar = s.rig.sensor_from_world(s.range_sensor).inverse();
  const RigSensor& ladar = s.rig.sensor(s.range_sensor);
  f.origin = world_from_ladar.translation;
  const RangeImage& r = s.range.measured;
  int returns = 0;
  for (int v = 0; v < r.height; ++v)
    for (int uu = 0; uu < r.width; ++uu) {
      const float d = r.range_m[static_cast<std::size_t>(v) * r.width + uu];
      if (!(std::isfinite(d) && d > 0)) continue;
      const bool vehicle = s.range.mask.at<std::uint8_t>(v, uu) == 1;
      if (f.empty && vehicle) continue;
      f.cloud.push_back((world_from_ladar * back_project(ladar.model, Eigen::Vector2d(uu, v), d)).cast<float>());
      returns += vehicle;
    }
  if (!f.empty) f.vehicles.push_back({m, s.world_from_model[0], o.range_m, returns});
  if (a.coregister > 0) {
    f.inputs = match_inputs_from_sim(s);
    if (f.empty) {  // the LADAR's vehicle returns taken out here too
      RangeImage& range = *f.inputs->data.range;
      for (int v = 0; v < range.height; ++v)
        for (int uu = 0; uu < range.width; ++uu)
          if (s.range.mask.at<std::uint8_t>(v, uu) == 1) range.range_m[static_cast<std::size_t>(v) * range.width + uu] = NAN;
    }
  }
  if (a.cameras) {
    OpticalTermOptions optical;
    optical.gradient_upsample = 1;
    f.cameras.push_back({s.rig.sensor(s.color_sensor).pinhole(), s.rig.sensor_from_world(s.color_sensor), make_gradient_image(s.color.rgb, optical)});
  }
  return f;
}

BenchFrame kitti_frame(const std::vector<LibraryEntry>& lib, const std::vector<std::size_t>& in_frames, int i, const Args& a) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(a.seed) * 1000 + static_cast<std::uint64_t>(i));
  std::uniform_real_distribution<double> u(0, 1);
  const int count = 1 + static_cast<int>(rng() % 3);
  for (int attempt = 0;; ++attempt) {
    KittiSimOptions o;
    o.sim.seed = rng();
    o.sim.time_hours = 7 + 10 * u(rng);
    o.sim.vehicles.clear();
    o.placements.clear();
    std::vector<std::size_t> chosen;
    std::vector<Eigen::Vector2d> spots;
    while (static_cast<int>(chosen.size()) < count) {
      const double forward = 8 + 37 * u(rng), bearing = (u(rng) - 0.5) * 70 * kPi / 180;
      const Eigen::Vector2d spot(forward, forward * std::tan(bearing));
      if (std::any_of(spots.begin(), spots.end(), [&](const Eigen::Vector2d& s) { return (s - spot).norm() < 8; })) continue;
      spots.push_back(spot);
      chosen.push_back(in_frames[rng() % in_frames.size()]);
      o.sim.vehicles.push_back(lib[chosen.back()].vehicle);
      o.placements.push_back({spot.x(), spot.y(), 2 * kPi * u(rng), ""});
    }
    try {
      const KittiSimFrame k = simulate_kitti_frame(o, load_vehicle_models(o.sim));
      BenchFrame f;
      f.hours = o.sim.time_hours;
      f.empty = a.empty_every > 0 && i % a.empty_every == a.empty_every - 1;
      for (std::size_t p = 0; p < k.cloud.points.size(); ++p) {
        if (f.empty && k.cloud_object_ids[p] >= 1 && k.cloud_object_ids[p] <= static_cast<int>(k.vehicles.size())) continue;
        f.cloud.push_back((world_from_velo() * k.cloud.points[p].cast<double>()).cast<float>());
      }
      if (!f.empty)
        for (std::size_t v = 0; v < k.vehicles.size(); ++v) {
          const Eigen::Vector3d c = k.vehicles[v].world_from_model.translation;
          f.vehicles.push_back({chosen[v], k.vehicles[v].world_from_model, std::hypot(c.x(), c.z()), static_cast<int>(k.vehicles[v].lidar_points)});
        }
      return f;
    } catch (const InputError&) {
      if (attempt > 20) throw;
    }
  }
}

// A library model's class, as KITTI and nuScenes label vehicles.
std::string class_of(const std::string& model) {
  for (const char* car : {"sedan", "suv", "gclass", "hmmwv"})
    if (model == car) return "car";
  if (model == "van") return "van";
  for (const char* truck : {"man", "mtv", "milktruck", "truck"})
    if (model == truck) return "truck";
  return "military";  // m113, apc, tank: none on these roads
}

// A label's class from an imported box's name ("0_Truck", "5_bus", "8_construction_vehicle").
std::string label_class(const std::string& box) {
  std::string c = box.substr(box.find('_') + 1);
  std::transform(c.begin(), c.end(), c.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (c == "car" || c == "van" || c == "bus") return c;
  return "truck";  // truck, tram, trailer, construction_vehicle
}

// The shared KITTI frames and nuScenes sample: every labelled vehicle, whether a
// candidate was found at it and which class the best model's is.
int run_real(const std::vector<LibraryModel>& library, const RecognizeOptions& ro) {
  namespace fs = std::filesystem;
  const fs::path shared = fs::path(MODELVIEW_SHARED_DIR) / "data";
  if (!fs::exists(shared / "kitti-object-vis")) {
    std::printf("shared data absent: nothing to measure\n");
    return 0;
  }
  const fs::path work = fs::temp_directory_path() / ("mv_bench_recognize_" + std::to_string(::getpid()));
  fs::create_directories(work);
  std::vector<std::pair<std::string, std::string>> scenes;
  for (const char* frame : {"000000", "000001", "000002"}) {
    if (!fs::exists(shared / "kitti-object-vis/training/velodyne" / (std::string(frame) + ".bin"))) continue;
    const std::string path = (work / (std::string("kitti-") + frame + ".yaml")).string();
    import_kitti_frame((shared / "kitti-object-vis").string(), frame, path);
    scenes.push_back({std::string("KITTI ") + frame, path});
  }
  const std::string nu = (work / "nuscenes.yaml").string();
  import_nuscenes_sample((shared / "nuscenes-sample/sample_info.json").string(), nu);
  scenes.push_back({"nuScenes", nu});
  std::printf("| frame | vehicle (label) | range m | lidar returns within its box | found (fit within 1 m / cluster within 2.5 m) | best model | class agrees | verdict |\n"
              "|---|---|---|---|---|---|---|---|\n");
  int vehicles = 0, found = 0, agree = 0, named = 0;
  double seconds = 0;
  for (const auto& [name, path] : scenes) {
    const Scene scene = load_scene(path);
    const SceneData data = load_scene_data(scene);
    const LidarInWorld points = lidar_in_world(scene, data);
    RecognizeOptions o = ro;
    o.detect.angular_spacing_rad = angular_spacing_of(scene.rig().sensor(*lidar_of(scene)).model);
    const auto t0 = std::chrono::steady_clock::now();
    const Recognition r = recognize_in_points(points.points, points.origin, library, o);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<bool> used(r.candidates.size(), false);
    for (std::size_t m = 0; m < scene.models.size(); ++m) {
      const Rigid3& t = scene.models[m].world_from_model;
      const Eigen::Vector3d size = data.models[m].bbox_max() - data.models[m].bbox_min();
      int inside = 0;
      for (const Eigen::Vector3f& p : points.points) {
        const Eigen::Vector3d q = t.inverse() * p.cast<double>();
        inside += (q - (data.models[m].bbox_min() + data.models[m].bbox_max()) / 2).cwiseAbs().cwiseProduct(size.cwiseInverse()).maxCoeff() <= 0.5;
      }
      ++vehicles;
      int hit = -1;
      for (std::size_t c = 0; c < r.candidates.size(); ++c) {
        const RecognizedCandidate& k = r.candidates[c];
        const double cluster = std::hypot(k.detection.centre.x() - t.translation.x(), k.detection.centre.z() - t.translation.z());
        const double fitted = k.ranked.empty() ? 1e9 : ground_pose_error(k.ranked.front().world_from_model, t).centre_m;
        if (!used[c] && (fitted < 1 || cluster < 2.5)) {
          hit = static_cast<int>(c);
          used[c] = true;
          break;
        }
      }
      const double range = std::hypot(t.translation.x() - points.origin.x(), t.translation.z() - points.origin.z());
      std::string best = "-", agrees = "-", verdict = "-";
      if (hit >= 0) {
        ++found;
        const RecognizedCandidate& k = r.candidates[static_cast<std::size_t>(hit)];
        verdict = to_string(k.verdict);
        if (!k.reason.empty()) verdict += ": " + k.reason;
        if (!k.ranked.empty() && k.verdict == MatchVerdict::no_match) best = "(" + k.ranked.front().name + ")";
        if (!k.ranked.empty() && k.verdict != MatchVerdict::no_match) {
          ++named;
          best = k.ranked.front().name;
          const bool same = class_of(best) == label_class(scene.models[m].name);
          agree += same;
          agrees = same ? "yes" : "no";
        }
      }
      std::printf("| %s | %s | %.0f | %d | %s | %s | %s | %s |\n", name.c_str(), scene.models[m].name.c_str(), range, inside,
                  hit < 0 ? "no" : "yes", best.c_str(), agrees.c_str(), verdict.c_str());
    }
    int alarms = 0;
    for (std::size_t c = 0; c < r.candidates.size(); ++c) alarms += !used[c] && r.candidates[c].verdict != MatchVerdict::no_match;
    std::printf("| %s | candidates not at a labelled vehicle and not \"no match\": %d (of %zu) | | | | | | |\n", name.c_str(), alarms,
                r.candidates.size());
  }
  std::printf("labelled vehicles %d: found %d, named %d, class agrees %d; %.1f s recognising (%zu frames)\n", vehicles, found, named, agree,
              seconds, scenes.size());
  fs::remove_all(work);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  const std::vector<LibraryEntry> lib = library_entries(a.library);
  std::vector<Model> models;
  for (const LibraryEntry& e : lib) {
    SimOptions o;
    o.vehicles = {e.vehicle};
    models.push_back(load_vehicle_models(o)[0]);
  }
  std::vector<LibraryModel> library;
  std::vector<std::size_t> in_frames;
  for (std::size_t i = 0; i < lib.size(); ++i) {
    library.push_back({lib[i].name, &models[i]});
    if (lib[i].in_frames) in_frames.push_back(i);
  }
  // The paper's LADAR: 1 ft of range noise and 2.3 mrad pixels (as `recognize` sets
  // them from a scene); the lidar: the defaults.
  RecognizeOptions ro = a.rig == "paper" ? recognize_options_for_range_noise(kPaperLadarNoiseM) : RecognizeOptions{};
  ro.threads = a.threads;
  if (a.max_screen_error > 0) ro.max_screen_error = a.max_screen_error;
  if (a.max_see_through >= 0) ro.max_see_through = a.max_see_through;
  if (a.max_error > 0) ro.max_error = a.max_error;
  ro.free_space = a.free_space;
  if (a.rig == "paper") {
    ro.detect.max_range_m = 1000;
    ro.detect.angular_spacing_rad = angular_spacing_of(fort_carson_rig().sensor(2).model);
  } else {
    ro.detect.angular_spacing_rad = LidarOptions{}.azimuth_step_deg * kPi / 180;
  }
  if (a.rig == "real") return run_real(library, ro);
  std::printf("bench_recognize: rig %s, %d frames (seed %d, every %d-th empty), library of %zu models (%zu in frames)\n",
              a.rig.c_str(), a.frames, a.seed, a.empty_every, lib.size(), in_frames.size());

  const std::size_t none = lib.size();  // the confusion matrix's "not found / no match" column
  std::vector<std::vector<int>> confusion(lib.size(), std::vector<int>(lib.size() + 1, 0));
  const int min_returns = a.min_returns >= 0 ? a.min_returns : a.rig == "paper" ? 20 : 50;
  int hidden = 0;
  int vehicles = 0, found = 0, named = 0, posed = 0, flipped = 0, alarms = 0, frames_full = 0, empty = 0, empty_said = 0;
  std::map<int, std::array<int, 3>> band;  // range band -> vehicles, found, named
  std::vector<double> seconds;
  double s_prepare = 0, s_detect = 0, s_screen = 0, s_refine = 0;
  for (int i = 0; i < a.frames; ++i) {
    if (a.only >= 0 && i != a.only) continue;
    const BenchFrame f = a.rig == "paper" ? paper_frame(lib, in_frames, i, a) : kitti_frame(lib, in_frames, i, a);
    const auto t0 = std::chrono::steady_clock::now();
    Recognition r;
    if (f.inputs) {
      // Range-only recognition, then each candidate's best hypotheses coregistered with
      // every sensor and ranked by the match's total error (match/recognize_frame.h).
      FrameRecognitionOptions fo;
      fo.recognize = ro;
      fo.coregister = a.coregister;
      const FrameRecognition fr = recognize_frame(*f.inputs, library, fo);
      r = ranked_by_coregistration(fr);
      if (a.diag)
        for (std::size_t c = 0; c < fr.coregistered.size(); ++c)
          if (!fr.coregistered[c].empty())
            std::printf("    candidate %zu coregistered: best %s total %.3f (%s)\n", c, fr.coregistered[c].front().name.c_str(),
                        fr.coregistered[c].front().total, to_string(fr.coregistered[c].front().result.confidence.verdict));
    } else {
      r = recognize_in_points(f.cloud, f.origin, library, ro, f.cameras);
    }
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    s_prepare += r.seconds_prepare, s_detect += r.seconds_detect, s_screen += r.seconds_screen, s_refine += r.seconds_refine;
    std::vector<bool> used(r.candidates.size(), false);
    if (f.empty) {
      ++empty;
      empty_said += r.verdict == MatchVerdict::no_match;
    } else {
      ++frames_full;
    }
    for (const TrueVehicle& v : f.vehicles) {
      if (v.returns < min_returns) {  // hidden: not counted (the sensor cannot see it)
        ++hidden;
        if (a.diag) std::printf("  frame %d: %s at %.0f m (%d returns): hidden, not counted\n", i, lib[v.model].name.c_str(), v.range_m, v.returns);
        continue;
      }
      ++vehicles;
      const int b = a.rig == "paper" ? (v.range_m < 100 ? 60 : v.range_m < 150 ? 100 : 150) : (v.range_m < 20 ? 5 : v.range_m < 35 ? 20 : 35);
      auto& bb = band[b];
      ++bb[0];
      int hit = -1;
      for (std::size_t c = 0; c < r.candidates.size(); ++c) {
        const RecognizedCandidate& k = r.candidates[c];
        const Eigen::Vector3d t = v.world_from_model.translation;
        const double cluster = std::hypot(k.detection.centre.x() - t.x(), k.detection.centre.z() - t.z());
        const double fitted = k.ranked.empty() ? 1e9 : ground_pose_error(k.ranked.front().world_from_model, v.world_from_model).centre_m;
        if (!used[c] && (fitted < 1 || cluster < 2.5)) {
          hit = static_cast<int>(c);
          break;
        }
      }
      std::size_t said = none;
      if (hit >= 0) {
        used[static_cast<std::size_t>(hit)] = true;
        ++found, ++bb[1];
        const RecognizedCandidate& k = r.candidates[static_cast<std::size_t>(hit)];
        if (k.verdict != MatchVerdict::no_match && !k.ranked.empty()) said = k.ranked.front().model;
        if (said == v.model) {
          ++named, ++bb[2];
          const GroundPoseError e = ground_pose_error(k.ranked.front().world_from_model, v.world_from_model);
          if (e.centre_m < 0.3 && e.heading_deg < 5) ++posed;
          else if (e.centre_m < 0.3 && e.heading_deg > 175) ++flipped;
        }
      }
      ++confusion[v.model][said];
      if (a.diag && hit < 0 && a.only >= 0) {
        // The returns around it by height above its true bottom (0.5 m bins) and by range.
        const Eigen::Vector3d t = v.world_from_model.translation;
        const double bottom = (v.world_from_model * models[v.model].bbox_min()).y();
        std::map<int, int> by_height;
        for (const Eigen::Vector3f& p : f.cloud)
          if (std::hypot(p.x() - t.x(), p.z() - t.z()) < 8) ++by_height[static_cast<int>(std::floor((p.y() - bottom) / 0.5))];
        if (FILE* dump = std::fopen("/tmp/s18/near.csv", "w")) {
          for (const Eigen::Vector3f& p : f.cloud)
            if (std::hypot(p.x() - t.x(), p.z() - t.z()) < 8) std::fprintf(dump, "%.3f,%.3f,%.3f\n", p.x(), p.y() - bottom, p.z());
          std::fclose(dump);
        }
        std::printf("    returns within 8 m of it by height above its bottom (0.5 m bins):");
        for (const auto& [b, n] : by_height) std::printf(" %.1f:%d", b * 0.5, n);
        std::printf("\n");
      }
      if (a.diag && hit < 0) {
        // Why: the clusters near it that the detector did not keep.
        std::vector<LidarRejection> rejected;
        detect_vehicles_in_lidar(f.cloud, f.origin, ro.detect, &rejected);
        for (const LidarRejection& j : rejected) {
          const Eigen::Vector3d t = v.world_from_model.translation;
          if (std::hypot(j.cluster.centre.x() - t.x(), j.cluster.centre.z() - t.z()) > 6 && j.cluster.points < 100) continue;
          std::printf("    rejected near it (%s): (%.1f, %.1f) %.1f x %.1f m, top %.1f m, ground %.2f m (its bottom %.2f), %d returns\n", j.reason.c_str(), j.cluster.centre.x(),
                      j.cluster.centre.z(), j.cluster.length_m, j.cluster.width_m, j.cluster.height_m, j.cluster.ground_y, (v.world_from_model * models[v.model].bbox_min()).y(), j.cluster.points);
        }
      }
      if (a.diag && hit >= 0 && said != v.model) {
        // The true model at its true pose, on the candidate's region: the error the search missed.
        const RecognizedCandidate& k = r.candidates[static_cast<std::size_t>(hit)];
        double half_diagonal = 0, height = 0;
        for (const Model& m : models) {
          const Eigen::Vector3d size = m.bbox_max() - m.bbox_min();
          half_diagonal = std::max(half_diagonal, std::hypot(size.x(), size.z()) / 2), height = std::max(height, size.y());
        }
        const auto region = candidate_points(k.detection, f.cloud, half_diagonal, height, ro).region;
        const double at_truth = LidarFitModel(models[v.model]).error(v.world_from_model, region, f.origin, ro.fit);
        double found_error = -1;
        GroundPoseError off{-1, -1};
        for (const RecognitionHypothesis& h : k.ranked)
          if (h.model == v.model) found_error = h.error, off = ground_pose_error(h.world_from_model, v.world_from_model);
        const Eigen::Vector3d nose = v.world_from_model.rotation * Eigen::Vector3d::UnitX();
        std::printf("    the true model at its true pose: error %.3f (its hypothesis: %.3f, %.2f m and %.1f deg off; -1: not in the top); "
                    "true heading %.1f deg, the cluster's %.1f deg\n", at_truth, found_error, off.centre_m, off.heading_deg,
                    std::atan2(-nose.z(), nose.x()) * 180 / kPi, k.detection.heading_rad * 180 / kPi);
      }
      if (a.diag)
        std::printf("  frame %d: %s at %.0f m (%d returns): %s%s\n", i, lib[v.model].name.c_str(), v.range_m, v.returns,
                    hit < 0 ? "not found" : "named ", hit < 0 ? "" : (said == none ? "nothing (no match)" : lib[said].name.c_str()));
    }
    for (std::size_t c = 0; c < r.candidates.size(); ++c) {
      const RecognizedCandidate& k = r.candidates[c];
      if (!used[c] && k.verdict != MatchVerdict::no_match) ++alarms;
      if (a.diag) {
        std::printf("    candidate %zu%s: (%.1f, %.1f) %.1f x %.1f x %.1f m, %d returns, %s", c, used[c] ? "" : " (no vehicle)",
                    k.detection.centre.x(), k.detection.centre.z(), k.detection.length_m, k.detection.width_m, k.detection.height_m,
                    k.detection.points, to_string(k.verdict));
        for (const RecognitionHypothesis& h : k.ranked)
          std::printf("  %s %.3f%s", h.name.c_str(), h.error,
                      h.refined ? (" see-through " + std::to_string(int(100 * h.see_through)) + "% camera " + std::to_string(h.camera_term).substr(0, 4)).c_str() : "s");
        std::printf("%s%s\n", k.reason.empty() ? "" : "; ", k.reason.c_str());
      }
    }
    if (a.diag) std::printf("  frame %d: %.2f s, %zu candidates, verdict %s%s\n", i, seconds.back(), r.candidates.size(), to_string(r.verdict), f.empty ? " (empty frame)" : "");
  }
  std::sort(seconds.begin(), seconds.end());
  const auto pct = [](int n, int d) { return d ? 100.0 * n / d : 0.0; };
  std::printf("vehicles with %d returns or more: %d (%d with fewer not counted)\n", min_returns, vehicles, hidden);
  std::printf("vehicles %d: detected %d (%.1f%%), named right %d (%.1f%%), pose within 0.3 m / 5 deg %d (%.1f%% of named; %d more turned 180 deg)\n",
              vehicles, found, pct(found, vehicles), named, pct(named, vehicles), posed, pct(posed, named), flipped);
  std::printf("false alarms: %d in %d frames (%.3f per frame); empty frames: %d, 'no match' on %d (%.1f%%)\n", alarms,
              frames_full + empty, double(alarms) / std::max(1, frames_full + empty), empty, empty_said, pct(empty_said, empty));
  for (const auto& [b, c] : band)
    std::printf("  range band from %d m: %d vehicles, detected %d (%.1f%%), named right %d (%.1f%%)\n", b, c[0], c[1], pct(c[1], c[0]), c[2], pct(c[2], c[0]));
  const int n = static_cast<int>(seconds.size());
  if (n)
    std::printf("time per frame: median %.2f s, max %.2f s; total by stage: prepare %.1f s, detect %.1f s, screen %.1f s, refine %.1f s\n",
                seconds[n / 2], seconds.back(), s_prepare, s_detect, s_screen, s_refine);
  std::vector<std::string> rows, cols;
  for (std::size_t m : in_frames) rows.push_back(lib[m].name);
  for (const LibraryEntry& e : lib) cols.push_back(e.name);
  cols.push_back("none");
  std::printf("confusion (rows true, columns named):\n%10s", "");
  for (const std::string& c : cols) std::printf(" %6.6s", c.c_str());
  std::printf("\n");
  std::vector<std::vector<int>> shown;
  for (std::size_t m : in_frames) {
    std::printf("%10s", lib[m].name.c_str());
    for (int c : confusion[m]) std::printf(" %6d", c);
    std::printf("\n");
    shown.push_back(confusion[m]);
  }
  if (!a.confusion.empty()) cv::imwrite(a.confusion, mv::batch::confusion_plot(rows, cols, shown));
  return 0;
}
