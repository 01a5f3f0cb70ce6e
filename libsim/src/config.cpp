#include "lfo/sim/config.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <type_traits>
#include <variant>
#include <optional>
#include <sstream>
#include <toml++/toml.h>
#include <vector>

#include "default_config.hpp"  // generated: kDefaultConfigText
#include "lfo/base/hash.hpp"
#include "lfo/sim/config_schema.hpp"

namespace lfo::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// The schema: every section and key (docs/config.md documents each one).
// ---------------------------------------------------------------------------------------------
// Every section and key: config_schema.hpp's table (docs/config.md documents each one).
std::span<const std::string_view> keys() {
  static const std::vector<std::string_view> names = [] {
    std::vector<std::string_view> v;
    for (const KeySpec& k : config_schema()) v.push_back(k.key);
    return v;
  }();
  return names;
}

/// Groups of keys of which at most one may be given; an override of one member replaces the others.
constexpr std::array<std::array<std::string_view, 3>, 4> kExclusive = {{
    {"particles.n", "particles.filling", ""},
    {"drive.omega", "drive.strength", "drive.gamma"},
    {"run.periods", "run.duration", ""},
    {"run.transient_periods", "run.transient", ""},
}};

/// A TOML number as a double: an integer beyond 2^53 too (toml++ gives no lossy conversion, and
/// .value() then threw "bad optional access", exit 1: issue #25 item 7); it is then range-checked
/// as any number.
double as_double(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return n.value<double>().value_or(std::numeric_limits<double>::quiet_NaN());
}

/// A message fragment on one line: control characters shown as escapes (toml++ quotes the
/// offending character, which may be a line break), at most 200 characters.
std::string one_line(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c == '\t') out += "\\t";
    else if (static_cast<unsigned char>(c) < 0x20) out += '?';
    else out += c;
  }
  return out.size() <= 200 ? out : out.substr(0, 197) + "...";
}

/// At most 80 characters of a user's text in an error line.
/// (Character by character: GCC 12's link-time optimiser warns falsely on substr's memcpy here.)
std::string clip(const std::string& s) {
  if (s.size() <= 80) return s;
  std::string out;
  out.reserve(80);
  for (std::size_t i = 0; i < 77; ++i) out.push_back(s[i]);
  return out.append("...");
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string nearest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

std::vector<std::string> sections() {
  std::vector<std::string> out;
  for (auto k : keys()) {
    std::string s(k.substr(0, k.find('.')));
    if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  }
  return out;
}

bool known_key(std::string_view full) { return find_key(full) != nullptr; }

/// Reads one config; every error message starts with the source name.
class Reader {
 public:
  Reader(toml::table& root, std::string source) : root_(root), src_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& msg) const { throw ConfigError(src_ + ": " + msg); }

  void check_schema() const {
    const auto secs = sections();
    for (auto&& [sk, node] : root_) {
      const std::string sec(sk.str());
      if (std::find(secs.begin(), secs.end(), sec) == secs.end()) {
        if (!node.is_table())
          fail("unknown top-level key '" + sec + "': every key belongs to a section (did you mean [" +
               nearest(sec, secs) + "]?)");
        fail("unknown section [" + sec + "] (did you mean [" + nearest(sec, secs) + "]?)");
      }
      const toml::table* tbl = node.as_table();
      if (!tbl) fail("'" + sec + "' must be a section [" + sec + "], not a value");
      for (auto&& [kk, _] : *tbl) {
        const std::string full = sec + "." + std::string(kk.str());
        if (!known_key(full)) {
          std::vector<std::string> all(keys().begin(), keys().end());
          fail("unknown key '" + full + "' (did you mean '" + nearest(full, all) + "'?)");
        }
      }
    }
  }

  const toml::node* node(std::string_view full) const {
    const auto dot = full.find('.');
    const toml::table* sec = root_[full.substr(0, dot)].as_table();
    if (!sec) return nullptr;
    return sec->get(full.substr(dot + 1));
  }
  bool has(std::string_view full) const { return node(full) != nullptr; }

  /// A value as the error line shows it: cut at 80 characters (a bad value may be megabytes).
  static std::string show(const toml::node& n) {
    if (auto s = n.as_string()) return '"' + clip(s->get()) + '"';
    if (auto f = n.as_floating_point()) return format_number(f->get(), false);
    if (auto i = n.as_integer()) return std::to_string(i->get());
    if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
    if (n.is_array()) return "an array";
    if (n.is_table()) return "a table";
    return "a date/time";
  }

  /// The schema's row of a key the parser reads (an unknown one is a bug of the parser).
  static const KeySpec& spec(std::string_view full) {
    const KeySpec* s = find_key(full);
    if (!s) throw std::logic_error("config parser reads '" + std::string(full) + "', which the schema lacks");
    return *s;
  }
  /// A number in the schema's range, with the schema's default (or `def` where the default is
  /// derived or another key's).
  double number(std::string_view full) const { return number(full, spec(full).fallback); }
  double number(std::string_view full, double def) const {
    const KeySpec& k = spec(full);
    return number(full, def, k.lo, k.hi, k.lo_open, k.hi_open);
  }
  /// A number the config must give; `what` says what it is in the error line.
  double required(std::string_view full, std::string_view what) const {
    const KeySpec& k = spec(full);
    return number(full, 0.0, k.lo, k.hi, k.lo_open, k.hi_open, true, what);
  }
  std::int64_t integer(std::string_view full) const {
    const KeySpec& k = spec(full);
    const auto bound = [](double x) {
      return x >= 9.2e18 ? std::numeric_limits<std::int64_t>::max() : x <= -9.2e18 ? std::numeric_limits<std::int64_t>::min()
                                                                                   : static_cast<std::int64_t>(x);
    };
    return integer(full, std::isnan(k.fallback) ? 0 : static_cast<std::int64_t>(k.fallback), bound(k.lo), bound(k.hi));
  }
  bool boolean(std::string_view full) const { return boolean(full, spec(full).fallback != 0.0); }
  /// A boolean whose default is derived (e.g. the build's), not the schema's.
  bool boolean(std::string_view full, bool def) const {
    const toml::node* n = node(full);
    if (!n) return def;
    if (!n->is_boolean()) fail(std::string(full) + " must be true or false, got " + show(*n));
    return n->value<bool>().value();
  }
  /// true, false or "auto" (nullopt); absent: `def`.
  std::optional<bool> boolean_or_auto(std::string_view full, std::optional<bool> def) const {
    const toml::node* n = node(full);
    if (!n) return def;
    if (n->is_boolean()) return n->value<bool>().value();
    if (n->is_string() && *n->value<std::string>() == "auto") return std::nullopt;
    fail(std::string(full) + " must be true, false or \"auto\", got " + show(*n));
  }
  std::vector<double> numbers(std::string_view full, std::vector<double> def, std::size_t min_len, std::size_t max_len) const {
    const KeySpec& k = spec(full);
    return numbers(full, std::move(def), k.lo, k.hi, k.lo_open, min_len, max_len);
  }

  /// A one-line string of at most 4096 characters (paths).
  std::string text(std::string_view full, const std::string& def) const {
    const toml::node* n = node(full);
    if (!n) return def;
    if (!n->is_string()) fail(std::string(full) + " must be a string, got " + show(*n));
    const std::string s = *n->value<std::string>();
    if (s.size() > 4096 || s.find_first_of(std::string("\n\r\0", 3)) != std::string::npos)
      fail(std::string(full) + ": allowed one line of at most 4096 characters");
    return s;
  }

  template <class E, std::size_t K>
  E choice(std::string_view full, E def, const std::array<std::pair<std::string_view, E>, K>& opts) const {
    const toml::node* n = node(full);
    if (!n) return def;
    std::string allowed;
    for (auto& [name, _] : opts) allowed += (allowed.empty() ? "\"" : ", \"") + std::string(name) + "\"";
    const auto s = n->value<std::string>();
    if (n->is_string())
      for (auto& [name, val] : opts)
        if (*s == name) return val;
    fail(std::string(full) + " must be one of " + allowed + "; got " + show(*n));
  }

 private:
  // The readers under the schema: every key goes through the spec-driven ones above, so that its
  // range and default have one home (config_schema.cpp).
  /// A real number in [lo, hi] (open ends where lo_open / hi_open).
  double number(std::string_view full, double def, double lo, double hi, bool lo_open = false,
                bool hi_open = false, bool required = false, std::string_view what = "") const {
    const toml::node* n = node(full);
    if (!n) {
      if (required) fail("missing required key '" + std::string(full) + "'" + (what.empty() ? "" : " (" + std::string(what) + ")"));
      return def;
    }
    if (!n->is_number()) fail(std::string(full) + " must be a number, got " + show(*n));
    const double x = as_double(*n);
    const bool ok = !std::isnan(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
    if (!ok) fail(std::string(full) + " = " + show(*n) + " is out of range: allowed " + range(lo, hi, lo_open, hi_open));
    return x;
  }

  /// An array of 1..max_len numbers, each > lo (lo_open) or ≥ lo, and < hi.
  std::vector<double> numbers(std::string_view full, std::vector<double> def, double lo, double hi, bool lo_open,
                              std::size_t min_len, std::size_t max_len) const {
    const toml::node* n = node(full);
    if (!n) return def;
    const toml::array* arr = n->as_array();
    if (!arr) fail(std::string(full) + " must be an array of numbers, e.g. [1.0, 0.75], got " + show(*n));
    if (arr->size() < min_len || arr->size() > max_len)
      fail(std::string(full) + " has " + std::to_string(arr->size()) + " entries: allowed " + std::to_string(min_len) + " to " +
           std::to_string(max_len));
    std::vector<double> out;
    for (const toml::node& e : *arr) {
      if (!e.is_number()) fail(std::string(full) + " must hold numbers only, got " + show(e));
      const double x = as_double(e);
      if (std::isnan(x) || (lo_open ? x <= lo : x < lo) || x >= hi)
        fail(std::string(full) + " entry " + show(e) + " is out of range: allowed " + range(lo, hi, lo_open, true));
      out.push_back(x);
    }
    return out;
  }

  std::int64_t integer(std::string_view full, std::int64_t def, std::int64_t lo, std::int64_t hi) const {
    const toml::node* n = node(full);
    if (!n) return def;
    if (!n->is_integer())
      fail(std::string(full) + " must be an integer, got " +
           (n->is_floating_point() ? "the decimal number " + show(*n) + " (write it without a decimal point)" : show(*n)));
    const std::int64_t x = n->value<std::int64_t>().value();
    if (x < lo || x > hi)
      fail(std::string(full) + " = " + show(*n) + " is out of range: allowed " + std::to_string(lo) + " ≤ " +
           std::string(full) + " ≤ " + std::to_string(hi));
    return x;
  }


  static std::string range(double lo, double hi, bool lo_open, bool hi_open) {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    std::string s;
    if (has_lo && has_hi)
      return (lo_open ? "(" : "[") + format_number(lo, false) + ", " + format_number(hi, false) + (hi_open ? ")" : "]");
    if (has_lo) return std::string(lo_open ? "> " : "≥ ") + format_number(lo, false) + (hi_open ? ", finite" : "");
    if (has_hi) return std::string(hi_open ? "< " : "≤ ") + format_number(hi, false) + (lo_open ? ", finite" : "");
    return "any number";
  }

  toml::table& root_;
  std::string src_;
};


constexpr std::array<std::pair<std::string_view, SideBoundary>, 2> kSide = {
    {{"wall", SideBoundary::wall}, {"periodic", SideBoundary::periodic}}};
constexpr std::array<std::pair<std::string_view, ZBoundary>, 2> kZ = {
    {{"open", ZBoundary::open}, {"periodic", ZBoundary::periodic}}};
constexpr std::array<std::pair<std::string_view, DriveShape>, 3> kShape = {
    {{"biparabolic", DriveShape::biparabolic}, {"sine", DriveShape::sine}, {"none", DriveShape::none}}};
constexpr std::array<std::pair<std::string_view, TcTangential>, 3> kTcTan = {
    {{"smooth", TcTangential::smooth}, {"rough_elastic", TcTangential::rough_elastic}, {"keep", TcTangential::keep}}};
constexpr std::array<std::pair<std::string_view, InitKind>, 2> kInit = {{{"lattice", InitKind::lattice}, {"continue", InitKind::continue_run}}};
constexpr std::array<std::pair<std::string_view, NeighbourSearch>, 2> kNeighbours = {
    {{"lists", NeighbourSearch::lists}, {"cells", NeighbourSearch::cells}}};

CollisionParams read_collision(const Reader& r, const std::string& sec, const CollisionParams& def) {
  CollisionParams c;
  c.e_n = r.number(sec + ".normal_restitution", def.e_n);
  c.beta0 = r.number(sec + ".tangential_restitution", def.beta0);
  c.mu = r.number(sec + ".friction", def.mu);
  c.t_c = r.number(sec + ".tc", def.t_c);
  c.tc_tangential = r.choice(sec + ".tc_tangential", def.tc_tangential, kTcTan);
  return c;
}

/// Parses "section.key=value" and stores it in the table.
void apply_override(toml::table& root, const std::string& ov, const std::string& source) {
  // One key, one value: a newline would end the value early or smuggle in another section.
  if (ov.find_first_of("\n\r") != std::string::npos)
    throw ConfigError(source + ": --set '" + clip(ov.substr(0, ov.find_first_of("\n\r"))) + "...' contains a line break: allowed one line");
  const auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(source + ": --set '" + clip(ov) + "' must have the form section.key=value");
  std::string key = ov.substr(0, eq);
  const std::string text = ov.substr(eq + 1);
  key.erase(0, key.find_first_not_of(" \t"));
  key.erase(key.find_last_not_of(" \t") + 1);
  const auto dot = key.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == key.size())
    throw ConfigError(source + ": --set key '" + clip(key) + "' must have the form section.key (e.g. drive.strength)");
  if (!known_key(key)) {
    std::vector<std::string> all(keys().begin(), keys().end());
    throw ConfigError(source + ": unknown key '" + clip(key) + "' in --set (did you mean '" + nearest(key, all) + "'?)");
  }
  const std::string sec = key.substr(0, dot), name = key.substr(dot + 1);
  if (!root.contains(sec)) root.insert(sec, toml::table{});
  toml::table* tbl = root[sec].as_table();
  if (!tbl) throw ConfigError(source + ": '" + sec + "' must be a section");
  // An override of one member of an exclusive group replaces the other members.
  for (const auto& group : kExclusive)
    if (std::find(group.begin(), group.end(), key) != group.end())
      for (auto other : group)
        if (!other.empty() && other != key) tbl->erase(other.substr(other.find('.') + 1));
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("v", text);  // a bare word such as sine or periodic
  }
  tbl->insert_or_assign(name, *parsed.get("v"));
}

}  // namespace

std::span<const std::string_view> config_keys() { return keys(); }

namespace {
/// A TOML basic string: quotes, backslashes and control characters escaped (a path may hold any).
std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += b;
    } else out += c;
  }
  return out + '"';
}
}  // namespace

std::string bulk_config_toml(std::int64_t n, double phi) {
  if (n < 1 || !(phi > 0 && phi < 0.74)) throw ConfigError("bulk config: n = " + std::to_string(n) + ", phi = " + format_number(phi, false) +
                                                           ": allowed n >= 1 and 0 < phi < 0.74");
  const double L = std::cbrt(static_cast<double>(n) * std::numbers::pi / 6.0 / phi);
  const double side = std::ceil(std::cbrt(static_cast<double>(n)) - 1e-9);
  const double spacing = std::floor(L / side * 1e6) / 1e6;
  const double pert = std::max(0.0, std::floor((spacing - 1.0) / 2.0 * 1e6) / 1e6 - 1e-6);
  const std::string l = format_number(L);
  return "[box]\nlx=" + l + "\nly=" + l + "\nlz=" + l + "\nx='periodic'\ny='periodic'\nz='periodic'\n[particles]\nn=" +
         std::to_string(n) + "\n[drive]\nshape='none'\n[gravity]\ng=0.0\n[init]\nspacing=" + format_number(spacing) +
         "\nperturbation=" + format_number(pert) + "\n";
}

std::string format_number(double x, bool toml_float) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (std::isnan(x)) return "nan";
  std::array<char, 64> buf{};
  auto res = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  std::string s(buf.data(), res.ptr);
  // TOML needs a '.' or an exponent to read a float back as a float.
  if (toml_float && s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

Params parse_config(std::string_view toml_text, std::span<const std::string> overrides, std::string_view source) {
  const std::string src(source);
  toml::table root;
  try {
    root = toml::parse(toml_text, src);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << src << ":" << e.source().begin.line << ":" << e.source().begin.column << ": TOML syntax error: "
       << one_line(std::string(e.description()));
    throw ConfigError(os.str());
  }
  // Two members of one exclusive group both given as overrides: which one is meant? Refuse naming
  // both (issue #25 item 7: the later one won silently). One override of a group still replaces
  // the file's member.
  {
    std::array<std::string, kExclusive.size()> seen;
    for (const auto& ov : overrides) {
      std::string key = ov.substr(0, ov.find('='));
      key.erase(0, key.find_first_not_of(" \t"));
      key.erase(key.find_last_not_of(" \t") + 1);
      for (std::size_t g = 0; g < kExclusive.size(); ++g)
        if (std::find(kExclusive[g].begin(), kExclusive[g].end(), key) != kExclusive[g].end()) {
          if (!seen[g].empty() && seen[g] != key)
            throw ConfigError(src + ": " + seen[g] + " and " + key + " are both set (--set, a sweep's [set], [grid] or [walk]): give only one of them");
          seen[g] = key;
        }
    }
  }
  for (const auto& ov : overrides) apply_override(root, ov, src);

  Reader r(root, src);
  r.check_schema();
  for (const auto& group : kExclusive) {
    int given = 0;
    std::string names;
    for (auto k : group)
      if (!k.empty()) {
        given += r.has(k) ? 1 : 0;
        names += (names.empty() ? "" : " or ") + std::string(k);
      }
    if (given > 1) r.fail("give only one of " + names);
  }

  Params p;
  // Every plain key (config_schema.cpp binds it to its member): the schema's type, range and
  // default. The keys below are those of a group, a choice or a condition.
  for (const KeySpec& k : config_schema()) {
    if (!k.field) continue;
    const FieldRef f = k.field(p);
    if (double* const* x = std::get_if<double*>(&f)) **x = r.number(k.key);
    else if (bool* const* b = std::get_if<bool*>(&f)) **b = r.boolean(k.key);
  }
  // [box]
  p.box.x = r.choice("box.x", SideBoundary::wall, kSide);
  p.box.y = r.choice("box.y", SideBoundary::wall, kSide);
  p.box.z = r.choice("box.z", ZBoundary::open, kZ);
  p.box.lx = r.required("box.lx", "box width in diameters, ≥ 1");
  p.box.ly = r.required("box.ly", "box depth in diameters, ≥ 1");
  if (p.box.z == ZBoundary::periodic)
    p.box.lz = r.required("box.lz", "periodic box height in diameters, ≥ 3");
  else if (r.has("box.lz"))
    r.fail("box.lz is only allowed with box.z = \"periodic\" (the open box is infinitely tall)");

  // [particles]
  if (r.has("particles.n")) {
    p.particles.n = r.integer("particles.n");
  } else if (r.has("particles.filling")) {
    p.particles.filling = r.number("particles.filling");
    p.particles.n_from_filling = true;
  } else {
    r.fail("missing required key 'particles.n' or 'particles.filling' (number of particles, or N/(lx ly))");
  }

  // [drive]
  p.drive.shape = r.choice("drive.shape", DriveShape::biparabolic, kShape);
  if (p.drive.shape == DriveShape::none) {
    for (auto k : {"drive.amplitude", "drive.omega", "drive.strength", "drive.gamma"})
      if (r.has(k)) r.fail(std::string(k) + " is not allowed with drive.shape = \"none\"");
  } else {
    p.drive.amplitude = r.required("drive.amplitude", "drive amplitude A in diameters, > 0");
    if (r.has("drive.omega")) {
      p.drive.frequency_key = FrequencyKey::omega;
      p.drive.frequency_value = r.number("drive.omega");
    } else if (r.has("drive.strength")) {
      p.drive.frequency_key = FrequencyKey::strength;
      p.drive.frequency_value = r.number("drive.strength");
    } else if (r.has("drive.gamma")) {
      p.drive.frequency_key = FrequencyKey::gamma;
      p.drive.frequency_value = r.number("drive.gamma");
    } else {
      r.fail("missing required key: one of drive.omega, drive.strength (S = A²ω²/gd) or drive.gamma (Γ = Aω²/g)");
    }
  }

  // [collision], [wall_collision] (defaults: the paper's values, physics.md §1.3)
  CollisionParams paper;  // the schema's defaults: the paper's values (physics.md §1.3)
  paper.e_n = Reader::spec("collision.normal_restitution").fallback;
  paper.beta0 = Reader::spec("collision.tangential_restitution").fallback;
  paper.mu = Reader::spec("collision.friction").fallback;
  paper.t_c = Reader::spec("collision.tc").fallback;
  p.collision = read_collision(r, "collision", paper);
  p.wall_collision = read_collision(r, "wall_collision", p.collision);

  // [init]
  p.init.kind = r.choice("init.kind", InitKind::lattice, kInit);
  if (r.has("init.z0")) p.init.z0 = r.number("init.z0");
  p.init.seed = static_cast<std::uint64_t>(r.integer("init.seed"));
  p.init.continue_from = r.text("init.continue_from", "");
  if (p.init.kind == InitKind::continue_run && p.init.continue_from.empty())
    r.fail("init.kind = \"continue\" needs init.continue_from = \"RUN_DIR\" (a finished run folder, whose final state it starts from)");
  if (p.init.kind != InitKind::continue_run && !p.init.continue_from.empty())
    r.fail("init.continue_from is given but init.kind is not \"continue\": allowed only with init.kind = \"continue\"");

  // [run]: lengths in drive periods (driven) or in t_g
  const bool by_periods = r.has("run.periods") || r.has("run.transient_periods");
  const bool by_time = r.has("run.duration") || r.has("run.transient");
  if (by_periods && by_time)
    r.fail("give the run length either in periods (run.periods, run.transient_periods) or in t_g "
           "(run.duration, run.transient), not both (an override switching the style needs its pair, e.g. --set "
           "run.duration=... --set run.transient=...: a transient in periods does not carry over to t_g)");
  if (by_periods && p.drive.shape == DriveShape::none)
    r.fail("run.periods needs a drive; with drive.shape = \"none\" give run.duration in t_g");
  if (!by_periods && !by_time) {
    if (p.drive.shape == DriveShape::none) r.fail("missing required key 'run.duration' (measured time in t_g, > 0)");
    r.fail("missing required key 'run.periods' (measured drive periods after the transient, > 0; or run.duration in t_g)");
  }
  p.run.unit = by_periods ? RunUnit::periods : RunUnit::time;
  if (p.run.unit == RunUnit::periods) {
    p.run.duration = r.required("run.periods", "measured drive periods after the transient, > 0");
    p.run.transient = r.number("run.transient_periods");
  } else {
    p.run.duration = r.required("run.duration", "run.periods (drive periods) or run.duration (t_g), > 0");
    p.run.transient = r.number("run.transient");
  }
  const double def_sample = p.drive.shape == DriveShape::none ? 0.1 : 0.05;
  p.run.sample_interval = r.number("run.sample_interval", def_sample);
  // [output] (run.checkpoint_interval, the profile and field bins: plain keys, above)
  p.output.g_free = r.numbers("output.g_free", {1.0, 0.75, 1.5}, 1, 8);
  // Default 100 (T or t_g), or longer where a run has samples further apart or more than 65536
  // such windows; a value given is checked in resolve().
  p.output.phase_window = r.number("output.phase_window", std::max({100.0, p.run.sample_interval, p.run.duration / 65536.0}));

  // [engine]
  p.engine.neighbours = r.choice("engine.neighbours", NeighbourSearch::lists, kNeighbours);
  p.engine.check_invariants = r.boolean("engine.check_invariants", EngineParams{}.check_invariants);
  // engine.riding: true, false or "auto" (the default), which resolve() decides.
  if (const std::optional<bool> riding = r.boolean_or_auto("engine.riding", std::nullopt)) {
    p.engine.riding = *riding;
  } else {
    p.engine.riding = false;
    p.engine.riding_choice.automatic = true;
  }

  try {
    resolve(p);  // converts periods to t_g and checks the cross-key constraints
  } catch (const ConfigError& e) {
    throw ConfigError(src + ": " + e.what());
  }
  return p;
}

Params load_config(const std::filesystem::path& path, std::span<const std::string> overrides) {
  // A regular file only (issue #25 items 2 and 8: a FIFO blocked forever, a folder or
  // /proc/self/mem read as an empty config said "missing required key 'box.lx'").
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    throw ConfigError(path.string() + ": not a config file (" +
                      (std::filesystem::is_directory(st) ? std::string("a folder") : std::string("not a regular file")) +
                      "): allowed a TOML file");
  if (!ec && std::filesystem::exists(st) && path.string().rfind("/proc/", 0) == 0)
    throw ConfigError(path.string() + ": not a config file (a /proc file): allowed a TOML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path.string() + ": cannot open config file");
  // A config is a page of text: read at most 1 MiB (so that /dev/zero or a wrong path to a
  // data file fails at once instead of reading forever).
  constexpr std::size_t kMaxConfig = 1 << 20;
  std::string text(kMaxConfig + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxConfig)
    throw ConfigError(path.string() + ": larger than 1 MiB: not a config file (allowed at most 1 MiB)");
  return parse_config(text, overrides, path.string());
}

std::string_view default_config_text() { return kDefaultConfigText; }

Params default_config(std::span<const std::string> overrides) {
  return parse_config(default_config_text(), overrides, "built-in default (data/configs/column.toml)");
}

namespace {
/// The value a resolved config writes for a key that is not plain (a group's member, a choice, a
/// key written only in some modes); nullopt: not written for these parameters.
std::optional<ConfigValue> special_value(const Params& p, std::string_view key) {
  auto str = [](auto e) { return std::optional<ConfigValue>{std::string(to_string(e))}; };
  const bool periods = p.run.unit == RunUnit::periods, driven = p.drive.shape != DriveShape::none;
  const std::string_view sec = key.substr(0, key.find('.')), name = key.substr(key.find('.') + 1);
  if (sec == "collision" || sec == "wall_collision") {
    const CollisionParams& c = sec == "collision" ? p.collision : p.wall_collision;
    if (name == "normal_restitution") return c.e_n;
    if (name == "tangential_restitution") return c.beta0;
    if (name == "friction") return c.mu;
    if (name == "tc") return c.t_c;
    if (name == "tc_tangential") return str(c.tc_tangential);
  }
  if (key == "box.lx") return p.box.lx;
  if (key == "box.ly") return p.box.ly;
  if (key == "box.lz") return p.box.z == ZBoundary::periodic ? std::optional<ConfigValue>(p.box.lz) : std::nullopt;
  if (key == "box.x") return str(p.box.x);
  if (key == "box.y") return str(p.box.y);
  if (key == "box.z") return str(p.box.z);
  if (key == "particles.n") return p.particles.n_from_filling ? std::nullopt : std::optional<ConfigValue>(p.particles.n);
  if (key == "particles.filling") return p.particles.n_from_filling ? std::optional<ConfigValue>(p.particles.filling) : std::nullopt;
  if (key == "drive.shape") return str(p.drive.shape);
  if (key == "drive.amplitude") return driven ? std::optional<ConfigValue>(p.drive.amplitude) : std::nullopt;
  for (auto [k, fk] : {std::pair{"drive.omega", FrequencyKey::omega}, std::pair{"drive.strength", FrequencyKey::strength},
                       std::pair{"drive.gamma", FrequencyKey::gamma}})
    if (key == k) return driven && p.drive.frequency_key == fk ? std::optional<ConfigValue>(p.drive.frequency_value) : std::nullopt;
  if (key == "init.kind") return str(p.init.kind);
  if (key == "init.z0") return p.init.z0 ? std::optional<ConfigValue>(*p.init.z0) : std::nullopt;
  if (key == "init.seed") return ConfigValue(static_cast<std::int64_t>(p.init.seed));
  if (key == "init.continue_from")
    return p.init.kind == InitKind::continue_run ? std::optional<ConfigValue>(p.init.continue_from) : std::nullopt;
  if (key == "run.periods") return periods ? std::optional<ConfigValue>(p.run.duration) : std::nullopt;
  if (key == "run.transient_periods") return periods ? std::optional<ConfigValue>(p.run.transient) : std::nullopt;
  if (key == "run.duration") return periods ? std::nullopt : std::optional<ConfigValue>(p.run.duration);
  if (key == "run.transient") return periods ? std::nullopt : std::optional<ConfigValue>(p.run.transient);
  if (key == "run.sample_interval") return p.run.sample_interval;
  if (key == "output.g_free") return p.output.g_free;
  if (key == "output.phase_window") return p.output.phase_window;
  if (key == "engine.neighbours") return str(p.engine.neighbours);
  if (key == "engine.check_invariants") return p.engine.check_invariants;
  if (key == "engine.riding") return p.engine.riding;
  throw std::logic_error("config: key '" + std::string(key) + "' has neither a field in the schema nor a value in special_value");
}
}  // namespace

// In the schema's order (config_schema.cpp: also docs/config.md's), which is config.toml's.
void visit_config(const Params& p, const ConfigVisitor& f) {
  Params& q = const_cast<Params&>(p);  // a field accessor takes Params&; the values are only read here
  for (const KeySpec& k : config_schema()) {
    std::optional<ConfigValue> v;
    if (k.field) {
      const FieldRef r = k.field(q);
      if (double* const* x = std::get_if<double*>(&r)) v = **x;
      else if (bool* const* b = std::get_if<bool*>(&r)) v = **b;
    } else {
      v = special_value(p, k.key);
    }
    if (!v) continue;
    const auto dot = k.key.find('.');
    f(k.key.substr(0, dot), k.key.substr(dot + 1), *v);
  }
}

namespace {
/// Keys added since the ensemble key was first defined whose value, when it is this, leaves a
/// run what it was before they existed (the same bits): the key leaves them out then, so that an
/// ensemble keeps its key across versions (engine.riding off is the engine without riding).
bool neutral_since_added(const Params& p, std::string_view sec, std::string_view key) {
  return sec == "engine" && !p.engine.riding && (key == "riding" || key == "ride_speed" || key == "ride_gap");
}

/// One config value as TOML (strings quoted and escaped, numbers as floats).
std::string toml_value(const ConfigValue& v) {
  std::ostringstream os;
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, double>) os << format_number(x);
        else if constexpr (std::is_same_v<T, bool>) os << (x ? "true" : "false");
        else if constexpr (std::is_same_v<T, std::string>) os << toml_string(x);
        else if constexpr (std::is_same_v<T, std::vector<double>>) {
          os << '[';
          for (std::size_t k = 0; k < x.size(); ++k) os << (k ? ", " : "") << format_number(x[k]);
          os << ']';
        } else os << x;
      },
      v);
  return os.str();
}

std::string toml_text(const Params& p, bool skip_neutral) {
  std::ostringstream os;
  os << "# lfo resolved configuration: every key with the value used; runnable as it is.\n";
  std::string current;
  visit_config(p, [&](std::string_view sec, std::string_view key, const ConfigValue& v) {
    if (skip_neutral && neutral_since_added(p, sec, key)) return;
    if (sec != current) {
      os << (current.empty() ? "" : "\n") << "[" << sec << "]\n";
      current = sec;
    }
    os << key << " = " << toml_value(v) << "\n";
  });
  return os.str();
}
}  // namespace

std::string override_for(std::string_view key, const ConfigValue& v) { return std::string(key) + "=" + toml_value(v); }

Params with_keys(const Params& p, std::span<const std::pair<std::string, ConfigValue>> values) {
  std::vector<std::string> ov;
  for (const auto& [key, v] : values) ov.push_back(override_for(key, v));
  return parse_config(to_toml(p), ov, "with_key");
}

Params with_key(const Params& p, std::string_view key, const ConfigValue& v) {
  const std::pair<std::string, ConfigValue> one{std::string(key), v};
  return with_keys(p, std::span(&one, 1));
}

ConfigValue get_key(const Params& p, std::string_view key) {
  std::optional<ConfigValue> out;
  visit_config(p, [&](std::string_view sec, std::string_view k, const ConfigValue& v) {
    if (key.size() == sec.size() + 1 + k.size() && key.substr(0, sec.size()) == sec && key[sec.size()] == '.' && key.substr(sec.size() + 1) == k)
      out = v;
  });
  if (!out) {
    if (!is_config_key(key)) throw ConfigError("unknown key '" + std::string(key) + "'");
    throw ConfigError("key '" + std::string(key) + "' is not in this resolved configuration (an alternative of its group is)");
  }
  return *out;
}

std::string ensemble_key(const Params& p) {
  Params q = p;
  q.init.seed = 0;
  return lfo::base::hex16(lfo::base::fnv1a(toml_text(q, true)));
}

std::string to_toml(const Params& p) { return toml_text(p, false); }

nlohmann::json to_json(const Params& p) {
  nlohmann::json j = nlohmann::json::object();
  visit_config(p, [&](std::string_view sec, std::string_view key, const ConfigValue& v) {
    std::visit(
        [&](const auto& x) {
          using T = std::decay_t<decltype(x)>;
          // JSON has no infinity: a non-finite number (friction = inf) is written as a string.
          if constexpr (std::is_same_v<T, double>) {
            if (std::isfinite(x)) j[std::string(sec)][std::string(key)] = x;
            else j[std::string(sec)][std::string(key)] = format_number(x);
          } else {
            j[std::string(sec)][std::string(key)] = x;
          }
        },
        v);
  });
  return j;
}

nlohmann::json derived_json(const Params& p) {
  const Derived& d = p.derived;
  auto finite = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["n"] = d.n;
  j["filling"] = d.filling;
  if (p.drive.shape != DriveShape::none) {
    j["omega"] = d.omega;
    j["frequency"] = d.frequency;
    j["period"] = d.period;
    j["strength"] = finite(d.strength);
    j["gamma"] = finite(d.gamma);
    if (p.drive.shape == DriveShape::biparabolic) {
      j["v0"] = d.v0;
      j["alpha"] = d.alpha;
    }
    j["max_wall_speed"] = d.max_wall_speed;
    j["max_wall_acceleration"] = d.max_wall_acceleration;
  }
  j["transient"] = d.transient;
  j["duration"] = d.duration;
  j["t_end"] = d.t_end;
  j["sample_interval"] = d.sample_interval;
  j["checkpoint_interval"] = d.checkpoint_interval;
  j["snapshot_interval"] = d.snapshot_interval;
  j["field_window"] = d.field_window;
  j["phase_window"] = d.phase_window;
  j["samples"] = d.samples;
  j["memory_bytes"] = d.memory_bytes;
  return j;
}

bool is_config_key(std::string_view key) { return known_key(key); }

}  // namespace lfo::sim
