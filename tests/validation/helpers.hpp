// Shared set-up for the validation runs (validation.md T4–T11).
#pragma once

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "lfo/sim/config.hpp"
#include "lfo/sim/simulation.hpp"

namespace lfo::sim::validation {

inline Params params(const std::string& toml, std::vector<std::string> sets = {}) {
  return parse_config(toml, sets, "validation");
}

/// Periodic cube of N spheres at packing fraction φ without gravity or drive, with the largest
/// simple-cubic lattice spacing that holds N (validation.md T5–T7).
inline std::string bulk_toml(int n, double phi, const std::string& extra = "") {
  const double L = std::cbrt(n * std::numbers::pi / 6.0 / phi);
  const double side = std::ceil(std::cbrt(static_cast<double>(n)) - 1e-9);
  const double spacing = std::floor(L / side * 1e6) / 1e6;
  const double pert = std::max(0.0, std::floor((spacing - 1.0) / 2.0 * 1e6) / 1e6 - 1e-6);
  const std::string l = format_number(L);
  return "[box]\nlx=" + l + "\nly=" + l + "\nlz=" + l + "\nx='periodic'\ny='periodic'\nz='periodic'\n[particles]\nn=" +
         std::to_string(n) + "\n[drive]\nshape='none'\n[gravity]\ng=0.0\n[init]\nspacing=" + format_number(spacing) +
         "\nperturbation=" + format_number(pert) + "\n" + extra;
}

/// A figure for docs/validation.md: printed so that the run's log holds the measured numbers.
inline void figure(const char* test, const std::string& what) { std::printf("[figure] %s: %s\n", test, what.c_str()); }

inline std::string fmt(double x, int digits = 6) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

}  // namespace lfo::sim::validation
