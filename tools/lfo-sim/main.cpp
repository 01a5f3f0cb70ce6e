// lfo-sim: simulate vibrated granular columns (libsim). Thin: parse, call libsim, print.
// Exit codes: 0 success, 1 runtime failure, 2 bad input.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lfo/sim/config.hpp"
#include "lfo/sim/params.hpp"

namespace {

using lfo::sim::Params;

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitBadInput = 2;

Params load(const std::string& path, const std::vector<std::string>& sets) {
  return path.empty() ? lfo::sim::default_config(sets) : lfo::sim::load_config(path, sets);
}

/// Seven significant digits for the human-readable block (the TOML above it is exact).
std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", x);
  return buf;
}

void print_derived(const Params& p) {
  const auto& d = p.derived;
  std::cout << "\n# derived (physics.md §1.1, §2.1)\n";
  std::cout << "#   N = " << d.n << " particles, filling N/(lx ly) = " << fmt(d.filling) << "\n";
  if (p.drive.shape != lfo::sim::DriveShape::none) {
    std::cout << "#   omega = " << fmt(d.omega) << " rad/t_g, f = " << fmt(d.frequency) << " 1/t_g, T = " << fmt(d.period)
              << " t_g\n";
    std::cout << "#   S = A^2 omega^2/(g d) = " << fmt(d.strength) << ", Gamma = A omega^2/g = " << fmt(d.gamma) << "\n";
    if (p.drive.shape == lfo::sim::DriveShape::biparabolic)
      std::cout << "#   bi-parabolic v0 = 8A/T = " << fmt(d.v0) << " d/t_g, alpha = 32A/T^2 = " << fmt(d.alpha) << " d/t_g^2\n";
    std::cout << "#   max wall speed = " << fmt(d.max_wall_speed) << " d/t_g, max wall acceleration = "
              << fmt(d.max_wall_acceleration) << " d/t_g^2\n";
  }
  std::cout << "#   run: transient " << fmt(d.transient) << " t_g, window " << fmt(d.duration) << " t_g (end at "
            << fmt(d.t_end) << " t_g), " << d.samples << " samples every " << fmt(d.sample_interval) << " t_g\n";
}

int cmd_check(const std::string& config, const std::vector<std::string>& sets, bool json) {
  const Params p = load(config, sets);
  if (json) {
    nlohmann::json j;
    j["config"] = lfo::sim::to_json(p);
    j["derived"] = lfo::sim::derived_json(p);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << lfo::sim::to_toml(p);
    print_derived(p);
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lfo-sim: event-driven simulation of a vertically vibrated column of rough inelastic spheres"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lfo-sim 0.1.0");

  std::string config;
  std::vector<std::string> sets;
  bool json = false;
  auto* check = app.add_subcommand("check", "Validate a config and print the resolved parameters, derived ones included");
  check->add_option("config", config, "TOML config file (default: the built-in column, data/configs/column.toml)");
  check->add_option("--set", sets, "Override a key: --set section.key=value (repeatable)")->take_all();
  check->add_flag("--json", json, "Print JSON instead of TOML");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "lfo-sim: error: " << e.what() << " (see lfo-sim --help)\n";
    return kExitBadInput;
  }

  try {
    if (check->parsed()) return cmd_check(config, sets, json);
  } catch (const lfo::sim::ConfigError& e) {
    std::cerr << "lfo-sim: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "lfo-sim: runtime error: " << e.what() << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}
