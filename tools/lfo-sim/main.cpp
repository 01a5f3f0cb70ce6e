// lfo-sim: simulate vibrated granular columns (libsim). Thin: parse, call libsim, print.
// Exit codes: 0 success, 1 runtime failure, 2 bad input.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <chrono>
#include <filesystem>
#include <unistd.h>

#include "lfo/sim/config.hpp"
#include "lfo/sim/io/files.hpp"
#include "lfo/sim/io/summary.hpp"
#include "lfo/sim/params.hpp"
#include "lfo/sim/simulation.hpp"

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

struct RunOptions {
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  std::int64_t seed = -1;
  bool force = false, quiet = false, json = false;
};

/// Runs one simulation into `out`: config.toml (resolved) and summary.json, both atomic.
int cmd_run(const RunOptions& o) {
  std::vector<std::string> sets = o.sets;
  if (o.seed >= 0) sets.push_back("init.seed=" + std::to_string(o.seed));
  const Params p = load(o.config, sets);  // bad input fails here, before any folder exists
  namespace fs = std::filesystem;
  std::string out = o.out;
  if (out.empty()) out = (o.config.empty() ? std::string("column") : fs::path(o.config).stem().string()) + "-run";
  const fs::path dir(out);
  if (fs::exists(dir) && !o.force) {
    std::cerr << "lfo-sim: error: output folder '" << out << "' exists (use --force to overwrite)\n";
    return kExitBadInput;
  }
  fs::create_directories(dir);
  lfo::sim::io::write_file_atomic(dir / "config.toml", lfo::sim::to_toml(p));

  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  lfo::sim::Simulation sim(p);
  const bool progress = !o.quiet && ::isatty(STDERR_FILENO);
  const double t_end = p.derived.t_end;
  const double chunk = t_end / 1000.0;
  double last_print = -1.0;
  for (int k = 1; k <= 1000; ++k) {
    sim.advance_to(k == 1000 ? t_end : chunk * k);
    const double el = seconds();
    if (progress && el - last_print > 0.5) {
      last_print = el;
      const double frac = sim.time() / t_end;
      const double eta = frac > 0 ? el * (1.0 - frac) / frac : 0.0;
      char line[256];
      if (p.derived.period > 0)
        std::snprintf(line, sizeof line, "\r%.0f/%.0f periods  t = %.4g t_g  %.3g events/s  ETA %.0f s   ",
                      sim.time() / p.derived.period, t_end / p.derived.period, sim.time(),
                      static_cast<double>(sim.statistics().events) / el, eta);
      else
        std::snprintf(line, sizeof line, "\rt = %.4g / %.4g t_g  %.3g events/s  ETA %.0f s   ", sim.time(), t_end,
                      static_cast<double>(sim.statistics().events) / el, eta);
      std::cerr << line << std::flush;
    }
  }
  if (progress) std::cerr << "\n";
  const nlohmann::json summary = lfo::sim::io::summary_json(sim, seconds());
  lfo::sim::io::write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
  if (o.json) {
    std::cout << summary.dump(2) << "\n";
  } else if (!o.quiet) {
    std::cout << "lfo-sim: " << out << ": " << summary["events"] << " events, " << summary["collisions"]
              << " collisions in " << fmt(summary["wall_seconds"].get<double>()) << " s ("
              << fmt(summary["events_per_second"].is_null() ? 0.0 : summary["events_per_second"].get<double>())
              << " events/s); <z_cm> = "
              << (summary["mean_z_cm"].is_null() ? std::string("n/a") : fmt(summary["mean_z_cm"].get<double>()))
              << ", std z_cm = "
              << (summary["std_z_cm"].is_null() ? std::string("n/a") : fmt(summary["std_z_cm"].get<double>())) << "\n";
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

  RunOptions ro;
  auto* run = app.add_subcommand("run", "Run a simulation into a run folder (config.toml, summary.json)");
  run->add_option("config", ro.config, "TOML config file (default: the built-in column)");
  run->add_option("--out", ro.out, "Run folder (default: CONFIGNAME-run)");
  run->add_option("--set", ro.sets, "Override a key: --set section.key=value (repeatable)")->take_all();
  run->add_option("--seed", ro.seed, "Random seed (overrides init.seed)")->check(CLI::NonNegativeNumber);
  run->add_flag("--force", ro.force, "Overwrite an existing run folder");
  run->add_flag("--quiet", ro.quiet, "Print nothing but errors");
  run->add_flag("--json", ro.json, "Print the summary as JSON");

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
    if (run->parsed()) return cmd_run(ro);
  } catch (const lfo::sim::ConfigError& e) {
    std::cerr << "lfo-sim: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "lfo-sim: runtime error: " << e.what() << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}
