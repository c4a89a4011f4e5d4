#include "gl/context.h"

#include <dlfcn.h>
#include <link.h>
#include <epoxy/egl.h>
#include <epoxy/gl.h>
// GLFW after epoxy, and without its own GL header, so the two loaders do not clash.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <array>
#include <cstdio>

#include "geometry/error.h"

namespace mv {
namespace {

[[noreturn]] void fail(const std::string& what) { throw InputError("<gl>", "", what); }

std::string egl_error_text() {
  std::array<char, 16> buf{};
  std::snprintf(buf.data(), buf.size(), "0x%04x", static_cast<unsigned>(eglGetError()));
  return buf.data();
}

std::string gl_description() {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(renderer ? renderer : "?") + "; " + (version ? version : "?");
}

void require_gl_33(const std::string& prefix) {
  if (epoxy_gl_version() < 33) fail(prefix + "OpenGL " + std::to_string(epoxy_gl_version()) + " < 3.3 core");
}

// Keeps the window system's GL driver modules loaded after glfwTerminate. Mesa's DRI
// drivers keep allocations for the process's life by design; once unloaded, leak
// checkers can no longer name the module those allocations came from (so the Mesa
// suppressions in scripts/lsan.supp cannot match) and a later window reloads the driver.
void pin_gl_driver_modules() {
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void*) {
        const std::string path = info->dlpi_name ? info->dlpi_name : "";
        if (path.find("_dri.so") != std::string::npos || path.find("libGLX_mesa") != std::string::npos ||
            path.find("libgallium") != std::string::npos) {
          // RTLD_NOLOAD: only takes a reference on what is already there.
          dlopen(path.c_str(), RTLD_LAZY | RTLD_NOLOAD | RTLD_NODELETE);
        }
        return 0;
      },
      nullptr);
}

}  // namespace

struct HeadlessContext::Impl {
  // libEGL stays loaded for the context's life: epoxy aborts the process when it cannot
  // find libEGL, so we check it is loadable before the first EGL call and hold it.
  struct Unload {
    void operator()(void* handle) const { dlclose(handle); }
  };
  std::unique_ptr<void, Unload> libegl;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string description;

  ~Impl() {
    if (context != EGL_NO_CONTEXT) {
      if (eglGetCurrentContext() == context) eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
      eglReleaseThread();
    }
    // No eglTerminate: an EGLDisplay is shared by every context in the process made
    // from the same platform display, so terminating it here would pull the display
    // out from under other live HeadlessContexts (EGL_KHR_display_reference, which
    // would make it reference-counted, is not in Mesa 22).
  }

  // Tries to initialise `dpy` and make a 3.3 core context current on it without a
  // surface. Returns "" on success, else why not.
  std::string try_display(EGLDisplay dpy) {
    if (dpy == EGL_NO_DISPLAY) return "no display";
    EGLint major = 0, minor = 0;
    if (!eglInitialize(dpy, &major, &minor)) return "eglInitialize failed " + egl_error_text();
    if (!epoxy_has_egl_extension(dpy, "EGL_KHR_surfaceless_context"))
      return "display lacks EGL_KHR_surfaceless_context";
    if (!eglBindAPI(EGL_OPENGL_API)) return "eglBindAPI(OpenGL) failed " + egl_error_text();
    const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                                     EGL_BLUE_SIZE, 8, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    const bool no_config = epoxy_has_egl_extension(dpy, "EGL_KHR_no_config_context");
    if (!eglChooseConfig(dpy, config_attribs, &config, 1, &configs) || configs < 1) {
      if (!no_config) return "no OpenGL-renderable EGL config";
      config = EGL_NO_CONFIG_KHR;
    }
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                      EGL_NONE};
    EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, context_attribs);
    if (ctx == EGL_NO_CONTEXT) return "eglCreateContext(3.3 core) failed " + egl_error_text();
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
      const std::string why = "eglMakeCurrent(surfaceless) failed " + egl_error_text();
      eglDestroyContext(dpy, ctx);
      return why;
    }
    display = dpy;
    context = ctx;
    return "";
  }
};

HeadlessContext::HeadlessContext() : impl_(std::make_unique<Impl>()) {
  impl_->libegl.reset(dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL));
  if (!impl_->libegl) fail("no EGL display: libEGL.so.1 cannot be loaded");

  // Every attempt's reason goes into the message, so a failure says what was tried.
  std::string tried;
  const auto attempt = [&](const std::string& name, EGLDisplay dpy) {
    const std::string why = impl_->try_display(dpy);
    if (!why.empty()) tried += " [" + name + ": " + why + "]";
    return why.empty();
  };
  bool made = false;
  if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless"))
    made = attempt("surfaceless",
                   eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr));
  else
    tried += " [surfaceless: EGL_MESA_platform_surfaceless not offered]";
  if (!made) {
    if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration") &&
        epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_device")) {
      std::array<EGLDeviceEXT, 8> devices{};
      EGLint count = 0;
      if (!eglQueryDevicesEXT(static_cast<EGLint>(devices.size()), devices.data(), &count)) count = 0;
      if (count == 0) tried += " [device: none enumerated]";
      for (EGLint i = 0; i < count && !made; ++i)
        made = attempt("device " + std::to_string(i),
                       eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr));
    } else {
      tried += " [device: EGL_EXT_device_enumeration not offered]";
    }
  }
  if (!made) fail("no EGL display:" + tried);
  require_gl_33("no EGL display: context gives ");
  impl_->description = gl_description();
}

HeadlessContext::~HeadlessContext() = default;

void HeadlessContext::make_current() const {
  if (eglGetCurrentContext() == impl_->context) return;
  if (!eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context))
    fail("eglMakeCurrent failed " + egl_error_text());
}

const std::string& HeadlessContext::description() const { return impl_->description; }

WindowContext::Library::Library() {
  if (!glfwInit()) {
    const char* why = nullptr;
    glfwGetError(&why);
    fail(std::string("no window: glfwInit failed: ") + (why ? why : "unknown reason"));
  }
}

WindowContext::Library::~Library() { glfwTerminate(); }

void WindowContext::DestroyWindow::operator()(GLFWwindow* w) const { glfwDestroyWindow(w); }

WindowContext::WindowContext(int width, int height, const std::string& title, bool visible) {
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_DEPTH_BITS, 24);
  window_.reset(glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr));
  if (!window_) {
    const char* why = nullptr;
    glfwGetError(&why);
    fail(std::string("no window: glfwCreateWindow(3.3 core) failed: ") + (why ? why : "unknown reason"));
  }
  glfwMakeContextCurrent(window_.get());
  pin_gl_driver_modules();
  require_gl_33("no window: context gives ");
}

WindowContext::~WindowContext() = default;

void WindowContext::make_current() const { glfwMakeContextCurrent(window_.get()); }
void WindowContext::swap_buffers() const { glfwSwapBuffers(window_.get()); }
void WindowContext::poll_events() const { glfwPollEvents(); }
bool WindowContext::should_close() const { return glfwWindowShouldClose(window_.get()); }

Eigen::Vector2i WindowContext::framebuffer_size() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_.get(), &w, &h);
  return {w, h};
}

}  // namespace mv
