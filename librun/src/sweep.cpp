#include "lfo/run/sweep.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>
#include <sys/stat.h>
#include <ctime>
#include <thread>

#include "lfo/sim/config.hpp"
#include "lfo/sim/io/files.hpp"
#include "lfo/sim/simulation.hpp"

namespace lfo::run {

namespace fs = std::filesystem;
using lfo::sim::Params;

Shard parse_shard(const std::string& text) {
  if (text.empty()) return {};
  auto number = [](const std::string& v, const char* what) {
    std::size_t used = 0;
    long long x = -1;
    try {
      x = std::stoll(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != v.size() || x < 0 || x > (1LL << 40))
      throw BadInput(std::string("--shard: ") + what + " '" + v.substr(0, 40) + "' is not an integer in 0 … 2^40");
    return static_cast<std::size_t>(x);
  };
  Shard s;
  if (text == "auto") {
    const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
    const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
    const char* min = std::getenv("SLURM_ARRAY_TASK_MIN");
    const char* step = std::getenv("SLURM_ARRAY_TASK_STEP");
    if (!id || !count)
      throw BadInput("--shard auto: SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT are not set (not a SLURM array task? give --shard I/N)");
    const std::size_t first = min ? number(min, "SLURM_ARRAY_TASK_MIN") : 0, task = number(id, "SLURM_ARRAY_TASK_ID");
    if (task < first) throw BadInput("--shard auto: SLURM_ARRAY_TASK_ID is below SLURM_ARRAY_TASK_MIN");
    // A stepped array (--array=0-6:2) numbers its tasks 0, 2, 4, 6: the shard is the task's place.
    const std::size_t stride = step ? number(step, "SLURM_ARRAY_TASK_STEP") : 1;
    if (stride < 1) throw BadInput("--shard auto: SLURM_ARRAY_TASK_STEP must be ≥ 1");
    if ((task - first) % stride != 0) throw BadInput("--shard auto: SLURM_ARRAY_TASK_ID is not on the array's step");
    s.index = (task - first) / stride, s.count = number(count, "SLURM_ARRAY_TASK_COUNT");
  } else {
    const auto slash = text.find('/');
    if (slash == std::string::npos) throw BadInput("--shard '" + text.substr(0, 40) + "': allowed I/N with 0 ≤ I < N, or auto");
    s.index = number(text.substr(0, slash), "I"), s.count = number(text.substr(slash + 1), "N");
  }
  if (s.count < 1 || s.index >= s.count)
    throw BadInput("--shard " + std::to_string(s.index) + "/" + std::to_string(s.count) + ": allowed I/N with N ≥ 1 and 0 ≤ I < N");
  return s;
}

std::vector<SweepRun> resolve_sweep(const SweepSpec& spec, const fs::path& root) {
  // A walk's step continues from the previous step's run of the same seed, by absolute path.
  const fs::path abs_root = fs::absolute(root).lexically_normal();
  // Point-major resolution (every point of every seed before anything is written: bad input
  // fails here), then dealt out seed-major.
  std::vector<SweepRun> by_point;
  for (const auto& pt : spec.points)
    for (std::int64_t s : spec.seeds) {
      std::vector<std::string> sets = spec.sets(pt);
      sets.push_back("init.seed=" + std::to_string(s));
      if (pt.previous >= 0) {
        const fs::path from = abs_root / spec.points[static_cast<std::size_t>(pt.previous)].name / seed_folder(s);
        // As values, not text: a path with quotes or backslashes is written escaped.
        sets.push_back(lfo::sim::override_for("init.kind", std::string("continue")));
        sets.push_back(lfo::sim::override_for("init.continue_from", from.string()));
      }
      SweepRun r;
      r.point = &pt, r.seed = s, r.dir = fs::path(pt.name) / seed_folder(s);
      try {
        r.params = load_params(spec.base, sets);
      } catch (const lfo::sim::ConfigError& e) {
        throw BadInput("sweep point " + pt.name + ": " + e.what());
      }
      by_point.push_back(std::move(r));
    }
  // Seed-major order: every point's first seed runs before any point's second, so a sweep cut
  // short (a session, a SLURM time limit) leaves every point with some seeds, not half the
  // points with all of them. A walk's steps run in order, one chain per seed and grid point.
  std::vector<SweepRun> order;
  order.reserve(by_point.size());
  for (std::size_t si = 0; si < spec.seeds.size(); ++si)
    for (std::size_t pi = 0; pi < spec.points.size(); ++pi) order.push_back(std::move(by_point[pi * spec.seeds.size() + si]));
  std::size_t chains = 0;
  const SweepPoint* chain_point = nullptr;
  std::int64_t chain_seed = -1;
  for (std::size_t u = 0; u < order.size(); ++u) {
    SweepRun& r = order[u];
    const bool same_chain = r.point->previous >= 0 && chain_seed == r.seed &&
                            chain_point == &spec.points[static_cast<std::size_t>(r.point->previous)];
    if (!same_chain) ++chains;
    chain_point = r.point, chain_seed = r.seed;
    r.unit = u, r.chain = chains - 1;
  }
  return order;
}

namespace {
std::string read_text(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Whether run folder `d` holds a run of exactly `r`'s config (config.toml's bytes).
bool holds_config(const fs::path& d, const SweepRun& r) {
  return fs::exists(d / "config.toml") && read_text(d / "config.toml") == lfo::sim::to_toml(r.params);
}

/// A sweep's run is done when its folder has finished and, for a walk step, still holds the
/// final_state.bin the next step starts from (issue #25 item 6: a step that lost it counted as
/// finished, and the next step failed for want of it).
bool sweep_run_done(const fs::path& d, const SweepRun& r) {
  return finished_run(d) && (r.point->walk_step < 0 || fs::exists(d / "final_state.bin"));
}
}  // namespace

void check_sweep_folder(const SweepSpec& spec, const fs::path& root, bool force) {
  if (fs::exists(root / "sweep.json")) {
    std::ifstream in(root / "sweep.json");
    const nlohmann::json m = nlohmann::json::parse(in, nullptr, false);
    const bool manifest = m.is_object() && m.contains("spec_hash") && m["spec_hash"].is_string();
    if (!manifest && !force)
      throw BadInput((root / "sweep.json").string() + ": not an lfo sweep manifest (damaged?): --force rewrites it from the folders");
    const std::string old = manifest ? m["spec_hash"].get<std::string>() : "";
    if (old != spec.hash && !force)
      throw BadInput("'" + root.string() + "' holds a sweep of another spec (sweep.json, spec hash " + old.substr(0, 16) +
                     "): use another --out, or --force to redo the runs whose config changed");
  } else if (fs::exists(root) && !fs::is_directory(root)) {
    throw BadInput("--out '" + root.string() + "' exists and is not a folder");
  }
}

ShardMark::ShardMark(const fs::path& root, const Shard& shard) {
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  const std::string mine = std::to_string(shard.index) + "/" + std::to_string(shard.count);
  for (const auto& e : fs::directory_iterator(root)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(".lfo-shard.", 0) != 0) continue;
    const int fd = ::open(e.path().c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_SH | LOCK_NB) == 0) {  // nobody holds it: its shard has ended
      std::error_code ec;
      fs::remove(e.path(), ec);
    } else {
      char buf[64] = {0};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      const std::string other = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
      const auto slash = other.find('/');
      if (warning_.empty() && slash != std::string::npos && other.substr(slash + 1) != std::to_string(shard.count))
        warning_ = "shard " + mine + " runs beside shard " + other + " (" + name.substr(11) +
                   ") in one sweep folder: shards of another N take different runs, some twice and some never; give every shard the same N";
    }
    ::close(fd);
  }
  path_ = root / (".lfo-shard." + std::string(host) + "." + std::to_string(::getpid()));
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0 || ::flock(fd_, LOCK_EX | LOCK_NB) != 0 || ::pwrite(fd_, mine.data(), mine.size(), 0) != static_cast<ssize_t>(mine.size())) {
    // Without its mark the shard still runs (each run's own lock keeps writers apart); only the warning is lost.
  }
}

ShardMark::~ShardMark() {
  std::error_code ec;
  fs::remove(path_, ec);
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<ShardMark> claim_sweep_folder(const SweepSpec& spec, const fs::path& root, bool force, const Shard& shard) {
  if (fs::exists(root) && !fs::is_directory(root)) throw BadInput("--out '" + root.string() + "' exists and is not a folder");
  fs::create_directories(root);
  const fs::path lock = root / ".lfo-sweep-lock";
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(lock.string() + ": cannot open the sweep folder's lock file");
  struct Close {
    int fd;
    ~Close() { ::close(fd); }
  } close_it{fd};
  if (::flock(fd, LOCK_EX) != 0) throw std::runtime_error(lock.string() + ": cannot lock the sweep folder");
  check_sweep_folder(spec, root, force);
  write_manifest(root, spec);
  return shard.count > 1 ? std::make_unique<ShardMark>(root, shard) : nullptr;
}

SweepPlan plan_sweep(const SweepSpec& spec, const std::vector<SweepRun>& runs, const fs::path& root, const Shard& shard, bool force) {
  check_sweep_folder(spec, root, force);
  fs::create_directories(root);
  SweepPlan plan;
  plan.runs = runs.size();
  const bool walk = !spec.walk_key.empty();
  std::size_t chain = static_cast<std::size_t>(-1);
  bool chain_dirty = false;
  for (const SweepRun& r : runs) {
    if (r.chain != chain) chain = r.chain, chain_dirty = false;
    // A shard takes whole chains (a walk's steps run in order in one process), else single runs.
    if (!shard.mine(r.shard_unit(walk))) {
      ++plan.others;
      continue;
    }
    const fs::path d = root / r.dir;
    auto add = [&](std::unique_ptr<Job> j) {
      plan.jobs.push_back(std::move(j));
      plan.chain_of.push_back(r.chain);
      chain_dirty = r.point->walk_step >= 0;
    };
    if (chain_dirty) {  // an earlier step runs again: every later step starts from its new state
      add(fresh_job(d, r.params));
      continue;
    }
    if (fs::exists(d / "config.toml")) {
      const bool same = holds_config(d, r);
      if (!same && !force) throw BadInput("'" + d.string() + "' holds a run of another config (the base config changed?): --force redoes it");
      if (same && sweep_run_done(d, r)) {
        ++plan.skipped;
        continue;
      }
      if (same) {
        add(resume_job(d));  // from its checkpoint, or afresh when it never wrote one
        continue;
      }
    }
    add(fresh_job(d, r.params));
  }
  return plan;
}

std::string_view to_string(RunEvent::Kind k) {
  switch (k) {
    case RunEvent::Kind::started: return "started";
    case RunEvent::Kind::resumed: return "resumed";
    case RunEvent::Kind::skipped_finished: return "skipped (finished before)";
    case RunEvent::Kind::skipped_locked: return "skipped (another process runs it)";
    case RunEvent::Kind::finished: return "finished";
    case RunEvent::Kind::interrupted: return "interrupted";
    case RunEvent::Kind::failed: return "failed";
    case RunEvent::Kind::bad_input: return "refused";
  }
  return "?";
}


DynamicSweep run_sweep_dynamic(const SweepSpec& spec, const std::vector<SweepRun>& runs, const fs::path& root, int threads, bool force,
                               std::atomic<bool>& stop, const RunEventFn& on_event, const ProgressFn& progress) {
  claim_sweep_folder(spec, root, force);
  // A run of another config is refused before anything runs (as plan_sweep does).
  if (!force)
    for (const SweepRun& r : runs)
      if (fs::exists(root / r.dir / "config.toml") && !holds_config(root / r.dir, r))
        throw BadInput("'" + (root / r.dir).string() + "' holds a run of another config (the base config changed?): --force redoes it");
  fs::create_directories(root);
  // The chains in seed-major order of their first run.
  std::vector<std::vector<const SweepRun*>> chains;
  std::map<std::size_t, std::size_t> chain_index;
  for (const SweepRun& r : runs) {
    const auto [it, added] = chain_index.try_emplace(r.chain, chains.size());
    if (added) chains.emplace_back();
    chains[it->second].push_back(&r);
  }
  DynamicSweep out;
  out.runs = runs.size();
  std::mutex mu;  // guards out, the events and `current`
  std::vector<Job*> current(static_cast<std::size_t>(std::max(1, threads)), nullptr);
  std::atomic<std::uint64_t> events_done{0};
  std::atomic<std::size_t> processed{0};
  int worst_rank = 0;
  auto note = [&](RunEvent::Kind k, const SweepRun& r, std::string detail = {}) {
    std::lock_guard<std::mutex> g(mu);
    if (on_event) on_event({k, r.dir, std::move(detail)});
  };
  auto rank_of = [](Outcome o) { return o == Outcome::bad_input ? 3 : o == Outcome::failed ? 2 : o == Outcome::interrupted ? 1 : 0; };
  std::atomic<std::size_t> next{0};
  std::atomic<int> active{0};
  auto worker = [&](std::size_t slot) {
    struct Leave {
      std::atomic<int>& n;
      ~Leave() { --n; }
    } leave{active};
    for (std::size_t c; !stop.load() && (c = next++) < chains.size();) {
      std::unique_ptr<FolderLock> held;  // the previous step's lock, let go once this step's is taken
      bool dirty = false;                // an earlier step ran again: every later one starts afresh
      for (const SweepRun* r : chains[c]) {
        if (stop.load()) break;  // the rest stays as it is: a later claim (or this sweep again) takes it
        const fs::path d = root / r->dir;
        std::unique_ptr<FolderLock> lock = try_lock(d);
        if (!lock) {  // another process owns this run, and the rest of its chain
          note(RunEvent::Kind::skipped_locked, *r);
          std::lock_guard<std::mutex> g(mu);
          ++out.skipped_locked;
          break;
        }
        held = nullptr;
        const bool same = holds_config(d, *r);
        if (!dirty && same && sweep_run_done(d, *r)) {
          held = std::move(lock);
          note(RunEvent::Kind::skipped_finished, *r);
          std::lock_guard<std::mutex> g(mu);
          ++out.skipped_finished;
          ++processed;
          continue;
        }
        std::unique_ptr<Job> job;
        try {
          job = !dirty && same ? resume_job(d, std::move(lock)) : fresh_job(d, r->params, std::move(lock));
        } catch (const std::exception& e) {
          note(RunEvent::Kind::bad_input, *r, e.what());
          std::lock_guard<std::mutex> g(mu);
          worst_rank = std::max(worst_rank, 3);
          break;
        }
        note(job->resume ? RunEvent::Kind::resumed : RunEvent::Kind::started, *r);
        {
          std::lock_guard<std::mutex> g(mu);
          current[slot] = job.get();
        }
        run_job(*job, stop);
        {
          std::lock_guard<std::mutex> g(mu);
          current[slot] = nullptr;
          ++out.ran;
          out.finished += job->result() == Outcome::finished;
          worst_rank = std::max(worst_rank, rank_of(job->result()));
        }
        events_done += job->events.load();
        ++processed;
        const Outcome o = job->result();
        std::string detail = job->error;
        if (o == Outcome::finished)
          detail = std::to_string(job->summary.value("events", std::uint64_t{0})) + " events, " +
                   std::to_string(job->summary.value("wall_seconds", 0.0)) + " s";
        note(o == Outcome::finished      ? RunEvent::Kind::finished
             : o == Outcome::interrupted ? RunEvent::Kind::interrupted
             : o == Outcome::bad_input   ? RunEvent::Kind::bad_input
                                         : RunEvent::Kind::failed,
             *r, detail);
        held = std::move(job->lock);
        if (o != Outcome::finished) break;  // a walk's later steps wait for this one
        dirty = r->point->walk_step >= 0;
      }
    }
  };
  std::vector<std::thread> pool;
  const int n = std::clamp(threads, 1, static_cast<int>(std::max<std::size_t>(chains.size(), 1)));
  active = n;
  for (int k = 0; k < n; ++k) pool.emplace_back(worker, static_cast<std::size_t>(k));
  const auto start = std::chrono::steady_clock::now();
  while (active.load() > 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (!progress) continue;
    Progress p;
    p.runs = runs.size(), p.done = processed.load();
    double partial = 0, events = static_cast<double>(events_done.load());
    {
      std::lock_guard<std::mutex> g(mu);
      for (Job* j : current)
        if (j) partial += j->fraction, events += static_cast<double>(j->events.load());
    }
    p.fraction = std::min(1.0, (static_cast<double>(p.done) + partial) / static_cast<double>(std::max<std::size_t>(runs.size(), 1)));
    p.events = events;
    p.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    progress(p);
  }
  for (auto& t : pool) t.join();
  if (stop.load() && worst_rank < 1) worst_rank = 1;  // stopped with work left: resumable
  out.status = worst_rank == 3 ? 2 : worst_rank == 2 ? 1 : worst_rank == 1 ? 75 : 0;
  return out;
}

void write_manifest(const fs::path& root, const SweepSpec& spec) {
  nlohmann::json m;
  m["format"] = "lfo sweep 1";
  m["lfo_version"] = LFO_VERSION;
  m["spec"] = fs::absolute(spec.path).string();
  m["spec_hash"] = spec.hash;
  m["base"] = spec.base.empty() ? "built-in column (data/configs/column.toml)" : spec.base;
  m["set"] = spec.fixed;
  m["swept"] = spec.swept;
  m["walk"] = spec.walk_key.empty() ? nlohmann::json(nullptr) : nlohmann::json(spec.walk_key);
  m["seeds"] = spec.seeds;
  m["points"] = nlohmann::json::array();
  std::size_t finished = 0, total = 0;
  for (const auto& pt : spec.points) {
    nlohmann::json jp;
    jp["name"] = pt.name;
    jp["keys"] = nlohmann::json::object();
    for (const auto& [k, v] : pt.keys)
      jp["keys"][k] = nlohmann::json::parse(v, nullptr, false).is_discarded() ? nlohmann::json(v) : nlohmann::json::parse(v);
    if (pt.walk_step >= 0) {
      jp["walk_step"] = pt.walk_step, jp["walk_leg"] = pt.walk_leg;
      jp["continues"] = pt.previous >= 0 ? nlohmann::json(spec.points[static_cast<std::size_t>(pt.previous)].name) : nlohmann::json(nullptr);
    }
    jp["runs"] = nlohmann::json::array();
    for (std::int64_t s : spec.seeds) {
      const fs::path rel = fs::path(pt.name) / seed_folder(s);
      const fs::path d = root / rel;
      const std::string status = finished_run(d) ? "finished" : fs::exists(d / "checkpoint.bin") ? "interrupted" : "pending";
      finished += status == "finished", ++total;
      jp["runs"].push_back({{"seed", s}, {"dir", rel.string()}, {"status", status},
                            {"summary", status == "finished" ? nlohmann::json((rel / "summary.json").string()) : nlohmann::json(nullptr)}});
    }
    m["points"].push_back(jp);
  }
  m["runs_finished"] = finished;
  m["runs_total"] = total;
  lfo::sim::io::write_file_atomic(root / "sweep.json", m.dump(2) + "\n");
}

std::vector<ManifestRun> read_manifest(const fs::path& root) {
  const fs::path manifest = root / "sweep.json";
  std::ifstream in(manifest);
  const nlohmann::json m = nlohmann::json::parse(in, nullptr, false);
  if (!m.is_object() || !m.contains("points") || !m["points"].is_array()) throw BadInput(manifest.string() + ": not an lfo sweep manifest");
  std::vector<ManifestRun> out;
  // Every field of the shape lfo writes, or one line naming the file (issue #25 item 8: a `dir`
  // that was not a string gave a raw JSON exception and exit 1).
  auto bad = [&](const std::string& what) { return BadInput(manifest.string() + ": not an lfo sweep manifest (" + what + ")"); };
  try {
    for (const auto& pt : m["points"]) {
      if (!pt.is_object() || !pt.contains("runs") || !pt["runs"].is_array()) throw bad("a point without its runs");
      for (const auto& r : pt["runs"]) {
        if (!r.is_object() || !r.contains("dir") || !r["dir"].is_string()) throw bad("a run without its folder");
        ManifestRun mr;
        mr.point = pt.value("name", "");
        mr.keys = pt.value("keys", nlohmann::json::object());
        mr.seed = r.value("seed", std::int64_t{0});
        const std::string rel = r["dir"].get<std::string>();
        bool outside = rel.empty() || fs::path(rel).is_absolute();
        for (const auto& c : fs::path(rel)) outside = outside || c == "..";
        if (outside) throw bad("a run folder outside the sweep: " + rel.substr(0, 80));
        mr.dir = root / rel;
        out.push_back(std::move(mr));
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw bad(e.what());
  }
  return out;
}

std::vector<std::string> expand_run_folders(const std::vector<std::string>& dirs, std::map<std::string, nlohmann::json>& point_of,
                                            std::vector<std::string>& notes) {
  std::vector<std::string> out;
  for (const auto& d : dirs) {
    if (!fs::exists(fs::path(d) / "sweep.json")) {
      const std::vector<fs::path> members = ensemble_members(d);
      if (members.empty()) {
        out.push_back(d);
        continue;
      }
      std::vector<std::string> used, skipped;
      for (const auto& m : members) {
        const std::string name = m.filename().string();
        if (finished_run(m)) {
          out.push_back(m.string());
          used.push_back(name);
        } else {
          skipped.push_back(name + (fs::exists(m / "checkpoint.bin") ? " (interrupted)" : " (not finished)"));
        }
      }
      std::string note = d + ": an ensemble folder: " + std::to_string(used.size()) + " of " + std::to_string(members.size()) + " members used";
      if (!used.empty()) note += " (" + used.front() + (used.size() > 1 ? " … " + used.back() : "") + ")";
      if (!skipped.empty()) {
        note += "; left out";
        for (const auto& k : skipped) note += " " + k;
        note += " (lfo-sim resume " + d + " finishes them)";
      }
      notes.push_back(note);
      if (used.empty()) throw BadInput(d + ": an ensemble folder with no finished member (lfo-sim resume " + d + " finishes them)");
      continue;
    }
    std::size_t pending = 0;
    for (const ManifestRun& r : read_manifest(d)) {
      // The folder, not the manifest's status, says whether a run has finished: the manifest is
      // written when a sweep starts and ends, and a sweep may be running.
      if (r.dir.empty() || !fs::exists(r.dir / "summary.json")) {
        ++pending;
        continue;
      }
      out.push_back(r.dir.string());
      point_of[r.dir.string()] = {{"point", r.point}, {"sweep_keys", r.keys}};
    }
    if (pending > 0)
      notes.push_back(d + ": " + std::to_string(pending) + " runs of the sweep are not finished (lfo-sim sweep completes them); left out");
  }
  if (out.empty()) throw BadInput("no finished run to fit");
  return out;
}

namespace {
/// A file's modification time as "YYYY-MM-DDTHH:MM:SSZ" (empty: no such file).
std::string mtime_utc(const fs::path& f) {
  struct stat st {};
  if (::stat(f.c_str(), &st) != 0) return "";
  std::tm tm{};
  gmtime_r(&st.st_mtime, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}
}  // namespace

SweepStatus sweep_status(const fs::path& root) {
  const fs::path manifest = root / "sweep.json";
  if (!fs::exists(manifest)) throw BadInput("'" + root.string() + "' holds no sweep (no sweep.json): give the folder of lfo-sim sweep --out");
  std::ifstream in(manifest);
  const nlohmann::json m = nlohmann::json::parse(in, nullptr, false);
  SweepStatus st;
  if (m.is_object()) st.spec = m.value("spec", ""), st.spec_hash = m.value("spec_hash", "");
  for (const char* k : {"finished", "running", "interrupted", "failed", "pending"}) st.counts[k] = 0;
  for (const ManifestRun& r : read_manifest(root)) {
    RunStatus s;
    s.point = r.point, s.seed = r.seed, s.dir = fs::relative(r.dir, root);
    const fs::path& d = r.dir;
    if (const auto h = lock_holder(d)) {
      s.state = "running", s.pid = h->pid, s.host = h->host, s.since = mtime_utc(d / ".lfo-lock");
    } else if (finished_run(d)) {
      s.state = "finished", s.since = mtime_utc(d / "summary.json");
      std::ifstream sj(d / "summary.json");
      const nlohmann::json j = nlohmann::json::parse(sj, nullptr, false);
      if (j.is_object() && j.contains("wall_seconds") && j["wall_seconds"].is_number()) s.wall_seconds = j["wall_seconds"].get<double>();
    } else if (fs::exists(d / ".lfo-failed")) {
      s.state = "failed", s.since = mtime_utc(d / ".lfo-failed");
      s.error = read_text(d / ".lfo-failed");
      while (!s.error.empty() && s.error.back() == '\n') s.error.pop_back();
    } else if (fs::exists(d / "checkpoint.bin")) {
      s.state = "interrupted", s.since = mtime_utc(d / "checkpoint.bin");
    } else {
      s.state = "pending", s.since = mtime_utc(d / "config.toml");
    }
    ++st.counts[s.state];
    st.runs.push_back(std::move(s));
  }
  return st;
}

nlohmann::json to_json(const SweepStatus& s) {
  nlohmann::json j;
  j["spec"] = s.spec, j["spec_hash"] = s.spec_hash, j["runs_total"] = s.runs.size(), j["counts"] = s.counts;
  j["runs"] = nlohmann::json::array();
  for (const RunStatus& r : s.runs) {
    nlohmann::json x{{"point", r.point}, {"seed", r.seed}, {"dir", r.dir.string()}, {"state", r.state}, {"since", r.since.empty() ? nlohmann::json() : nlohmann::json(r.since)}};
    if (r.state == "running") x["pid"] = r.pid, x["host"] = r.host;
    if (r.state == "finished") x["wall_seconds"] = r.wall_seconds;
    if (r.state == "failed") x["error"] = r.error;
    j["runs"].push_back(x);
  }
  return j;
}

double calibrate_seconds_per_run(const Params& given, const std::atomic<bool>& stop) {
  Params p = given;
  p.init.kind = lfo::sim::InitKind::lattice, p.init.continue_from.clear();  // a walk's step calibrates from the lattice
  lfo::sim::Simulation sim(p);
  // The first periods after the lattice melts are cheap (the column is still dilute): time the
  // second 20 periods (or 2% of the run), not the first.
  const double piece = std::min(0.02 * p.derived.t_end, p.derived.period > 0 ? 20 * p.derived.period : 20.0);
  sim.advance_to(piece, &stop);
  const double t1 = sim.time();
  const auto t0 = std::chrono::steady_clock::now();
  sim.advance_to(2 * piece, &stop);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return wall * p.derived.t_end / std::max(sim.time() - t1, 1e-12);
}

}  // namespace lfo::run
