// The intrude executable: sub-commands, flags and exit codes (0 ok, 1 failure while running,
// 2 bad input with one line on stderr naming the key or flag).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <iostream>

#include "app/impact_command.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"intrude: discrete-element simulation of objects driven into granular beds"};
  app.require_subcommand(1);

  std::string impact_spec;
  auto* impact = app.add_subcommand("impact", "Two-body impact experiment; JSON result on stdout");
  impact->add_option("SPEC", impact_spec, "impact spec (TOML)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "intrude: " << e.what() << " (see intrude --help)\n";
    return 2;
  }

  try {
    if (impact->parsed()) {
      std::cout << intrude::run_impact_file(impact_spec).dump(2) << "\n";
    }
  } catch (const intrude::InputError& e) {
    std::cerr << "intrude: " << e.what() << "\n";
    return 2;
  } catch (const intrude::RunError& e) {
    std::cerr << "intrude: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "intrude: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
