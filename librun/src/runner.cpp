#include "lfo/run/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "lfo/model/phase.hpp"
#include "lfo/model/results_json.hpp"
#include "lfo/model/run_data.hpp"
#include "lfo/sim/config.hpp"
#include "lfo/sim/io/files.hpp"
#include "lfo/sim/io/run_folder.hpp"
#include "lfo/sim/lattice.hpp"
#include "lfo/sim/observe/recorder.hpp"
#include "lfo/sim/simulation.hpp"

namespace lfo::run {

namespace fs = std::filesystem;
using lfo::sim::Params;

namespace {

/// Seven significant digits, as lfo-sim prints times.
std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", x);
  return buf;
}

/// The outcome; a failure also leaves DIR/.lfo-failed with its line (sweep --status reports it).
void finish(Job& job, Outcome o, bool ran = true) {
  if (ran && (o == Outcome::failed || o == Outcome::bad_input)) {
    try {
      lfo::sim::io::write_file_atomic(job.dir / ".lfo-failed", job.error + "\n");
    } catch (const std::exception&) {  // a full disk: the outcome still says it
    }
  }
  job.outcome = static_cast<int>(o);
}

}  // namespace

nlohmann::json phase_annotation(const fs::path& run_h5) {
  auto none = [](const std::string& why) {
    return nlohmann::json{{"phase", nullptr}, {"phase_rule", why}, {"phase_indicators", nullptr}, {"rolls", nullptr}};
  };
  try {
    const lfo::model::RunData r = lfo::model::read_run(run_h5.parent_path());
    if (!r.phase.present) return none("output.phase = false");
    return lfo::model::phase_json(lfo::model::classify(r.phase));
  } catch (const lfo::model::InputError& e) {
    return none(std::string("not classified: ") + e.what());  // e.g. a window too short to classify
  }
}

void run_job(Job& job, const std::atomic<bool>& stop) {
  try {
    fs::remove(job.dir / ".lfo-failed");  // an earlier attempt's
    const Params& p = job.params;
    const auto start = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    const fs::path snaps = p.output.snapshot_interval > 0 ? job.dir / "snapshots" : fs::path{};
    if (!snaps.empty()) fs::create_directories(snaps);
    // A run resumed from its checkpoint overwrites the starting state: a continued run then needs
    // no longer the run it continued (any state of the right N serves to build the engine).
    const bool from_checkpoint = job.resume && fs::exists(job.dir / "checkpoint.bin");
    Params lattice = p;
    lattice.init.kind = lfo::sim::InitKind::lattice, lattice.init.continue_from.clear();
    lfo::sim::Simulation sim(p, from_checkpoint ? lfo::sim::initial_state(lattice) : lfo::sim::io::starting_state(p));
    lfo::sim::observe::Recorder rec(p, snaps);
    double wall_before = 0.0;
    if (job.resume) wall_before = lfo::sim::io::read_checkpoint(job.dir, sim, rec, job.config_toml);
    sim.on_sample([&rec](const lfo::sim::Simulation& s) { rec.sample(s); });

    const double t_end = p.derived.t_end, dc = p.derived.checkpoint_interval;
    const double step = t_end / 2000.0;  // progress granularity; does not change the dynamics
    double next_ckpt = dc > 0 ? (std::floor(sim.time() / dc) + 1) * dc : t_end * 2;
    while (sim.time() < t_end) {
      const double target = std::min({t_end, next_ckpt, sim.time() + step});
      sim.advance_to(target, &stop);  // returns early once stop is set
      job.fraction = sim.time() / t_end;
      job.events = sim.statistics().events;
      if (sim.time() >= next_ckpt && sim.time() < t_end) {
        lfo::sim::io::write_checkpoint(job.dir, sim, rec, wall_before + elapsed(), job.config_toml);
        next_ckpt += dc;
      }
      if (stop.load() && sim.time() < t_end) {
        lfo::sim::io::write_checkpoint(job.dir, sim, rec, wall_before + elapsed(), job.config_toml);
        job.error = "interrupted at t = " + fmt(sim.time()) + " t_g; checkpoint written, continue with: lfo-sim resume " +
                    job.dir.string();
        job.interrupted = true;
        return finish(job, Outcome::interrupted);
      }
    }
    try {
      job.summary = lfo::sim::io::write_outputs(job.dir, sim, rec, wall_before + elapsed(), job.config_toml, phase_annotation);
    } catch (const std::exception& e) {
      // A full disk or a failed write: keep the run as a checkpoint (the outputs' temporary file
      // is gone, freeing its space) so that `resume` writes the outputs once there is room.
      try {
        lfo::sim::io::write_checkpoint(job.dir, sim, rec, wall_before + elapsed(), job.config_toml);
        job.error = std::string("cannot write the outputs: ") + e.what() + "; the finished run is kept in checkpoint.bin: " +
                    "lfo-sim resume " + job.dir.string() + " writes them once the cause (a full disk?) is fixed";
      } catch (const std::exception& e2) {
        job.error = std::string("cannot write the outputs: ") + e.what() + ", nor a checkpoint: " + e2.what() +
                    (fs::exists(job.dir / "checkpoint.bin") ? "; the last periodic checkpoint stands: lfo-sim resume " + job.dir.string()
                                                             : "; the run is lost");
      }
      return finish(job, Outcome::failed);
    }
    fs::remove(job.dir / "checkpoint.bin");
    job.fraction = 1.0;
    finish(job, Outcome::finished);
  } catch (const lfo::sim::io::CheckpointError& e) {
    job.error = e.what();
    finish(job, Outcome::bad_input);
  } catch (const std::bad_alloc&) {
    job.error = "out of memory (lfo-sim check estimates a run's memory; a checkpoint, if any, stands)";
    finish(job, Outcome::failed);
  } catch (const std::exception& e) {
    job.error = std::string("runtime error: ") + e.what();
    finish(job, Outcome::failed);
  }
}

void run_jobs(Jobs& jobs, int threads, std::atomic<bool>& stop, const ProgressFn& progress, const std::vector<std::size_t>& chain_of,
              double interval) {
  if (jobs.empty()) return;
  std::vector<std::vector<std::size_t>> chains;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::size_t c = chain_of.empty() ? i : chain_of[i];
    if (chains.empty() || (chain_of.empty() ? true : c != chain_of[chains.back().back()])) chains.push_back({});
    chains.back().push_back(i);
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  const int n = std::clamp(threads, 1, static_cast<int>(chains.size()));
  for (int k = 0; k < n; ++k)
    pool.emplace_back([&] {
      for (std::size_t c; (c = next++) < chains.size();) {
        Outcome previous = Outcome::finished;  // of the chain's step before
        for (std::size_t i : chains[c]) {
          Job& j = *jobs[i];
          // Interrupted (its folder resumes later), or its walk's previous step did not finish:
          // failed if that step failed, interrupted if it was interrupted.
          if (stop.load() || previous != Outcome::finished) {
            const bool failed = previous == Outcome::failed || previous == Outcome::bad_input;
            j.error = previous != Outcome::finished
                          ? "not started: the walk's previous step did not finish; the same sweep command continues it"
                          : "not started (interrupted); lfo-sim resume or the same sweep command starts it";
            j.interrupted = !failed;
            finish(j, failed ? Outcome::failed : Outcome::interrupted, false);
            previous = j.result();
            continue;
          }
          run_job(j, stop);
          previous = j.result();
        }
      }
    });
  const auto start = std::chrono::steady_clock::now();
  auto done = [&] {
    std::size_t k = 0;
    for (auto& j : jobs) k += j->result() != Outcome::pending;
    return k;
  };
  for (std::size_t d; (d = done()) < jobs.size();) {
    std::this_thread::sleep_for(std::chrono::duration<double>(interval));
    if (!progress) continue;
    Progress p;
    p.runs = jobs.size(), p.done = d;
    for (auto& j : jobs) p.fraction += j->fraction, p.events += static_cast<double>(j->events.load());
    p.fraction /= static_cast<double>(jobs.size());
    p.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const Params& first = jobs[0]->params;
    p.t_end = first.derived.t_end, p.t = p.fraction * p.t_end, p.period = first.derived.period;
    progress(p);
  }
  for (auto& t : pool) t.join();
}

int exit_status(const Jobs& jobs) {
  auto rank = [](Outcome o) { return o == Outcome::bad_input ? 3 : o == Outcome::failed ? 2 : o == Outcome::interrupted ? 1 : 0; };
  Outcome worst = Outcome::finished;
  for (const auto& j : jobs)
    if (rank(j->result()) > rank(worst)) worst = j->result();
  return static_cast<int>(worst);
}

Params load_params(const std::string& config, const std::vector<std::string>& sets) {
  Params p = config.empty() ? lfo::sim::default_config(sets) : lfo::sim::load_config(config, sets);
  lfo::sim::check_time_resolution(p);
  return p;
}

void check_starting_state(const Params& p) {
  if (p.init.kind != lfo::sim::InitKind::continue_run) return;
  try {
    (void)lfo::sim::io::starting_state(p);
  } catch (const lfo::sim::io::CheckpointError& e) {
    throw BadInput(e.what());
  }
}

Jobs plan_run(const fs::path& root, const std::vector<Params>& members, const std::vector<std::int64_t>& seeds, bool force) {
  if (members.empty() || (!seeds.empty() && seeds.size() != members.size()))
    throw BadInput("plan_run: one parameter set per seed (or one for a single run)");
  Jobs jobs;
  for (std::size_t k = 0; k < members.size(); ++k) {
    auto job = std::make_unique<Job>();
    job->params = members[k];
    job->dir = seeds.empty() ? root : root / seed_folder(seeds[k]);
    job->config_toml = lfo::sim::to_toml(job->params);
    jobs.push_back(std::move(job));
  }
  for (auto& j : jobs)
    if (fs::exists(j->dir / "config.toml") && !force)
      throw BadInput("output folder '" + j->dir.string() + "' holds a run (use --force to overwrite, or lfo-sim resume)");
  if (fs::exists(root) && !fs::is_directory(root)) throw BadInput("--out '" + root.string() + "' exists and is not a folder");
  // An ensemble's folder is not a run: a single run there would be read in place of the members.
  const bool root_is_run = !seeds.empty() && fs::exists(root / "config.toml");
  if (root_is_run && !force)
    throw BadInput("output folder '" + root.string() +
                   "' holds a single run; an ensemble needs a folder of its own (use --force to replace the run)");
  std::unique_ptr<FolderLock> root_lock;
  if (root_is_run) root_lock = std::make_unique<FolderLock>(root);
  for (auto& j : jobs) {  // every lock first: a live writer anywhere refuses the whole command
    fs::create_directories(j->dir);
    j->lock = std::make_unique<FolderLock>(j->dir);
  }
  if (root_is_run) clear_run_folder(root);
  for (auto& j : jobs) {
    clear_run_folder(j->dir);
    lfo::sim::io::write_file_atomic(j->dir / "config.toml", j->config_toml);
  }
  return jobs;
}

std::unique_ptr<Job> resume_job(const fs::path& d) { return resume_job(d, std::make_unique<FolderLock>(d)); }

std::unique_ptr<Job> resume_job(const fs::path& d, std::unique_ptr<FolderLock> lock) {
  auto job = std::make_unique<Job>();
  job->lock = std::move(lock);
  job->params = lfo::sim::load_config(d / "config.toml");
  lfo::sim::check_time_resolution(job->params);
  job->dir = d;
  job->config_toml = lfo::sim::to_toml(job->params);
  job->resume = fs::exists(d / "checkpoint.bin");
  if (!job->resume) {
    clear_run_folder(d);  // partial files of a run that never checkpointed
    lfo::sim::io::write_file_atomic(d / "config.toml", job->config_toml);
  } else {
    remove_temporary_files(d);
  }
  return job;
}

std::unique_ptr<Job> fresh_job(const fs::path& d, const Params& p) {
  fs::create_directories(d);
  return fresh_job(d, p, std::make_unique<FolderLock>(d));
}

std::unique_ptr<Job> fresh_job(const fs::path& d, const Params& p, std::unique_ptr<FolderLock> lock) {
  auto job = std::make_unique<Job>();
  job->lock = std::move(lock);
  clear_run_folder(d);
  job->params = p, job->dir = d, job->config_toml = lfo::sim::to_toml(p);
  lfo::sim::io::write_file_atomic(d / "config.toml", job->config_toml);
  return job;
}

std::unique_ptr<FolderLock> try_lock(const fs::path& d) {
  fs::create_directories(d);
  try {
    return std::make_unique<FolderLock>(d);
  } catch (const BadInput&) {
    return nullptr;  // held by a live process
  }
}

Jobs plan_resume(const fs::path& d, std::size_t* finished_before, std::size_t* member_count) {
  const std::string dir = d.string();
  if (dir.empty()) throw BadInput("resume: the folder name is empty");
  if (!fs::is_directory(d)) throw BadInput("'" + dir + "' is not a folder");
  Jobs jobs;
  if (fs::exists(d / "config.toml")) {
    if (finished_run(d)) throw BadInput("'" + dir + "' has finished (summary.json is there); nothing to resume");
    jobs.push_back(resume_job(d));
    return jobs;
  }
  const std::vector<fs::path> members = ensemble_members(d);
  if (members.empty()) throw BadInput("'" + dir + "' is not a run folder (no config.toml) and not an ensemble (no seed-*/config.toml)");
  std::size_t done = 0;
  for (const auto& m : members) {
    if (finished_run(m)) {
      ++done;
      continue;
    }
    jobs.push_back(resume_job(m));
  }
  if (jobs.empty()) throw BadInput("'" + dir + "': all " + std::to_string(done) + " members have finished; nothing to resume");
  if (finished_before) *finished_before = done;
  if (member_count) *member_count = members.size();
  return jobs;
}

}  // namespace lfo::run
