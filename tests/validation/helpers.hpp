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

/// A validation config: `toml` with `sets` applied. The runs drive Simulation directly and never
/// checkpoint, so run.checkpoint_interval is 0 (the default, 100, is refused beside their
/// sample_interval of 1e9) unless a set says otherwise.
inline Params params(const std::string& toml, std::vector<std::string> sets = {}) {
  sets.insert(sets.begin(), "run.checkpoint_interval=0");
  return parse_config(toml, sets, "validation");
}

/// Periodic cube of N spheres at packing fraction φ without gravity or drive (validation.md
/// T5–T7; lfo::sim::bulk_config_toml), with `extra` sections appended.
inline std::string bulk_toml(int n, double phi, const std::string& extra = "") { return bulk_config_toml(n, phi) + extra; }

/// A figure for docs/validation.md: printed so that the run's log holds the measured numbers.
inline void figure(const char* test, const std::string& what) { std::printf("[figure] %s: %s\n", test, what.c_str()); }

inline std::string fmt(double x, int digits = 6) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

}  // namespace lfo::sim::validation
