// apps/viewer/viewer_app.h
// The interactive viewer window (GLFW + Dear ImGui): every ModelView display in its
// own panel, linked through one ViewerModel, and the control panel that drives pose,
// rig, calibration, de-clutter and recognition (paper Fig. 7, §5.2-5.3, §6.2, §8).
//
// Drawing: each panel renders its Display (view/) with the same gl/ Renderer as
// `modelview render`, into its own offscreen texture, and only when one of the
// display's inputs changed (view/display_catalog.h DisplayInput), its size changed or the view came
// to rest; otherwise the frame just shows the textures (ImGui images). While a 3-D
// view moves, displays with more than lod_max_quads range rectangles draw a decimated
// copy (lod.h) without multisampling; at rest they draw in full with MSAA.
//
// ImGui's context is library-global state: this class creates it, owns it and destroys
// it, and nothing else touches ImGui. Keep one ViewerApp alive at a time (GLFW too).
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "apps/viewer/script.h"
#include "apps/viewer/viewer_model.h"

namespace mv::viewer {

struct ViewerAppOptions {
  int width = 1600, height = 1000;   // window size, screen coordinates
  std::string title = "ModelView";
  bool visible = true;
  std::vector<ScriptCommand> script;  // run one command per frame (wait/frames hold it)
  int max_frames = 0;                 // quit after this many frames; 0 = until closed or `quit`
  // ImGui layout and panel visibility are kept here between runs; "" = not kept.
  std::string layout_file;
  int msaa = 4;                       // samples per pixel for panels at rest (1 = none)
  std::size_t lod_max_quads = 60000;  // above this, a moving 3-D view draws a decimated copy
  bool vsync = true;                  // swap interval 1; off for benchmarks
  bool all_panels = false;            // open every available display (benchmarks)
  std::string screenshot_dir = ".";   // where F12 writes viewer-NNN.png
};

// Where a panel is and what it last drew (for tests, benchmarks and the status bar).
struct PanelInfo {
  std::string name;
  bool visible = false;
  int x = 0, y = 0, width = 0, height = 0;  // image rectangle in the window's framebuffer, pixels, origin top-left
  std::uint64_t renders = 0;                // offscreen renders so far
  std::string error;                        // why the display could not be built ("" when drawn)
};

class ViewerApp {
 public:
  // Opens the window and ImGui. Throws InputError("<gl>", "", "no window: ...") when no
  // window can be made (no display): callers fall back to headless output.
  ViewerApp(ViewerModel& model, ViewerAppOptions options);
  ~ViewerApp();
  ViewerApp(const ViewerApp&) = delete;
  ViewerApp& operator=(const ViewerApp&) = delete;

  // The event loop; returns when the window is closed, the script says quit or
  // max_frames is reached. Returns 0, or 1 when a script command failed.
  int run();
  // One frame: events, model update, one script step, UI, panel renders, swap.
  // False once the viewer should quit.
  bool frame();

  std::vector<PanelInfo> panels() const;
  void set_panel_visible(const std::string& name, bool visible);
  int frames() const;
  // What the last frame drew (RGB8, row 0 at the top): the whole window, or one
  // panel's texture. Throws InputError for an unknown or hidden panel.
  cv::Mat screenshot_window();
  cv::Mat screenshot_panel(const std::string& name);
  // Messages from the script ("command 3 (open): ..."), in order.
  const std::vector<std::string>& script_log() const;
  // Pretend the view is moving (for benchmarks: LOD and no MSAA), or at rest.
  void set_moving(bool moving);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The keyboard shortcuts the help panel lists: {keys, what}.
std::vector<std::pair<std::string, std::string>> shortcuts();

}  // namespace mv::viewer
