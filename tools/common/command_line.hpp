// Command-line parsing shared by lfo-sim and lfo-model (CLI11): help and version exit 0; a bad
// flag prints one line and exits 2 (ARCHITECTURE.md: 0 success, 1 runtime failure, 2 bad input).
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>

#include "lfo/base/error.hpp"

namespace lfo::tools {

/// A number that must be finite and > 0 (CLI11's PositiveNumber lets NaN through the tools'
/// "not given" sentinel and prints DBL_MAX with 309 digits in its range message).
inline CLI::Validator finite_positive() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(x) || !(x > 0))
          return "allowed a finite number > 0, got '" + s.substr(0, 40) + "'";
        return {};
      },
      "FINITE > 0");
}

/// A number that must be finite and in [lo, hi] (CLI11's Range lets NaN through: issue #25 item 7).
inline CLI::Validator finite_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(x) || x < lo || x > hi) {
          char b[96];
          std::snprintf(b, sizeof b, "allowed a finite number in [%g, %g], got '", lo, hi);
          return b + s.substr(0, 40) + "'";
        }
        return {};
      },
      "FINITE in range");
}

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
    std::cerr << tool << ": error: " << lfo::one_line(e.what()) << " (see " << tool << " --help)\n";
    return 2;
  }
  return std::nullopt;
}

}  // namespace lfo::tools
