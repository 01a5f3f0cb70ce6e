// Running runs: one run into its folder (checkpoint cadence, stop request, full-disk recovery),
// and many on a thread pool (a walk's steps in order), with progress reported on the caller's
// thread. Planning a run, an ensemble or a resume into jobs: the folders made, locked and
// cleared, config.toml written, before anything simulates. lfo-sim and the Python module are
// thin layers over these (docs/python.md).
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lfo/run/folder.hpp"
#include "lfo/sim/params.hpp"

namespace lfo::run {

/// A job's outcome; the values are lfo-sim's exit statuses (README, "exit status").
enum class Outcome : int {
  pending = -1,
  finished = 0,      ///< outputs written, checkpoint removed
  failed = 1,        ///< a runtime failure (a full disk, memory), or not started after its walk's step failed
  bad_input = 2,     ///< a checkpoint or starting state that cannot be used
  interrupted = 75,  ///< stopped by a stop request with a checkpoint written, or not started because of
                     ///< it: resumable, nothing is wrong (EX_TEMPFAIL: "try again")
};

/// One run of `params` into `dir`.
struct Job {
  std::unique_ptr<FolderLock> lock;  ///< taken before the folder is touched
  lfo::sim::Params params;
  std::filesystem::path dir;
  std::string config_toml;  ///< config.toml's bytes (to_toml(params))
  bool resume = false;      ///< continue from dir/checkpoint.bin
  // Written by the running thread, read by the caller's (progress).
  std::atomic<double> fraction{0.0};
  std::atomic<std::uint64_t> events{0};
  std::atomic<int> outcome{static_cast<int>(Outcome::pending)};
  // Valid once outcome != pending.
  bool interrupted = false;  ///< result() == interrupted: stopped by the stop flag (a checkpoint is written, or it never started)
  std::string error;         ///< why it did not finish (one line)
  nlohmann::json summary;    ///< summary.json's content once finished

  Outcome result() const { return static_cast<Outcome>(outcome.load()); }
};
using Jobs = std::vector<std::unique_ptr<Job>>;

/// What a progress callback sees, on the caller's thread, about every 0.2 s.
struct Progress {
  std::size_t runs = 0, done = 0;  ///< jobs, and jobs with an outcome
  double fraction = 0;             ///< of the whole work, 0 … 1 (mean of the jobs' sim-time fractions)
  double events = 0;               ///< events so far, all jobs
  double elapsed = 0;              ///< wall seconds since the jobs started
  double t = 0, t_end = 0;         ///< a single job: its time and end [t_g]
  double period = 0;               ///< a single job: the drive period [t_g] (0: no drive)
  double events_per_second() const { return events / (elapsed > 1e-9 ? elapsed : 1e-9); }
  double eta() const { return fraction > 0 ? elapsed * (1 - fraction) / fraction : 0.0; }
};
using ProgressFn = std::function<void(const Progress&)>;

/// Runs one job to its end, or until `stop` is set (then a checkpoint is written and the job is
/// `interrupted`). Never throws: the outcome and error say what happened.
/// Checkpoints every derived.checkpoint_interval; a failed write of the outputs keeps the
/// finished run as a checkpoint that `resume` completes.
void run_job(Job& job, const std::atomic<bool>& stop);

/// Runs `jobs` on `threads` threads. `chain_of[i]`: the chain of job i (a walk's steps: run in
/// order by one thread; a failed step leaves the rest of its chain unstarted); empty: every job
/// on its own. `progress` is called on this thread every `interval` seconds while jobs run (it may
/// set `stop`). Returns when every job has an outcome.
void run_jobs(Jobs& jobs, int threads, std::atomic<bool>& stop, const ProgressFn& progress = {},
              const std::vector<std::size_t>& chain_of = {}, double interval = 0.2);

/// The jobs' exit status: bad input (2) before a failure (1) before an interruption (75) before
/// success (0) — what needs a person comes first.
int exit_status(const Jobs& jobs);

/// The resolved parameters of a config file (empty: the built-in column) with `sets` ("key=value"
/// overrides), checked for a time step the engine resolves. ConfigError on bad input.
lfo::sim::Params load_params(const std::string& config, const std::vector<std::string>& sets);

/// A run continuing another (init.kind = "continue") whose state does not exist or does not fit:
/// BadInput, before any folder is made.
void check_starting_state(const lfo::sim::Params& p);

/// A new run or ensemble: `members` the parameters of each run (one: a single run into `root`;
/// several, with `seeds`: an ensemble, each into root/seed-NNNN/). Refuses (BadInput) a folder
/// that holds a run unless `force`, an ensemble into a single run's folder unless `force`, a
/// folder another process writes; then takes every lock, clears the folders and writes their
/// config.toml. Nothing is written before every check has passed.
Jobs plan_run(const std::filesystem::path& root, const std::vector<lfo::sim::Params>& members,
              const std::vector<std::int64_t>& seeds, bool force);

/// The job that completes the run folder `dir`: from its checkpoint, or from the start when it
/// was stopped before its first one (the run is then repeated bit for bit).
std::unique_ptr<Job> resume_job(const std::filesystem::path& dir);

/// A new run of `p` in `dir`: the folder made and locked, cleared of an earlier run, config.toml written.
std::unique_ptr<Job> fresh_job(const std::filesystem::path& dir, const lfo::sim::Params& p);
/// The same with the folder's lock already taken (the dynamic sweep locks before it looks).
std::unique_ptr<Job> fresh_job(const std::filesystem::path& dir, const lfo::sim::Params& p, std::unique_ptr<FolderLock> lock);
std::unique_ptr<Job> resume_job(const std::filesystem::path& dir, std::unique_ptr<FolderLock> lock);

/// Tries to take `dir`'s lock (the folder made if missing); nullptr when another process holds it.
std::unique_ptr<FolderLock> try_lock(const std::filesystem::path& dir);

/// What `resume DIR` does: a run folder is continued; an ensemble folder's unfinished members are
/// (finished ones left alone). BadInput for a finished run, a folder that is neither, or an
/// ensemble with nothing left. `finished_before`: the ensemble's members already finished.
Jobs plan_resume(const std::filesystem::path& dir, std::size_t* finished_before = nullptr, std::size_t* members = nullptr);

/// summary.json's phase keys (docs/phase.md): the run's label by libmodel's classifier with the
/// default thresholds. A run without the phase observer gets phase = null.
nlohmann::json phase_annotation(const std::filesystem::path& run_h5);

}  // namespace lfo::run
