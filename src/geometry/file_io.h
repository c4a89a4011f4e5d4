// geometry/file_io.h
// File checks and atomic writes shared by every layer that reads or writes files.
// Errors are InputError naming the file.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace mv {

// Throws InputError(path, ...) unless `path` names an existing, readable, regular,
// non-empty file ("no such file", "is a directory", "is empty").
void require_readable_file(const std::string& path);

// Reads a whole file; same checks as require_readable_file.
std::string read_file(const std::string& path);

// Writes by calling `write(tmp_path)` for a temporary file beside `path` and then
// renaming it over `path`, so a reader never sees half a file and a failure leaves
// any old file untouched. Throws InputError(path, ...) on failure (the temporary is
// removed). The parent directory must exist.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace mv
