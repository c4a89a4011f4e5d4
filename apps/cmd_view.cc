// `modelview view [SCENE]`: the interactive viewer (apps/viewer, docs/viewer.md). Without
// SCENE it opens the built-in default (Fort Carson rig, APC at 100 m) as a simulated
// frame, with the search ready to run from a perturbed start. When no window can be
// opened (no display) it writes the headless Figure 1 mosaic instead.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/cli_checks.h"
#include "apps/commands.h"
#include "apps/render_common.h"
#include "apps/viewer/script.h"
#include "apps/viewer/viewer_app.h"
#include "apps/viewer/viewer_model.h"
#include "geometry/error.h"
#include "geometry/file_io.h"
#include "gl/renderer.h"
#include "sim/frame_directory.h"
#include "sim/simulate.h"

namespace mv::app {
namespace {
namespace fs = std::filesystem;

struct ViewArgs {
  std::string scene_path, script_file, commands, layout, size = "1600x1000", frame_dir = "out/view/frame",
              out_dir = "out/view", init, models;
  int frames = 0, msaa = 4;
  std::uint64_t seed = 1;
  bool no_layout = false, demo = false, hidden = false, headless = false;
};

std::string default_layout_path() {
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x) return (fs::path(x) / "modelview" / "viewer.ini").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".config" / "modelview" / "viewer.ini").string();
  return "";
}

// The built-in default scene as a simulated frame on disk (so it has data to match).
std::string write_default_frame(const std::string& dir) {
  std::cout << "simulating the built-in default frame (Fort Carson rig, APC at 100 m) into " << dir << "\n";
  const SimFrame frame = simulate_frame(SimOptions{}, "<default scene>");
  write_frame_directory(frame, dir);
  return (fs::path(dir) / "scene.yaml").string();
}

int run_view(const ViewArgs& a) {
  viewer::ViewerAppOptions opt;
  std::tie(opt.width, opt.height) = parse_size_argument(a.size, "--size", 320, 240);
  std::string script = a.commands;
  if (!a.script_file.empty()) script = read_file(a.script_file, std::uintmax_t{4} << 20) + ";" + script;  // scripts are typed by people
  if (a.demo)
    script += "; frames 3; run; wait; frames 2; screenshot " + (fs::path(a.out_dir) / "viewer.png").string() + "; quit";
  opt.script = viewer::parse_script(script, a.script_file.empty() ? "--commands" : a.script_file);
  opt.max_frames = a.frames;
  opt.visible = !a.hidden;
  opt.msaa = a.msaa;
  opt.layout_file = a.no_layout ? "" : (a.layout.empty() ? default_layout_path() : a.layout);
  opt.screenshot_dir = a.out_dir;

  viewer::ViewerModel model;
  const bool builtin = a.scene_path.empty();
  const std::string path = builtin ? write_default_frame(a.frame_dir) : a.scene_path;
  if (!model.open(path)) {
    // Nothing good to keep yet: show the built-in model (no data) with the error.
    const std::string why = model.error();
    std::cerr << "error: " << why << "\n";
    if (a.headless) return 2;
    model.open(default_scene(), "built-in default (no data)");
    model.set_error(why);
  }
  if (builtin) model.match_options.init = MatchInit::perturb;  // the frame is at the truth: start off it
  if (!a.init.empty()) {
    const auto i = match_init_from_string(a.init);
    if (!i) throw InputError("<command line>", "--init", "expected pose, truth, perturb or headings");
    model.match_options.init = *i;
  }
  model.match_options.seed = a.seed;
  model.recognition_library = a.models;

  std::unique_ptr<viewer::ViewerApp> app;
  std::string no_window;
  if (!a.headless) try {
      app = std::make_unique<viewer::ViewerApp>(model, opt);
    } catch (const InputError& e) {
      no_window = e.what();
    }
  if (!app) {
    std::cout << "no window (" << (a.headless ? "--headless" : no_window) << "): writing the headless mosaic instead\n";
    HeadlessRenderer renderer(4);
    render_all(model.views(), model.options(), renderer, a.out_dir, std::cout);
    return model.error().empty() ? 0 : 2;
  }
  const int status = app->run();
  for (const std::string& line : app->script_log()) std::cout << line << "\n";
  if (!model.status().empty()) std::cout << model.status() << "\n";
  return status;
}

}  // namespace

Command add_view_command(CLI::App& modelview) {
  auto a = std::make_shared<ViewArgs>();
  CLI::App* c = modelview.add_subcommand("view", "Open the interactive viewer (GLFW + Dear ImGui) on a scene");
  c->add_option("scene", a->scene_path, "scene file (YAML); default: the built-in Fort Carson frame, simulated");
  c->add_option("--script", a->script_file, "run viewer commands from FILE (docs/viewer.md)");
  c->add_option("--commands", a->commands, "viewer commands, e.g. \"az 30; run; wait; screenshot out.png; quit\"");
  c->add_flag("--demo", a->demo, "run the search, save OUT/viewer.png and quit");
  c->add_option("--frames", a->frames, "quit after N frames (0 = until closed)");
  c->add_option("--size", a->size, "window size WxH")->capture_default_str();
  c->add_option("--layout", a->layout, "layout file (default ~/.config/modelview/viewer.ini)");
  c->add_flag("--no-layout", a->no_layout, "neither read nor write a layout file");
  c->add_option("--init", a->init, "search start: pose, truth, perturb or headings (default pose; perturb for the built-in)");
  c->add_option("--models", a->models, "model library for Recognize: a folder, a .yaml library or a list (a.obj,builtin:apc)");
  c->add_option("--seed", a->seed, "seed of the perturbed start")->capture_default_str()->check(whole_number_check());
  c->add_option("--msaa", a->msaa, "multisampling of panels at rest")->capture_default_str()->check(CLI::Range(1, 16));
  c->add_option("--frame-dir", a->frame_dir, "where the built-in default frame is written")->capture_default_str();
  c->add_option("--out", a->out_dir, "screenshots, and the headless mosaic when there is no display")->capture_default_str();
  c->add_flag("--hidden", a->hidden, "an invisible window (scripts)");
  c->add_flag("--headless", a->headless, "do not open a window: write the headless mosaic");
  return {c, [a] { return run_view(*a); }};
}

}  // namespace mv::app
