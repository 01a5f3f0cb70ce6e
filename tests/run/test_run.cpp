// lfo::run without the command line: sweep planning for every spec in data/studies/ (folder
// names, seed-major order, walk chains, shard membership for 1-8 shards), a run folder's status
// through its life, and the runner's stop and failure handling on a short column.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <unistd.h>

#include "lfo/run/folder.hpp"
#include "lfo/run/runner.hpp"
#include "lfo/run/sweep.hpp"
#include "lfo/sim/config.hpp"

namespace fs = std::filesystem;
using namespace lfo::run;

namespace {

std::vector<fs::path> study_specs() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(fs::path(LFO_SOURCE_DIR) / "data/studies"))
    if (e.path().extension() == ".toml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// This process's scratch folder, removed when the tests end.
const fs::path& scratch_root() {
  static const struct Root {
    fs::path path = fs::temp_directory_path() / ("lfo-test-run-" + std::to_string(::getpid()));
    ~Root() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  } root;
  return root.path;
}

fs::path scratch(const std::string& name) {
  const fs::path d = scratch_root() / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

/// A column of 30 periods after 5 (about 0.1 s), checkpointed every 10 periods.
lfo::sim::Params short_column(std::int64_t seed = 1) {
  return load_params("", {"run.periods=30", "run.transient_periods=5", "run.checkpoint_interval=10", "init.seed=" + std::to_string(seed)});
}

}  // namespace

TEST(SweepPlanning, EveryStudySpecResolvesInSeedMajorOrderWithItsFolderNames) {
  const auto specs = study_specs();
  ASSERT_GE(specs.size(), 20u) << "data/studies/ lost its sweep specs";
  for (const fs::path& file : specs) {
    SCOPED_TRACE(file.filename().string());
    const SweepSpec spec = read_sweep_spec(file);
    const std::vector<SweepRun> runs = resolve_sweep(spec, "/nonexistent/sweep");
    const std::size_t P = spec.points.size(), S = spec.seeds.size();
    ASSERT_EQ(runs.size(), P * S);
    std::set<fs::path> dirs;
    for (std::size_t u = 0; u < runs.size(); ++u) {
      const SweepRun& r = runs[u];
      // Seed-major: unit u is seed u / P of point u % P (a sweep cut short has every point's first seeds).
      EXPECT_EQ(r.unit, u);
      EXPECT_EQ(r.seed, spec.seeds[u / P]);
      EXPECT_EQ(r.point, &spec.points[u % P]);
      EXPECT_EQ(r.dir, fs::path(r.point->name) / seed_folder(r.seed));
      EXPECT_TRUE(dirs.insert(r.dir).second) << "two runs share " << r.dir;
      // The run's config is the spec's: its seed, and each swept key at the point's value.
      EXPECT_EQ(r.params.init.seed, r.seed);
      for (const auto& [k, v] : r.point->keys) {
        const lfo::sim::ConfigValue got = lfo::sim::get_key(r.params, k);
        if (const double* x = std::get_if<double>(&got)) {
          EXPECT_DOUBLE_EQ(*x, std::stod(v)) << k;
        }
      }
      // Folder names hold nothing a shell must quote.
      for (char c : r.dir.string()) EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(c)) || std::string("._-+/").find(c) != std::string::npos) << r.dir;
    }
  }
}

TEST(SweepPlanning, WalkStepsChainToTheirPredecessorAndEveryOtherRunIsItsOwnChain) {
  for (const fs::path& file : study_specs()) {
    SCOPED_TRACE(file.filename().string());
    const SweepSpec spec = read_sweep_spec(file);
    const std::vector<SweepRun> runs = resolve_sweep(spec, "/sweep");
    std::map<std::pair<const SweepPoint*, std::int64_t>, const SweepRun*> by;
    for (const SweepRun& r : runs) by[{r.point, r.seed}] = &r;
    std::set<std::size_t> chains;
    for (const SweepRun& r : runs) {
      chains.insert(r.chain);
      if (spec.walk_key.empty()) {
        EXPECT_EQ(r.chain, r.unit);
        EXPECT_EQ(r.params.init.kind, lfo::sim::InitKind::lattice);
        continue;
      }
      if (r.point->previous < 0) {
        EXPECT_EQ(r.params.init.kind, lfo::sim::InitKind::lattice);
        continue;
      }
      const SweepRun* prev = by.at({&spec.points[static_cast<std::size_t>(r.point->previous)], r.seed});
      EXPECT_EQ(r.chain, prev->chain) << r.dir << " is not in its predecessor's chain";
      EXPECT_LT(prev->unit, r.unit) << "a step runs before the step it continues";
      EXPECT_EQ(r.params.init.kind, lfo::sim::InitKind::continue_run);
      EXPECT_EQ(fs::path(r.params.init.continue_from), fs::path("/sweep") / prev->dir);
    }
    if (!spec.walk_key.empty()) {
      std::size_t starts = 0;
      for (const auto& p : spec.points) starts += p.previous < 0;
      EXPECT_EQ(chains.size(), starts * spec.seeds.size()) << "one chain per grid point and seed";
    }
  }
}

TEST(SweepPlanning, ShardsOneToEightTakeEveryRunOnceAndSplitAsBefore) {
  for (const fs::path& file : study_specs()) {
    SCOPED_TRACE(file.filename().string());
    const SweepSpec spec = read_sweep_spec(file);
    const std::vector<SweepRun> runs = resolve_sweep(spec, "/sweep");
    const bool walk = !spec.walk_key.empty();
    for (std::size_t n = 1; n <= 8; ++n) {
      std::vector<int> owners(runs.size(), 0);
      std::map<std::size_t, std::set<std::size_t>> shards_of_chain;
      for (std::size_t i = 0; i < n; ++i) {
        const Shard s = parse_shard(std::to_string(i) + "/" + std::to_string(n));
        for (std::size_t u = 0; u < runs.size(); ++u)
          if (s.mine(runs[u].shard_unit(walk))) {
            ++owners[u];
            shards_of_chain[runs[u].chain].insert(i);
            // The split a running SLURM array relies on: run u (walk: chain c) goes to shard u mod N (c mod N).
            EXPECT_EQ(i, (walk ? runs[u].chain : u) % n);
          }
      }
      for (std::size_t u = 0; u < runs.size(); ++u) EXPECT_EQ(owners[u], 1) << runs[u].dir << " with " << n << " shards";
      for (const auto& [c, set] : shards_of_chain) EXPECT_EQ(set.size(), 1u) << "chain " << c << " split over shards";
    }
  }
}

TEST(SweepPlanning, ShardTextIsCheckedWithOneLine) {
  EXPECT_THROW(parse_shard("3/3"), BadInput);
  EXPECT_THROW(parse_shard("1"), BadInput);
  EXPECT_THROW(parse_shard("a/2"), BadInput);
  try {
    parse_shard("2/2");
  } catch (const lfo::Error& e) {
    EXPECT_EQ(e.kind(), lfo::ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("allowed I/N with N ≥ 1 and 0 ≤ I < N"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parse_shard("").count, 1u);
}

TEST(Seeds, RangesListsAndRepeats) {
  EXPECT_EQ(parse_seeds("1-3,9"), (std::vector<std::int64_t>{1, 2, 3, 9}));
  EXPECT_THROW(parse_seeds("3-1"), BadInput);
  EXPECT_THROW(parse_seeds("1,1"), BadInput);
  EXPECT_THROW(parse_seeds("-2"), BadInput);
  EXPECT_EQ(seed_folder(7), "seed-0007");
  EXPECT_EQ(seed_folder(123456), "seed-123456");
}

TEST(Folder, StatusThroughARunsLife) {
  const fs::path d = scratch("life");
  EXPECT_EQ(folder_status(d), FolderStatus::empty);
  std::atomic<bool> stop{true};  // stopped before its first event: a checkpoint at t = 0
  {
    Jobs jobs = plan_run(d, {short_column()}, {}, false);
    EXPECT_EQ(folder_status(d), FolderStatus::configured);
    EXPECT_EQ(slurp(d / "config.toml"), lfo::sim::to_toml(short_column()));
    run_job(*jobs[0], stop);  // (run_jobs would not start it: a stop request leaves jobs unstarted)
    EXPECT_EQ(jobs[0]->result(), Outcome::interrupted);
    EXPECT_TRUE(jobs[0]->interrupted);
    EXPECT_NE(jobs[0]->error.find("checkpoint written, continue with: lfo-sim resume"), std::string::npos) << jobs[0]->error;
  }
  EXPECT_EQ(folder_status(d), FolderStatus::interrupted);
  // A second writer is refused while the first holds the lock.
  {
    FolderLock held(d);
    EXPECT_THROW(plan_resume(d), BadInput);
  }
  stop = false;
  Jobs again = plan_resume(d);
  run_jobs(again, 1, stop);
  EXPECT_EQ(again[0]->result(), Outcome::finished) << again[0]->error;
  EXPECT_EQ(folder_status(d), FolderStatus::finished);
  EXPECT_TRUE(finished_run(d));
  EXPECT_THROW(plan_resume(d), BadInput);          // nothing left to resume
  EXPECT_THROW(plan_run(d, {short_column()}, {}, false), BadInput);  // a run is there: --force needed
}

TEST(Runner, AStopMidRunThenResumeGivesTheUninterruptedBits) {
  const fs::path whole = scratch("whole"), cut = scratch("cut");
  std::atomic<bool> stop{false};
  Jobs a = plan_run(whole, {short_column(5)}, {}, false);
  run_jobs(a, 1, stop);
  ASSERT_EQ(a[0]->result(), Outcome::finished) << a[0]->error;
  // The stop is requested by the progress callback (the caller's thread) once a third is done.
  Jobs b = plan_run(cut, {short_column(5)}, {}, false);
  std::size_t calls = 0;
  run_jobs(b, 1, stop, [&](const Progress& p) {
    ++calls;
    EXPECT_EQ(p.runs, 1u);
    EXPECT_GE(p.fraction, 0.0);
    EXPECT_LE(p.fraction, 1.0);
    if (p.fraction > 0.3) stop = true;
  }, {}, 0.002);
  if (b[0]->result() == Outcome::finished) GTEST_SKIP() << "the run finished before the stop (a very fast machine)";
  EXPECT_GT(calls, 0u);
  ASSERT_TRUE(b[0]->interrupted);
  b.clear();  // its lock goes with it
  stop = false;
  Jobs c = plan_resume(cut);
  ASSERT_TRUE(c[0]->resume);
  run_jobs(c, 1, stop);
  ASSERT_EQ(c[0]->result(), Outcome::finished) << c[0]->error;
  EXPECT_EQ(slurp(whole / "final_state.bin"), slurp(cut / "final_state.bin")) << "a resumed run must end on the same bits";
  EXPECT_EQ(slurp(whole / "profile_lab.csv"), slurp(cut / "profile_lab.csv"));
}

TEST(Runner, AFailedWalkStepLeavesTheRestOfItsChainUnstartedAndOtherChainsRun) {
  const fs::path root = scratch("chains");
  // Chain 0: a step whose checkpoint is corrupt (bad input), then one more step; chain 1: one run.
  Jobs jobs;
  jobs.push_back(fresh_job(root / "a0", short_column(1)));
  jobs.push_back(fresh_job(root / "a1", short_column(2)));
  jobs.push_back(fresh_job(root / "b0", short_column(3)));
  { std::ofstream(root / "a0" / "checkpoint.bin") << "not a checkpoint"; }
  jobs[0]->resume = true;
  std::atomic<bool> stop{false};
  run_jobs(jobs, 2, stop, {}, {0, 0, 1});
  EXPECT_EQ(jobs[0]->result(), Outcome::bad_input) << jobs[0]->error;
  EXPECT_EQ(jobs[1]->result(), Outcome::failed);
  EXPECT_FALSE(jobs[1]->interrupted);
  EXPECT_NE(jobs[1]->error.find("the walk's previous step did not finish"), std::string::npos) << jobs[1]->error;
  EXPECT_EQ(folder_status(root / "a1"), FolderStatus::configured);
  EXPECT_EQ(jobs[2]->result(), Outcome::finished) << jobs[2]->error;
  EXPECT_EQ(exit_status(jobs), 2);
}

TEST(Runner, AnEnsemblePlanRefusesASingleRunsFolderAndNamesTheMembers) {
  const fs::path d = scratch("ens");
  std::atomic<bool> stop{false};
  Jobs one = plan_run(d, {short_column()}, {}, false);
  one.clear();  // configured, never run: still a single run's folder
  EXPECT_THROW(plan_run(d, {short_column(1), short_column(2)}, {1, 2}, false), BadInput);
  Jobs ens = plan_run(d, {short_column(1), short_column(2)}, {1, 2}, true);
  ASSERT_EQ(ens.size(), 2u);
  EXPECT_EQ(ens[0]->dir, d / "seed-0001");
  EXPECT_FALSE(fs::exists(d / "config.toml")) << "the single run's files are cleared";
  EXPECT_EQ(ensemble_members(d), (std::vector<fs::path>{d / "seed-0001", d / "seed-0002"}));
}

TEST(Manifest, WrittenAndReadByTheSameCode) {
  const fs::path root = scratch("manifest");
  const SweepSpec spec = read_sweep_spec(fs::path(LFO_SOURCE_DIR) / "data/studies/phase-mini.toml");
  const std::vector<SweepRun> runs = resolve_sweep(spec, root);
  fs::create_directories(root);
  write_manifest(root, spec);
  const std::vector<ManifestRun> m = read_manifest(root);
  ASSERT_EQ(m.size(), runs.size());
  std::set<fs::path> want, got;
  for (const auto& r : runs) want.insert(root / r.dir);
  for (const auto& r : m) got.insert(r.dir);
  EXPECT_EQ(want, got);
  std::vector<std::string> notes;
  std::map<std::string, nlohmann::json> point_of;
  EXPECT_THROW(expand_run_folders({root.string()}, point_of, notes), BadInput);  // nothing finished yet
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find(std::to_string(runs.size()) + " runs of the sweep are not finished"), std::string::npos) << notes[0];
  { std::ofstream(root / "sweep.json") << "[]"; }
  EXPECT_THROW(read_manifest(root), BadInput);
}

TEST(Runner, ExitStatusPutsWhatNeedsAPersonFirst) {
  // 2 (bad input) before 1 (a failure) before 75 (interrupted, resumable) before 0.
  auto with = [](std::initializer_list<Outcome> os) {
    Jobs jobs;
    for (Outcome o : os) {
      jobs.push_back(std::make_unique<Job>());
      jobs.back()->outcome = static_cast<int>(o);
    }
    return exit_status(jobs);
  };
  EXPECT_EQ(with({Outcome::finished, Outcome::finished}), 0);
  EXPECT_EQ(with({Outcome::finished, Outcome::interrupted}), 75);
  EXPECT_EQ(with({Outcome::interrupted, Outcome::failed}), 1);
  EXPECT_EQ(with({Outcome::failed, Outcome::bad_input, Outcome::interrupted}), 2);
}

TEST(Runner, AStopLeavesTheRestOfAWalkInterruptedNotFailed) {
  const fs::path root = scratch("stopped-chain");
  Jobs jobs;
  jobs.push_back(fresh_job(root / "s0", short_column(1)));
  jobs.push_back(fresh_job(root / "s1", short_column(2)));
  std::atomic<bool> stop{false};
  // The stop arrives while the first step runs: it checkpoints; the second never starts.
  run_jobs(jobs, 1, stop, [&](const Progress&) { stop = true; }, {0, 0}, 0.001);
  if (jobs[0]->result() == Outcome::finished) GTEST_SKIP() << "the first step finished before the stop";
  EXPECT_EQ(jobs[0]->result(), Outcome::interrupted);
  EXPECT_EQ(jobs[1]->result(), Outcome::interrupted) << jobs[1]->error;
  EXPECT_EQ(exit_status(jobs), 75);
}

TEST(Seeds, ASpecTakesTheTextTheFlagTakes) {
  // A spec's `seeds` string is read by the --seeds parser: a single seed, lists and ranges mixed;
  // the same refusals (a reversed range, a repeat), named by the spec's file.
  const fs::path dir = scratch("seeds-spec");
  fs::create_directories(dir);
  const fs::path file = dir / "spec.toml";
  auto seeds_of = [&](const std::string& text) {
    std::ofstream(file) << "seeds = " << text << "\n[grid]\ndrive.strength = [64.0]\n";
    return read_sweep_spec(file).seeds;
  };
  EXPECT_EQ(seeds_of("\"7\""), (std::vector<std::int64_t>{7}));
  EXPECT_EQ(seeds_of("\"1-3,9\""), (std::vector<std::int64_t>{1, 2, 3, 9}));
  EXPECT_EQ(seeds_of("[4, 2]"), (std::vector<std::int64_t>{4, 2}));
  for (const std::string bad : {"\"3-1\"", "\"1,1\"", "\"x\"", "\"\""}) {
    try {
      seeds_of(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const lfo::Error& e) {
      EXPECT_EQ(e.kind(), lfo::ErrorKind::sweep_spec) << bad;
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("seeds ="), std::string::npos) << e.what();
    }
  }
}
