// apps/commands.h
// The subcommands of `modelview`. Each add_<name>_command adds its subcommand, with
// its options and --help, to the top-level CLI::App and returns what to run when the
// user chose it; modelview_main.cc parses, runs the chosen one and reports errors.
// To add a subcommand: write apps/cmd_<name>.cc, declare add_<name>_command here,
// list it in modelview_main.cc and in apps/CMakeLists.txt.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <ostream>
#include <string>

#include "scene/scene.h"

namespace mv::app {

struct Command {
  CLI::App* app = nullptr;  // the subcommand; owned by the top-level CLI::App
  // Runs the subcommand after a successful parse and returns the exit status. Bad
  // input throws mv::InputError, which main reports as `error: <file>: <what>`, exit 2.
  std::function<int()> run;
};

Command add_info_command(CLI::App& modelview);  // apps/cmd_info.cc
Command add_demo_command(CLI::App& modelview);  // apps/cmd_demo.cc
Command add_render_command(CLI::App& modelview);  // apps/cmd_render.cc
Command add_view_command(CLI::App& modelview);  // apps/cmd_view.cc
Command add_simulate_command(CLI::App& modelview);  // apps/cmd_simulate.cc
Command add_match_command(CLI::App& modelview);  // apps/cmd_match.cc
Command add_import_command(CLI::App& modelview);  // apps/cmd_import.cc
Command add_recognize_command(CLI::App& modelview);  // apps/cmd_recognize.cc
Command add_batch_command(CLI::App& modelview);  // apps/cmd_batch.cc

// What `modelview info` prints: every sensor (intrinsics in pixels, fields of view in
// radians and degrees as in the paper's Table 1, data file), the rig (platform_from_world,
// each sensor's mounting and sensor_from_world: metres and degrees), the models (size in
// metres, face and edge counts) and the ground truth. `label` names the scene's origin.
void print_scene_info(std::ostream& out, const std::string& label, const Scene& scene, const SceneData& data);

}  // namespace mv::app
