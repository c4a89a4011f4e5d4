// apps/render_common.h
// Rendering steps shared by `modelview render` and `modelview demo`.
#pragma once

#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "gl/renderer.h"
#include "view/scene_views.h"

namespace mv::app {

// "WxH" from the command line (`flag` names the option for the message): each side
// within [min, 8192] pixels. Throws InputError("<command line>", flag, ...).
std::pair<int, int> parse_size_argument(const std::string& text, const std::string& flag, int min_width = 1,
                                        int min_height = 1);

// A built-in palette name or a palette file path.
Palette load_palette_argument(const std::string& name_or_path);

// Output size for a display: image displays keep their image's size (upscaled so
// the small LADAR image is visible), 3-D displays use the options' size.
std::pair<int, int> output_size(const Display& display, const ViewOptions& options);

// Every file render_all may write into `dir` (whatever the scene's data allows).
std::vector<std::string> all_output_files(const std::string& dir);

// Writes every display the scene's data allows into `dir` (created if missing) as
// <name>.png, plus mosaic.png laid out like the paper's Figure 1; says which displays
// were skipped and why.
void render_all(const SceneViews& views, const ViewOptions& options, HeadlessRenderer& renderer, const std::string& dir,
                std::ostream& log);

}  // namespace mv::app
