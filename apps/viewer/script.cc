#include "apps/viewer/script.h"

#include <charconv>
#include <cmath>
#include <map>
#include <sstream>

#include "geometry/error.h"

namespace mv::viewer {
namespace {

// Argument shape of each verb: 'n' number, 's' word, 'w' number or word; a trailing
// '?' makes the rest optional.
const std::map<std::string, std::string>& verbs() {
  static const std::map<std::string, std::string> v = {
      {"az", "n"}, {"el", "n"}, {"dist", "n"}, {"poi", "nnn"}, {"orbit", "nn"}, {"reset-camera", ""},
      {"heading", "n"}, {"pitch", "n"}, {"roll", "n"}, {"depth", "n"}, {"offset", "snn"},
      {"intrinsics", "snnnn"}, {"reset-rig", ""},
      {"palette", "s"}, {"style", "s"}, {"sensor-window", "nn"}, {"viewer-window", "nn"}, {"gamma", "n"},
      {"fusion-depth", "w"}, {"depth-mode", "s"}, {"hsv", "s"},
      {"init", "s"}, {"seed", "n"}, {"run", ""}, {"run-paused", ""}, {"pause", ""}, {"resume", ""}, {"step", ""},
      {"cancel", ""}, {"wait", ""}, {"models", "s"}, {"recognize", ""}, {"hypothesis", "nn"}, {"scrub", "w"}, {"follow", "s"}, {"matched-edges", "s"}, {"zoom", "s"},
      {"open", "s"}, {"save", "s?s"},
      {"show", "s"}, {"hide", "s"}, {"pick", "snn"}, {"screenshot", "s"}, {"screenshot-panel", "ss"},
      {"frames", "n"}, {"quit", ""}};
  return v;
}

bool parse_number(const std::string& s, double& out) {
  std::istringstream in(s);
  in >> out;
  return !in.fail() && in.eof() && std::isfinite(out);
}

}  // namespace

std::vector<ScriptCommand> parse_script(const std::string& text, const std::string& source) {
  std::vector<ScriptCommand> out;
  std::string cleaned;
  bool comment = false;
  for (char ch : text) {
    if (ch == '#') comment = true;
    if (ch == '\n') comment = false, ch = ';';
    if (!comment) cleaned += ch;
  }
  std::istringstream parts(cleaned);
  std::string part;
  int index = 0;
  while (std::getline(parts, part, ';')) {
    std::istringstream words(part);
    ScriptCommand c;
    if (!(words >> c.verb)) continue;
    c.index = ++index;
    for (std::string w; words >> w;) c.args.push_back(w);
    const std::string key = "command " + std::to_string(c.index) + " (" + c.verb + ")";
    const auto it = verbs().find(c.verb);
    if (it == verbs().end()) throw InputError(source, key, "unknown command; see docs/viewer.md");
    const std::string& shape = it->second;
    const auto q = shape.find('?');
    const std::size_t required = q == std::string::npos ? shape.size() : q;
    const std::string kinds = q == std::string::npos ? shape : shape.substr(0, q) + shape.substr(q + 1);
    if (c.args.size() < required || c.args.size() > kinds.size())
      throw InputError(source, key,
                       "expected " + std::to_string(required) +
                           (kinds.size() != required ? " to " + std::to_string(kinds.size()) : std::string()) +
                           " arguments, got " + std::to_string(c.args.size()));
    for (std::size_t i = 0; i < c.args.size(); ++i) {
      double v = 0;
      if (kinds[i] == 'n' && !parse_number(c.args[i], v))
        throw InputError(source, key, "argument " + std::to_string(i + 1) + " should be a number, got '" + c.args[i] + "'");
    }
    out.push_back(std::move(c));
  }
  return out;
}

double number_arg(const ScriptCommand& c, std::size_t i) {
  double v = 0;
  if (i >= c.args.size() || !parse_number(c.args[i], v))
    throw InputError("<script>", "command " + std::to_string(c.index) + " (" + c.verb + ")", "expected a number");
  return v;
}

}  // namespace mv::viewer
