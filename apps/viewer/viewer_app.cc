#include "apps/viewer/viewer_app.h"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_internal.h>  // ImGuiSettingsHandler: panel visibility in the layout file
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>

#include "apps/viewer/lod.h"
#include "apps/viewer/picking.h"
#include "geometry/error.h"
#include "gl/context.h"
#include "gl/png_export.h"
#include "gl/renderer.h"

namespace mv::viewer {
namespace {

constexpr double kDeg = M_PI / 180.0;
using Clock = std::chrono::steady_clock;

// An offscreen target: a multisampled framebuffer drawn at rest, resolved into a
// texture framebuffer that ImGui shows; a moving view draws into the texture one directly.
struct Target {
  GLuint tex = 0, fbo = 0, depth = 0;               // single-sample, texture-backed
  GLuint ms_fbo = 0, ms_color = 0, ms_depth = 0;    // multisampled
  int width = 0, height = 0, samples = 1;

  Target() = default;
  Target(const Target&) = delete;
  Target& operator=(const Target&) = delete;
  ~Target() { release(); }

  void release() {
    if (fbo) glDeleteFramebuffers(1, &fbo);
    if (ms_fbo) glDeleteFramebuffers(1, &ms_fbo);
    if (tex) glDeleteTextures(1, &tex);
    GLuint rbs[] = {depth, ms_color, ms_depth};
    for (GLuint r : rbs)
      if (r) glDeleteRenderbuffers(1, &r);
    tex = fbo = depth = ms_fbo = ms_color = ms_depth = 0;
    width = height = 0;
  }

  void ensure(int w, int h, int want_samples) {
    if (w == width && h == height && want_samples == samples && fbo) return;
    release();
    width = w;
    height = h;
    samples = want_samples;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    // Shown 1:1 (the texture is the panel's image size in framebuffer pixels): nearest
    // sampling is exact there and llvmpipe's cheapest texture path.
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindTexture(GL_TEXTURE_2D, 0);
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    if (samples > 1) {
      glGenRenderbuffers(1, &ms_color);
      glBindRenderbuffer(GL_RENDERBUFFER, ms_color);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
      glGenRenderbuffers(1, &ms_depth);
      glBindRenderbuffer(GL_RENDERBUFFER, ms_depth);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
      glGenFramebuffers(1, &ms_fbo);
      glBindFramebuffer(GL_FRAMEBUFFER, ms_fbo);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ms_color);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, ms_depth);
    }
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  cv::Mat read() const {
    cv::Mat rgba(height, width, CV_8UC4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    cv::Mat rgb(height, width, CV_8UC3);
    for (int y = 0; y < height; ++y)  // GL rows go up; images go down
      for (int x = 0; x < width; ++x) {
        const cv::Vec4b p = rgba.at<cv::Vec4b>(height - 1 - y, x);
        rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(p[0], p[1], p[2]);
      }
    return rgb;
  }
};

struct Panel {
  std::string name;
  bool visible = false;
  bool focus_next = false;
  Target target;
  std::optional<Display> display, decimated;
  std::string error;
  std::uint64_t data_sig = ~0ull, camera_sig = ~0ull;
  bool drawn_moving = false, dirty = true;
  std::uint64_t renders = 0;
  ImVec2 image_min{0, 0}, image_size{0, 0};  // screen coordinates of the image
  int want_width = 0, want_height = 0;       // image size the panel last asked for, framebuffer pixels
  ImGuiWindow* window = nullptr;             // its ImGui window this frame (nullptr: not begun)
  bool opaque = false;    // this frame its window is opaque all over (title bar + unblended image)
  bool occluded = false;  // last frame its window was hidden under an opaque panel: not drawn, not re-rendered
};

// ImGui draw callback: copies a panel's texture 1:1 into the window framebuffer at the
// panel's image rectangle, clipped to the command's clip rectangle. A framebuffer blit
// instead of a textured quad: no shading, no blending (llvmpipe's cheapest way to put
// pixels on the screen).
void blit_panel(const ImDrawList*, const ImDrawCmd* cmd) {
  const Panel& p = *static_cast<const Panel*>(cmd->UserCallbackData);
  const ImDrawData* dd = ImGui::GetDrawData();
  if (!dd || !p.target.fbo) return;
  const float sx = dd->FramebufferScale.x, sy = dd->FramebufferScale.y;
  const int fb_h = static_cast<int>(std::lround(dd->DisplaySize.y * sy));
  const int w = p.target.width, h = p.target.height;
  const int x0 = static_cast<int>(std::lround((p.image_min.x - dd->DisplayPos.x) * sx));
  const int y0 = static_cast<int>(std::lround((p.image_min.y - dd->DisplayPos.y) * sy));  // from the top
  const int ix0 = std::max(x0, static_cast<int>(std::lround((cmd->ClipRect.x - dd->DisplayPos.x) * sx)));
  const int iy0 = std::max(y0, static_cast<int>(std::lround((cmd->ClipRect.y - dd->DisplayPos.y) * sy)));
  const int ix1 = std::min(x0 + w, static_cast<int>(std::lround((cmd->ClipRect.z - dd->DisplayPos.x) * sx)));
  const int iy1 = std::min(y0 + h, static_cast<int>(std::lround((cmd->ClipRect.w - dd->DisplayPos.y) * sy)));
  if (ix1 <= ix0 || iy1 <= iy0) return;
  glDisable(GL_SCISSOR_TEST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, p.target.fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  // Texture row r (GL, from the bottom) shows at window row y0 + h - 1 - r (from the top).
  glBlitFramebuffer(ix0 - x0, y0 + h - iy1, ix1 - x0, y0 + h - iy0, ix0, fb_h - iy1, ix1, fb_h - iy0, GL_COLOR_BUFFER_BIT,
                    GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

// The picking layer for an image panel: the model (optical images) or the range
// rectangles (range image), drawn in 3-D and cached per rig.
struct PickCache {
  std::uint64_t sig = ~0ull;
  Layer3D layer;
};

}  // namespace

std::vector<std::pair<std::string, std::string>> shortcuts() {
  return {{"Space", "run the search; pause / resume while it runs"},
          {"N", "one search step (pauses)"},
          {"Esc", "cancel the search"},
          {"Left / Right", "azimuth -5 / +5 degrees"},
          {"Up / Down", "elevation +5 / -5 degrees"},
          {"+ / -", "zoom in / out"},
          {"R", "reset the camera"},
          {"1 ... 9", "show / hide panel 1 ... 9 (order of the Panels list)"},
          {"F1", "this help"},
          {"F12", "screenshot of the window (viewer-NNN.png)"},
          {"Ctrl+S", "save the refined scene"},
          {"Ctrl+Q", "quit"},
          {"drag (left)", "orbit a 3-D panel about the point of interest"},
          {"drag (right / middle)", "pan a 3-D panel"},
          {"wheel", "zoom a 3-D panel"},
          {"click", "pick a point of interest (range rectangle, model point, image pixel)"}};
}

struct ViewerApp::Impl {
  ViewerModel& model;
  ViewerAppOptions opt;
  WindowContext window;
  std::unique_ptr<Renderer> renderer;
  ImGuiContext* imgui = nullptr;
  std::vector<std::unique_ptr<Panel>> panels;
  std::map<std::string, PickCache> pick_caches;
  std::size_t script_pos = 0;
  int frames = 0, wait_frames = 0, screenshot_count = 0;
  bool quit = false, show_help = false, waiting = false, moving_forced = false;
  int forced = -1;  // -1 none, 0 at rest, 1 moving
  Clock::time_point last_camera_change = Clock::now() - std::chrono::seconds(10);
  std::uint64_t last_camera_sig = 0;
  std::vector<std::string> log;
  bool script_failed = false;
  std::string ini_path;
  // Control-panel text fields.
  char open_path[1024] = "", palette_path[1024] = "", save_path[1024] = "", shot_path[1024] = "viewer.png";
  bool overwrite_input = false;
  double frame_ms = 0;
  Clock::time_point frame_start = Clock::now();

  Impl(ViewerModel& m, ViewerAppOptions o)
      : model(m), opt(std::move(o)), window(opt.width, opt.height, opt.title, opt.visible) {
    window.make_current();
    glfwSwapInterval(opt.vsync ? 1 : 0);
    renderer = std::make_unique<Renderer>();
    for (const std::string& n : default_panels()) {
      auto p = std::make_unique<Panel>();
      p->name = n;
      const auto vis = default_visible_panels();
      // Figure 7's panels, less those the open scene has no data for (a KITTI scene has
      // no FLIR): an empty "needs ..." panel is not worth a quarter of the window.
      const bool available = model.unavailable_reason(n).empty();
      p->visible = opt.all_panels ? available
                                  : std::find(vis.begin(), vis.end(), n) != vis.end() && (available || !model.has_scene());
      panels.push_back(std::move(p));
    }
    IMGUI_CHECKVERSION();
    imgui = ImGui::CreateContext();
    ImGui::SetCurrentContext(imgui);
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // loaded and saved here, at opt.layout_file
    ImGui::StyleColorsDark();
    install_settings_handler();
    ini_path = opt.layout_file;
    if (!ini_path.empty() && std::filesystem::exists(ini_path) && !opt.all_panels)
      ImGui::LoadIniSettingsFromDisk(ini_path.c_str());
    ImGui_ImplGlfw_InitForOpenGL(window.glfw_window(), true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    std::snprintf(save_path, sizeof save_path, "%s", model.has_scene() ? model.default_save_path().c_str() : "");
  }

  ~Impl() {
    ImGui::SetCurrentContext(imgui);
    save_layout();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    window.make_current();
    panels.clear();  // GL objects while the context is current
    renderer.reset();
    ImGui::DestroyContext(imgui);
  }

  void save_layout() {
    if (ini_path.empty()) return;
    std::error_code ec;
    const auto dir = std::filesystem::path(ini_path).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    // Written beside and renamed, so a crash never leaves half a layout.
    const std::string tmp = ini_path + ".tmp";
    ImGui::SaveIniSettingsToDisk(tmp.c_str());
    std::filesystem::rename(tmp, ini_path, ec);
  }

  // "[ModelView][Panels]" in the ini: one "name=0|1" line per panel.
  void install_settings_handler() {
    ImGuiSettingsHandler h;
    h.TypeName = "ModelView";
    h.TypeHash = ImHashStr("ModelView");
    h.UserData = this;
    h.ReadOpenFn = [](ImGuiContext*, ImGuiSettingsHandler*, const char* name) -> void* {
      return std::string(name) == "Panels" ? reinterpret_cast<void*>(1) : nullptr;
    };
    h.ReadLineFn = [](ImGuiContext*, ImGuiSettingsHandler* handler, void*, const char* line) {
      auto* self = static_cast<Impl*>(handler->UserData);
      const std::string s = line;
      const auto eq = s.find('=');
      if (eq == std::string::npos) return;
      for (auto& p : self->panels)
        if (p->name == s.substr(0, eq)) p->visible = s.substr(eq + 1) == "1";
    };
    h.WriteAllFn = [](ImGuiContext*, ImGuiSettingsHandler* handler, ImGuiTextBuffer* buf) {
      auto* self = static_cast<Impl*>(handler->UserData);
      buf->appendf("[%s][Panels]\n", handler->TypeName);
      for (auto& p : self->panels) buf->appendf("%s=%d\n", p->name.c_str(), p->visible ? 1 : 0);
      buf->append("\n");
    };
    ImGui::GetCurrentContext()->SettingsHandlers.push_back(h);
  }

  Panel* find(const std::string& name) {
    for (auto& p : panels)
      if (p->name == name) return p.get();
    return nullptr;
  }

  bool moving() const {
    if (forced >= 0) return forced == 1;
    return Clock::now() - last_camera_change < std::chrono::milliseconds(250);
  }

  bool viewer_window_active() const {
    const auto& r = model.options().range;
    return r.viewer_min_m > 0 || r.viewer_max_m < 1e8;
  }

  // Brings panel p's texture up to date for a w x h framebuffer-pixel image.
  void render_panel(Panel& p, int w, int h) {
    if (!model.has_scene()) return;
    w = std::max(w, 8);
    h = std::max(h, 8);
    const unsigned inputs = inputs_of(p.name);
    const std::uint64_t dsig = model.signature(inputs & ~kCameraInput);
    const std::uint64_t csig = model.signature(inputs & kCameraInput);
    const bool three_d = is_3d(p.name);
    const bool mv = three_d && moving();
    const bool rebuild = dsig != p.data_sig || !p.display ||
                         (three_d && csig != p.camera_sig && viewer_window_active() && p.name.rfind("range", 0) == 0);
    if (rebuild) {
      p.error.clear();
      p.display.reset();
      p.decimated.reset();
      const std::string why = model.unavailable_reason(p.name);
      if (!why.empty()) {
        p.error = why;
      } else {
        try {
          p.display = model.build(p.name, w, h);
          if (quad_count(*p.display) > opt.lod_max_quads) p.decimated = decimate_quads(*p.display, opt.lod_max_quads);
        } catch (const std::exception& e) {
          p.error = e.what();
        }
      }
      p.data_sig = dsig;
      p.camera_sig = csig;
      p.dirty = true;
    }
    if (!p.display) return;
    if (three_d && csig != p.camera_sig) {
      p.display->camera = model.camera();
      if (p.decimated) p.decimated->camera = model.camera();
      p.camera_sig = csig;
      p.dirty = true;
    }
    if (three_d) {
      // A 3-D view adapts to its panel: no letterbox.
      if (p.display->width != w || p.display->height != h) p.dirty = true;
      p.display->width = w;
      p.display->height = h;
      if (p.decimated) p.decimated->width = w, p.decimated->height = h;
    }
    const Display& d = (mv && p.decimated) ? *p.decimated : *p.display;
    // An image alone (sensor images, lidar dots drawn into the picture, fusion) has no
    // edges to smooth: multisampling would only cost llvmpipe 4x the fill.
    const bool image_alone = d.scene.empty() && d.overlay.lines.empty() && d.overlay.points.empty();
    const int samples = mv || image_alone ? 1 : std::max(1, opt.msaa);
    if (p.target.width != w || p.target.height != h) p.dirty = true;
    if (p.drawn_moving && !mv) p.dirty = true;  // the view came to rest: full quality
    if (!p.dirty) return;
    p.target.ensure(w, h, samples > 1 ? samples : 1);
    try {
      if (samples > 1 && p.target.ms_fbo) {
        glBindFramebuffer(GL_FRAMEBUFFER, p.target.ms_fbo);
        renderer->draw(d, Viewport{0, 0, w, h});
        glBindFramebuffer(GL_READ_FRAMEBUFFER, p.target.ms_fbo);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, p.target.fbo);
        glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
      } else {
        glBindFramebuffer(GL_FRAMEBUFFER, p.target.fbo);
        renderer->draw(d, Viewport{0, 0, w, h});
      }
    } catch (const std::exception& e) {
      p.error = e.what();
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    p.dirty = false;
    p.drawn_moving = mv;
    ++p.renders;
  }

  // ---- picking -------------------------------------------------------------------
  const Layer3D* pick_layer(const std::string& source) {
    PickCache& c = pick_caches[source];
    const std::uint64_t sig = model.signature(kSceneInput | kRigInput | kRangeInput);
    if (c.sig != sig) {
      c.sig = sig;
      c.layer = {};
      if (model.unavailable_reason(source).empty()) try {
          c.layer = model.build(source, 64, 64).scene;
        } catch (const std::exception&) {
        }
    }
    return &c.layer;
  }

  // Picks at (fx, fy), fractions of panel p's image from its top-left corner.
  void pick_at(Panel& p, double fx, double fy) {
    if (!p.display || !model.has_scene()) return;
    const int w = std::max(1, p.target.width), h = std::max(1, p.target.height);
    std::optional<PickHit> hit;
    if (is_3d(p.name)) {
      const Eigen::Vector2d px(fx * w - 0.5, fy * h - 0.5);
      hit = pick(p.display->scene, ray_through_pixel(p.display->camera, px, w, h));
    } else {
      const Rig& rig = model.rig();
      std::optional<std::size_t> s;
      std::string source = "model";
      if (p.name.rfind("color", 0) == 0 || p.name.rfind("fusion", 0) == 0) s = rig.find_kind(SensorKind::color);
      if (p.name.rfind("flir", 0) == 0) s = rig.find_kind(SensorKind::thermal);
      if (p.name == "range") s = rig.find_kind(SensorKind::range), source = "range-3d";
      if (!s || !rig.sensor(*s).is_pinhole()) return;  // a lidar's panels are not picked through yet
      const Display& d = *p.display;
      const Viewport vp = fit_viewport(d.width, d.height, Viewport{0, 0, w, h});
      const double top = h - vp.y - vp.height;  // fit_viewport's y is from the bottom
      // The display's frame pixel, then the sensor's (a zoomed overlay is a crop).
      const Eigen::Vector2d pixel =
          Eigen::Vector2d((fx * w - vp.x) * d.width / vp.width - 0.5, (fy * h - top) * d.height / vp.height - 0.5) +
          d.image_origin.cast<double>();
      const Pinhole& k = rig.sensor(*s).pinhole();
      SensorCamera cam{k, rig.sensor_from_world(*s)};
      // The range image shows the sensor's pixels; rays through the optical images hit the model.
      hit = pick(*pick_layer(source), ray_through_pixel(Camera(cam), pixel, k.width, k.height));
    }
    if (hit) {
      model.set_point_of_interest(hit->point_in_world);
      model.set_error("");
      char buf[200];
      std::snprintf(buf, sizeof buf, "picked %s at (%.3f, %.3f, %.3f) m in W", hit->what.c_str(), hit->point_in_world.x(),
                    hit->point_in_world.y(), hit->point_in_world.z());
      log.push_back(buf);
    }
  }

  // ---- screenshots ---------------------------------------------------------------
  cv::Mat read_window() {
    const Eigen::Vector2i fb = window.framebuffer_size();
    cv::Mat rgba(fb.y(), fb.x(), CV_8UC4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, fb.x(), fb.y(), GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
    cv::Mat rgb(fb.y(), fb.x(), CV_8UC3);
    for (int y = 0; y < fb.y(); ++y)
      for (int x = 0; x < fb.x(); ++x) {
        const cv::Vec4b p = rgba.at<cv::Vec4b>(fb.y() - 1 - y, x);
        rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(p[0], p[1], p[2]);
      }
    return rgb;
  }
  cv::Mat last_window;  // the last frame drawn, read before the swap when asked for
  bool want_window_shot = false;
  std::vector<std::string> pending_window_shots;

  cv::Mat read_panel(const std::string& name) {
    Panel* p = find(name);
    if (!p) throw InputError("<viewer>", name, "no such panel");
    if (!p->visible || !p->target.fbo) throw InputError("<viewer>", name, "the panel is not shown");
    if (p->want_width > 0) render_panel(*p, p->want_width, p->want_height);  // an occluded panel may be behind
    return p->target.read();
  }

  // ---- script --------------------------------------------------------------------
  void fail(const ScriptCommand& c, const std::string& why) {
    log.push_back("command " + std::to_string(c.index) + " (" + c.verb + "): " + why);
    script_failed = true;
  }

  bool on_off(const ScriptCommand& c) { return c.args.at(0) == "on" || c.args.at(0) == "true" || c.args.at(0) == "1"; }

  std::optional<std::size_t> sensor_arg(const ScriptCommand& c) {
    const auto i = model.rig().find(c.args.at(0));
    if (!i) fail(c, "no sensor named '" + c.args.at(0) + "'");
    return i;
  }

  // Runs script commands until one has to wait for a later frame.
  void run_script() {
    if (wait_frames > 0) {
      --wait_frames;
      return;
    }
    if (waiting) {
      if (model.match().active() || model.recognition().active()) return;
      waiting = false;
    }
    while (script_pos < opt.script.size() && !quit) {
      const ScriptCommand& c = opt.script[script_pos++];
      const std::string before = model.error();
      execute(c);
      if (model.error() != before && !model.error().empty()) fail(c, model.error());
      if (waiting || wait_frames > 0 || !pending_window_shots.empty()) return;
    }
  }

  void execute(const ScriptCommand& c) {
    const std::string& v = c.verb;
    auto n = [&](std::size_t i) { return number_arg(c, i); };
    OrbitCamera cam = model.camera();
    try {
      if (v == "az") cam.azimuth = n(0) * kDeg, model.set_camera(cam);
      else if (v == "el") cam.elevation = n(0) * kDeg, model.set_camera(cam);
      else if (v == "dist") cam.distance = n(0), model.set_camera(cam);
      else if (v == "orbit") cam.azimuth += n(0) * kDeg, cam.elevation += n(1) * kDeg, model.set_camera(cam);
      else if (v == "poi") model.set_point_of_interest(Eigen::Vector3d(n(0), n(1), n(2)));
      else if (v == "reset-camera") model.reset_camera();
      else if (v == "heading" || v == "pitch" || v == "roll") {
        Eigen::Vector3d hpr = model.pose_heading_pitch_roll();
        hpr[v == "heading" ? 0 : v == "pitch" ? 1 : 2] = n(0) * kDeg;
        model.set_pose_heading_pitch_roll(hpr);
      } else if (v == "depth") model.set_pose_depth(n(0));
      else if (v == "offset") {
        if (const auto i = sensor_arg(c)) model.set_xy_offset(*i, Eigen::Vector2d(n(1), n(2)));
      } else if (v == "intrinsics") {
        if (const auto i = sensor_arg(c)) {
          Pinhole k = model.rig().sensor(*i).pinhole();
          k.su = n(1), k.sv = n(2), k.tu = n(3), k.tv = n(4);
          model.set_intrinsics(*i, k);
        }
      } else if (v == "reset-rig") model.reset_rig();
      else if (v == "palette") model.set_palette(c.args[0]);
      else if (v == "style") model.set_range_style(c.args[0] == "outline" ? QuadStyle::outline : QuadStyle::filled);
      else if (v == "sensor-window") model.set_sensor_window(n(0), n(1));
      else if (v == "viewer-window") model.set_viewer_window(n(0), n(1));
      else if (v == "gamma") model.set_gamma(n(0));
      else if (v == "fusion-depth") {
        if (c.args[0] == "auto") model.set_fusion_depth(std::nullopt);
        else model.set_fusion_depth(n(0));
      } else if (v == "depth-mode") model.set_per_pixel_depth(c.args[0] != "constant");
      else if (v == "hsv") model.fusion_saturation = c.args[0] == "saturation", model.touch(kFusionInput);
      else if (v == "init") {
        const auto i = match_init_from_string(c.args[0]);
        if (!i) fail(c, "unknown start '" + c.args[0] + "' (pose, truth, perturb, headings)");
        else model.match_options.init = *i;
      } else if (v == "seed") model.match_options.seed = static_cast<std::uint64_t>(n(0));
      else if (v == "run") model.run_match(false);
      else if (v == "run-paused") model.run_match(true);
      else if (v == "pause") model.match().pause();
      else if (v == "resume") model.match().resume();
      else if (v == "step") model.match().step();
      else if (v == "cancel") model.match().cancel(), model.recognition().cancel();
      else if (v == "models") model.recognition_library = c.args[0];
      else if (v == "recognize") model.run_recognize();
      else if (v == "hypothesis") {
        const int rank = static_cast<int>(n(1));  // 1 = best, as `recognize` lists them; 0 = none
        model.show_hypothesis(static_cast<std::size_t>(std::max(0.0, n(0))), rank - 1);
      }
      else if (v == "wait") waiting = true;
      else if (v == "scrub") model.show_step(c.args[0] == "last" ? 1 << 30 : static_cast<int>(n(0)));
      else if (v == "follow") model.follow_latest = on_off(c);
      else if (v == "matched-edges") model.show_matched_edges = on_off(c), model.touch(kMatchedInput);
      else if (v == "zoom") model.set_zoom_to_model(on_off(c));
      else if (v == "open") {
        if (model.open(c.args[0])) std::snprintf(save_path, sizeof save_path, "%s", model.default_save_path().c_str());
      } else if (v == "save") model.save(c.args[0], c.args.size() > 1 && c.args[1] == "overwrite");
      else if (v == "show" || v == "hide") {
        if (Panel* p = find(c.args[0])) p->visible = v == "show";
        else fail(c, "no panel named '" + c.args[0] + "'");
        wait_frames = 1;  // let the layout settle before a screenshot
      } else if (v == "pick") {
        Panel* p = find(c.args[0]);
        if (!p || !p->visible) fail(c, "panel '" + c.args[0] + "' is not shown");
        else pick_at(*p, n(1), n(2));
      } else if (v == "screenshot") pending_window_shots.push_back(c.args[0]);
      else if (v == "screenshot-panel") save_png(read_panel(c.args[0]), c.args[1]), log.push_back("wrote " + c.args[1]);
      else if (v == "frames") wait_frames = std::max(0, static_cast<int>(n(0)));
      else if (v == "quit") quit = true;
    } catch (const std::exception& e) {
      fail(c, e.what());
    }
  }

  // ---- UI ------------------------------------------------------------------------
  void keyboard() {
    ImGuiIO& io = ImGui::GetIO();
    if (io.WantTextInput) return;
    auto pressed = [](int key) { return ImGui::IsKeyPressed(key, false); };
    OrbitCamera cam = model.camera();
    bool cam_changed = false;
    if (pressed(GLFW_KEY_SPACE)) {
      if (model.match().state() == MatchState::running) model.match().pause();
      else if (model.match().state() == MatchState::paused) model.match().resume();
      else model.run_match(false);
    }
    if (pressed(GLFW_KEY_N)) {
      if (model.match().active()) model.match().step();
      else model.run_match(true);
    }
    if (pressed(GLFW_KEY_ESCAPE)) model.match().cancel();
    if (ImGui::IsKeyPressed(GLFW_KEY_LEFT)) cam.azimuth -= 5 * kDeg, cam_changed = true;
    if (ImGui::IsKeyPressed(GLFW_KEY_RIGHT)) cam.azimuth += 5 * kDeg, cam_changed = true;
    if (ImGui::IsKeyPressed(GLFW_KEY_UP)) cam.elevation += 5 * kDeg, cam_changed = true;
    if (ImGui::IsKeyPressed(GLFW_KEY_DOWN)) cam.elevation -= 5 * kDeg, cam_changed = true;
    if (ImGui::IsKeyPressed(GLFW_KEY_EQUAL) || ImGui::IsKeyPressed(GLFW_KEY_KP_ADD)) cam.distance /= 1.1, cam_changed = true;
    if (ImGui::IsKeyPressed(GLFW_KEY_MINUS) || ImGui::IsKeyPressed(GLFW_KEY_KP_SUBTRACT)) cam.distance *= 1.1, cam_changed = true;
    if (cam_changed) model.set_camera(cam);
    if (pressed(GLFW_KEY_R) && !io.KeyCtrl) model.reset_camera();
    for (int i = 0; i < 9 && i < static_cast<int>(panels.size()); ++i)
      if (pressed(GLFW_KEY_1 + i)) panels[i]->visible = !panels[i]->visible;
    if (pressed(GLFW_KEY_F1)) show_help = !show_help;
    if (pressed(GLFW_KEY_F12)) {
      char name[64];
      std::snprintf(name, sizeof name, "viewer-%03d.png", screenshot_count++);
      pending_window_shots.push_back((std::filesystem::path(opt.screenshot_dir) / name).string());
    }
    if (io.KeyCtrl && pressed(GLFW_KEY_S)) model.save(save_path, overwrite_input);
    if (io.KeyCtrl && pressed(GLFW_KEY_Q)) quit = true;
  }

  static bool slider_deg(const char* label, double& rad, float lo, float hi) {
    float d = static_cast<float>(rad / kDeg);
    if (ImGui::SliderFloat(label, &d, lo, hi, "%.2f deg")) {
      rad = d * kDeg;
      return true;
    }
    return false;
  }
  static bool slider_d(const char* label, double& v, double lo, double hi, const char* fmt = "%.3f",
                       ImGuiSliderFlags flags = 0) {
    return ImGui::SliderScalar(label, ImGuiDataType_Double, &v, &lo, &hi, fmt, flags);
  }

  // What the colours mean: the range palette over its window, the overlays' edges and
  // the matched features.
  void legend() {
    if (!ImGui::CollapsingHeader("Legend", ImGuiTreeNodeFlags_DefaultOpen)) return;
    const ViewOptions& o = model.options();
    ImDrawList* dl = ImGui::GetWindowDrawList();
    const auto col = [](const Rgba& c) { return ImGui::ColorConvertFloat4ToU32(ImVec4(c.r, c.g, c.b, c.a)); };
    const ImVec2 at = ImGui::GetCursorScreenPos();
    const float bar_w = 240, bar_h = 12;
    constexpr int kSteps = 48;
    for (int i = 0; i < kSteps; ++i) {
      const float x0 = at.x + bar_w * i / kSteps, x1 = at.x + bar_w * (i + 1) / kSteps;
      dl->AddRectFilledMultiColor(ImVec2(x0, at.y), ImVec2(x1, at.y + bar_h), col(o.range.palette.at(double(i) / kSteps)),
                                  col(o.range.palette.at(double(i + 1) / kSteps)), col(o.range.palette.at(double(i + 1) / kSteps)),
                                  col(o.range.palette.at(double(i) / kSteps)));
    }
    ImGui::Dummy(ImVec2(bar_w, bar_h));
    if (o.range_window_set)
      ImGui::Text("range %.1f m (near) to %.1f m (far), %s", o.range.sensor_min_m, o.range.sensor_max_m, o.range.palette.name.c_str());
    else
      ImGui::TextWrapped("range near to far (%s): the model's range +- 15 m; lidar dots over the sweep's 2nd-98th percentile",
                         o.range.palette.name.c_str());
    const auto swatch = [&](const Rgba& c, const char* what) {
      const ImVec2 p = ImGui::GetCursorScreenPos();
      dl->AddRectFilled(p, ImVec2(p.x + 14, p.y + 12), col(c));
      ImGui::Dummy(ImVec2(14, 12));
      ImGui::SameLine();
      ImGui::TextUnformatted(what);
    };
    swatch({1, 0, 0, 1}, "silhouette edge (colour overlay)");
    swatch({0, 1, 0, 1}, "internal edge (colour overlay)");
    swatch({0, 0, 0, 1}, "predicted edge (FLIR overlay)");
    swatch({1, 1, 0, 1}, "matched: the model's edge or range pixel");
    swatch({0, 1, 1, 1}, "matched: the data's edge or range pixel");
  }

  void control_panel() {
    const ImGuiViewport* vp = ImGui::GetMainViewport();
    ImGui::SetNextWindowPos(vp->WorkPos, ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(400, vp->WorkSize.y), ImGuiCond_FirstUseEver);
    ImGui::Begin("Control panel");
    if (!model.error().empty()) {
      ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 90, 90, 255));
      ImGui::TextWrapped("error: %s", model.error().c_str());
      ImGui::PopStyleColor();
      if (ImGui::SmallButton("dismiss")) model.clear_error();
    }
    ImGui::TextWrapped("%s", model.has_scene() ? model.label().c_str() : "no scene");
    if (!model.status().empty()) {  // wrapped: the verdict's reason runs to several clauses
      ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
      ImGui::TextWrapped("%s", model.status().c_str());
      ImGui::PopStyleColor();
    }
    ImGui::Text("frame %.1f ms", frame_ms);

    if (ImGui::CollapsingHeader("Scene and files", ImGuiTreeNodeFlags_DefaultOpen)) {
      ImGui::InputText("##open", open_path, sizeof open_path);
      ImGui::SameLine();
      if (ImGui::Button("Open") && model.open(open_path))
        std::snprintf(save_path, sizeof save_path, "%s", model.default_save_path().c_str());
      ImGui::InputText("##save", save_path, sizeof save_path);
      ImGui::SameLine();
      if (ImGui::Button("Save")) model.save(save_path, overwrite_input);
      ImGui::Checkbox("overwrite input", &overwrite_input);
      ImGui::InputText("##shot", shot_path, sizeof shot_path);
      ImGui::SameLine();
      if (ImGui::Button("Screenshot")) pending_window_shots.push_back(shot_path);
      ImGui::SameLine();
      if (ImGui::Button("Help")) show_help = !show_help;
    }
    if (!model.has_scene()) {
      ImGui::End();
      return;
    }
    if (ImGui::CollapsingHeader("Panels", ImGuiTreeNodeFlags_DefaultOpen)) {
      for (std::size_t i = 0; i < panels.size(); ++i) {
        Panel& p = *panels[i];
        const std::string why = model.unavailable_reason(p.name);
        ImGui::BeginDisabled(!why.empty());
        ImGui::Checkbox(p.name.c_str(), &p.visible);
        ImGui::EndDisabled();
        if (!why.empty() && ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) ImGui::SetTooltip("%s", why.c_str());
        if (i % 2 == 0 && i + 1 < panels.size()) ImGui::SameLine(190);
      }
    }
    bool zoom = model.options().zoom_to_model;
    if (ImGui::Checkbox("overlays zoomed to the model", &zoom)) model.set_zoom_to_model(zoom);
    if (ImGui::CollapsingHeader("Camera (3-D views)", ImGuiTreeNodeFlags_DefaultOpen)) {
      OrbitCamera cam = model.camera();
      bool ch = slider_deg("azimuth", cam.azimuth, -180, 180);
      ch |= slider_deg("elevation", cam.elevation, -89, 89);
      ch |= slider_d("distance m", cam.distance, 0.5, 500, "%.2f", ImGuiSliderFlags_Logarithmic);
      double poi[3] = {cam.point_of_interest.x(), cam.point_of_interest.y(), cam.point_of_interest.z()};
      if (ImGui::DragScalarN("POI x,y,z m", ImGuiDataType_Double, poi, 3, 0.02f)) {
        model.set_point_of_interest(Eigen::Vector3d(poi[0], poi[1], poi[2]));
        cam = model.camera();
      }
      if (ch) model.set_camera(cam);
      if (ImGui::Button("Reset camera")) model.reset_camera();
      if (const auto& pt = model.point()) {
        ImGui::Text("point of interest");
        ImGui::Text("  W     (%.3f, %.3f, %.3f) m", pt->p_in_world.x(), pt->p_in_world.y(), pt->p_in_world.z());
        ImGui::Text("  model (%.3f, %.3f, %.3f) m", pt->p_in_model.x(), pt->p_in_model.y(), pt->p_in_model.z());
        for (const auto& s : pt->sensors) {
          ImGui::Text("  %-6s (%.3f, %.3f, %.3f) m", s.name.c_str(), s.p_in_sensor.x(), s.p_in_sensor.y(), s.p_in_sensor.z());
          if (s.pixel)
            ImGui::Text("         pixel (%.1f, %.1f)%s", s.pixel->x(), s.pixel->y(), s.on_image ? "" : " off the image");
          else
            ImGui::Text("         behind the sensor");
        }
      } else {
        ImGui::TextDisabled("click a range rectangle or model point to pick");
      }
    }
    legend();
    if (ImGui::CollapsingHeader("De-clutter (range)")) {
      ViewOptions& o = model.options();
      double s_lo = o.range.sensor_min_m, s_hi = std::min(o.range.sensor_max_m, 1500.0);
      if (!o.range_window_set) {
        ImGui::TextDisabled("sensor window: the model's range +- 15 m");
        if (ImGui::Button("set sensor window")) model.set_sensor_window(s_lo, s_hi);
      } else if (slider_d("sensor min m", s_lo, 0, 400, "%.1f") | slider_d("sensor max m", s_hi, 0, 400, "%.1f")) {
        model.set_sensor_window(s_lo, std::max(s_hi, s_lo + 0.1));
      }
      double v_lo = o.range.viewer_min_m, v_hi = std::min(o.range.viewer_max_m, 1000.0);
      if (slider_d("viewer min m", v_lo, 0, 1000, "%.1f") | slider_d("viewer max m", v_hi, 0, 1000, "%.1f"))
        model.set_viewer_window(v_lo, std::max(v_hi, v_lo + 0.1));
      if (ImGui::Button("no viewer window")) model.set_viewer_window(0, 1e9);
      if (ImGui::BeginCombo("palette", o.range.palette.name.c_str())) {
        for (const std::string& n : builtin_palette_names())
          if (ImGui::Selectable(n.c_str(), n == o.range.palette.name)) model.set_palette(n);
        ImGui::EndCombo();
      }
      ImGui::InputText("##palfile", palette_path, sizeof palette_path);
      ImGui::SameLine();
      if (ImGui::Button("Load palette")) model.set_palette(palette_path);
      int style = o.range.style == QuadStyle::outline ? 1 : 0;
      if (ImGui::RadioButton("filled", &style, 0) | (ImGui::SameLine(), ImGui::RadioButton("outline", &style, 1)))
        model.set_range_style(style ? QuadStyle::outline : QuadStyle::filled);
    }
    if (ImGui::CollapsingHeader("Fusion (color + FLIR)")) {
      ViewOptions& o = model.options();
      double g = o.gamma;
      if (slider_d("gamma", g, 0, 1)) model.set_gamma(g);
      bool constant = !o.fusion_per_pixel_depth;
      if (ImGui::Checkbox("constant depth D", &constant)) model.set_per_pixel_depth(!constant);
      double d = o.fusion_depth_m.value_or(model.views().fusion_depth());
      if (slider_d("D m", d, 5, 400, "%.1f")) model.set_fusion_depth(d);
      int mode = model.fusion_saturation ? 1 : 0;
      if (ImGui::RadioButton("HSV value (eq 20)", &mode, 0) | (ImGui::SameLine(), ImGui::RadioButton("saturation (eq 21)", &mode, 1))) {
        model.fusion_saturation = mode == 1;
        model.touch(kFusionInput);
      }
    }
    if (ImGui::CollapsingHeader("Pose and rig (coupled network)", ImGuiTreeNodeFlags_DefaultOpen)) {
      Eigen::Vector3d hpr = model.pose_heading_pitch_roll();
      bool ch = slider_deg("heading", hpr[0], -180, 180);
      ch |= slider_deg("pitch", hpr[1], -20, 20);
      ch |= slider_deg("roll", hpr[2], -20, 20);
      if (ch) model.set_pose_heading_pitch_roll(hpr);
      double z = model.pose_depth(), z0 = model.opened_rig().platform_from_world().translation.z();
      if (slider_d("depth Tz m", z, std::max(1.0, z0 - 30), z0 + 30, "%.2f")) model.set_pose_depth(z);
      const Rig& rig = model.rig();
      for (std::size_t i = 0; i < rig.sensors().size(); ++i) {
        ImGui::PushID(static_cast<int>(i));
        Eigen::Vector2d xy = rig.xy_offset(i), xy0 = model.opened_rig().xy_offset(i);
        double v[2] = {xy.x(), xy.y()};
        const double lo = std::min(xy0.x(), xy0.y()) - 1.5, hi = std::max(xy0.x(), xy0.y()) + 1.5;
        const std::string label = rig.sensor(i).name + " XY m";
        if (ImGui::SliderScalarN(label.c_str(), ImGuiDataType_Double, v, 2, &lo, &hi, "%.3f"))
          model.set_xy_offset(i, Eigen::Vector2d(v[0], v[1]));
        ImGui::PopID();
      }
      if (ImGui::Button("Reset rig")) model.reset_rig();
    }
    if (ImGui::CollapsingHeader("Calibration refinement")) {
      const Rig& rig = model.rig();
      for (std::size_t i = 0; i < rig.sensors().size(); ++i) {
        if (!rig.sensor(i).is_pinhole()) continue;  // a lidar has no su, sv, tu, tv to refine
        ImGui::PushID(100 + static_cast<int>(i));
        Pinhole k = rig.sensor(i).pinhole();
        const Pinhole& k0 = model.opened_rig().sensor(i).pinhole();
        ImGui::Text("%s", rig.sensor(i).name.c_str());
        bool ch = slider_d("su px", k.su, k0.su * 0.95, k0.su * 1.05, "%.2f");
        ch |= slider_d("sv px", k.sv, k0.sv * 0.95, k0.sv * 1.05, "%.2f");
        ch |= slider_d("tu px", k.tu, k0.tu - 20, k0.tu + 20, "%.2f");
        ch |= slider_d("tv px", k.tv, k0.tv - 20, k0.tv + 20, "%.2f");
        if (ch) model.set_intrinsics(i, k);
        ImGui::PopID();
      }
    }
    if (ImGui::CollapsingHeader("Which vehicle? (recognize)", ImGuiTreeNodeFlags_DefaultOpen)) identify_panel();
    if (ImGui::CollapsingHeader("Recognition", ImGuiTreeNodeFlags_DefaultOpen)) recognition_panel();
    ImGui::End();
  }

  // Recognition among a library (match/recognize_scene.h): the search's progress and each
  // candidate's leading hypothesis while it runs, then every candidate's ranked list, whose
  // entries switch the displays to that hypothesis (click again: none).
  void identify_panel() {
    char library[1024];
    std::snprintf(library, sizeof library, "%s", model.recognition_library.c_str());
    if (ImGui::InputText("library", library, sizeof library)) model.recognition_library = library;
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("a folder of models, a .yaml library, or a list: a.obj,builtin:apc");
    RecognizeController& rc = model.recognition();
    if (ImGui::Button("Recognize")) model.run_recognize();
    ImGui::SameLine();
    if (ImGui::Button("Cancel##recognize")) rc.cancel();
    ImGui::SameLine();
    ImGui::Text("%s", to_string(rc.state()));
    if (rc.active()) {
      ImGui::Text("%s: %d of %d", to_string(rc.stage()), rc.done(), rc.total());
      ImGui::ProgressBar(rc.total() > 0 ? static_cast<float>(rc.done()) / rc.total() : 0.0f, ImVec2(-1, 0));
    }
    if (rc.active() || !rc.result()) {
      const auto& lead = model.leading_hypotheses();
      for (std::size_t k = 0; k < lead.size(); ++k) {
        if (!lead[k] || lead[k]->model >= rc.entries().size()) ImGui::Text("candidate %zu: not fitted yet", k);
        else
          ImGui::Text("candidate %zu: %s, E %.3f (%s)", k, rc.entries()[lead[k]->model].name.c_str(), lead[k]->error,
                      to_string(lead[k]->stage));
      }
      return;
    }
    const Recognition& r = *rc.result();
    ImGui::Text("frame: %s; %zu candidate(s)", to_string(r.verdict), r.candidates.size());
    const std::vector<int>& shown = model.shown_hypotheses();
    for (std::size_t k = 0; k < r.candidates.size(); ++k) {
      const RecognizedCandidate& c = r.candidates[k];
      ImGui::PushID(static_cast<int>(1000 + k));
      ImGui::Separator();
      ImGui::TextWrapped("candidate %zu at (%.1f, %.1f, %.1f) m, %d returns: %s", k, c.detection.centre.x(), c.detection.centre.y(),
                         c.detection.centre.z(), c.detection.points, to_string(c.verdict));
      if (!c.reason.empty()) ImGui::TextWrapped("%s", c.reason.c_str());
      const int at = k < shown.size() ? shown[k] : -1;
      for (std::size_t i = 0; i < c.ranked.size(); ++i) {
        const RecognitionHypothesis& h = c.ranked[i];
        char label[200], seen[48] = "";
        if (h.refined && !h.coregistered) std::snprintf(seen, sizeof seen, ", sees through %.0f%%", 100 * h.see_through);
        std::snprintf(label, sizeof label, "%zu. %s   E %.3f%s%s", i + 1, h.name.c_str(), h.error,
                      h.coregistered ? " (coregistered)" : h.refined ? "" : " (screened)", seen);
        if (ImGui::Selectable(label, at == static_cast<int>(i)))
          model.show_hypothesis(k, at == static_cast<int>(i) ? -1 : static_cast<int>(i));
      }
      ImGui::PopID();
    }
  }

  void recognition_panel() {
    MatchOptions& mo = model.match_options;
    const char* inits[] = {"pose", "truth", "perturb", "headings"};
    int init = static_cast<int>(mo.init);
    if (ImGui::Combo("start", &init, inits, 4)) mo.init = static_cast<MatchInit>(init);
    int seed = static_cast<int>(mo.seed);
    if (ImGui::InputInt("seed", &seed)) mo.seed = static_cast<std::uint64_t>(std::max(0, seed));
    ImGui::Checkbox("Ceres polish", &mo.polish);
    MatchController& m = model.match();
    if (ImGui::Button("Run")) model.run_match(false);
    ImGui::SameLine();
    if (m.state() == MatchState::paused ? ImGui::Button("Resume") : ImGui::Button("Pause"))
      m.state() == MatchState::paused ? m.resume() : m.pause();
    ImGui::SameLine();
    if (ImGui::Button("Step")) m.active() ? m.step() : (void)model.run_match(true);
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) m.cancel();
    ImGui::Text("search: %s, %zu steps", to_string(m.state()), m.trace().size());
    const int n = static_cast<int>(m.trace().size());
    if (n > 0) {
      int k = model.shown_step() < 0 ? n - 1 : model.shown_step();
      if (ImGui::SliderInt("step", &k, 0, n - 1)) model.show_step(k);
      ImGui::Checkbox("follow the search", &model.follow_latest);
      ImGui::SameLine();
      if (ImGui::Checkbox("matched edges", &model.show_matched_edges)) model.touch(kMatchedInput);
      const TraceStep& s = m.trace()[std::clamp(k, 0, n - 1)];
      ImGui::Text("step %d (%s), %d evaluations", s.step, s.phase.c_str(), s.evaluations);
      ImGui::Text("E total %.4f  range %.4f  color %.4f  flir %.4f", s.terms.total, s.terms.range, s.terms.color,
                  s.terms.flir);
      for (const char* term : {"total", "range", "color", "flir"}) {
        std::vector<float> v = model.term_series(term);
        if (v.empty() || std::isnan(v.back())) continue;
        for (float& x : v)
          if (!std::isfinite(x)) x = 0;
        ImGui::PlotLines(term, v.data(), static_cast<int>(v.size()), 0, nullptr, FLT_MAX, FLT_MAX, ImVec2(0, 45));
      }
    }
  }

  void help_panel() {
    if (!show_help) return;
    ImGui::SetNextWindowSize(ImVec2(460, 420), ImGuiCond_FirstUseEver);
    ImGui::Begin("Help: keyboard and mouse", &show_help);
    if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg)) {
      for (const auto& [k, what] : shortcuts()) {
        ImGui::TableNextRow();
        ImGui::TableSetColumnIndex(0);
        ImGui::TextUnformatted(k.c_str());
        ImGui::TableSetColumnIndex(1);
        ImGui::TextWrapped("%s", what.c_str());
      }
      ImGui::EndTable();
    }
    ImGui::End();
  }

  void panel_windows() {
    const ImGuiViewport* vp = ImGui::GetMainViewport();
    // A first layout (no layout file) tiles the visible panels right of the control
    // panel with no empty cells: 1-3 in one row, 4 in 2 x 2, 5-6 in 3 x 2, more 3 wide.
    const int shown = static_cast<int>(std::count_if(panels.begin(), panels.end(), [](const auto& p) { return p->visible; }));
    const int cols = shown <= 3 ? std::max(shown, 1) : shown == 4 ? 2 : 3;
    const int rows = std::max(1, (shown + cols - 1) / cols);
    const float left = vp->WorkPos.x + 400, cw = (vp->WorkSize.x - 400) / cols, ch = vp->WorkSize.y / std::min(rows, 2);
    int slot = 0;
    ImGuiIO& io = ImGui::GetIO();
    for (auto& pp : panels) {
      Panel& p = *pp;
      if (!p.visible) continue;
      const int my_slot = slot++;
      ImGui::SetNextWindowPos(ImVec2(left + (my_slot % cols) * cw, vp->WorkPos.y + ((my_slot / cols) % 2) * ch), ImGuiCond_FirstUseEver);
      ImGui::SetNextWindowSize(ImVec2(cw, ch), ImGuiCond_FirstUseEver);
      // A panel showing its image: the image fills the window below the title bar
      // (x padding 1 = the border; no y padding) and is drawn opaque, so the window needs
      // no background (llvmpipe fills every window pixel once instead of twice).
      const bool image = p.display && p.target.tex;
      ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, image ? ImVec2(1, 0) : ImVec2(4, 4));
      const bool open = ImGui::Begin(p.name.c_str(), &p.visible,
                                     ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse |
                                         (image ? ImGuiWindowFlags_NoBackground : 0));
      ImGui::PopStyleVar();
      p.window = ImGui::GetCurrentWindow();
      p.opaque = false;
      if (!open) {
        ImGui::End();
        continue;
      }
      const ImVec2 avail = ImGui::GetContentRegionAvail();
      const int w = static_cast<int>(avail.x * io.DisplayFramebufferScale.x);
      const int h = static_cast<int>(avail.y * io.DisplayFramebufferScale.y);
      p.want_width = w, p.want_height = h;
      // Hidden under another panel last frame: its texture can wait (it is brought up to
      // date the frame it shows again, or when read).
      if (!p.occluded || !p.target.tex || !p.display) render_panel(p, w, h);
      if (!p.error.empty() && !p.display) {
        ImGui::TextWrapped("%s", p.error.c_str());
      } else if (p.target.tex) {
        p.image_min = ImGui::GetCursorScreenPos();
        p.image_size = avail;
        ImGui::Dummy(avail);  // the image's item (hover, clicks); its pixels come from blit_panel
        ImDrawList* dl = ImGui::GetWindowDrawList();
        dl->AddCallback(blit_panel, &p);
        dl->AddCallback(ImDrawCallback_ResetRenderState, nullptr);
        p.opaque = image && !p.window->Collapsed;
        interact(p);
        if (!p.error.empty()) ImGui::TextWrapped("%s", p.error.c_str());
      }
      ImGui::End();
    }
  }

  // After ImGui::Render: drops from the draw data the panel windows that lie entirely
  // under an opaque panel window above them (they would be overdrawn pixel for pixel),
  // and remembers which they were (their textures then wait, see panel_windows).
  void cull_occluded_panels() {
    ImGuiContext& g = *ImGui::GetCurrentContext();
    auto z = [&](ImGuiWindow* w) {
      ImGuiWindow** it = g.Windows.find(w);
      return it == g.Windows.end() ? -1 : g.Windows.index_from_ptr(it);
    };
    auto rect = [](const ImGuiWindow* w) { return ImRect(w->Pos, ImVec2(w->Pos.x + w->Size.x, w->Pos.y + w->Size.y)); };
    std::vector<const ImDrawList*> hidden;
    for (auto& pp : panels) {
      Panel& p = *pp;
      p.occluded = false;
      if (!p.visible || !p.window || !p.window->Active) continue;
      const int zp = z(p.window);
      for (auto& qq : panels) {
        const Panel& q = *qq;
        if (&q == &p || !q.visible || !q.opaque || !q.window || !q.window->Active || z(q.window) <= zp) continue;
        if (rect(q.window).Contains(rect(p.window))) {
          p.occluded = true;
          hidden.push_back(p.window->DrawList);
          break;
        }
      }
    }
    ImDrawData* dd = ImGui::GetDrawData();
    if (hidden.empty() || !dd) return;
    int n = 0;
    dd->TotalVtxCount = dd->TotalIdxCount = 0;
    for (int i = 0; i < dd->CmdListsCount; ++i) {
      ImDrawList* l = dd->CmdLists[i];
      if (std::find(hidden.begin(), hidden.end(), l) != hidden.end()) continue;
      dd->CmdLists[n++] = l;
      dd->TotalVtxCount += l->VtxBuffer.Size;
      dd->TotalIdxCount += l->IdxBuffer.Size;
    }
    dd->CmdListsCount = n;
  }

  void interact(Panel& p) {
    if (!ImGui::IsItemHovered()) return;
    ImGuiIO& io = ImGui::GetIO();
    if (is_3d(p.name)) {
      OrbitCamera cam = model.camera();
      bool ch = false;
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
        cam.azimuth -= io.MouseDelta.x * 0.01;
        cam.elevation += io.MouseDelta.y * 0.01;
        ch = io.MouseDelta.x != 0 || io.MouseDelta.y != 0;
      }
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Right) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle)) {
        const Rigid3 cam_from_world = cam.camera_from_world();
        const Eigen::Matrix3d world_from_cam = cam_from_world.rotation.conjugate().toRotationMatrix();
        const double k = cam.distance * 2 * std::tan(cam.vertical_fov / 2) / std::max(1.0f, p.image_size.y);
        // Camera +X right, +Y down: dragging right moves the scene right (the POI left).
        cam.point_of_interest += world_from_cam * Eigen::Vector3d(-io.MouseDelta.x * k, -io.MouseDelta.y * k, 0);
        ch = true;
      }
      if (io.MouseWheel != 0) {
        cam.distance *= std::exp(-0.1 * io.MouseWheel);
        ch = true;
      }
      if (ch) model.set_camera(cam);
    }
    if (ImGui::IsMouseReleased(ImGuiMouseButton_Left) && io.MouseDragMaxDistanceSqr[0] < 9) {
      const double fx = (io.MousePos.x - p.image_min.x) / std::max(1.0f, p.image_size.x);
      const double fy = (io.MousePos.y - p.image_min.y) / std::max(1.0f, p.image_size.y);
      pick_at(p, fx, fy);
    }
  }

  bool frame() {
    const Clock::time_point t0 = Clock::now();
    window.poll_events();
    if (window.should_close()) quit = true;
    try {
      model.update();
      run_script();
    } catch (const std::exception& e) {
      model.set_error(e.what());
    }
    const std::uint64_t csig = model.signature(kCameraInput);
    if (csig != last_camera_sig) last_camera_change = Clock::now(), last_camera_sig = csig;

    ImGui::SetCurrentContext(imgui);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    try {
      keyboard();
      for (auto& p : panels) p->window = nullptr;
      control_panel();
      panel_windows();
      help_panel();
    } catch (const std::exception& e) {
      model.set_error(e.what());  // the frame still ends cleanly below
    }
    ImGui::Render();
    cull_occluded_panels();
    const Eigen::Vector2i fb = window.framebuffer_size();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, fb.x(), fb.y());
    glClearColor(0.08f, 0.08f, 0.09f, 1);
    glClear(GL_COLOR_BUFFER_BIT);  // ImGui draws without depth
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!pending_window_shots.empty() || want_window_shot) {
      last_window = read_window();
      for (const std::string& path : pending_window_shots) try {
          save_png(last_window, path);
          log.push_back("wrote " + path);
        } catch (const std::exception& e) {
          model.set_error(e.what());
        }
      pending_window_shots.clear();
      want_window_shot = false;
    }
    window.swap_buffers();
    ImGuiIO& io = ImGui::GetIO();
    if (io.WantSaveIniSettings) {
      save_layout();
      io.WantSaveIniSettings = false;
    }
    ++frames;
    frame_ms = 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
    if (opt.max_frames > 0 && frames >= opt.max_frames) quit = true;
    return !quit;
  }
};

ViewerApp::ViewerApp(ViewerModel& model, ViewerAppOptions options)
    : impl_(std::make_unique<Impl>(model, std::move(options))) {}
ViewerApp::~ViewerApp() = default;

int ViewerApp::run() {
  while (impl_->frame()) {
  }
  return impl_->script_failed ? 1 : 0;
}
bool ViewerApp::frame() { return impl_->frame(); }

std::vector<PanelInfo> ViewerApp::panels() const {
  std::vector<PanelInfo> out;
  for (const auto& p : impl_->panels) {
    const ImVec2 s = ImGui::GetIO().DisplayFramebufferScale;
    out.push_back({p->name, p->visible, static_cast<int>(std::lround(p->image_min.x * s.x)),
                   static_cast<int>(std::lround(p->image_min.y * s.y)), p->target.width, p->target.height, p->renders,
                   p->error});
  }
  return out;
}

void ViewerApp::set_panel_visible(const std::string& name, bool visible) {
  if (Panel* p = impl_->find(name)) p->visible = visible;
}
int ViewerApp::frames() const { return impl_->frames; }
cv::Mat ViewerApp::screenshot_window() {
  impl_->want_window_shot = true;
  impl_->frame();
  return impl_->last_window;
}
cv::Mat ViewerApp::screenshot_panel(const std::string& name) { return impl_->read_panel(name); }
const std::vector<std::string>& ViewerApp::script_log() const { return impl_->log; }
void ViewerApp::set_moving(bool moving) { impl_->forced = moving ? 1 : 0; }

}  // namespace mv::viewer
