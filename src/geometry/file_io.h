// geometry/file_io.h
// File checks and atomic writes shared by every layer that reads or writes files.
// Errors are InputError naming the file.
//
// Limits before work: every read checks the file's size before reading it, so a
// hostile (or sparse, or device) file is refused at once rather than read whole.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace mv {

// Default size limit of read_file and require_readable_file (bytes). Readers with
// smaller natural inputs (scenes, palettes, scripts) pass their own.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{256} << 20;

// Throws InputError(path, ...) unless `path` names an existing, readable, regular,
// non-empty file of at most `max_bytes` ("no such file", "is a directory", "is empty",
// "is 3.0 GB, more than the 256 MB limit for this kind of file"). Returns its size.
std::uintmax_t require_readable_file(const std::string& path, std::uintmax_t max_bytes = kMaxInputFileBytes);

// Reads a whole file; same checks as require_readable_file.
std::string read_file(const std::string& path, std::uintmax_t max_bytes = kMaxInputFileBytes);

// "1.5 MB": a byte count for messages.
std::string size_text(std::uintmax_t bytes);

// Writes by calling `write(tmp_path)` for a temporary file beside `path` and then
// renaming it over `path`, so a reader never sees half a file and a failure leaves
// any old file untouched. Throws InputError(path, ...) on failure (the temporary is
// removed), when the parent directory does not exist, and when `path` exists and is
// not a regular file (a directory, device, FIFO or socket is never replaced).
// Temporaries are named temporary_name(path); stale ones (their process is gone)
// are removed first, so killed runs do not pile them up.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);
// The checks write_atomically makes before writing: the parent folder exists and
// `path` is absent or a regular file (or a link to one). Throws InputError(path, ...).
void require_replaceable(const std::string& path);
void write_file_atomically(const std::string& path, const std::string& contents);

// ".<name>.tmp<pid>" beside `path`: the one pattern of ModelView's temporaries.
std::string temporary_name(const std::string& path);
// True for a file name made by temporary_name (any pid).
bool is_temporary_name(const std::string& file_name);
// Removes temporaries of `path` (files or folders) left by processes that no longer run.
void remove_stale_temporaries(const std::string& path);

// Throws InputError(output, ...) when `output` exists and is not a regular file, or
// when it names the same file as one of `inputs` (after resolving links and "..";
// inputs that do not exist are skipped). `what` names the output in the message
// ("--out"). Call before any work, so no input is ever overwritten.
void require_output_distinct(const std::string& output, const std::vector<std::string>& inputs,
                             const std::string& what = "output");

}  // namespace mv
