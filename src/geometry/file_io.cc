#include "geometry/file_io.h"

#include <fstream>
#include <sstream>
#include <system_error>
#include <unistd.h>

#include "geometry/error.h"

namespace mv {
namespace fs = std::filesystem;

void require_readable_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, "no such file");
  if (fs::is_directory(st)) throw InputError(path, "is a directory, expected a file");
  if (!fs::is_regular_file(st)) throw InputError(path, "is not a regular file");
  if (fs::file_size(path, ec) == 0) throw InputError(path, "is empty");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be opened for reading");
}

std::string read_file(const std::string& path) {
  require_readable_file(path);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(path, "read failed");
  return s.str();
}

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const fs::path target(path);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) throw InputError(path, "directory " + parent.string() + " does not exist");
  if (fs::is_directory(target, ec)) throw InputError(path, "is a directory, cannot write a file there");
  std::string tmp_name = ".";  // built step by step: GCC 12 warns falsely (-Wrestrict) on a + chain here
  tmp_name += target.filename().string();
  tmp_name += ".tmp";
  tmp_name += std::to_string(::getpid());
  const std::string tmp = (parent / tmp_name).string();
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, target, ec);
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

}  // namespace mv
