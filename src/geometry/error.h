// geometry/error.h
// The one exception type ModelView throws at I/O and validation boundaries.
// It carries where the problem is (file, and optionally the key or line in it)
// so the command line can print `error: <file>: <what>` and exit 2, and the
// viewer can show the same text and keep its last good scene.
#pragma once

#include <stdexcept>
#include <string>

namespace mv {

class InputError : public std::runtime_error {
 public:
  // file: the path the user gave (or a name like "<command line>");
  // key: YAML key path ("sensors[1].intrinsics.su"), a line ("line 12"), or empty.
  InputError(std::string file, std::string key, std::string what);
  InputError(std::string file, std::string what) : InputError(std::move(file), "", std::move(what)) {}

  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, key_, problem_;
};

}  // namespace mv
