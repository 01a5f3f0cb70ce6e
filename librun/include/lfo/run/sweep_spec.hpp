// A sweep spec (docs/sweeps.md): a base config, fixed overrides, a grid over config keys (the
// product of [grid]'s lists, times one axis of [zip]'s equal-length lists) and the seeds of every
// point, and optionally a walk ([walk]): one key stepped up and/or down, each step starting from
// the previous step's final state (hysteresis). Parsing only: sweep.hpp turns points into runs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lfo/base/error.hpp"

namespace lfo::run {

/// Bad sweep spec: the message names the key and what is allowed (exit status 2).
struct SweepSpecError : lfo::Error {
  explicit SweepSpecError(const std::string& what) : lfo::Error(lfo::ErrorKind::sweep_spec, what) {}
};

struct SweepPoint {
  std::string name;                                       ///< folder name, e.g. "amplitude-0.4_strength-64"
  std::vector<std::pair<std::string, std::string>> keys;  ///< swept key → value (TOML text)
  // A walk ([walk]): the point's step along it, its leg ("up" or "down") and the point whose
  // final state (same seed) it starts from (−1: the first step starts from the lattice).
  int walk_step = -1;
  std::string walk_leg;
  std::ptrdiff_t previous = -1;
};

struct SweepSpec {
  std::filesystem::path path;
  std::string base;                    ///< base config file (resolved path), empty: the built-in column
  std::vector<std::string> fixed;      ///< "key=value" overrides of every point ([set])
  std::vector<std::string> swept;      ///< the swept keys, in order (the walk's key last)
  std::string walk_key;                ///< [walk] key, empty: no walk
  std::vector<SweepPoint> points;
  std::vector<std::int64_t> seeds;
  std::string hash;                    ///< FNV-1a 64 of the spec's text (16 hex digits)
  std::vector<std::string> sets(const SweepPoint& p) const;  ///< fixed + the point's overrides
};

/// Reads and checks the spec's shape (not yet the configs: the tool resolves every point before
/// any run starts). Throws SweepSpecError naming the key.
SweepSpec read_sweep_spec(const std::filesystem::path& file);

}  // namespace lfo::run
