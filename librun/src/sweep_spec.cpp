#include "lfo/run/sweep_spec.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "lfo/base/hash.hpp"
#include "lfo/run/folder.hpp"
#include "lfo/sim/config.hpp"

namespace lfo::run {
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
    // The text --seeds takes: "1-10", "1,3,5", "7" or a mix (one parser for both).
    if (str->get().size() > 4096) fail(s, "seeds: a text of " + std::to_string(str->get().size()) + " characters; allowed \"A-B\", \"A,B,C\" or a mix, at most 4096");
    try {
      out = lfo::run::parse_seeds(str->get(), "seeds =");
    } catch (const BadInput& e) {
      fail(s, e.what());
    }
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
  std::error_code ec;
  if (const auto st = std::filesystem::status(file, ec); !ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    fail(s, std::string("not a sweep spec (") + (std::filesystem::is_directory(st) ? "a folder" : "not a regular file") + "): allowed a TOML file");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(s, "cannot open the sweep spec");
  std::string text(1 << 20, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (!in.eof()) fail(s, "larger than 1 MiB: not a sweep spec");
  s.hash = lfo::base::hex16(lfo::base::fnv1a(text));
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
    if (key != "base" && key != "seeds" && key != "set" && key != "grid" && key != "zip" && key != "walk")
      fail(s, "unknown entry '" + key + "': allowed base, seeds, [set], [grid], [zip], [walk] (docs/sweeps.md)");
    if ((key == "set" || key == "grid" || key == "zip" || key == "walk") && !v.is_table()) fail(s, key + " must be a table, e.g. [" + key + "]");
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
  // The walk: its values sorted, then stepped up, down, or both (the turning value once).
  struct Step {
    std::string value, leg;
  };
  std::vector<Step> steps;
  if (const toml::table* w = root["walk"].as_table()) {
    for (const auto& [k, v] : *w)
      if (k.str() != "key" && k.str() != "values" && k.str() != "direction")
        fail(s, "[walk] " + std::string(k.str()) + ": unknown entry: allowed key, values, direction");
    const auto* key = w->get_as<std::string>("key");
    if (!key) fail(s, "[walk] key: missing, e.g. key = \"drive.strength\"");
    s.walk_key = key->get();
    check_key(s.walk_key, "[walk]");
    // Each step starts from the previous step's particles: the box and N must stay.
    if (s.walk_key.rfind("box.", 0) == 0 || s.walk_key.rfind("particles.", 0) == 0 || s.walk_key.rfind("init.", 0) == 0)
      fail(s, "[walk] key = \"" + s.walk_key + "\": a walk continues each step from the previous one's particles, so it cannot step the box, the particles or the initial state: allowed e.g. drive.strength, drive.omega, drive.gamma, drive.amplitude");
    const toml::array* a = w->get_as<toml::array>("values");
    if (!a || a->size() < 2) fail(s, "[walk] values: allowed a list of at least 2 numbers, e.g. values = [10.0, 12.0, 14.0]");
    std::vector<double> vals;
    for (const toml::node& e : *a) {
      if (!e.is_number()) fail(s, "[walk] values: allowed numbers");
      vals.push_back(e.is_integer() ? static_cast<double>(e.as_integer()->get()) : e.value<double>().value_or(0.0));
    }
    std::sort(vals.begin(), vals.end());
    if (std::adjacent_find(vals.begin(), vals.end()) != vals.end()) fail(s, "[walk] values: a value is given twice");
    const auto* dir = w->get_as<std::string>("direction");
    const std::string d = dir ? dir->get() : "up-down";
    std::vector<Step> up, down;
    for (double v : vals) up.push_back({lfo::sim::format_number(v, true), "up"});
    for (auto it = vals.rbegin(); it != vals.rend(); ++it) down.push_back({lfo::sim::format_number(*it, true), "down"});
    if (d == "up") steps = up;
    else if (d == "down") steps = down;
    else if (d == "up-down") steps = up, steps.insert(steps.end(), down.begin() + 1, down.end());
    else if (d == "down-up") steps = down, steps.insert(steps.end(), up.begin() + 1, up.end());
    else fail(s, "[walk] direction = \"" + d.substr(0, 40) + "\": allowed \"up\", \"down\", \"up-down\", \"down-up\"");
    s.swept.push_back(s.walk_key);
  }
  std::set<std::string> names;
  for (auto& c : combos) {
    SweepPoint base;
    base.keys = c;
    for (const auto& [k, v] : c) base.name += (base.name.empty() ? "" : "_") + short_name(k) + "-" + name_text(v);
    if (steps.empty()) {
      if (base.name.empty()) base.name = "point";
      if (!names.insert(base.name).second) fail(s, "two points have the same folder name '" + base.name + "': the lists repeat a value");
      s.points.push_back(std::move(base));
      continue;
    }
    for (std::size_t j = 0; j < steps.size(); ++j) {
      SweepPoint p = base;
      p.keys.push_back({s.walk_key, steps[j].value});
      char step[32];
      std::snprintf(step, sizeof step, "walk-%03zu-%s", j, steps[j].leg.c_str());
      p.name = (base.name.empty() ? "" : base.name + "_") + step + "_" + short_name(s.walk_key) + "-" + name_text(steps[j].value);
      p.walk_step = static_cast<int>(j);
      p.walk_leg = steps[j].leg;
      p.previous = j == 0 ? -1 : static_cast<std::ptrdiff_t>(s.points.size()) - 1;
      names.insert(p.name);
      s.points.push_back(std::move(p));
    }
  }
  return s;
}

}  // namespace lfo::run
