// view/display_catalog.h
// What every ModelView display is, in one list (SceneViews::catalog(), built in
// view/scene_views.cc beside each display's builder): its name, title, the sensor data
// it needs, what it depends on and how the viewer offers it. A new display is one
// entry there; `modelview render`, the viewer and the tests read the list.
#pragma once

#include <string>

namespace mv {

// What a display depends on; the viewer re-renders a panel only when one changed.
enum DisplayInput : unsigned {
  kSceneInput = 1u << 0,    // the scene itself (opened)
  kRigInput = 1u << 1,      // pose, XY offsets, intrinsics (features re-predicted)
  kRangeInput = 1u << 2,    // de-clutter windows, palette, style
  kFusionInput = 1u << 3,   // gamma, depth D, HSV mode
  kCameraInput = 1u << 4,   // the orbit camera (azimuth, elevation, distance, POI): a 3-D view
  kMatchedInput = 1u << 5,  // matched features of the shown trace step
};
inline constexpr int kDisplayInputCount = 6;

struct DisplayInfo {
  std::string name;   // as `modelview render --display` and the viewer name it
  std::string title;  // for people: tiles, panels
  // The sensors whose data it needs, '+'-joined: color, thermal, range (a pinhole
  // range image), lidar (a lidar's points: a spinning lidar or unordered points); empty:
  // the model alone.
  std::string needs;
  unsigned inputs = kSceneInput;
  bool in_viewer = true;          // offered as a viewer panel
  bool viewer_visible = false;    // shown when the viewer opens (Figure 7)
  bool three_d() const { return (inputs & kCameraInput) != 0; }
};

}  // namespace mv
