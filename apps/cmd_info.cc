// `modelview info`: what a scene holds, in the paper's terms (Table 1, §5.2).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numbers>
#include <set>
#include <algorithm>

#include <chrono>
#include <filesystem>

#include "apps/commands.h"
#include "apps/tessellation_flags.h"
#include "cad/brlcad_model.h"
#include "geometry/error.h"
#include "geometry/fort_carson.h"
#include "geometry/pinhole.h"
#include "sensor/point_cloud_io.h"
#include "model/reduce.h"

namespace mv::app {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string fmt(const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, a);
  return buf;
}

// Degrees to 0.1, without a "-0.0" for values that round to zero.
std::string angle(double deg) { return fmt("%.1f", std::abs(deg) < 0.05 ? 0.0 : deg); }

std::string vec3(const Eigen::Vector3d& v) {
  return "[" + fmt("%.3f", v.x()) + ", " + fmt("%.3f", v.y()) + ", " + fmt("%.3f", v.z()) + "]";
}

// Translation in metres and R = Ry(heading) Rx(pitch) Rz(roll) in degrees (geometry/rigid3.h).
std::string pose(const Rigid3& p) {
  const Eigen::Vector3d hpr = heading_pitch_roll_from_rotation(p.rotation) / kDeg;
  return "translation " + vec3(p.translation) + " m, heading " + angle(hpr.x()) + ", pitch " + angle(hpr.y()) +
         ", roll " + angle(hpr.z()) + " deg";
}

std::string fov(double rad) { return fmt("%.3f", rad) + " rad (" + fmt("%.1f", rad / kDeg) + " deg)"; }

void print_lidar(std::ostream& out, const RigSensor& s, const SpinningLidar& l, const SensorEntry& e,
                 const SceneData& data) {
  out << "  " << s.name << " (" << to_string(s.kind) << ", spinning lidar): " << l.rows() << " beams x " << l.cols()
      << " azimuth steps\n";
  out << "    beams from " << fmt("%.2f", l.beam_elevation_rad.front() / kDeg) << " to "
      << fmt("%.2f", l.beam_elevation_rad.back() / kDeg) << " deg; azimuth step " << fmt("%.4f", l.azimuth_step_rad / kDeg)
      << " deg from " << fmt("%.1f", l.azimuth_start_rad / kDeg) << " deg, " << (l.clockwise ? "clockwise" : "counter-clockwise")
      << "; range to " << fmt("%g", l.max_range_m) << " m\n";
  out << "    data: ";
  if (e.data_file.empty()) {
    out << "none\n";
    return;
  }
  out << e.data_file;
  if (const auto c = data.clouds.find(s.name); c != data.clouds.end()) {
    SphericalProjectionReport r;
    (void)to_spherical_image(c->second, l, !c->second.ring.empty(), &r);
    out << " (loaded, " << c->second.size() << " points; on the beam grid " << r.placed << " cells filled, "
        << r.occluded << " points behind a nearer one, " << r.outside << " outside)";
  }
  out << "\n";
}

// A point cloud file: its points, fields, bounds and ranges (docs/recordings.md).
void print_cloud_info(std::ostream& out, const std::string& path) {
  const auto t0 = std::chrono::steady_clock::now();
  const PointCloud c = read_point_cloud(path);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out << "point cloud: " << path << "\n";
  out << "  read in " << fmt("%.1f", ms) << " ms: " << c.size() << " points";
  if (c.dropped_non_finite) out << " (" << c.dropped_non_finite << " not finite, left out)";
  out << "\n  fields: x y z" << (c.intensity.empty() ? "" : " intensity") << (c.ring.empty() ? "" : " ring")
      << (c.time_s.empty() ? "" : " time") << "\n";
  if (c.points.empty()) return;
  Eigen::AlignedBox3f box;
  std::vector<float> range;
  for (const Eigen::Vector3f& p : c.points) box.extend(p), range.push_back(p.norm());
  std::sort(range.begin(), range.end());
  const auto at = [&](double q) { return range[static_cast<std::size_t>(q * static_cast<double>(range.size() - 1))]; };
  out << "  bounds (m, the cloud's frame): x " << fmt("%.2f", box.min().x()) << " .. " << fmt("%.2f", box.max().x())
      << ", y " << fmt("%.2f", box.min().y()) << " .. " << fmt("%.2f", box.max().y()) << ", z "
      << fmt("%.2f", box.min().z()) << " .. " << fmt("%.2f", box.max().z()) << "\n";
  out << "  range from the origin (m): median " << fmt("%.2f", at(0.5)) << ", 2% " << fmt("%.2f", at(0.02)) << ", 98% "
      << fmt("%.2f", at(0.98)) << ", max " << fmt("%.2f", range.back()) << "\n";
  if (!c.ring.empty()) {
    const std::set<int> rings(c.ring.begin(), c.ring.end());
    out << "  rings: " << rings.size() << " (" << *rings.begin() << " .. " << *rings.rbegin() << ")\n";
  }
}

void print_sensors(std::ostream& out, const Scene& scene, const SceneData& data) {
  out << "sensors: " << scene.sensors.size() << "\n";
  for (const SensorEntry& e : scene.sensors) {
    const RigSensor& s = e.sensor;
    if (const SpinningLidar* l = std::get_if<SpinningLidar>(&s.model)) {
      print_lidar(out, s, *l, e, data);
      continue;
    }
    if (const UnorderedPoints* u = std::get_if<UnorderedPoints>(&s.model)) {
      out << "  " << s.name << " (" << to_string(s.kind) << ", unordered points): resolution "
          << fmt("%.3f", u->resolution_rad / kDeg) << " deg, range to " << fmt("%g", u->max_range_m) << " m\n    data: "
          << (e.data_file.empty() ? "none" : e.data_file);
      if (const auto c = data.clouds.find(s.name); c != data.clouds.end()) out << " (loaded, " << c->second.size() << " points)";
      out << "\n";
      continue;
    }
    const Pinhole& k = s.pinhole();
    out << "  " << s.name << " (" << to_string(s.kind) << "): " << k.width << " x " << k.height << " pixels\n";
    out << "    su " << fmt("%g", k.su) << "  sv " << fmt("%g", k.sv) << "  tu " << fmt("%g", k.tu) << "  tv "
        << fmt("%g", k.tv) << " (pixels)\n";
    out << "    field of view: horizontal " << fov(horizontal_fov(k)) << ", vertical " << fov(vertical_fov(k)) << "\n";
    if (!k.distortion.is_zero()) {
      const Distortion& d = k.distortion;
      out << "    distortion: k1 " << fmt("%g", d.k1) << "  k2 " << fmt("%g", d.k2) << "  p1 " << fmt("%g", d.p1)
          << "  p2 " << fmt("%g", d.p2) << "  k3 " << fmt("%g", d.k3) << "\n";
    }
    if (s.kind == SensorKind::range) {
      const RangeUnits& u = e.range_units;
      out << "    range units: "
          << (u.encoding == RangeUnits::Encoding::raw_counts
                  ? "raw counts, " + std::to_string(u.max_raw) + " = " + fmt("%.3f", u.max_range_m) + " m (" +
                        fmt("%.1f", u.max_range_m / fort_carson::kMetresPerFoot) + " ft)"
                  : std::string("millimetres"))
          << "\n";
    }
    out << "    data: ";
    if (e.data_file.empty()) {
      out << "none\n";
    } else {
      out << e.data_file;
      if (const auto r = data.ranges.find(s.name); r != data.ranges.end())
        out << " (loaded, " << r->second.return_count() << " of " << r->second.range_m.size() << " pixels with a return)";
      else if (data.images.count(s.name))
        out << " (loaded)";
      out << "\n";
    }
  }
}

void print_rig(std::ostream& out, const Scene& scene) {
  const Rig rig = scene.rig();
  out << "rig: " << to_string(rig.mode()) << "\n";
  out << "  platform_from_world: " << pose(rig.platform_from_world()) << "\n";
  out << "  range to the world origin: " << fmt("%.3f", rig.platform_from_world().translation.norm()) << " m\n";
  for (std::size_t i = 0; i < rig.sensors().size(); ++i) {
    const RigSensor& s = rig.sensor(i);
    if (rig.mode() == RigMode::constrained) {
      const Eigen::Vector2d xy = rig.xy_offset(i);
      out << "  " << s.name << ": offset (" << fmt("%.3f", xy.x()) << ", " << fmt("%.3f", xy.y())
          << ") m in the common XY plane\n";
    } else {
      out << "  " << s.name << ": sensor_from_platform " << pose(s.sensor_from_platform) << "\n";
    }
    out << "    " << s.name << "_from_world: " << pose(rig.sensor_from_world(i)) << "\n";
  }
}

void print_models(std::ostream& out, const Scene& scene, const SceneData& data) {
  out << "models: " << scene.models.size() << "\n";
  for (std::size_t i = 0; i < scene.models.size(); ++i) {
    const ModelEntry& m = scene.models[i];
    out << "  " << m.name << ": " << m.source << "\n";
    if (i < data.models.size()) {
      const Model& model = data.models[i];
      const Eigen::Vector3d size = model.size();
      out << "    size: length " << fmt("%.2f", size.x()) << " x height " << fmt("%.2f", size.y()) << " x width "
          << fmt("%.2f", size.z()) << " m; " << model.faces.size() << " faces, " << model.edges.size() << " edges, "
          << model.surfaces.size() << " surfaces\n";
    }
    out << "    world_from_model: " << pose(m.world_from_model) << "\n";
  }
}

void print_truth(std::ostream& out, const Scene& scene) {
  if (!scene.truth) {
    out << "truth: none\n";
    return;
  }
  const GroundTruth& t = *scene.truth;
  out << "truth:\n  platform_from_world: " << pose(t.platform_from_world) << "\n";
  for (const auto& [name, p] : t.sensor_from_platform) out << "  " << name << " sensor_from_platform: " << pose(p) << "\n";
  for (std::size_t i = 0; i < t.world_from_model.size(); ++i)
    out << "  " << (i < scene.models.size() ? scene.models[i].name : "model " + std::to_string(i))
        << " world_from_model: " << pose(t.world_from_model[i]) << "\n";
}

// A match result's record (scene/scene.h MatchRecord).
void print_match_record(std::ostream& out, const Scene& scene) {
  if (!scene.match) return;
  const MatchRecord& m = *scene.match;
  out << "match result: " << m.model << " " << m.verdict << (m.reason.empty() ? "" : " (" + m.reason + ")") << "\n";
  if (m.errors.empty()) return;
  out << "  against the truth:";
  for (const auto& [name, v] : m.errors) out << " " << name << " " << fmt("%.3f", v);
  out << "\n";
}

bool is_scene_file(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".yaml" || ext == ".yml";
}

// A model file: what the database holds (BRL-CAD), the imported model, and its
// reduced feature models at the Fort Carson colour camera's footprint for a few ranges.
int print_model_info(std::ostream& out, const std::string& path, const std::string& object, bool use_cache,
                     const TessellationFlags& tolerance) {
  ImportOptions options = import_defaults_for(path);
  options.object = object;
  tolerance.apply(options, path);
  if (!use_cache) options.brlcad_cache_dir.clear();
  out << "model file: " << path << "\n";
  if (is_brlcad_database(path)) {
    const BrlcadSummary s = summarize_brlcad(path);
    out << "BRL-CAD database (v" << s.format_version << "): \"" << s.title << "\"\n";
    out << "  " << s.solids << " solids, " << s.combinations << " combinations of which " << s.regions << " regions\n";
    out << "  top-level objects: " << s.tops.size() << "\n";
    for (const BrlcadSummary::Top& t : s.tops) out << "    " << t.name << ": " << t.regions << " regions\n";
  } else if (!object.empty()) {
    throw InputError("<command line>", "--object", "names an object of a BRL-CAD database (.asc)");
  }
  const auto start = std::chrono::steady_clock::now();
  BrlcadImportReport report;
  const Model model = is_brlcad_database(path) ? import_brlcad(path, options, {}, &report) : import_model(path, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Eigen::Vector3d size = model.size();
  out << "imported" << (object.empty() ? "" : " object " + object) << " in " << fmt("%.2f", seconds) << " s: "
      << model.surfaces.size() << " parts, " << model.triangle_count() << " triangles, " << model.faces.size()
      << " faces, " << model.edges.size() << " edges\n";
  out << "  size: length " << fmt("%.2f", size.x()) << " x height " << fmt("%.2f", size.y()) << " x width "
      << fmt("%.2f", size.z()) << " m (model frame: +x forward, +y up)\n";
  if (is_brlcad_database(path)) {
    const brlcad::CsgReport& c = report.csg;
    out << "  CSG: " << c.regions << " regions (" << c.empty_regions << " empty";
    if (c.duplicate_regions > 0) out << "; " << c.duplicate_regions << " more shared by the objects, imported once";
    out << "), " << c.solids_tessellated
        << " solid instances tessellated to " << c.triangles_tessellated << " triangles; " << c.booleans
        << " booleans by corefinement, " << c.booleans_skipped << " decided by bounds, " << c.booleans_failed
        << " failed\n";
    out << "  tessellation: object-relative " << fmt("%g", options.brlcad_tolerance_object_relative)
        << ", relative " << fmt("%g", options.brlcad_tolerance_relative) << ", absolute "
        << fmt("%g", options.brlcad_tolerance_absolute_mm) << " mm, normal " << fmt("%g", options.brlcad_tolerance_normal_deg)
        << " deg (0: unset)\n";
    out << "  watertight: " << (c.open_regions == 0 ? "yes" : "no") << " (" << c.open_regions
        << " regions not closed)\n";
    out << "  cache: "
        << (options.brlcad_cache_dir.empty() ? std::string("off")
            : report.objects_from_cache == report.objects.size()
                ? "read from " + options.brlcad_cache_dir
                : (report.cache_problem.empty() ? "written to " + options.brlcad_cache_dir
                                                : "not written (" + report.cache_problem + ")"))
        << "\n";
    if (!c.abandoned.empty()) {
      out << "  evaluated without their booleans (operands kept): " << c.abandoned.size() << " regions\n";
      for (std::size_t i = 0; i < c.abandoned.size() && i < 10; ++i) out << "    " << c.abandoned[i] << "\n";
    }
  }
  out << "reduced to the colour camera (su " << fmt("%g", fort_carson::color().su) << "):\n";
  for (const double range_m : {60.0, 100.0, 150.0, 200.0}) {
    ReductionOptions r;
    r.footprint_m = range_m / fort_carson::color().su;
    ReductionReport rr;
    const Model reduced = reduce_model(model, r, &rr);
    out << "  at " << fmt("%.0f", range_m) << " m (footprint " << fmt("%.3f", r.footprint_m) << " m): "
        << reduced.triangle_count() << " triangles, " << reduced.faces.size() << " faces, " << reduced.edges.size()
        << " edges, " << rr.parts_dropped << " small parts dropped" << (rr.reduced ? "" : " (kept as it is)") << "\n";
  }
  return 0;
}

}  // namespace

void print_scene_info(std::ostream& out, const std::string& label, const Scene& scene, const SceneData& data) {
  out << "scene: " << label << "\n";
  print_sensors(out, scene, data);
  print_rig(out, scene);
  print_models(out, scene, data);
  print_truth(out, scene);
  print_match_record(out, scene);
}

Command add_info_command(CLI::App& modelview) {
  struct Options {
    std::string scene, preset, object;
    bool no_cache = false;
    TessellationFlags tolerance;
  };
  auto options = std::make_shared<Options>();
  CLI::App* info = modelview.add_subcommand(
      "info",
      "Print a scene's sensors (intrinsics, fields of view), rig, models and ground truth; or a model file's parts, "
      "size and reduced levels (a BRL-CAD database's top-level objects and regions too)");
  CLI::App* source = info->add_option_group("scene", "where the scene comes from: give one");
  source->add_option("scene", options->scene,
                     "scene file (YAML, docs/scene-format.md), a model file (mesh, BRL-CAD .asc), or a point cloud "
                     "(.pcd, KITTI .bin, nuScenes .pcd.bin)");
  source->add_option("--preset", options->preset, "a built-in scene: fort-carson");
  source->require_option(1);
  info->add_option("--object", options->object, "with a BRL-CAD database: the object to import (default: every top)");
  info->add_flag("--no-cache", options->no_cache,
                 "with a BRL-CAD database: evaluate its booleans again, neither reading nor writing the cache of "
                 "evaluated regions (docs/brlcad.md)");
  options->tolerance.add_to(info);
  return {info, [options] {
            if (!options->scene.empty() && cloud_format_of(options->scene)) {
              print_cloud_info(std::cout, options->scene);
              return 0;
            }
            if (!options->scene.empty() && !is_scene_file(options->scene))
              return print_model_info(std::cout, options->scene, options->object, !options->no_cache,
                                      options->tolerance);
            if (!options->object.empty())
              throw InputError("<command line>", "--object", "is for a BRL-CAD model file, not a scene");
            if (options->tolerance.given())
              throw InputError("<command line>", "--tolerance-rel/--tolerance-abs/--tolerance-normal",
                               "is for a BRL-CAD model file, not a scene");
            if (options->no_cache)
              throw InputError("<command line>", "--no-cache", "is for a BRL-CAD model file, not a scene");
            const Scene scene = options->preset.empty() ? load_scene(options->scene) : preset_scene(options->preset);
            const SceneData data = load_scene_data(scene);
            print_scene_info(std::cout, options->preset.empty() ? options->scene : "preset " + options->preset, scene,
                             data);
            return 0;
          }};
}

}  // namespace mv::app
