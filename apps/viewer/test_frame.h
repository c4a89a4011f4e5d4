// apps/viewer/test_frame.h
// Test support: one simulated Fort Carson frame on disk (sim/), made once per test
// binary, and an Xvfb server of the test's own for window tests.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "sim/frame_directory.h"
#include "sim/simulate.h"

namespace mv::viewer::testing {

// scene.yaml of a simulated frame (default SimOptions: APC at 100 m, heading 30 deg),
// made once per test process in a folder removed when the process exits.
inline const std::string& simulated_scene() {
  struct FrameFolder {
    std::filesystem::path dir = std::filesystem::temp_directory_path() / ("mv_viewer_test_frame_" + std::to_string(::getpid()));
    ~FrameFolder() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  static const FrameFolder folder;
  static const std::string path = [] {
    std::filesystem::remove_all(folder.dir);
    write_frame_directory(simulate_frame(SimOptions{}, "<test>"), folder.dir.string());
    return (folder.dir / "scene.yaml").string();
  }();
  return path;
}

// A file name in the temporary folder for this test process; the file is removed when
// the process exits.
inline std::string temp_path(const std::string& name) {
  struct Removed {
    std::vector<std::string> paths;
    ~Removed() {
      for (const std::string& p : paths) {
        std::error_code ec;
        std::filesystem::remove(p, ec);
      }
    }
  };
  static Removed removed;
  const std::string path =
      (std::filesystem::temp_directory_path() / ("mv_viewer_" + std::to_string(::getpid()) + "_" + name)).string();
  removed.paths.push_back(path);
  return path;
}

// Starts an Xvfb on a display number it picks itself (-displayfd: the server takes the
// first free one under its own lock and reports it, so tests run in parallel never
// share or race for a number) and points DISPLAY at it; stops it on destruction. ok()
// is false when Xvfb is not installed or did not start within 10 s.
class Xvfb {
 public:
  Xvfb() {
    const char* candidates[] = {"/usr/bin/Xvfb", "/usr/local/bin/Xvfb"};
    std::string exe;
    for (const char* c : candidates)
      if (std::filesystem::exists(c)) exe = c;
    if (exe.empty()) return;
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::close(fds[0]);
      const std::string fd = std::to_string(fds[1]);
      ::execl(exe.c_str(), exe.c_str(), "-displayfd", fd.c_str(), "-screen", "0", "1920x1200x24", "-nolisten", "tcp",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    std::string number;
    pollfd p{fds[0], POLLIN, 0};
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline && number.find('\n') == std::string::npos) {
      if (::poll(&p, 1, 100) <= 0) continue;
      char buf[16];
      const ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n <= 0) break;
      number.append(buf, static_cast<std::size_t>(n));
    }
    ::close(fds[0]);
    int status = 0;
    if (pid_ > 0 && number.find('\n') != std::string::npos && ::waitpid(pid_, &status, WNOHANG) == 0) {
      const std::string disp = ":" + number.substr(0, number.find('\n'));
      ::setenv("DISPLAY", disp.c_str(), 1);
      ok_ = true;
      return;
    }
    stop();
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
