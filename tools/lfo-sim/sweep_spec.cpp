#include "sweep_spec.hpp"

#include <toml++/toml.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "lfo/sim/config.hpp"

namespace lfo::tools {
namespace {

[[noreturn]] void fail(const SweepSpec& s, const std::string& msg) { throw SweepSpecError(s.path.string() + ": " + msg); }

/// A value as TOML text for a --set override (strings quoted, floats as lfo writes them).
std::string value_text(const SweepSpec& s, const std::string& key, const toml::node& n) {
  if (auto v = n.as_string()) return '"' + v->get() + '"';
  if (auto v = n.as_integer()) return std::to_string(v->get());
  if (auto v = n.as_floating_point()) return lfo::sim::format_number(v->get(), true);
  if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
  if (auto a = n.as_array()) {
    std::string t = "[";
    for (std::size_t i = 0; i < a->size(); ++i) t += (i ? ", " : "") + value_text(s, key, *a->get(i));
    return t + "]";
  }
  fail(s, key + ": allowed a number, string, boolean or array of them");
}

/// The display text of a value in a folder name: no quotes, no characters a shell dislikes.
std::string name_text(std::string v) {
  std::string out;
  for (char c : v)
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+') out += c;
  return out.empty() ? "x" : out;
}

/// Every leaf of a table as (dotted key, node): `run.periods = 5` and `[set.run] periods = 5` alike.
void leaves(const toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table()) leaves(*sub, key, out);
    else out.emplace_back(key, &v);
  }
}

std::vector<std::int64_t> parse_seeds(const SweepSpec& s, const toml::node& n) {
  std::vector<std::int64_t> out;
  if (const toml::array* a = n.as_array()) {
    for (const toml::node& e : *a) {
      if (!e.is_integer() || e.as_integer()->get() < 0) fail(s, "seeds: allowed integers ≥ 0, e.g. seeds = [1, 2, 3] or \"1-10\"");
      out.push_back(e.as_integer()->get());
    }
  } else if (const auto* str = n.as_string()) {
    long long lo = -1, hi = -1;
    char extra = 0;
    if (std::sscanf(str->get().c_str(), "%lld-%lld%c", &lo, &hi, &extra) != 2 || lo < 0 || hi < lo || hi - lo > 100000)
      fail(s, "seeds = \"" + str->get().substr(0, 40) + "\": allowed a range \"A-B\" with 0 ≤ A ≤ B (at most 100001 seeds)");
    for (long long k = lo; k <= hi; ++k) out.push_back(k);
  } else if (const auto* i = n.as_integer()) {
    if (i->get() < 0) fail(s, "seeds: allowed integers ≥ 0");
    out.push_back(i->get());
  } else {
    fail(s, "seeds: allowed an array of integers or a range \"A-B\"");
  }
  if (out.empty()) fail(s, "seeds: the list is empty");
  std::set<std::int64_t> seen;
  for (std::int64_t v : out)
    if (!seen.insert(v).second) fail(s, "seeds: seed " + std::to_string(v) + " is given twice");
  return out;
}

}  // namespace

std::vector<std::string> SweepSpec::sets(const SweepPoint& p) const {
  std::vector<std::string> out = fixed;
  for (const auto& [k, v] : p.keys) out.push_back(k + "=" + v);
  return out;
}

SweepSpec read_sweep_spec(const std::filesystem::path& file) {
  SweepSpec s;
  s.path = file;
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(s, "cannot open the sweep spec");
  std::string text(1 << 20, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (!in.eof()) fail(s, "larger than 1 MiB: not a sweep spec");
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  s.hash = hex;
  toml::table root;
  try {
    root = toml::parse(text, file.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "line " << e.source().begin.line << ": TOML syntax error: " << e.description();
    std::string msg = os.str();
    for (char& c : msg)
      if (c == '\n' || c == '\r') c = ' ';
    fail(s, msg);
  }
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key != "base" && key != "seeds" && key != "set" && key != "grid" && key != "zip")
      fail(s, "unknown entry '" + key + "': allowed base, seeds, [set], [grid], [zip] (docs/sweeps.md)");
    if ((key == "set" || key == "grid" || key == "zip") && !v.is_table()) fail(s, key + " must be a table, e.g. [" + key + "]");
  }
  if (const toml::node* b = root.get("base")) {
    if (!b->is_string() || b->as_string()->get().empty()) fail(s, "base: allowed the path of a config file (relative to the spec)");
    const std::filesystem::path p(b->as_string()->get());
    s.base = (p.is_absolute() ? p : file.parent_path() / p).string();
  }
  const toml::node* seeds = root.get("seeds");
  if (!seeds) fail(s, "seeds: missing (e.g. seeds = [1, 2, 3] or seeds = \"1-10\")");
  s.seeds = parse_seeds(s, *seeds);
  std::set<std::string> used;
  auto check_key = [&](const std::string& key, const char* where) {
    if (!lfo::sim::is_config_key(key)) fail(s, std::string(where) + ": unknown config key '" + key + "' (docs/config.md)");
    if (key == "init.seed") fail(s, std::string(where) + ": init.seed cannot be swept or set: give the seeds in seeds = [...]");
    if (!used.insert(key).second) fail(s, std::string(where) + ": key '" + key + "' is given twice (in [set], [grid] or [zip])");
  };
  if (const toml::table* set = root["set"].as_table()) {
    std::vector<std::pair<std::string, const toml::node*>> l;
    leaves(*set, "", l);
    for (const auto& [key, node] : l) {
      check_key(key, "[set]");
      s.fixed.push_back(key + "=" + value_text(s, key, *node));
    }
  }
  // Axes: each [grid] key is one axis; the [zip] keys together are one more.
  std::vector<std::vector<std::vector<std::pair<std::string, std::string>>>> axes;
  for (const char* section : {"grid", "zip"}) {
    const toml::table* t = root[section].as_table();
    if (!t) continue;
    std::vector<std::pair<std::string, const toml::node*>> l;
    leaves(*t, "", l);
    std::size_t zip_len = 0;
    std::vector<std::vector<std::pair<std::string, std::string>>> zip_axis;
    for (const auto& [key, node] : l) {
      check_key(key, section == std::string("grid") ? "[grid]" : "[zip]");
      const toml::array* a = node->as_array();
      if (!a) fail(s, std::string("[") + section + "] " + key + ": allowed a list of values, e.g. " + key + " = [1.0, 2.0]");
      if (a->empty()) fail(s, std::string("[") + section + "] " + key + ": the list is empty");
      s.swept.push_back(key);
      if (section == std::string("grid")) {
        std::vector<std::vector<std::pair<std::string, std::string>>> axis;
        for (const toml::node& e : *a) axis.push_back({{key, value_text(s, key, e)}});
        axes.push_back(std::move(axis));
      } else {
        if (zip_len == 0) zip_len = a->size(), zip_axis.resize(zip_len);
        if (a->size() != zip_len)
          fail(s, "[zip] " + key + ": " + std::to_string(a->size()) + " values where the other [zip] lists have " +
                      std::to_string(zip_len) + ": allowed lists of one length");
        for (std::size_t i = 0; i < zip_len; ++i) zip_axis[i].push_back({key, value_text(s, key, *a->get(i))});
      }
    }
    if (!zip_axis.empty()) axes.push_back(std::move(zip_axis));
  }
  // Folder names: the key's last part, or the whole key where two last parts collide.
  std::map<std::string, int> last_count;
  for (const auto& k : s.swept) ++last_count[k.substr(k.rfind('.') + 1)];
  auto short_name = [&](const std::string& k) {
    const std::string last = k.substr(k.rfind('.') + 1);
    std::string full = k;
    for (char& c : full) c = c == '.' ? '-' : c;
    return last_count[last] > 1 ? full : last;
  };
  std::vector<std::vector<std::pair<std::string, std::string>>> combos{{}};
  for (const auto& axis : axes) {
    std::vector<std::vector<std::pair<std::string, std::string>>> next;
    for (const auto& c : combos)
      for (const auto& v : axis) {
        auto n = c;
        n.insert(n.end(), v.begin(), v.end());
        next.push_back(std::move(n));
      }
    combos = std::move(next);
    if (combos.size() > 100000) fail(s, "the grid has more than 100000 points");
  }
  std::set<std::string> names;
  for (auto& c : combos) {
    SweepPoint p;
    p.keys = c;
    for (const auto& [k, v] : c) p.name += (p.name.empty() ? "" : "_") + short_name(k) + "-" + name_text(v);
    if (p.name.empty()) p.name = "point";
    if (!names.insert(p.name).second) fail(s, "two points have the same folder name '" + p.name + "': the lists repeat a value");
    s.points.push_back(std::move(p));
  }
  return s;
}

}  // namespace lfo::tools
