// fuzz/fuzz_support.h
// What the harnesses share: a per-process temporary folder for readers that take a
// path, and an optional note of each rejected input (the harness's own flag
// -mv_verbose=1, taken out of argv before libFuzzer reads it), so a seed corpus can be
// checked for inputs the reader accepts.
//
// A harness catches mv::InputError only, the reader's documented way to refuse an
// input; any other exception, a crash, a sanitizer report, a leak, a hang (-timeout)
// or a blow-up of memory (-rss_limit_mb / -malloc_limit_mb) is a libFuzzer finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "geometry/error.h"

namespace mv_fuzz {

namespace detail {
inline char g_dir[4096];  // plain storage: still valid when the atexit handler runs

inline void remove_dir() {
  if (g_dir[0] == '\0') return;
  std::error_code ec;
  std::filesystem::remove_all(g_dir, ec);
  g_dir[0] = '\0';
}
}  // namespace detail

// "$TMPDIR/mv-fuzz.<pid>.XXXXXX" (TMPDIR defaults to /tmp), made on first use with
// mkdtemp and removed at normal exit. libFuzzer leaves through _exit after a finding,
// so scripts/fuzz.sh also removes /tmp/mv-fuzz.<pid>.* once the harness has ended.
inline const char* temp_dir() {
  if (detail::g_dir[0] == '\0') {
    const char* base = std::getenv("TMPDIR");
    const std::string tmpl = std::string(base && *base ? base : "/tmp") + "/mv-fuzz." + std::to_string(getpid()) + ".XXXXXX";
    if (tmpl.size() >= sizeof(detail::g_dir)) std::abort();
    std::memcpy(detail::g_dir, tmpl.c_str(), tmpl.size() + 1);
    if (mkdtemp(detail::g_dir) == nullptr) {
      std::perror("fuzz: mkdtemp");
      std::abort();
    }
    std::atexit(detail::remove_dir);
  }
  return detail::g_dir;
}

// Writes the input to <temp_dir>/<name> (replacing it) and returns the path. The
// name carries the extension the reader dispatches on ("input.ply").
inline std::string write_input(const uint8_t* data, size_t size, const std::string& name) {
  const std::string path = std::string(temp_dir()) + "/" + name;
  // Removed first rather than truncated: ext4 flushes a file truncated and rewritten at
  // close (auto_da_alloc), which made every run wait on the disk (30x slower in /tmp).
  ::unlink(path.c_str());
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    std::perror("fuzz: cannot write the input file");
    std::abort();
  }
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  if (std::fclose(f) != 0) std::abort();
  return path;
}

inline bool& verbose() {
  static bool on = false;
  return on;
}

// With -mv_verbose=1, prints why an input was refused.
inline void rejected(const mv::InputError& e) {
  if (verbose()) std::fprintf(stderr, "fuzz: InputError: %s\n", e.what());
}

// With -mv_verbose=1, says that an input was accepted (seed checking).
inline void accepted(const char* what) {
  if (verbose()) std::fprintf(stderr, "fuzz: accepted: %s\n", what);
}

}  // namespace mv_fuzz

// libFuzzer calls this once with the command line: -mv_verbose=1 is the harness's own
// flag, removed so that libFuzzer does not warn about it. (One harness source per binary
// includes this header.)
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  int kept = 0;
  for (int i = 0; i < *argc; ++i) {
    if (std::strcmp((*argv)[i], "-mv_verbose=1") == 0) mv_fuzz::verbose() = true;
    else (*argv)[kept++] = (*argv)[i];
  }
  *argc = kept;
  return 0;
}
