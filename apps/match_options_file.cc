#include "apps/match_options_file.h"

#include <yaml-cpp/yaml.h>

#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv::app {
namespace {

std::string line_of(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.is_null() ? std::string() : " (line " + std::to_string(m.line + 1) + ")";
}

void apply_node(MatchOptions& options, const YAML::Node& node, const std::string& prefix, const std::string& path) {
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) throw InputError(path, prefix, "keys must be plain names" + line_of(kv.first));
    const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
    if (kv.second.IsMap()) {
      apply_node(options, kv.second, key, path);
    } else if (kv.second.IsScalar()) {
      try {
        set_match_option(options, key, kv.second.Scalar(), path);
      } catch (const InputError& e) {
        throw InputError(path, e.key(), e.problem() + line_of(kv.second));
      }
    } else {
      throw InputError(path, key, "expected a value or a mapping" + line_of(kv.second));
    }
  }
}

}  // namespace

void apply_match_options_file(MatchOptions& options, const std::string& path) {
  const std::string text = read_file(path, std::uintmax_t{1} << 20);  // a page of options
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, "line " + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  if (root.IsNull()) return;  // only comments
  if (!root.IsMap()) throw InputError(path, "expected a mapping of option names to values" + line_of(root));
  apply_node(options, root, "", path);
  validate(options, path);
}

void apply_match_option_assignments(MatchOptions& options, const std::vector<std::string>& assignments) {
  for (const std::string& a : assignments) {
    const std::size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("<command line>", "--set", "expected key=value, got '" + a + "'");
    set_match_option(options, a.substr(0, eq), a.substr(eq + 1), "<command line>: --set");
  }
  validate(options, "<command line>: --set");
}

}  // namespace mv::app
