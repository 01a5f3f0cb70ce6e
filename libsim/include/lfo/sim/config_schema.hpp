// The config schema: one table of every key — its type, unit, default, allowed range and one-line
// meaning. The parser takes each key's range and plain default from it (config.cpp), the
// unknown-key errors and `--set` check against it, `lfo-sim keys` prints it, and a test checks
// that docs/config.md lists every key with this unit, default and range. The names are a public
// contract: added to, never renamed.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <variant>

#include "lfo/sim/params.hpp"

namespace lfo::sim {

enum class KeyType : std::uint8_t { number, integer, boolean, text, choice, numbers };
std::string_view to_string(KeyType t);

/// A plain key's member in Params (config_schema.cpp's LFO_FIELD): a number or a bool.
using FieldRef = std::variant<std::monostate, double*, bool*>;
using FieldOf = FieldRef (*)(Params&);

struct KeySpec {
  std::string_view key;      ///< "section.key"
  KeyType type = KeyType::number;
  std::string_view unit;     ///< "d", "t_g", "T or t_g", … ("—" for none)
  /// The default as docs/config.md states it ("required", "0.95", "`collision`'s", …).
  std::string_view default_text;
  /// The allowed values as docs/config.md states them (for numbers also lo/hi below, which the
  /// parser enforces; cross-key limits, e.g. a periodic side's 3 cells, are in resolve()).
  std::string_view allowed;
  std::string_view meaning;  ///< one line
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = true;  ///< open ends; hi_open with hi = inf: finite
  double fallback = std::numeric_limits<double>::quiet_NaN();  ///< the plain default (NaN: none, or derived)
  /// A plain key's member: the parser reads it with the row's range and default, the writer and
  /// get_key read it back; nullptr for a key read and written by hand (config.cpp).
  FieldOf field = nullptr;
};

/// Every key, in documentation order.
std::span<const KeySpec> config_schema();
/// The spec of `key`; nullptr for an unknown key.
const KeySpec* find_key(std::string_view key);

/// The schema as JSON (`lfo-sim keys --json`, `lfo.keys()`): per key its key, type, unit, default,
/// allowed, meaning, and for numbers min, max (null: unbounded), min_exclusive, max_exclusive.
nlohmann::json config_schema_json();

}  // namespace lfo::sim
