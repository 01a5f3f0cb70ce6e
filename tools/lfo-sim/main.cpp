// lfo-sim: simulate vibrated granular columns. Thin: parse the command line, call lfo::run (runs,
// ensembles, resumes, sweeps) and libsim (configs), print, and map outcomes to exit codes.
// Exit codes: 0 success, 1 runtime failure, 2 bad input, 75 interrupted (a checkpoint is written: resumable).
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "../common/command_line.hpp"
#include "lfo/run/runner.hpp"
#include "lfo/run/slurm.hpp"
#include "lfo/run/sweep.hpp"
#include "lfo/sim/config.hpp"
#include "lfo/sim/config_schema.hpp"
#include "lfo/sim/params.hpp"

namespace {

namespace fs = std::filesystem;
using lfo::sim::Params;

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitBadInput = 2;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

using lfo::run::BadInput;
using lfo::run::load_params;

/// Seven significant digits for the human-readable lines (files hold full precision).
std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", x);
  return buf;
}
std::string fmt(const nlohmann::json& j) { return j.is_number() ? fmt(j.get<double>()) : std::string("n/a"); }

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
  // A bed resting on the floor costs the TC model's rate (docs/performance.md, "a bed at rest";
  // issue #12 item 1): say so before a long run is started.
  if (p.engine.riding_choice.automatic)
    std::cout << "#   engine.riding = \"auto\": " << lfo::sim::riding_auto_decision(p).why << " (docs/engine.md, \"Riding\")\n";
  const bool floor = p.box.z == lfo::sim::ZBoundary::open && p.gravity.g > 0;
  const bool moving = p.drive.shape != lfo::sim::DriveShape::none;
  if (floor && (!moving || d.gamma < 2.5)) {
    const double lift_off = lfo::sim::lift_off_gamma(p.drive.shape);
    const bool at_rest = !moving || d.gamma < lift_off;
    // Riding bounds a bed at rest and cuts one that rests most of each cycle; from Γ = 2 on it
    // changes the cost by 0.66-2.3x (docs/performance.md, "Riding").
    const bool riding_helps = !moving || d.gamma < 2.0;
    std::cout << "#   note: " << (moving ? "Gamma = " + fmt(d.gamma) + " < 2.5" : std::string("no drive"));
    if (p.engine.riding && riding_helps)
      std::cout << ": with engine.riding it rides with the floor while at rest (a bed at rest then costs only its list renewals, "
                   "Gamma = 1.5 35-48x fewer events; docs/performance.md, \"Riding\")\n";
    else
      std::cout << ": a bed resting on the floor costs up to ~10/t_c events per particle and t_g (t_c = " << fmt(p.collision.t_c)
                << (moving && at_rest ? "; below Gamma = " + fmt(lift_off) + " it never leaves the floor" : std::string())
                << (at_rest        ? "; engine.riding = true bounds that"
                    : riding_helps ? "; engine.riding = true cuts it (35-48x at Gamma = 1.5)"
                                   : "; collision.tc = 1e-4 costs 2-16x fewer events, engine.riding = true 1.5-1.7x fewer at Gamma = 2")
                << "; docs/performance.md, \"a bed at rest\")\n";
  }
  std::cout << "#   run: transient " << fmt(d.transient) << " t_g, window " << fmt(d.duration) << " t_g (end at "
            << fmt(d.t_end) << " t_g), " << d.samples << " samples every " << fmt(d.sample_interval) << " t_g\n";
  std::cout << "#   memory: about " << fmt(d.memory_bytes / (1 << 20)) << " MiB (engine and recorded series)\n";
}

/// The config schema (lfo/sim/config_schema.hpp): every key with its type, unit, default and
/// allowed values, as a table or JSON (for scripts that build configs).
int cmd_keys(bool json) {
  using lfo::sim::KeySpec;
  if (json) {
    std::cout << lfo::sim::config_schema_json().dump(2) << "\n";
    return kExitOk;
  }
  for (const KeySpec& k : lfo::sim::config_schema())
    std::cout << k.key << "  [" << lfo::sim::to_string(k.type) << (k.unit == "—" ? "" : ", " + std::string(k.unit)) << "]  default: "
              << k.default_text << "  allowed: " << k.allowed << "\n    " << k.meaning << "\n";
  return kExitOk;
}

int cmd_check(const std::string& config, const std::vector<std::string>& sets, bool json) {
  const Params p = load_params(config, sets);
  lfo::run::check_starting_state(p);  // a continued run's source, as run reads it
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

// ---------------------------------------------------------------------------------------------
// Runs (lfo::run): the tool adds the signals, the progress line and the printing.
// ---------------------------------------------------------------------------------------------
/// The progress line on a terminal (stderr), every 0.2 s: runs done, periods or time, events/s, ETA.
lfo::run::ProgressFn progress_line(bool quiet) {
  if (quiet || !::isatty(STDERR_FILENO)) return {};
  return [](const lfo::run::Progress& p) {
    char line[256];
    if (p.runs > 1)  // an ensemble or a sweep: one line for all of it
      std::snprintf(line, sizeof line, "\r%zu/%zu runs done  %.1f%% of the work  %.3g events/s  ETA %.0f s   ", p.done, p.runs,
                    100 * p.fraction, p.events_per_second(), p.eta());
    else if (p.period > 0)
      std::snprintf(line, sizeof line, "\r%.0f/%.0f periods  t = %.4g t_g  %.3g events/s  ETA %.0f s   ", p.t / p.period,
                    p.t_end / p.period, p.t, p.events_per_second(), p.eta());
    else
      std::snprintf(line, sizeof line, "\rt = %.4g / %.4g t_g  %.3g events/s  ETA %.0f s   ", p.t, p.t_end, p.events_per_second(), p.eta());
    std::cerr << line << std::flush;
  };
}

/// Runs the jobs (SIGINT and SIGTERM checkpoint them), then prints each outcome; returns the exit status.
int run_jobs(lfo::run::Jobs& jobs, int threads, bool quiet, bool json, const std::vector<std::size_t>& chain_of = {}) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const lfo::run::ProgressFn progress = progress_line(quiet);
  lfo::run::run_jobs(jobs, threads, g_stop, progress, chain_of);
  if (progress) std::cerr << "\n";
  nlohmann::json all = nlohmann::json::array();
  for (auto& j : jobs) {
    if (j->result() != lfo::run::Outcome::finished) {
      std::cerr << "lfo-sim: " << (j->result() == lfo::run::Outcome::bad_input ? "error: " : "") << lfo::one_line(j->dir.string() + ": " + j->error)
                << "\n";
      continue;
    }
    all.push_back(j->summary);
    if (!quiet && !json) {
      const auto& s = j->summary;
      std::cout << "lfo-sim: " << j->dir.string() << ": " << s["events"] << " events, " << s["collisions"] << " collisions, "
                << fmt(s["wall_seconds"]) << " s (" << fmt(s["events_per_second"]) << " events/s); <z_cm> = "
                << fmt(s["mean_z_cm"]) << " d, std z_cm = " << fmt(s["std_z_cm"]) << " d, T = " << fmt(s["temperature"])
                << (s.contains("phase") && s["phase"].is_string() ? "; state " + s["phase"].get<std::string>() + " (docs/phase.md)" : std::string())
                << "\n";
    }
  }
  if (json) std::cout << (jobs.size() == 1 && all.size() == 1 ? all[0] : all).dump(2) << "\n";
  return lfo::run::exit_status(jobs);
}

struct RunOptions {
  std::string config, out, seeds;
  std::vector<std::string> sets;
  std::string seed;  ///< --seed as given (validated here: CLI11 would clamp beyond int64)
  bool config_given = false, out_given = false, seeds_given = false;
  int jobs = 1;
  bool force = false, quiet = false, json = false;
};

int cmd_run(const RunOptions& o) {
  std::vector<std::int64_t> seeds;
  // An empty name given on purpose is an error, never a silent fall-back to the default.
  if (o.config_given && o.config.empty()) throw BadInput("the config file name is empty (omit it for the built-in column)");
  if (o.out_given && o.out.empty()) throw BadInput("--out '': the folder name is empty");
  if (o.seeds_given && o.seeds.empty()) throw BadInput("--seeds '': no seed given (e.g. --seeds 1-10)");
  std::int64_t seed = -1;
  if (!o.seed.empty()) {
    long long v = -1;
    const auto [end, ec] = std::from_chars(o.seed.data(), o.seed.data() + o.seed.size(), v);
    if (ec != std::errc() || end != o.seed.data() + o.seed.size() || v < 0)
      throw BadInput("--seed " + o.seed.substr(0, 40) + ": allowed an integer from 0 to 9223372036854775807");
    seed = v;
  }
  if (o.seeds_given) {
    if (seed >= 0) throw BadInput("give --seed or --seeds, not both");
    seeds = lfo::run::parse_seeds(o.seeds);
  }
  std::vector<std::string> sets = o.sets;
  if (seed >= 0) sets.push_back("init.seed=" + std::to_string(seed));
  const Params base = load_params(o.config, sets);  // bad input fails here, before any folder exists
  lfo::run::check_starting_state(base);
  std::string out = o.out;
  if (out.empty()) out = (o.config.empty() ? std::string("column") : fs::path(o.config).stem().string()) + "-run";
  std::vector<Params> members;
  if (seeds.empty()) members.push_back(base);
  for (std::int64_t s : seeds) {
    std::vector<std::string> ms = sets;
    ms.push_back("init.seed=" + std::to_string(s));
    members.push_back(load_params(o.config, ms));
  }
  lfo::run::Jobs jobs = lfo::run::plan_run(out, members, seeds, o.force);
  return run_jobs(jobs, std::min<int>(o.jobs, static_cast<int>(jobs.size())), o.quiet, o.json);
}

/// A run folder: continue it. An ensemble folder (seed-NNNN/ members): finish every unfinished
/// member, leave the finished ones alone.
int cmd_resume(const std::string& dir, int threads, bool quiet, bool json) {
  std::size_t done = 0, members = 0;
  lfo::run::Jobs jobs = lfo::run::plan_resume(dir, &done, &members);
  if (members > 0 && !quiet)
    std::cerr << "lfo-sim: " << dir << ": " << done << " of " << members << " members finished; completing " << jobs.size() << "\n";
  return run_jobs(jobs, std::min<int>(threads, static_cast<int>(jobs.size())), quiet, json);
}

// ---------------------------------------------------------------------------------------------
// Sweeps (docs/sweeps.md)
// ---------------------------------------------------------------------------------------------
struct SweepOptions {
  std::string spec, out;
  int jobs = 1;
  bool force = false, dry_run = false, quiet = false, status = false, json = false, slurm = false;
  int slurm_tasks = 0;   ///< --slurm-tasks (0: one per chain, at most 16)
  std::string sbatch;    ///< --sbatch "OPTIONS" for both jobs
  std::string shard;  ///< "I/N" or "auto" (a SLURM array task); empty: every run
};

std::string span(double s) {
  char b[64];
  if (s < 120) std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 7200) std::snprintf(b, sizeof b, "%.0f min", s / 60);
  else std::snprintf(b, sizeof b, "%.1f h", s / 3600);
  return b;
}

/// --dry-run: a calibration run of each point (its first seed) measures its speed; the estimate
/// scales that to every seed's whole run.
int sweep_estimate(const SweepOptions& o, const lfo::run::SweepSpec& spec, const std::vector<lfo::run::SweepRun>& runs) {
  std::cout << "sweep " << o.spec << ": " << spec.points.size() << " points × " << spec.seeds.size() << " seeds = " << runs.size()
            << " runs into " << o.out << "\n";
  double total = 0;
  for (const lfo::run::SweepRun& r : runs) {
    if (r.seed != spec.seeds.front()) continue;  // each point's first seed (the first units, seed-major)
    const double per_run = lfo::run::calibrate_seconds_per_run(r.params, g_stop);
    total += per_run * static_cast<double>(spec.seeds.size());
    std::cout << "  " << r.point->name << ":";
    for (const auto& [key, v] : r.point->keys) std::cout << " " << key << "=" << v;
    std::cout << "  ≈ " << fmt(per_run) << " s per run\n";
    if (g_stop.load()) return kExitRuntime;
  }
  // A walk's steps run one after another: at most one job per chain (seed × grid point).
  const std::size_t chains = runs.empty() ? 1 : runs.back().chain + 1;
  const int parallel = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(std::max(1, o.jobs)), std::max<std::size_t>(chains, 1)));
  std::cout << "estimate: " << span(total) << " on one core, " << span(total / parallel) << " with --jobs " << o.jobs
            << (parallel < o.jobs && !spec.walk_key.empty() ? " (a walk: " + std::to_string(chains) + " chains run in parallel at most)" : std::string())
            << " (from " << spec.points.size() << " calibration runs: periods 20-40 of each point; a column settles further later)\n";
  return kExitOk;
}

/// --shard dynamic: claim runs until none is left (lfo::run::run_sweep_dynamic); one line per run
/// this process started, resumed, skipped or finished (the log of a SLURM array task).
int sweep_dynamic(const SweepOptions& o, const lfo::run::SweepSpec& spec, const std::vector<lfo::run::SweepRun>& runs) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const fs::path root(o.out);
  const char* host = std::getenv("SLURMD_NODENAME");
  if (!o.quiet)
    std::cerr << "lfo-sim: sweep " << o.spec << ": " << runs.size() << " runs, claimed dynamically by " << o.jobs << " job(s) of this process"
              << (std::getenv("SLURM_ARRAY_TASK_ID") ? std::string(" (SLURM array task ") + std::getenv("SLURM_ARRAY_TASK_ID") + ")" : std::string())
              << (host ? std::string(" on ") + host : std::string()) << "\n";
  const lfo::run::RunEventFn log = [&](const lfo::run::RunEvent& e) {
    if (o.quiet && e.kind != lfo::run::RunEvent::Kind::failed && e.kind != lfo::run::RunEvent::Kind::bad_input) return;
    std::cerr << "lfo-sim: " << e.dir.string() << ": " << lfo::run::to_string(e.kind) << (e.detail.empty() ? "" : ": " + e.detail) << "\n";
  };
  const lfo::run::DynamicSweep r = lfo::run::run_sweep_dynamic(spec, runs, root, o.jobs, o.force, g_stop, log, {});
  lfo::run::write_manifest(root, spec);
  if (!o.quiet)
    std::cerr << "lfo-sim: sweep " << o.spec << ": this process ran " << r.ran << " (" << r.finished << " finished), skipped "
              << r.skipped_finished << " finished before and " << r.skipped_locked << " another process runs; exit "
              << r.status << (r.status == 75 ? " (interrupted: the same command continues)" : "") << "\n";
  if (!o.quiet) std::cout << "lfo-sim: sweep manifest " << (root / "sweep.json").string() << "\n";
  return r.status;
}

/// --status: every run's state from the manifest and the folders (no squeue needed).
int sweep_status(const SweepOptions& o) {
  const fs::path root(o.out.empty() ? o.spec : o.out);
  if (root.empty()) throw BadInput("sweep --status: give the sweep's folder (lfo-sim sweep --status DIR)");
  const lfo::run::SweepStatus st = lfo::run::sweep_status(root);
  if (o.json) {
    std::cout << lfo::run::to_json(st).dump(2) << "\n";
    return kExitOk;
  }
  std::cout << root.string() << ": " << st.runs.size() << " runs of " << st.spec << "\n ";
  for (const auto& [k, n] : st.counts) std::cout << " " << k << " " << n;
  std::cout << "\n";
  for (const lfo::run::RunStatus& r : st.runs) {
    if (r.state == "finished" && !o.quiet) {
      std::cout << "  " << r.dir.string() << "  finished " << r.since << " (" << fmt(r.wall_seconds) << " s)\n";
      continue;
    }
    if (r.state == "finished") continue;
    std::cout << "  " << r.dir.string() << "  " << r.state;
    if (r.state == "running") std::cout << " (PID " << r.pid << (r.host.empty() ? "" : " on " + r.host) << ", since " << r.since << ")";
    else if (r.state == "failed") std::cout << " " << r.since << ": " << r.error;
    else if (!r.since.empty()) std::cout << " " << r.since;
    std::cout << "\n";
  }
  return kExitOk;
}

/// --slurm: the array job and its gather job written into DIR/slurm/ and (without --dry-run) submitted.
int sweep_slurm(const SweepOptions& o, const std::vector<lfo::run::SweepRun>& runs) {
  const fs::path self = fs::read_symlink("/proc/self/exe");
  const fs::path model = fs::exists(self.parent_path() / "lfo-model") ? self.parent_path() / "lfo-model" : fs::path("lfo-model");
  const std::size_t chains = runs.empty() ? 1 : runs.back().chain + 1;
  const int tasks = o.slurm_tasks > 0 ? o.slurm_tasks : static_cast<int>(std::min<std::size_t>(chains, 16));
  const lfo::run::SlurmJobs j = lfo::run::write_slurm_jobs(o.spec, o.out, self, model, tasks, o.jobs, o.sbatch);
  std::cout << "lfo-sim: wrote " << j.array_script.string() << " and " << j.gather_script.string() << "\n";
  if (o.dry_run) {
    std::cout << lfo::run::shell_line(j.array_command) << "\n" << lfo::run::shell_line(j.gather_command) << "   # AFTEROK_JOBID: the array's job id\n";
    return kExitOk;
  }
  const auto [array_id, gather_id] = lfo::run::submit_slurm_jobs(j);
  std::cout << "lfo-sim: submitted array job " << array_id << " (" << tasks << " tasks) and gather job " << gather_id
            << " (afterok: " << (fs::absolute(o.out) / "fit.csv").string() << "); lfo-sim sweep --status " << o.out << " follows it\n";
  return kExitOk;
}

int cmd_sweep(const SweepOptions& o) {
  if (o.status) return sweep_status(o);
  if (o.spec.empty()) throw BadInput("sweep: the spec file name is empty");
  if (o.out.empty()) throw BadInput("sweep: --out DIR is required (the sweep's folder)");
  const bool dynamic = o.shard == "dynamic";
  const lfo::run::Shard shard = dynamic ? lfo::run::Shard{} : lfo::run::parse_shard(o.shard);
  const lfo::run::SweepSpec spec = lfo::run::read_sweep_spec(o.spec);
  const fs::path root(o.out);
  // Every point of every seed is resolved before anything is written (bad input: exit 2).
  const std::vector<lfo::run::SweepRun> runs = lfo::run::resolve_sweep(spec, root);
  lfo::run::check_sweep_folder(spec, root, o.force);
  if (o.slurm) return sweep_slurm(o, runs);
  if (o.dry_run) return sweep_estimate(o, spec, runs);
  if (dynamic) return sweep_dynamic(o, spec, runs);
  // From the shard's mark on, SIGINT and SIGTERM stop through the normal path (the mark is
  // removed on the way out; the default action would leave it behind for the next shard to clear).
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto mark = lfo::run::claim_sweep_folder(spec, root, o.force, shard);
  if (mark && !mark->warning().empty()) std::cerr << "lfo-sim: warning: " << mark->warning() << "\n";
  lfo::run::SweepPlan plan = lfo::run::plan_sweep(spec, runs, root, shard, o.force);
  if (!o.quiet)
    std::cerr << "lfo-sim: sweep " << o.spec << ": " << plan.runs << " runs"
              << (shard.count > 1 ? ", shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) + " takes " +
                                        std::to_string(plan.runs - plan.others)
                                  : std::string())
              << ", " << plan.skipped << " finished before, " << plan.jobs.size() << " to run with "
              << std::min<std::size_t>(static_cast<std::size_t>(o.jobs), std::max<std::size_t>(plan.jobs.size(), 1)) << " jobs\n";
  int status = kExitOk;
  if (!plan.jobs.empty()) status = run_jobs(plan.jobs, std::min<int>(o.jobs, static_cast<int>(plan.jobs.size())), true, false, plan.chain_of);
  lfo::run::write_manifest(root, spec);
  if (!o.quiet) std::cout << "lfo-sim: sweep manifest " << (root / "sweep.json").string() << "\n";
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lfo-sim: event-driven simulation of a vertically vibrated column of rough inelastic spheres"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lfo-sim " LFO_VERSION);

  std::string config;
  std::vector<std::string> sets;
  bool json = false;
  auto* check = app.add_subcommand("check", "Validate a config and print the resolved parameters, derived ones included");
  check->add_option("config", config, "TOML config file (default: the built-in column, data/configs/column.toml)");
  check->add_option("--set", sets, "Override a key: --set section.key=value (repeatable)")->take_all()->allow_extra_args(false);
  check->add_flag("--json", json, "Print JSON instead of TOML");

  bool keys_json = false;
  auto* keys = app.add_subcommand("keys", "List every config key with its type, unit, default and allowed values (docs/config.md)");
  keys->add_flag("--json", keys_json, "Print JSON (key, type, unit, default, allowed, meaning, min, max)");

  RunOptions ro;
  auto* run = app.add_subcommand("run", "Run a simulation into a run folder (docs/file-formats.md)");
  run->add_option("config", ro.config, "TOML config file (default: the built-in column)");
  run->add_option("--out", ro.out, "Run folder (default: CONFIGNAME-run)");
  run->add_option("--set", ro.sets, "Override a key: --set section.key=value (repeatable)")->take_all()->allow_extra_args(false);
  run->add_option("--seed", ro.seed, "Random seed (overrides init.seed), 0 … 2^63−1");
  run->add_option("--seeds", ro.seeds, "An ensemble: seeds A-B or A,B,C, one run each in OUT/seed-NNNN/");
  run->add_option("--jobs", ro.jobs, "Runs in parallel (with --seeds)")->check(CLI::Range(1, 1024));
  run->add_flag("--force", ro.force, "Overwrite an existing run folder");
  run->add_flag("--quiet", ro.quiet, "Print nothing but errors");
  run->add_flag("--json", ro.json, "Print the summary as JSON");

  std::string resume_dir;
  bool rquiet = false, rjson = false;
  int rjobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  auto* resume = app.add_subcommand("resume", "Continue an interrupted run from its last checkpoint, or finish an ensemble");
  resume->add_option("dir", resume_dir, "Run folder, or an ensemble folder (its seed-NNNN/ members)")->required();
  resume->add_option("--jobs", rjobs, "Members in parallel for an ensemble (default: the cores)")->check(CLI::Range(1, 1024));
  resume->add_flag("--quiet", rquiet, "Print nothing but errors");
  resume->add_flag("--json", rjson, "Print the summary as JSON");

  SweepOptions so;
  so.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  auto* sweep = app.add_subcommand("sweep", "Run a grid of configs × seeds (docs/sweeps.md); resumable, one manifest sweep.json");
  sweep->add_option("spec", so.spec, "Sweep spec (TOML: base, seeds, [set], [grid], [zip]); with --status: the sweep's folder")->required();
  sweep->add_option("--out", so.out, "The sweep's folder: DIR/POINT/seed-NNNN/ and DIR/sweep.json (required but with --status)");
  sweep->add_flag("--status", so.status, "Print every run's state (finished, running: by which PID and host, interrupted, failed, pending) and when; nothing runs");
  sweep->add_flag("--json", so.json, "With --status: print JSON");
  sweep->add_flag("--slurm", so.slurm, "Write DIR/slurm/array.sbatch (tasks claim runs dynamically) and gather.sbatch (lfo-model fit into DIR/fit.csv, afterok) and submit both with sbatch (--dry-run: write and print the commands only)");
  sweep->add_option("--slurm-tasks", so.slurm_tasks, "With --slurm: array tasks (default: one per run or walk chain, at most 16)")->check(CLI::Range(1, 100000));
  sweep->add_option("--sbatch", so.sbatch, "With --slurm: more sbatch options for both jobs, e.g. \"--time=2:00:00 --partition=short\"");
  sweep->add_option("--jobs", so.jobs, "Runs at once (default: the cores)")->check(CLI::Range(1, 1024));
  sweep->add_flag("--force", so.force, "Accept a changed spec: redo the runs whose config changed");
  sweep->add_flag("--dry-run", so.dry_run, "Print the points and a run-time estimate from short calibration runs; run nothing");
  sweep->add_flag("--quiet", so.quiet, "Print nothing but errors (with --status: leave the finished runs out)");
  sweep->add_option("--shard", so.shard,
                    "Run only this process's share I/N of the runs (a walk: of its chains), 0 ≤ I < N; 'auto': the SLURM array "
                    "task's (SLURM_ARRAY_TASK_ID, _COUNT, _MIN, _STEP); 'dynamic': claim the next unfinished, unlocked run "
                    "until none is left (any number of processes, re-submitted or extra tasks share what is left). "
                    "Shards may run at once into one --out");

  if (const auto stop = lfo::tools::parse_command_line(app, argc, argv, "lfo-sim")) return *stop;
  if (so.slurm && sweep->count("--jobs") == 0) so.jobs = 1;
  if (sweep->parsed() && sweep->count("--shard") > 0 && so.shard.empty()) {  // issue #25 item 7: '' ran everything
    std::cerr << "lfo-sim: error: --shard '': allowed I/N with 0 ≤ I < N, auto or dynamic\n";
    return kExitBadInput;
  }  // an array task asks for one CPU unless told
  ro.config_given = run->count("config") > 0, ro.out_given = run->count("--out") > 0, ro.seeds_given = run->count("--seeds") > 0;
  if (check->parsed() && check->count("config") > 0 && config.empty()) {
    std::cerr << "lfo-sim: error: the config file name is empty (omit it for the built-in column)\n";
    return kExitBadInput;
  }

  try {
    if (check->parsed()) return cmd_check(config, sets, json);
    if (keys->parsed()) return cmd_keys(keys_json);
    if (run->parsed()) return cmd_run(ro);
    if (resume->parsed()) return cmd_resume(resume_dir, rjobs, rquiet, rjson);
    if (sweep->parsed()) return cmd_sweep(so);
  } catch (const lfo::Error& e) {  // configuration, input, sweep spec, checkpoint: bad input
    std::cerr << "lfo-sim: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "lfo-sim: runtime error: " << lfo::one_line(e.what()) << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}
