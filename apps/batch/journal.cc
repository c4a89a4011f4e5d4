#include "apps/batch/journal.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

#include "geometry/error.h"

namespace mv::batch {

std::uint64_t read_journal(std::istream& in, const std::string& path, const std::function<void(const nlohmann::json&)>& on_header,
                           const std::function<void(const nlohmann::json&, std::uint64_t)>& on_record) {
  constexpr std::size_t kMaxLine = 16u << 20;
  std::uint64_t offset = 0, good = 0;
  std::string line;
  std::size_t n = 0;
  // A line is only judged once the next is known to exist: a bad last line is a torn
  // write, a bad line before it damage.
  std::optional<std::pair<std::string, std::uint64_t>> pending;  // a whole line (newline seen) not yet judged
  const auto judge = [&](const std::string& text, std::uint64_t at, bool last) -> bool {
    const std::string key = "line " + std::to_string(n);
    nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    const bool header = n == 1;
    const bool ok = j.is_object() && (header || (j.contains("id") && j["id"].is_string()));
    if (!ok) {
      if (last) return false;
      throw InputError(path, key, header ? "the header is not a JSON object" : "is not a frame record (a JSON object with a string \"id\")");
    }
    if (header) on_header(j);
    else on_record(j, at);
    return true;
  };
  while (true) {
    line.clear();
    char c = 0;
    bool newline = false;
    while (in.get(c)) {
      if (c == '\n') {
        newline = true;
        break;
      }
      if (line.size() >= kMaxLine) throw InputError(path, "line " + std::to_string(n + 1), "is longer than 16 MiB");
      line += c;
    }
    if (!newline) break;  // end of input: what is in `line` is a torn tail (or nothing)
    if (pending) {
      if (!judge(pending->first, pending->second, false)) break;
      good = offset;
    }
    ++n;
    pending = std::make_pair(line, offset);
    offset += line.size() + 1;
  }
  if (pending && judge(pending->first, pending->second, true)) good = offset;
  return good;
}

Journal::Journal(const std::string& path, const nlohmann::json& header) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path, "journal", std::string("cannot be opened for writing: ") + std::strerror(errno));
  // One writer at a time: a second batch on the same results (or ranks started without
  // --mpi) is refused, not mixed in. The lock goes with the process, so a killed run
  // leaves none behind.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw InputError(path, "journal", "is being written by another batch (one still running on these results?)");
  }
  std::uint64_t good = 0;
  bool have_header = false;
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "journal", "cannot be read");
    good = read_journal(
        in, path,
        [&](const nlohmann::json& h) {
          have_header = true;
          if (h != header)
            throw InputError(path, "header",
                             "was written by a batch with another task or options; give another --out, or remove " + path);
        },
        [&](const nlohmann::json& r, std::uint64_t at) { done_[r["id"].get<std::string>()] = at; });
  } catch (...) {
    ::close(fd_);
    throw;
  }
  // Cut a torn tail (an earlier run killed mid-write) so the next record starts a line.
  if (!have_header) done_.clear(), good = 0;
  const std::string first = have_header ? std::string() : header.dump() + "\n";
  if (::ftruncate(fd_, static_cast<off_t>(good)) != 0 || ::lseek(fd_, 0, SEEK_END) < 0 ||
      (!first.empty() && (::write(fd_, first.data(), first.size()) != static_cast<ssize_t>(first.size()) || ::fsync(fd_) != 0))) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw InputError(path, "journal", "cannot be written: " + why);
  }
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::append(const nlohmann::json& record) {
  const std::string line = record.dump() + "\n";
  std::lock_guard lock(mutex_);
  std::size_t written = 0;
  while (written < line.size()) {
    const ssize_t w = ::write(fd_, line.data() + written, line.size() - written);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw InputError(path_, "journal", std::string("cannot be written: ") + std::strerror(errno));
    written += static_cast<std::size_t>(w);
  }
  if (::fsync(fd_) != 0) throw InputError(path_, "journal", std::string("cannot be synced: ") + std::strerror(errno));
}

}  // namespace mv::batch
