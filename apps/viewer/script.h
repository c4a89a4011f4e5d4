// apps/viewer/script.h
// The viewer's scripted mode: the same actions a person takes in the window, as text,
// so tests, demos and CI drive the real viewer (`modelview view --script FILE` or
// `--commands "az 30; run; wait; screenshot out.png; quit"`).
//
// Commands are separated by ';' or newlines; '#' starts a comment. Angles in degrees,
// lengths in metres, pixels in pixels. The verbs (docs/viewer.md lists them all):
//   camera     az DEG | el DEG | dist M | poi X Y Z | orbit DAZ DEL | reset-camera
//   pose, rig  heading DEG | pitch DEG | roll DEG | depth M | offset SENSOR X Y |
//              intrinsics SENSOR SU SV TU TV | reset-rig
//   de-clutter palette NAME|FILE | style filled|outline | sensor-window MIN MAX |
//              viewer-window MIN MAX | gamma G | fusion-depth D|auto |
//              depth-mode per-pixel|constant | hsv value|saturation
//   search     init pose|truth|perturb|headings | seed N | run | run-paused | pause |
//              resume | step | cancel | wait | scrub K|last | follow on|off |
//              matched-edges on|off
//   recognize  models LIBRARY | recognize | hypothesis CANDIDATE RANK (RANK 1 = best,
//              0 = none; `cancel` and `wait` also apply)
//   files      open FILE | save FILE [overwrite]
//   window     show PANEL | hide PANEL | pick PANEL FX FY | screenshot FILE |
//              screenshot-panel PANEL FILE | frames N | quit
// `pick` clicks a panel at fractions (FX, FY) of its image, (0, 0) top-left.
// `wait` blocks the script (not the window) until the search or recognition has finished.
#pragma once

#include <string>
#include <vector>

namespace mv::viewer {

struct ScriptCommand {
  std::string verb;
  std::vector<std::string> args;
  int index = 0;  // 1-based position in the script, for messages
};

// Splits and checks a script: every verb known, argument counts right, numbers
// numbers. Throws InputError(source, "command N (verb)", problem).
std::vector<ScriptCommand> parse_script(const std::string& text, const std::string& source = "<script>");

// A number argument (already checked by parse_script).
double number_arg(const ScriptCommand& c, std::size_t i);

}  // namespace mv::viewer
