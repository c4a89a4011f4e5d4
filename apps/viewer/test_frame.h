// apps/viewer/test_frame.h
// Test support: one simulated Fort Carson frame on disk (sim/), made once per test
// binary, and an Xvfb server of the test's own for window tests.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "sim/frame_directory.h"
#include "sim/simulate.h"

namespace mv::viewer::testing {

// scene.yaml of a simulated frame (default SimOptions: APC at 100 m, heading 30 deg).
inline const std::string& simulated_scene() {
  static const std::string path = [] {
    const auto dir = std::filesystem::temp_directory_path() / ("mv_viewer_test_frame_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    write_frame_directory(simulate_frame(SimOptions{}, "<test>"), dir.string());
    return (dir / "scene.yaml").string();
  }();
  return path;
}

inline std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("mv_viewer_" + std::to_string(::getpid()) + "_" + name)).string();
}

// Starts `Xvfb :N` on the first free display number from 90 and points DISPLAY at it;
// stops it on destruction. ok() is false when Xvfb is not installed or did not start.
class Xvfb {
 public:
  Xvfb() {
    const char* candidates[] = {"/usr/bin/Xvfb", "/usr/local/bin/Xvfb"};
    std::string exe;
    for (const char* c : candidates)
      if (std::filesystem::exists(c)) exe = c;
    if (exe.empty()) return;
    for (int n = 90; n < 160; ++n) {
      const std::string sock = "/tmp/.X11-unix/X" + std::to_string(n), lock = "/tmp/.X" + std::to_string(n) + "-lock";
      if (std::filesystem::exists(sock) || std::filesystem::exists(lock)) continue;
      const std::string disp = ":" + std::to_string(n);
      pid_ = ::fork();
      if (pid_ == 0) {
        ::execl(exe.c_str(), exe.c_str(), disp.c_str(), "-screen", "0", "1920x1200x24", "-nolisten", "tcp",
                static_cast<char*>(nullptr));
        ::_exit(127);
      }
      for (int i = 0; i < 100 && !std::filesystem::exists(sock); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      int status = 0;
      if (std::filesystem::exists(sock) && ::waitpid(pid_, &status, WNOHANG) == 0) {
        ::setenv("DISPLAY", disp.c_str(), 1);
        ok_ = true;
        return;
      }
      stop();
    }
  }
  ~Xvfb() { stop(); }
  Xvfb(const Xvfb&) = delete;
  Xvfb& operator=(const Xvfb&) = delete;
  bool ok() const { return ok_; }

 private:
  void stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    pid_ = -1;
    ok_ = false;
  }
  pid_t pid_ = -1;
  bool ok_ = false;
};

}  // namespace mv::viewer::testing
