// gl/context.h
// OpenGL 3.3 core contexts for the renderer: one without any display (tests, PNG
// export, batch jobs) and one in a GLFW window (the interactive viewer).
//
// A context is current on one thread at a time; call make_current() on the thread that
// renders. Every failure to make a context throws InputError("<gl>", "", what) with the
// reason — never aborts — so callers (and tests) can report or skip.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

struct GLFWwindow;

namespace mv {

// EGL without a surface: EGL_MESA_platform_surfaceless first, then the first EGL device
// (EGL_EXT_device_enumeration) that gives a 3.3 core context. Render into your own
// framebuffer object; there is no default framebuffer. Current after construction.
class HeadlessContext {
 public:
  // Throws InputError("<gl>", "", "no EGL display: ...") when EGL, a display, a 3.3 core
  // context or surfaceless make-current is unavailable.
  HeadlessContext();
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  void make_current() const;
  // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits); 4.5 (Core Profile) Mesa 22.3.6".
  const std::string& description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A GLFW window with a 3.3 core context, current after construction. Draw with
// Renderer::draw into its default framebuffer (bound as framebuffer 0). GLFW is process
// state: keep at most one WindowContext alive at a time (its destructor terminates GLFW).
class WindowContext {
 public:
  // width, height: requested window size in screen coordinates. Throws
  // InputError("<gl>", "", "no window: ...") when GLFW cannot start (e.g. no DISPLAY) or
  // cannot make the window.
  WindowContext(int width, int height, const std::string& title, bool visible = true);
  ~WindowContext();
  WindowContext(const WindowContext&) = delete;
  WindowContext& operator=(const WindowContext&) = delete;

  void make_current() const;
  void swap_buffers() const;
  void poll_events() const;
  bool should_close() const;
  // Size of the default framebuffer in pixels (differs from the window size on HiDPI).
  Eigen::Vector2i framebuffer_size() const;
  // The GLFW handle, for input callbacks and the ImGui backend; owned by this object.
  GLFWwindow* glfw_window() const { return window_.get(); }

 private:
  // glfwInit in the constructor, glfwTerminate in the destructor; declared before the
  // window so it outlives it.
  struct Library {
    Library();
    ~Library();
    Library(const Library&) = delete;
    Library& operator=(const Library&) = delete;
  };
  struct DestroyWindow {
    void operator()(GLFWwindow* w) const;
  };
  Library glfw_;
  std::unique_ptr<GLFWwindow, DestroyWindow> window_;
};

}  // namespace mv
