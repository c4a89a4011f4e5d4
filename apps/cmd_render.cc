// `modelview render`: any ModelView display of a scene, headless (EGL on Mesa), to PNG;
// or with --all every display plus the Figure 1 mosaic.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/cli_checks.h"
#include "apps/commands.h"
#include "geometry/file_io.h"
#include "apps/render_common.h"
#include "geometry/error.h"
#include "gl/png_export.h"
#include "gl/renderer.h"
#include "match/trace.h"
#include "view/scene_views.h"

namespace mv::app {
namespace {
namespace fs = std::filesystem;

struct RenderArgs {
  std::string scene_path, view, out, all_dir, size = "1280x720", palette = "pseudo", style = "filled";
  std::string thermal_palette = "ironbow";
  std::vector<double> thermal_range;
  std::optional<double> az_deg, el_deg, dist_m, fusion_depth_m, gamma;
  std::vector<double> poi, sensor_depth, viewer_depth;
  bool constant_depth = false;
  std::string trace;
  int step = -1;
};

ViewOptions view_options(const RenderArgs& a) {
  ViewOptions o;
  std::tie(o.width, o.height) = parse_size_argument(a.size, "--size");
  constexpr double kDeg = M_PI / 180.0;
  if (a.az_deg) o.azimuth = *a.az_deg * kDeg;
  if (a.el_deg) o.elevation = *a.el_deg * kDeg;
  if (a.dist_m) {
    if (!(*a.dist_m > 0)) throw InputError("<command line>", "--dist", "must be positive");
    o.distance = *a.dist_m;
  }
  if (!a.poi.empty()) o.point_of_interest = Eigen::Vector3d(a.poi[0], a.poi[1], a.poi[2]);
  if (a.gamma) {
    if (!(*a.gamma >= 0 && *a.gamma <= 1)) throw InputError("<command line>", "--gamma", "must be in [0, 1]");
    o.gamma = *a.gamma;
  }
  if (a.fusion_depth_m) {
    if (!(*a.fusion_depth_m > 0)) throw InputError("<command line>", "--fusion-depth", "must be positive");
    o.fusion_depth_m = *a.fusion_depth_m;
  }
  o.fusion_per_pixel_depth = !a.constant_depth;
  o.range.palette = load_palette_argument(a.palette);
  o.thermal_palette = load_palette_argument(a.thermal_palette);
  if (!a.thermal_range.empty()) {
    if (!(std::isfinite(a.thermal_range[0]) && std::isfinite(a.thermal_range[1]) && a.thermal_range[0] < a.thermal_range[1]))
      throw InputError("<command line>", "--thermal-range", "expected MIN,MAX counts with MIN < MAX, both finite");
    o.thermal_min_counts = a.thermal_range[0];
    o.thermal_max_counts = a.thermal_range[1];
  }
  o.range.style = a.style == "outline" ? QuadStyle::outline : QuadStyle::filled;
  for (const auto& [values, flag] : {std::pair{&a.sensor_depth, "--sensor-depth"}, std::pair{&a.viewer_depth, "--viewer-depth"}})
    if (!values->empty() && !(std::isfinite((*values)[0]) && std::isfinite((*values)[1]) && (*values)[0] >= 0 &&
                              (*values)[0] < (*values)[1]))
      throw InputError("<command line>", flag, "expected MIN,MAX metres with 0 <= MIN < MAX, both finite");
  if (!a.sensor_depth.empty()) {
    o.range.sensor_min_m = a.sensor_depth[0];
    o.range.sensor_max_m = a.sensor_depth[1];
    o.range_window_set = true;
  }
  if (!a.viewer_depth.empty()) {
    o.range.viewer_min_m = a.viewer_depth[0];
    o.range.viewer_max_m = a.viewer_depth[1];
  }
  return o;
}

int run_render(const RenderArgs& a) {
  if (a.view.empty() == a.all_dir.empty())
    throw InputError("<command line>", "--view/--all", "give exactly one of --view NAME (with --out) or --all DIR");
  if (!a.view.empty() && a.out.empty()) throw InputError("<command line>", "--out", "--view needs --out FILE.png");
  if (!a.view.empty()) require_output_extension(a.out, {".png"}, "--out");
  const ViewOptions options = view_options(a);
  Scene scene = load_scene(a.scene_path);
  // No output may replace an input: the scene, its data and models, the trace, the palette.
  std::vector<std::string> inputs = scene.input_files();
  if (!a.trace.empty()) inputs.push_back(a.trace);
  if (options.range.palette.name == a.palette) inputs.push_back(a.palette);  // a palette file, not a built-in
  if (options.thermal_palette.name == a.thermal_palette) inputs.push_back(a.thermal_palette);
  if (!a.view.empty()) require_output_distinct(a.out, inputs, "--out");
  else
    for (const std::string& name : all_output_files(a.all_dir)) require_output_distinct(name, inputs, "--all");
  std::vector<std::pair<int, int>> matched_uv;
  if (!a.trace.empty()) {
    // Step K of a search: its pose and offsets, and the range pixels it matched (§6.2's yellow/cyan).
    const std::vector<TraceStep> steps = load_trace(a.trace);
    if (steps.empty()) throw InputError(a.trace, "the trace has no steps");
    const int k = a.step < 0 ? static_cast<int>(steps.size()) - 1 : a.step;
    if (k >= static_cast<int>(steps.size()))
      throw InputError(a.trace, "--step", "no step " + std::to_string(k) + " (the trace has " + std::to_string(steps.size()) + ")");
    scene = scene_at_trace_step(scene, steps[k]);
    for (const MatchedRangePixel& p : steps[k].matched.range)
      if (p.kind == RangeMatchKind::fit) matched_uv.emplace_back(p.u, p.v);
  } else if (a.step >= 0) {
    throw InputError("<command line>", "--step", "needs --trace FILE");
  }
  SceneViews views(std::move(scene));
  if (const auto range = views.rig().find_kind(SensorKind::range); range && !matched_uv.empty()) {
    std::vector<int> pixels;
    const Pinhole& k = views.rig().sensor(*range).pinhole();
    for (const auto& [u, v] : matched_uv)  // a trace from a file may name pixels off the image
      if (u < k.width && v < k.height) pixels.push_back(v * k.width + u);
    views.set_matched_pixels(std::move(pixels));
  }
  HeadlessRenderer renderer(4);
  if (!a.view.empty()) {
    const Display d = views.build(a.view, options);
    const auto [w, h] = output_size(d, options);
    export_png(renderer, d, w, h, a.out);
    std::cout << "wrote " << a.out << " (" << a.view << ", " << w << "x" << h << ")\n";
    return 0;
  }
  render_all(views, options, renderer, a.all_dir, std::cout);
  return 0;
}

}  // namespace

Command add_render_command(CLI::App& modelview) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* c = modelview.add_subcommand("render", "Render ModelView displays of a scene to PNG, headless");
  c->add_option("scene", a->scene_path, "scene file (YAML, docs/scene-format.md)")->required();
  std::string names;
  for (const auto& n : SceneViews::names()) names += (names.empty() ? "" : ", ") + n;
  c->add_option("--view", a->view, "display to render: " + names);
  c->add_option("--out", a->out, "PNG file to write (with --view)");
  c->add_option("--all", a->all_dir, "folder: write every display the scene's data allows, and mosaic.png (Figure 1)");
  c->add_option("--size", a->size, "output size WxH in pixels for 3-D views (images keep their size)")->capture_default_str();
  c->add_option("--az", a->az_deg, "orbit camera azimuth, degrees about world +y");
  c->add_option("--el", a->el_deg, "orbit camera elevation, degrees above the horizon");
  c->add_option("--dist", a->dist_m, "orbit camera distance from the point of interest, metres");
  c->add_option("--poi", a->poi, "orbit camera point of interest x,y,z in the world (model) frame, metres")->expected(3)->delimiter(',');
  c->add_option("--gamma", a->gamma, "HSV fusion weight of the FLIR (eq 20-21), default 0.4");
  c->add_option("--fusion-depth", a->fusion_depth_m, "constant depth D for the eq 19 mapping, metres (default: the model's)");
  c->add_flag("--constant-depth", a->constant_depth, "map color to FLIR at the constant depth D even when range data exists");
  c->add_option("--palette", a->palette, "range palette: gray, pseudo, hot, terrain, or a palette file (docs/palette-format.md)")
      ->capture_default_str();
  c->add_option("--thermal-palette", a->thermal_palette,
                "flir-palette's palette: ironbow, white-hot, black-hot, any range palette, or a palette file")
      ->capture_default_str();
  c->add_option("--thermal-range", a->thermal_range, "flir-palette: the counts MIN,MAX the palette spans (default: 1st-99th percentile)")
      ->expected(2)
      ->delimiter(',');
  c->add_option("--style", a->style, "range rectangles: filled or outline")->check(CLI::IsMember({"filled", "outline"}))->capture_default_str();
  c->add_option("--sensor-depth", a->sensor_depth, "show range pixels with range MIN,MAX metres from the sensor")->expected(2)->delimiter(',');
  c->add_option("--trace", a->trace, "a search trace (modelview match --trace): draw the scene as it stood at --step");
  c->add_option("--step", a->step, "trace step K to draw (default: the last)");
  c->add_option("--viewer-depth", a->viewer_depth, "show range pixels MIN,MAX metres from the viewer")->expected(2)->delimiter(',');
  return {c, [a] { return run_render(*a); }};
}

}  // namespace mv::app
