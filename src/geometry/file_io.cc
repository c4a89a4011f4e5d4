#include "geometry/file_io.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <system_error>

#include "geometry/error.h"

namespace mv {
namespace fs = std::filesystem;

namespace {

const char* file_type_text(fs::file_type t) {
  switch (t) {
    case fs::file_type::directory: return "a directory";
    case fs::file_type::character: return "a character device";
    case fs::file_type::block: return "a block device";
    case fs::file_type::fifo: return "a FIFO";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

// The pid in ".<name>.tmp<pid>", or 0.
pid_t temporary_pid(const std::string& file_name, const std::string& target_name) {
  const std::string prefix = "." + target_name + ".tmp";
  if (file_name.size() <= prefix.size() || file_name.compare(0, prefix.size(), prefix) != 0) return 0;
  pid_t pid = 0;
  for (std::size_t i = prefix.size(); i < file_name.size(); ++i) {
    const char c = file_name[i];
    if (c < '0' || c > '9' || pid > 1'000'000'000) return 0;
    pid = pid * 10 + (c - '0');
  }
  return pid;
}

}  // namespace

std::string size_text(std::uintmax_t bytes) {
  char buf[32];
  if (bytes >= (std::uintmax_t{1} << 30)) std::snprintf(buf, sizeof buf, "%.1f GB", bytes / double(1 << 30));
  else if (bytes >= (std::uintmax_t{1} << 20)) std::snprintf(buf, sizeof buf, "%.1f MB", bytes / double(1 << 20));
  else std::snprintf(buf, sizeof buf, "%ju bytes", bytes);
  return buf;
}

std::uintmax_t require_readable_file(const std::string& path, std::uintmax_t max_bytes) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, "no such file");
  if (fs::is_directory(st)) throw InputError(path, "is a directory, expected a file");
  if (!fs::is_regular_file(st)) throw InputError(path, std::string("is ") + file_type_text(st.type()) + ", expected a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path, "cannot read its size: " + ec.message());
  if (size == 0) throw InputError(path, "is empty");
  if (size > max_bytes)
    throw InputError(path, "is " + size_text(size) + ", more than the " + size_text(max_bytes) +
                               " limit for this kind of file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be opened for reading");
  return size;
}

std::string read_file(const std::string& path, std::uintmax_t max_bytes) {
  const std::uintmax_t size = require_readable_file(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  std::string data(static_cast<std::size_t>(size), '\0');
  in.read(data.data(), static_cast<std::streamsize>(size));
  // A file that shrank while being read is cut to what was there.
  data.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw InputError(path, "read failed");
  if (data.empty()) throw InputError(path, "is empty");
  return data;
}

std::string temporary_name(const std::string& path) {
  const fs::path target(path);
  std::string name = ".";  // built step by step: GCC 12 warns falsely (-Wrestrict) on a + chain here
  name += target.filename().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  return (target.has_parent_path() ? target.parent_path() / name : fs::path(name)).string();
}

bool is_temporary_name(const std::string& file_name) {
  if (file_name.size() < 6 || file_name[0] != '.') return false;
  const std::size_t at = file_name.rfind(".tmp");
  if (at == std::string::npos || at == 0 || at + 4 == file_name.size()) return false;
  for (std::size_t i = at + 4; i < file_name.size(); ++i)
    if (file_name[i] < '0' || file_name[i] > '9') return false;
  return true;
}

void remove_stale_temporaries(const std::string& path) {
  const fs::path target(path);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string name = target.filename().string();
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const pid_t pid = temporary_pid(it->path().filename().string(), name);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // its writer may still run
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

void require_replaceable(const std::string& path) {
  const fs::path target(path);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) throw InputError(path, "directory " + parent.string() + " does not exist");
  const fs::file_status st = fs::symlink_status(target, ec);
  if (fs::is_directory(st)) throw InputError(path, "is a directory, cannot write a file there");
  if (fs::exists(st) && !fs::is_regular_file(st) && !fs::is_symlink(st))
    throw InputError(path, std::string("exists and is ") + file_type_text(st.type()) + "; refusing to replace it");
  if (fs::is_symlink(st)) {
    const fs::file_status to = fs::status(target, ec);
    if (fs::exists(to) && !fs::is_regular_file(to))
      throw InputError(path, std::string("is a link to ") + file_type_text(to.type()) + "; refusing to replace it");
  }
}

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  require_replaceable(path);
  remove_stale_temporaries(path);
  const std::string tmp = temporary_name(path);
  std::error_code ec;
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path, "cannot write: " + ec.message());
  }
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, "cannot open for writing");
    out << contents;
    out.close();
    if (!out) throw InputError(path, "write failed (disk full?)");
  });
}

void require_output_distinct(const std::string& output, const std::vector<std::string>& inputs, const std::string& what) {
  std::error_code ec;
  const fs::file_status st = fs::status(output, ec);
  if (fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st))
    throw InputError(output, what, std::string("exists and is ") + file_type_text(st.type()) + "; refusing to replace it");
  if (!fs::exists(st)) return;
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    std::error_code e2;
    if (fs::equivalent(output, in, e2) && !e2)
      throw InputError(output, what, "is also an input of this run (" + in + "); choose another output");
  }
}

}  // namespace mv
