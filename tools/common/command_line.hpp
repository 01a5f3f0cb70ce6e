// Command-line parsing shared by lfo-sim and lfo-model (CLI11): help and version exit 0; a bad
// flag prints one line and exits 2 (ARCHITECTURE.md: 0 success, 1 runtime failure, 2 bad input).
#pragma once

#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>

namespace lfo::tools {

/// Parses argv; returns the exit status when the program should stop now, nothing to go on.
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const char* tool) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << tool << ": error: " << e.what() << " (see " << tool << " --help)\n";
    return 2;
  }
  return std::nullopt;
}

}  // namespace lfo::tools
