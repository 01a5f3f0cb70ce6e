// A sweep's runs (docs/sweeps.md): every point × seed resolved into parameters, put in
// seed-major order with a walk's steps chained, split into shards, turned into jobs against what
// the sweep folder already holds, and the manifest DIR/sweep.json that lists them, written and
// read by this one piece (lfo-sim sweep, lfo-model, Python).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lfo/run/runner.hpp"
#include "lfo/run/sweep_spec.hpp"
#include "lfo/sim/params.hpp"

namespace lfo::run {

/// This process's share of a sweep: the work units u (runs in seed-major order, or a walk's
/// chains) with u % count == index.
struct Shard {
  std::size_t index = 0, count = 1;
  bool mine(std::size_t unit) const { return unit % count == index; }
};

/// "I/N" (0 ≤ I < N), or "auto": SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN of
/// SLURM_ARRAY_TASK_COUNT, as sbatch --array sets them; empty: the whole sweep. BadInput.
Shard parse_shard(const std::string& text);

/// One run of a sweep.
struct SweepRun {
  const SweepPoint* point = nullptr;
  std::int64_t seed = 0;
  lfo::sim::Params params;
  std::filesystem::path dir;  ///< relative to the sweep folder: POINT/seed-NNNN
  std::size_t unit = 0;       ///< its place in seed-major order
  std::size_t chain = 0;      ///< its chain (a walk's grid point and seed; otherwise == unit)
  /// The unit a shard is dealt: the run's place, or its chain's (a walk's steps stay together).
  std::size_t shard_unit(bool walk) const { return walk ? chain : unit; }
};

/// Every run of the spec into `root`, resolved (ConfigError → BadInput "sweep point NAME: …")
/// before anything is written, in seed-major order: every point's first seed before any point's
/// second, so that a sweep cut short leaves every point with some seeds. A walk's step continues
/// from the previous step's run of the same seed (by absolute path under `root`).
std::vector<SweepRun> resolve_sweep(const SweepSpec& spec, const std::filesystem::path& root);

/// The jobs of this shard, against what `root` holds: a finished run of the same config is
/// skipped, one interrupted resumes, one of another config is refused unless `force` (then
/// redone), and once a walk's step runs again every later step of its chain starts afresh.
/// Refuses (BadInput) a folder holding another spec's sweep unless `force`.
struct SweepPlan {
  Jobs jobs;
  std::vector<std::size_t> chain_of;  ///< per job: its chain (run_jobs)
  std::size_t runs = 0;               ///< of the whole sweep
  std::size_t skipped = 0;            ///< finished before, this shard's
  std::size_t others = 0;             ///< other shards' runs
};
SweepPlan plan_sweep(const SweepSpec& spec, const std::vector<SweepRun>& runs, const std::filesystem::path& root,
                     const Shard& shard, bool force);

/// Refuses `root` if it holds a sweep of another spec (unless `force`) or is not a folder.
void check_sweep_folder(const SweepSpec& spec, const std::filesystem::path& root, bool force);

/// The manifest DIR/sweep.json: the spec, and every point's keys, runs and their status (written
/// atomically; format "lfo sweep 1", docs/sweeps.md).
void write_manifest(const std::filesystem::path& root, const SweepSpec& spec);

/// One run as a manifest lists it.
struct ManifestRun {
  std::string point;          ///< the point's folder name
  nlohmann::json keys;        ///< the point's swept keys → values
  std::int64_t seed = 0;
  std::filesystem::path dir;  ///< the run's folder (the sweep folder joined)
};
/// Reads DIR/sweep.json (InputError-kind BadInput if it is not a manifest).
std::vector<ManifestRun> read_manifest(const std::filesystem::path& root);

/// Folders given to an analysis, as runs: a run folder is itself; an ensemble folder its finished
/// members; a sweep folder (sweep.json) its finished runs, each with its point and swept keys in
/// `point_of[dir]` ({"point", "sweep_keys"}). `notes`: one line per folder that left runs out, and why.
/// BadInput when nothing finished is left.
std::vector<std::string> expand_run_folders(const std::vector<std::string>& dirs, std::map<std::string, nlohmann::json>& point_of,
                                            std::vector<std::string>& notes);

/// A sweep's calibration (lfo-sim sweep --dry-run): the wall seconds per whole run of the point,
/// from the second 20 periods (or 2% of the run) of a run started on the lattice. Stops early when `stop` is set.
double calibrate_seconds_per_run(const lfo::sim::Params& p, const std::atomic<bool>& stop);

}  // namespace lfo::run
