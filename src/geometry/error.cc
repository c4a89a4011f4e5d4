#include "geometry/error.h"

namespace mv {
namespace {
std::string compose(const std::string& file, const std::string& key, const std::string& what) {
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on a chain of + here.
  std::string s = file.empty() ? std::string("<input>") : file;
  if (!key.empty()) {
    s += ": ";
    s += key;
  }
  s += ": ";
  s += what;
  return s;
}
}  // namespace

InputError::InputError(std::string file, std::string key, std::string what)
    : std::runtime_error(compose(file, key, what)),
      file_(std::move(file)),
      key_(std::move(key)),
      problem_(std::move(what)) {}

}  // namespace mv
