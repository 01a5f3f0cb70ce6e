// A sweep's runs (docs/sweeps.md): every point × seed resolved into parameters, put in
// seed-major order with a walk's steps chained, split into shards, turned into jobs against what
// the sweep folder already holds, and the manifest DIR/sweep.json that lists them, written and
// read by this one piece (lfo-sim sweep, lfo-model, Python).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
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

/// "I/N" (0 ≤ I < N), or "auto": (SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP
/// of SLURM_ARRAY_TASK_COUNT, as sbatch --array sets them; empty: the whole sweep. BadInput.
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

/// check_sweep_folder and the first write_manifest as one step, under the sweep folder's own lock
/// (root/.lfo-sweep-lock, held for those milliseconds): of two processes starting sweeps of two
/// specs into one folder at once, one writes its manifest and the other is refused (issue #25
/// item 5: both ran, and the folder mixed them). The folder is made if missing.
///
/// A static shard (`shard.count` > 1) also leaves its mark there, under the same lock: a
/// ShardMark, held while it lives. Shards of one sweep must share N: two live shards of another N
/// (2 and 3 at once) partition the runs differently, some runs are taken by both and some by
/// neither run of either count (issue #25 item 5) — the mark's `warning` then names the other.
class ShardMark;
std::unique_ptr<ShardMark> claim_sweep_folder(const SweepSpec& spec, const std::filesystem::path& root, bool force,
                                              const Shard& shard = {});

/// root/.lfo-shard.HOST.PID holding "I/N", flocked by its process while this object lives
/// (removed when it ends; a mark whose process died is removed by the next shard that looks).
class ShardMark {
 public:
  ShardMark(const std::filesystem::path& root, const Shard& shard);
  ~ShardMark();
  ShardMark(const ShardMark&) = delete;
  ShardMark& operator=(const ShardMark&) = delete;
  /// One line when a live shard of another N shares the folder, else empty.
  const std::string& warning() const { return warning_; }

 private:
  int fd_ = -1;
  std::filesystem::path path_;
  std::string warning_;
};

/// Dynamic shards (`lfo-sim sweep --shard dynamic`; a SLURM array's tasks): any number of
/// processes share one sweep folder by claiming work as they go. Each worker takes the sweep's
/// chains in seed-major order (a chain: one run, or a walk's steps of one grid point and seed)
/// and, step by step, the folder's lock: a locked run is another process's (skipped, with the
/// rest of its chain), a finished run of the same config is skipped, an interrupted one resumed,
/// any other run; a walk's next step is locked before the last one is let go (no other process
/// can slip in between). Re-submitted or extra tasks thus share what is left, whatever their
/// count, index or step. The same folders and bits as one process (tests/cli/sweep_dynamic.sh).
struct RunEvent {
  enum class Kind { started, resumed, skipped_finished, skipped_locked, finished, interrupted, failed, bad_input };
  Kind kind;
  std::filesystem::path dir;  ///< relative to the sweep folder
  std::string detail;         ///< the outcome's line (failed, interrupted), or the summary's events and seconds
};
std::string_view to_string(RunEvent::Kind k);
using RunEventFn = std::function<void(const RunEvent&)>;  ///< called on the workers' threads, one at a time

struct DynamicSweep {
  std::size_t runs = 0;                                       ///< of the whole sweep
  std::size_t ran = 0, finished = 0, skipped_finished = 0, skipped_locked = 0;
  int status = 0;                                             ///< as exit_status: 2, 1, 75 or 0
};
/// Runs this process's claims with `threads` workers until no chain is left; refuses (BadInput),
/// before any run, a folder of another spec or a run of another config (unless `force`).
/// `progress` as in run_jobs (runs: the sweep's, done: the runs this process ran or skipped).
DynamicSweep run_sweep_dynamic(const SweepSpec& spec, const std::vector<SweepRun>& runs, const std::filesystem::path& root, int threads,
                               bool force, std::atomic<bool>& stop, const RunEventFn& on_event = {}, const ProgressFn& progress = {});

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

/// One run of a sweep as `lfo-sim sweep --status` reports it, from the manifest and the folder:
/// `state` is running (a live process holds its lock: `pid`, `host`), finished, failed (its
/// .lfo-failed line in `error`), interrupted (a checkpoint to resume) or pending (not started, or
/// stopped before its first checkpoint); `since` the UTC time of the file that says so.
struct RunStatus {
  std::string point;
  std::int64_t seed = 0;
  std::filesystem::path dir;  ///< relative to the sweep folder
  std::string state, since, pid, host, error;
  double wall_seconds = 0;    ///< finished: summary.json's wall_seconds
};
struct SweepStatus {
  std::string spec, spec_hash;
  std::vector<RunStatus> runs;
  std::map<std::string, std::size_t> counts;  ///< per state, every state present (0 included)
};
/// BadInput when `root` holds no sweep manifest.
SweepStatus sweep_status(const std::filesystem::path& root);
nlohmann::json to_json(const SweepStatus& s);

/// A sweep's calibration (lfo-sim sweep --dry-run): the wall seconds per whole run of the point,
/// from the second 20 periods (or 2% of the run) of a run started on the lattice. Stops early when `stop` is set.
double calibrate_seconds_per_run(const lfo::sim::Params& p, const std::atomic<bool>& stop);

}  // namespace lfo::run
