#include "geometry/error.h"

namespace mv {
namespace {
std::string compose(const std::string& file, const std::string& key, const std::string& what) {
  std::string s = file.empty() ? std::string("<input>") : file;
  if (!key.empty()) s += ": " + key;
  return s + ": " + what;
}
}  // namespace

InputError::InputError(std::string file, std::string key, std::string what)
    : std::runtime_error(compose(file, key, what)),
      file_(std::move(file)),
      key_(std::move(key)),
      problem_(std::move(what)) {}

}  // namespace mv
