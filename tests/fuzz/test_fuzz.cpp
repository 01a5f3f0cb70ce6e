// Issue #25 item 9: a seeded fuzz target for configs and sweep specs, with the inputs as
// its regression corpus (tests/fuzz/corpus). The contract, for every input:
//   * it is refused with an lfo::Error whose message is one line (exit 2 in the tools), or
//   * it is accepted, and then the engine builds from it and runs its first events without a
//     crash, a hang or any other exception (what check accepts, run runs: spacing 1e10 used to
//     pass check and crash the engine; intervals of 1e-300 passed and hung).
// Checkpoints have their own fuzz (tests/sim/test_run_file_fuzz.cpp, 400 random forgeries) and
// targeted forgeries (tests/sim/test_forged_state.cpp); run.h5 files are fuzzed there too.
// Bounded: ≈ 3000 inputs, a few seconds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "lfo/base/error.hpp"
#include "lfo/run/sweep.hpp"
#include "lfo/run/sweep_spec.hpp"
#include "lfo/sim/config.hpp"
#include "lfo/sim/config_schema.hpp"
#include "lfo/sim/io/run_folder.hpp"
#include "lfo/sim/simulation.hpp"

namespace fs = std::filesystem;
using namespace lfo::sim;

namespace {

const fs::path kCorpus = fs::path(LFO_SOURCE_DIR) / "tests" / "fuzz" / "corpus";

/// A 20-particle box under the column's drive: every case runs in well under a millisecond.
std::vector<std::string> small_box() { return {"particles.n=20", "box.lx=3.01", "box.ly=3.01", "run.periods=20", "run.transient_periods=2"}; }

enum class Verdict { refused, ran };

/// The contract above for one set of overrides on the small box. Returns what happened; fails the
/// test (with `what`) on a two-line refusal or on any exception that is not an lfo::Error.
Verdict try_config(const std::vector<std::string>& sets, const std::string& what) {
  std::vector<std::string> all = small_box();
  all.insert(all.end(), sets.begin(), sets.end());
  Params p;
  ParticleStates start;
  try {
    p = default_config(all);
    check_time_resolution(p);
    start = io::starting_state(p);
  } catch (const lfo::Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << what << ": " << e.what();
    return Verdict::refused;
  }
  // Accepted: the engine must run its first events (at most 300; a hostile config that checks
  // may still be slow, but never crash or throw). The memory estimate bounds what is built.
  if (p.derived.memory_bytes > 256e6) return Verdict::ran;
  try {
    Simulation sim(p, start);
    for (int k = 0; k < 300 && sim.time() < p.derived.t_end; ++k) sim.advance_to(std::min(sim.next_event_time(), p.derived.t_end));
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": accepted, then the engine threw: " << e.what();
  }
  return Verdict::ran;
}

std::vector<std::string> split_sets(const std::string& line) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at <= line.size()) {
    const std::size_t bar = line.find(" | ", at);
    out.push_back(line.substr(at, bar == std::string::npos ? std::string::npos : bar - at));
    if (bar == std::string::npos) break;
    at = bar + 3;
  }
  for (std::string& s : out) {  // "\n" in the corpus is a real line break in the value
    std::string u;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const bool escape = s[i] == '\\' && i + 1 < s.size() && s[i + 1] == 'n';
      u.push_back(escape ? '\n' : s[i]);
      i += escape;
    }
    s = u;
  }
  return out;
}

TEST(Fuzz, TheRegressionCorpusOfConfigsIsRefusedOrRuns) {
  std::ifstream in(kCorpus / "configs.txt");
  ASSERT_TRUE(in) << "tests/fuzz/corpus/configs.txt";
  int cases = 0, refused = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    ++cases;
    refused += try_config(split_sets(line), line) == Verdict::refused;
  }
  std::printf("[figure] config corpus: %d cases, %d refused, %d ran\n", cases, refused, cases - refused);
  EXPECT_GE(cases, 30);
  EXPECT_GE(refused, 25);  // nearly all of the inputs are bad input; the rest must run
}

TEST(Fuzz, HostileValuesForEveryKeyAreRefusedOrRun) {
  // 1500 seeded trials: one to three keys of the schema set to values at the edges of doubles,
  // integers and strings (the hostile user's 2400 mutated configs drew from the same kinds).
  static const char* kValues[] = {"0", "-0.0", "1e-300", "5e-324", "1e300", "inf", "-inf", "nan", "-1", "1", "0.5", "2", "3.01",
                                  "9007199254740993", "2147483648", "1e10", "1e-12", "\"\"", "\"a\\nb\"", "true", "[1.0]", "[]",
                                  "\"lattice\"", "\"continue\"", "\"periodic\"", "\"sine\"", "\"none\"", "100", "0.001", "1e6"};
  std::vector<std::string> keys;
  for (const KeySpec& k : config_schema())
    if (k.key.substr(0, 4) != "run." && k.key != "particles.n" && k.key != "particles.filling")  // keep the runs short and small
      keys.emplace_back(k.key);
  std::mt19937_64 eng(25);
  int refused = 0, ran = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    std::vector<std::string> sets;
    for (int m = 0, n = 1 + static_cast<int>(eng() % 3); m < n; ++m)
      sets.push_back(keys[eng() % keys.size()] + "=" + kValues[eng() % std::size(kValues)]);
    std::string what = "trial " + std::to_string(trial) + ":";
    for (const std::string& s : sets) what += " --set " + s;
    (try_config(sets, what) == Verdict::refused ? refused : ran)++;
  }
  std::printf("[figure] hostile values: %d refused, %d ran of 1500\n", refused, ran);
  EXPECT_GT(refused, 500);  // most edge values are outside a key's range
  EXPECT_GT(ran, 100);      // and the test reaches the engine often
}

/// read_sweep_spec and resolve_sweep: every point resolved, or an lfo::Error of one line.
Verdict try_spec(const fs::path& file, const std::string& what) {
  try {
    const lfo::run::SweepSpec spec = lfo::run::read_sweep_spec(file);
    (void)lfo::run::resolve_sweep(spec, file.parent_path() / "out");
    return Verdict::ran;
  } catch (const lfo::Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << what << ": " << e.what();
    return Verdict::refused;
  }
}

TEST(Fuzz, TheRegressionCorpusOfSweepSpecsIsRefusedOrResolved) {
  int cases = 0, refused = 0;
  for (const auto& e : fs::directory_iterator(kCorpus / "specs")) {
    ++cases;
    refused += try_spec(e.path(), e.path().filename().string()) == Verdict::refused;
  }
  std::printf("[figure] spec corpus: %d cases, %d refused\n", cases, refused);
  EXPECT_GE(cases, 8);
  EXPECT_GE(refused, 6);  // huge_grid.toml (3000 runs) resolves; the others are bad input
}

TEST(Fuzz, MutatedSweepSpecsAreRefusedOrResolved) {
  // 600 seeded byte-level mutations (1-3 each) of a good spec (half of them) and the corpus's.
  const fs::path dir = fs::path(LFO_BINARY_DIR) / "tests" / "fuzz_specs";
  fs::create_directories(dir);
  std::vector<std::string> bases = {"seeds = [1, 2]\n[set]\nrun.periods = 20.0\n[grid]\ndrive.strength = [100.0, 200.0]\n"
                                    "[walk]\nkey = \"drive.amplitude\"\nvalues = [1.0, 2.0]\ndirection = \"up-down\"\n"};
  for (const auto& e : fs::directory_iterator(kCorpus / "specs")) {
    std::ifstream in(e.path());
    std::stringstream s;
    s << in.rdbuf();
    if (e.path().filename() != "huge_grid.toml") bases.push_back(s.str());
  }
  {  // the control: the good spec resolves as it is
    std::ofstream(dir / "spec.toml", std::ios::trunc) << bases[0];
    ASSERT_EQ(try_spec(dir / "spec.toml", "the good spec"), Verdict::ran);
  }
  const char* alphabet = "=[].\"'#\n 0123456789eE+-_abcdefghijklmnopqrstuvwxyz,{}";
  std::mt19937_64 eng(2512);
  int refused = 0;
  for (int trial = 0; trial < 600; ++trial) {
    std::string text = eng() % 2 ? bases[0] : bases[eng() % bases.size()];  // the good spec half the time
    for (int m = 0, n = 1 + static_cast<int>(eng() % 3); m < n; ++m) {
      const std::size_t at = eng() % (text.size() + 1);
      const char c = alphabet[eng() % std::strlen(alphabet)];
      switch (eng() % 3) {
        case 0: if (at < text.size()) text[at] = c; break;
        case 1: text.insert(at, 1, c); break;
        default: if (at < text.size()) text.erase(at, 1 + eng() % 6);
      }
    }
    const fs::path file = dir / "spec.toml";
    std::ofstream(file, std::ios::trunc) << text;
    refused += try_spec(file, "trial " + std::to_string(trial)) == Verdict::refused;
  }
  std::printf("[figure] mutated specs: %d refused, %d resolved of 600\n", refused, 600 - refused);
  EXPECT_GT(refused, 200);  // most mutations break the TOML, a key or a value
  EXPECT_GT(600 - refused, 5);  // and some stay whole (measured: 10 of 600; one edit rarely leaves TOML valid)
}

}  // namespace
