// `modelview simulate`: color, FLIR and LADAR frames of a vehicle on terrain, with
// ground truth, written as frame directories the rest of ModelView loads
// (sim/frame_directory.h). With --count, a dataset of varied frames. With --format
// kitti, spinning-lidar frames in the KITTI object layout (sim/kitti_frame.h).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <regex>
#include <set>

#include "apps/cli_checks.h"
#include "apps/commands.h"
#include "apps/tessellation_flags.h"
#include "geometry/error.h"
#include "geometry/file_io.h"
#include "sim/frame_directory.h"
#include "sim/kitti_frame.h"
#include "sim/simulate.h"

namespace mv::app {
namespace {
namespace fs = std::filesystem;

// The spinning lidar's flags (--format kitti); unset ones keep LidarOptions' defaults.
struct LidarFlags {
  std::optional<int> beams, footprint_rays;
  std::optional<double> top_deg, bottom_deg, step_deg, max_range_m, divergence_mrad, sigma_m, sigma_fraction, dropout,
      max_incidence_deg;
  std::string which = "first";
  bool which_given = false;

  void add_to(CLI::App* c) {
    c->add_option("--lidar-beams", beams, "kitti: lidar beams (default 64)");
    c->add_option("--lidar-top", top_deg, "kitti: the top beam's elevation, degrees (default 2.0)");
    c->add_option("--lidar-bottom", bottom_deg, "kitti: the bottom beam's elevation, degrees (default -24.9)");
    c->add_option("--lidar-azimuth-step", step_deg, "kitti: azimuth step, degrees (default 0.09: 4000 columns)");
    c->add_option("--lidar-max-range", max_range_m, "kitti: maximum range, metres (default 120)");
    c->add_option("--lidar-divergence", divergence_mrad, "kitti: beam divergence, mrad (default 2)");
    c->add_option("--lidar-footprint-rays", footprint_rays, "kitti: sub-rays per beam (default 5; 1: first = last)");
    c->add_option("--lidar-sigma", sigma_m, "kitti: range noise at normal incidence, metres (default 0.02)");
    c->add_option("--lidar-sigma-fraction", sigma_fraction, "kitti: range noise per metre of range (default 0.001)");
    c->add_option("--lidar-dropout", dropout, "kitti: probability a beam returns nothing (default 0.01)");
    c->add_option("--lidar-max-incidence", max_incidence_deg, "kitti: no return beyond this incidence, degrees (default 88.5)");
    c->add_option("--lidar-return", which, "kitti: the return the .bin holds: first or last")
        ->check(CLI::IsMember({"first", "last"}))
        ->capture_default_str()
        ->each([this](const std::string&) { which_given = true; });
  }
  bool any() const {
    return beams || footprint_rays || top_deg || bottom_deg || step_deg || max_range_m || divergence_mrad || sigma_m ||
           sigma_fraction || dropout || max_incidence_deg || which_given;
  }
  void apply(LidarOptions& l) const {
    if (beams) l.beams = *beams;
    if (footprint_rays) l.footprint_rays = *footprint_rays;
    if (top_deg) l.top_deg = *top_deg;
    if (bottom_deg) l.bottom_deg = *bottom_deg;
    if (step_deg) l.azimuth_step_deg = *step_deg;
    if (max_range_m) l.max_range_m = *max_range_m;
    if (divergence_mrad) l.divergence_mrad = *divergence_mrad;
    if (sigma_m) l.sigma_m = *sigma_m;
    if (sigma_fraction) l.sigma_range_fraction = *sigma_fraction;
    if (dropout) l.dropout = *dropout;
    if (max_incidence_deg) l.max_incidence_deg = *max_incidence_deg;
  }
};

struct SimulateArgs {
  std::string format = "frames", type;
  double azimuth_deg = 0;
  bool range_given = false;
  LidarFlags lidar;
  std::string out, vehicle = "apc", model, up, forward, object, time = "12:00";  // up, forward: empty = the format's
  std::optional<double> scale;  // unset: the format's (1; BRL-CAD 0.001)
  std::uint64_t seed = 1;
  double range_m = 100, heading_deg = 30, height_m = 0;
  int count = 1;
  bool vehicle_given = false;
  TessellationFlags tolerance;
};

double parse_time(const std::string& s) {
  static const std::regex hhmm(R"(^(\d{1,2}):(\d{2})$)");
  std::smatch m;
  if (!std::regex_match(s, m, hhmm)) throw InputError("<command line>", "--time", "expected HH:MM, got '" + s + "'");
  const int h = std::stoi(m[1]), min = std::stoi(m[2]);
  if (h > 23 || min > 59) throw InputError("<command line>", "--time", "no such time of day: '" + s + "'");
  return h + min / 60.0;
}

Axis parse_axis(const std::string& s, const char* flag) {
  const auto a = axis_from_string(s);
  if (!a) throw InputError("<command line>", flag, "expected an axis like +x, -z; got '" + s + "'");
  return *a;
}

SimOptions sim_options(const SimulateArgs& a) {
  SimOptions o;
  o.seed = a.seed;
  o.range_m = a.range_m;
  o.heading_rad = a.heading_deg * M_PI / 180.0;
  o.time_hours = parse_time(a.time);
  SimVehicle v;
  if (!a.model.empty()) {
    if (a.vehicle_given) throw InputError("<command line>", "--vehicle/--model", "give one of --vehicle or --model, not both");
    v.model_path = fs::absolute(a.model).string();
    v.import = import_defaults_for(v.model_path);
    if (!a.up.empty()) v.import.up = parse_axis(a.up, "--up");
    if (!a.forward.empty()) v.import.forward = parse_axis(a.forward, "--forward");
    if (a.scale) v.import.metres_per_unit = *a.scale;
    v.import.object = a.object;
    a.tolerance.apply(v.import, v.model_path);
  } else {
    if (!a.object.empty()) throw InputError("<command line>", "--object", "names an object of a BRL-CAD --model");
    v.builtin = a.vehicle;
  }
  v.height_above_ground_m = a.height_m;
  o.vehicles = {v};
  validate(o, "<command line>");
  return o;
}

// A KITTI root may be new, empty, or hold only the KITTI layout's folders.
void check_kitti_root(const fs::path& root) {
  std::error_code ec;
  if (!fs::exists(root, ec)) return;
  if (!fs::is_directory(root, ec)) throw InputError(root.string(), "exists and is not a directory");
  static const std::set<std::string> kFolders = {"velodyne", "image_2", "calib", "label_2", "truth"};
  for (const auto& entry : fs::directory_iterator(root)) {
    const std::string name = entry.path().filename().string();
    if (is_temporary_name(name)) continue;
    if (!entry.is_directory() || !kFolders.count(name))
      throw InputError(root.string(), "exists and holds other files (" + name + "); choose a new, empty or KITTI-layout folder");
  }
}

KittiSimOptions kitti_options(const SimulateArgs& a) {
  KittiSimOptions k;
  SimulateArgs common = a;
  common.range_m = 20;  // the Fort Carson range checks do not apply; the placement is checked below
  const SimOptions given = sim_options(common);  // vehicle, seed, time (validated)
  k.sim.seed = given.seed;
  k.sim.vehicles = given.vehicles;
  k.sim.time_hours = given.time_hours;
  const double range = a.range_given ? a.range_m : 15.0, azimuth = a.azimuth_deg * M_PI / 180;
  KittiPlacement p;
  p.forward_m = range * std::cos(azimuth);
  p.left_m = range * std::sin(azimuth);
  p.yaw_rad = a.heading_deg * M_PI / 180;
  p.type = a.type;
  k.placements = {p};
  a.lidar.apply(k.lidar);
  k.written_return = a.lidar.which == "last" ? LidarReturn::last : LidarReturn::first;
  k.validate("<command line>");
  return k;
}

int run_simulate_kitti(const SimulateArgs& a) {
  const KittiSimOptions base = kitti_options(a);
  const fs::path root(a.out);
  check_kitti_root(root);
  std::vector<std::string> inputs;
  if (!a.model.empty()) inputs.push_back(base.sim.vehicles.front().model_path);
  const auto start = std::chrono::steady_clock::now();
  std::size_t points = 0;
  for (int i = 0; i < a.count; ++i) {
    const KittiSimOptions o = a.count == 1 ? base : kitti_dataset_frame_options(base, i);
    const KittiSimFrame f = simulate_kitti_frame(o, load_vehicle_models(o.sim, "<command line>"), "<command line>");
    write_kitti_frame(f, root.string(), kitti_frame_id(i), inputs);
    points += f.cloud.size();
    if (a.count == 1)
      std::cout << "frame 000000: " << f.cloud.size() << " points from " << f.lidar.rays << " rays; world "
                << std::setprecision(3) << f.seconds_world << " s, lidar " << f.seconds_lidar << " s, camera 2 "
                << f.seconds_image << " s\n";
    else
      std::cerr << "\r" << (i + 1) << "/" << a.count << " frames" << std::flush;
  }
  if (a.count > 1) std::cerr << "\n";
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "wrote " << a.count << " KITTI frame" << (a.count == 1 ? "" : "s") << " into " << root.string() << " ("
            << points / a.count << " points a frame) in " << std::fixed << std::setprecision(2) << secs << " s\n";
  return 0;
}

int run_simulate(const SimulateArgs& a) {
  if (a.count < 1) throw InputError("<command line>", "--count", "must be at least 1 (got " + std::to_string(a.count) + ")");
  if (a.format == "kitti") return run_simulate_kitti(a);
  if (a.lidar.any() || !a.type.empty() || a.azimuth_deg != 0)
    throw InputError("<command line>", "--lidar-*/--type/--azimuth", "spinning-lidar options need --format kitti");
  const SimOptions base = sim_options(a);
  if (a.count == 1) {
    const SimFrame frame = simulate_frame(base, "<command line>");
    write_frame_directory(frame, a.out);
    std::cout << "wrote " << (fs::path(a.out) / "scene.yaml").string() << " (" << frame.model_names.front() << " at "
              << base.range_m << " m)\n";
    return 0;
  }
  const auto start = std::chrono::steady_clock::now();
  write_simulated_dataset(base, a.count, a.out, [&](int i) {
    const double done = double(i + 1) / a.count;
    const int bar = static_cast<int>(done * 30);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cerr << "\r[" << std::string(bar, '#') << std::string(30 - bar, '.') << "] " << (i + 1) << "/" << a.count << "  "
              << std::fixed << std::setprecision(1) << (i + 1) / secs << " frames/s" << std::flush;
  });
  const fs::path root(a.out);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "\n";
  std::cout << "wrote " << a.count << " frames into " << root.string() << " in " << std::fixed << std::setprecision(2)
            << secs << " s (" << a.count / secs << " frames per second)\n";
  return 0;
}

}  // namespace

Command add_simulate_command(CLI::App& modelview) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* c = modelview.add_subcommand("simulate", "Simulate color, FLIR and LADAR frames of a vehicle with ground truth");
  c->add_option("--out", a->out, "frame directory to write (with --count: a folder of frame-NNNN directories)")->required();
  c->add_option("--seed", a->seed, "random seed (the same seed gives byte-identical frames)")->capture_default_str()->check(whole_number_check());
  c->add_option("--vehicle", a->vehicle, "built-in vehicle: apc, tank or truck")->capture_default_str()->each([a](const std::string&) {
    a->vehicle_given = true;
  });
  c->add_option("--model", a->model,
                "a model file to simulate instead of a built-in: a mesh (OBJ, PLY, STL, OFF, glTF) or a BRL-CAD database (.asc)");
  c->add_option("--object", a->object, "the object of a BRL-CAD --model to import (default: all its top-level objects)");
  a->tolerance.add_to(c);
  c->add_option("--up", a->up, "the model's up axis (--model; default +y, BRL-CAD +z)");
  c->add_option("--forward", a->forward, "the model's forward axis (--model; default +x)");
  c->add_option("--scale", a->scale, "metres per model unit (--model; default 1, BRL-CAD 0.001)");
  c->add_option("--format", a->format,
                "frames: Fort Carson frame directories; kitti: spinning-lidar frames in the KITTI object layout "
                "(velodyne, image_2, calib, label_2, truth)")
      ->check(CLI::IsMember({"frames", "kitti"}))
      ->capture_default_str();
  c->add_option("--range", a->range_m,
                "range from the color camera to the vehicle, metres (LADAR maximum 327 m); kitti: from the lidar to the "
                "vehicle's centre, 4-60 m, default 15")
      ->capture_default_str()
      ->each([a](const std::string&) { a->range_given = true; });
  c->add_option("--heading", a->heading_deg,
                "vehicle heading seen from the sensor, degrees (0: right side on); kitti: the nose's yaw from the "
                "lidar's forward axis, counter-clockwise seen from above")
      ->capture_default_str();
  c->add_option("--azimuth", a->azimuth_deg, "kitti: where the vehicle stands, degrees left of straight ahead")->capture_default_str();
  c->add_option("--type", a->type, "kitti: the KITTI type to label it (Car, Van, Truck, Tram; default: by its name or size)");
  a->lidar.add_to(c);
  c->add_option("--height-above-ground", a->height_m, "vehicle's lowest point above the terrain, metres")->capture_default_str();
  c->add_option("--time", a->time, "local solar time HH:MM")->capture_default_str();
  c->add_option("--count", a->count, "frames to simulate; more than 1 varies vehicle, heading, range (80-150 m) and time (kitti: frames 000000..N-1, the vehicle 8-50 m ahead, 0-2 others around)")
      ->capture_default_str();
  return {c, [a] { return run_simulate(*a); }};
}

}  // namespace mv::app
