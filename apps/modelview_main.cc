// The `modelview` command line: parses with CLI11, runs the chosen subcommand and is
// the one place errors become messages. Every failure exits 2 with a message on
// stderr; nothing escapes as an abort.
#include <exception>
#include <iostream>
#include <vector>

#include "apps/cli_checks.h"
#include "apps/commands.h"
#include "geometry/error.h"

int main(int argc, char** argv) {
  try {
    CLI::App app{"ModelView: color, thermal and range sensors and CAD vehicle models in one 3-D frame "
                 "(Stevens, Beveridge and Goss, 1997)."};
    app.require_subcommand(1);
    std::vector<mv::app::Command> commands = {
        mv::app::add_info_command(app),
        mv::app::add_demo_command(app),
        mv::app::add_render_command(app),
        mv::app::add_view_command(app),
        mv::app::add_simulate_command(app),
        mv::app::add_match_command(app),
        mv::app::add_import_command(app),
        mv::app::add_recognize_command(app),
        mv::app::add_batch_command(app),
    };
    if (argc < 2) {
      std::cerr << "error: <command line>: no subcommand given (known: " << mv::app::subcommand_names(app)
                << "; run with --help)\n";
      return 2;
    }
    // An unknown subcommand is named, not reported as "A subcommand is required".
    if (argc > 1 && argv[1][0] != '-' && !mv::app::has_subcommand(app, argv[1])) {
      std::cerr << "error: <command line>: unknown subcommand '" << argv[1]
                << "' (known: " << mv::app::subcommand_names(app) << ")\n";
      return 2;
    }
    if (const auto status = mv::app::parse_command_line(app, argc, argv)) return *status;
    for (const auto& c : commands)
      if (c.app->parsed()) return c.run();
    std::cerr << "error: no subcommand given (run with --help)\n";
    return 2;
  } catch (const mv::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";  // what() is "<file>: <key>: <problem>"
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (...) {
    std::cerr << "error: unexpected failure\n";
    return 2;
  }
}
