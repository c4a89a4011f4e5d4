// apps/cli_checks.h
// Command-line checks every subcommand shares, so that every command-line mistake
// reads like every other error (`error: <command line>: --flag: problem`, exit 2).
#pragma once

#include <CLI/CLI.hpp>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

namespace mv::app {

// For unsigned flags (--seed, --count): only decimal digits that fit 64 bits, so
// "-1" and "18446744073709551616" are refused instead of wrapping around.
CLI::Validator whole_number_check();

// Throws InputError("<command line>", flag, ...) unless `path` ends in one of
// `extensions` (lower-case, with the dot), so no writer is asked for a format it
// cannot honour (a PNG written under .jpg).
void require_output_extension(const std::string& path, std::initializer_list<const char*> extensions, const char* flag);

// Parses the command line. Returns the exit status when the run ends here: 0 after
// --help, 2 after a parse error printed as `error: <command line>: --flag: ...`; empty
// when the command should run.
std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv);

// The problem a CLI11 parse error describes, rewritten to start with the flag it is
// about ("--step: expected a number, got 'abc'").
std::string cli_problem(const CLI::ParseError& e);

// True when `name` is one of `app`'s subcommands.
bool has_subcommand(const CLI::App& app, const std::string& name);
// The subcommand names of `app`, comma-separated, for messages.
std::string subcommand_names(const CLI::App& app);

}  // namespace mv::app
