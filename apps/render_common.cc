#include "apps/render_common.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "geometry/error.h"
#include "gl/png_export.h"

namespace mv::app {
namespace fs = std::filesystem;

std::pair<int, int> parse_size_argument(const std::string& text, const std::string& flag, int min_width,
                                        int min_height) {
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(text);
  const bool whole = (in >> w >> x >> h) && (in >> std::ws).eof();  // nothing after H ("12x12x12")
  if (!whole || (x != 'x' && x != 'X') || w < min_width || h < min_height || w > 8192 || h > 8192)
    throw InputError("<command line>", flag,
                     "expected WxH with " + std::to_string(min_width) + "x" + std::to_string(min_height) +
                         " to 8192x8192 pixels, got '" + text + "'");
  return {w, h};
}

Palette load_palette_argument(const std::string& name_or_path) {
  const auto names = builtin_palette_names();
  if (std::find(names.begin(), names.end(), name_or_path) != names.end()) return builtin_palette(name_or_path);
  return load_palette(name_or_path);
}

std::pair<int, int> output_size(const Display& d, const ViewOptions& o) {
  const bool image_only = d.scene.empty() && d.overlay.background_image >= 0;
  if (!image_only) return {o.width, o.height};
  // Small images (the 120 x 24 LADAR) are shown at least 480 pixels wide.
  const int scale = std::max(1, static_cast<int>(std::ceil(480.0 / d.width)));
  return {d.width * scale, d.height * scale};
}

std::vector<std::string> all_output_files(const std::string& dir) {
  std::vector<std::string> files;
  for (const std::string& name : SceneViews::names()) files.push_back((fs::path(dir) / (name + ".png")).string());
  files.push_back((fs::path(dir) / "mosaic.png").string());
  return files;
}

void render_all(const SceneViews& views, const ViewOptions& options, HeadlessRenderer& renderer, const std::string& dir,
                std::ostream& log) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw InputError(dir, "cannot create the output folder");
  std::vector<std::pair<std::string, cv::Mat>> tiles;
  for (const std::string& name : SceneViews::names()) {
    if (const std::string why = views.unavailable_reason(name); !why.empty()) {
      log << "skipped " << name << ": " << why << "\n";
      continue;
    }
    const Display d = views.build(name, options);
    const auto [w, h] = output_size(d, options);
    const std::string path = (fs::path(dir) / (name + ".png")).string();
    tiles.emplace_back(name, export_png(renderer, d, w, h, path));
    log << "wrote " << path << "\n";
  }
  // Figure 1 shows the overlays enlarged around the model, crisply: render them zoomed
  // at several times the image's resolution.
  for (const char* name : {"color-overlay", "flir-overlay"}) {
    if (!views.unavailable_reason(name).empty()) continue;
    ViewOptions zoom = options;
    zoom.zoom_to_model = true;
    const Display d = views.build(name, zoom);
    const int scale = std::max(1, 480 / std::max(1, d.width));
    for (auto& tile : tiles)
      if (tile.first == name) tile.second = renderer.render(d, d.width * scale, d.height * scale);
  }
  // Figure 1's second textured view: the same range data from above and to the side.
  if (views.unavailable_reason("range-color").empty()) {
    ViewOptions other = options;
    const OrbitCamera base = views.camera(options);
    other.azimuth = base.azimuth + 0.9;
    other.elevation = 0.6;
    const Display d = views.build("range-color", other);
    tiles.emplace_back("range-color-2", renderer.render(d, options.width, options.height));
  }
  const std::string mosaic = (fs::path(dir) / "mosaic.png").string();
  save_png(compose_figure1_mosaic(tiles), mosaic);
  log << "wrote " << mosaic << "\n";
}

}  // namespace mv::app
