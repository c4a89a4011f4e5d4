#include "apps/cli_checks.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <regex>

#include "geometry/error.h"

namespace mv::app {

CLI::Validator whole_number_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.empty() || text.size() > 20 || !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
          return "expected a whole number from 0 to 18446744073709551615, got '" + text + "'";
        if (text.size() == 20 && text > "18446744073709551615") return "is larger than 18446744073709551615: '" + text + "'";
        return {};
      },
      "UINT");
}

void require_output_extension(const std::string& path, std::initializer_list<const char*> extensions, const char* flag) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::string known;
  for (const char* e : extensions) {
    if (ext == e) return;
    known += (known.empty() ? "" : ", ") + std::string(e);
  }
  throw InputError("<command line>", flag, "'" + path + "': this output is written as " + known + "; name it so");
}

std::string cli_problem(const CLI::ParseError& e) {
  const std::string what = e.what();
  std::smatch m;
  static const std::regex convert(R"(^Could not convert: (\S+) = (.*)$)");
  if (std::regex_match(what, m, convert)) return m[1].str() + ": expected a number, got '" + m[2].str() + "'";
  static const std::regex required(R"(^(\S+) is required$)");
  if (std::regex_match(what, m, required)) return m[1].str() + ": is required";
  static const std::regex flagged(R"(^(--?[A-Za-z][\w-]*): (.*)$)");
  if (std::regex_match(what, m, flagged)) return m[1].str() + ": " + m[2].str();
  // CLI11 words a few errors from the option's inside ("Value 0 not in range 1 to 16").
  return what;
}

std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are ParseErrors too, with status 0: app.exit prints them.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "error: <command line>: " << cli_problem(e) << "\n";
    return 2;
  }
  return std::nullopt;
}

bool has_subcommand(const CLI::App& app, const std::string& name) {
  for (const CLI::App* sub : app.get_subcommands({}))
    if (sub->check_name(name)) return true;
  return false;
}

std::string subcommand_names(const CLI::App& app) {
  std::string names;
  for (const CLI::App* sub : app.get_subcommands({})) names += (names.empty() ? "" : ", ") + sub->get_name();
  return names;
}

}  // namespace mv::app
