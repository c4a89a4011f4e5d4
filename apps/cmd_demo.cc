// `modelview demo`: the main job on the built-in default scene, one step after
// another. Steps share a DemoRun; later work adds simulate and render steps to
// demo_steps() without touching the rest.
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "apps/render_common.h"
#include "geometry/error.h"
#include "gl/renderer.h"
#include "sim/frame_directory.h"
#include "sim/simulate.h"
#include "view/scene_views.h"

namespace mv::app {
namespace {
namespace fs = std::filesystem;

struct DemoRun {
  fs::path out_dir;
  Scene scene;
  SceneData data;
  std::string frame_scene;  // the simulated frame's scene file
};

struct DemoStep {
  const char* name;
  std::function<void(DemoRun&)> run;
};

std::vector<DemoStep> demo_steps() {
  return {
      {"describe the scene",
       [](DemoRun& r) { print_scene_info(std::cout, "built-in default (preset fort-carson)", r.scene, r.data); }},
      {"write the scene",
       [](DemoRun& r) {
         const std::string path = (r.out_dir / "scene.yaml").string();
         save_scene(r.scene, path);
         r.scene.path = path;
         std::cout << "wrote " << path << "\n";
       }},
      {"simulate the sensors (color, FLIR, LADAR) for the default scene",
       [](DemoRun& r) {
         // The simulator's defaults are the default scene's: the apc at 100 m, heading 30 degrees.
         const SimFrame frame = simulate_frame(SimOptions{}, "<demo>");
         const std::string dir = (r.out_dir / "frame").string();
         write_frame_directory(frame, dir);
         r.frame_scene = (fs::path(dir) / "scene.yaml").string();
         std::cout << "wrote " << r.frame_scene << " and its color, FLIR, LADAR and truth files\n";
       }},
      {"render every display and the Figure 1 mosaic",
       [](DemoRun& r) {
         const SceneViews views(load_scene(r.frame_scene));
         HeadlessRenderer renderer(4);
         render_all(views, ViewOptions{}, renderer, (r.out_dir / "views").string(), std::cout);
       }},
  };
}

}  // namespace

Command add_demo_command(CLI::App& modelview) {
  auto out_dir = std::make_shared<std::string>("out/demo");
  CLI::App* demo = modelview.add_subcommand("demo", "Run ModelView on the built-in Fort Carson scene and write the results");
  demo->add_option("--out", *out_dir, "folder for the results (created if missing)")->capture_default_str();
  return {demo, [out_dir] {
            DemoRun r;
            r.out_dir = *out_dir;
            std::error_code ec;
            fs::create_directories(r.out_dir, ec);
            if (ec || !fs::is_directory(r.out_dir))
              throw InputError(*out_dir, "cannot create the output folder" + (ec ? ": " + ec.message() : std::string()));
            r.scene = default_scene();
            r.data = load_scene_data(r.scene);
            for (const DemoStep& step : demo_steps()) {
              std::cout << "== " << step.name << "\n";
              step.run(r);
            }
            return 0;
          }};
}

}  // namespace mv::app
