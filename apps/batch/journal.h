// apps/batch/journal.h
// The batch's journal (RESULTS/journal.jsonl): one JSON object per line, appended and
// flushed to the disk (fsync) per frame, so that a run killed at any moment keeps every
// frame it finished and a rerun of the same command skips them ("nothing lost, nothing
// twice"). Line 1 is the header: the task and its options, so a rerun with other options
// is refused rather than mixed in. Every further line is one frame's record, with its
// "id" (batch/dataset.h). Records are appended in the order frames finish; the result
// files put them in the data set's order.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <istream>
#include <map>
#include <mutex>
#include <string>

namespace mv::batch {

// Reads a journal from `in`: calls on_header once with line 1, then on_record(record,
// byte offset of its line) for every whole record line. A last line without its newline,
// or that does not parse (a write cut short), is the torn tail: left out. Returns the
// bytes up to the end of the last whole line. Throws InputError(path, "line N", ...)
// for a damaged journal: a line before the last that is not a JSON object with a string
// "id", a header that is not an object, or a line over 16 MiB.
std::uint64_t read_journal(std::istream& in, const std::string& path, const std::function<void(const nlohmann::json&)>& on_header,
                           const std::function<void(const nlohmann::json&, std::uint64_t)>& on_record);

class Journal {
 public:
  // Opens `path`, creating it with `header` as line 1, or reading what an earlier run
  // wrote: its torn tail is cut off, and a header other than `header` is refused
  // (InputError(path, "header", ...): the results were made with another task or options).
  Journal(const std::string& path, const nlohmann::json& header);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // The frames an earlier run finished (ok or failed), by id: their lines' byte offsets.
  const std::map<std::string, std::uint64_t>& done() const { return done_; }
  // Appends one record (it must have a string "id") as one line, and syncs it to the
  // disk before returning. Thread-safe.
  void append(const nlohmann::json& record);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mutex_;
  std::map<std::string, std::uint64_t> done_;
};

}  // namespace mv::batch
