// sensor/test_files.h (tests only)
// A scratch directory per test, removed afterwards, and byte-level file helpers.
#pragma once

#include <gtest/gtest.h>

#include "geometry/error.h"

#include <filesystem>
#include <fstream>
#include <string>

namespace mv::testing_files {

// The InputError that f() throws (a test failure when it throws none), to check its
// file, key and message.
template <class F>
InputError catch_input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError thrown";
  return InputError("", "");
}

class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::path(::testing::TempDir()) /
            ("mv_sensor_" + std::string(info->test_suite_name()) + "_" + info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// Keeps the first `fraction` of a file, as an interrupted copy would.
inline void truncate_file(const std::string& path, double fraction) {
  const std::string all = bytes_of(path);
  write_bytes(path, all.substr(0, static_cast<std::size_t>(all.size() * fraction)));
}

}  // namespace mv::testing_files
