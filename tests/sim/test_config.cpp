// Config parsing, derived parameters (physics.md §1.1, §2.1) and every validation error path.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "lfo/sim/config.hpp"
#include "lfo/sim/config_schema.hpp"

using namespace lfo::sim;

namespace {

const char* kMinimal = lfo::sim::test::kColumnToml;

const char* kBulk = R"(
[box]
lx = 10.0
ly = 10.0
lz = 10.0
x = "periodic"
y = "periodic"
z = "periodic"
[particles]
n = 100
[drive]
shape = "none"
[gravity]
g = 0.0
[run]
duration = 5.0
)";

Params parse(const std::string& text, std::vector<std::string> sets = {}) { return parse_config(text, sets, "test.toml"); }

/// The error message of parsing `text` with `sets`, or "" when it parses.
std::string error_of(const std::string& text, std::vector<std::string> sets = {}) {
  try {
    parse(text, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(ConfigDerived, ColumnFromStrength) {
  const Params p = parse(kMinimal);
  // S = A²ω²/g with A = 1, g = 1 → ω = √400 = 20 exactly (sqrt of a perfect square is exact).
  EXPECT_EQ(p.derived.omega, 20.0);
  EXPECT_EQ(p.derived.n, 300);  // N = F lx ly = 12·25
  const double T = 2 * std::numbers::pi / 20.0;
  // 1 ulp-level agreement: the same formulas evaluated in the same order.
  EXPECT_DOUBLE_EQ(p.derived.period, T);
  EXPECT_DOUBLE_EQ(p.derived.strength, 400.0);
  EXPECT_DOUBLE_EQ(p.derived.gamma, 400.0);
  EXPECT_DOUBLE_EQ(p.derived.v0, 8.0 / T);               // physics.md §2.1: v0 = 8A/T = (4/π) A ω
  EXPECT_NEAR(p.derived.v0, 4.0 / std::numbers::pi * 20.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.derived.alpha, 32.0 / (T * T));     // α = 32A/T² = (8/π²) A ω²
  EXPECT_NEAR(p.derived.alpha, 8.0 / (std::numbers::pi * std::numbers::pi) * 400.0, 1e-10);
  // Run in periods: 10 T measured, 0.05 T sampling → exactly 200 samples.
  EXPECT_EQ(p.derived.samples, 200);
  EXPECT_DOUBLE_EQ(p.derived.duration, 10 * T);
}

TEST(ConfigDerived, GammaAndOmegaGiveTheSameDrive) {
  // Γ = Aω²/g: A = 2, Γ = 8 → ω = 2; S = AΓ = 16.
  const Params pg = parse(kMinimal, {"drive.amplitude=2.0", "drive.gamma=8.0"});
  const Params po = parse(kMinimal, {"drive.amplitude=2.0", "drive.omega=2.0"});
  EXPECT_DOUBLE_EQ(pg.derived.omega, 2.0);
  EXPECT_DOUBLE_EQ(pg.derived.strength, 16.0);
  EXPECT_DOUBLE_EQ(po.derived.gamma, 8.0);
  EXPECT_DOUBLE_EQ(po.derived.strength, pg.derived.strength);
}

TEST(ConfigDerived, GravityEntersStrengthAndGamma) {
  // S = A²ω²/(g d): with g = 4 the same S needs twice the ω.
  const Params p = parse(kMinimal, {"gravity.g=4.0"});
  EXPECT_DOUBLE_EQ(p.derived.omega, 40.0);
  EXPECT_DOUBLE_EQ(p.derived.gamma, 400.0);
}

TEST(ConfigDerived, RunInTimeUnits) {
  const Params p = parse(kMinimal, {"run.duration=100.0", "run.transient=10", "run.sample_interval=0.5"});
  EXPECT_EQ(p.run.unit, RunUnit::time);
  EXPECT_DOUBLE_EQ(p.derived.t_end, 110.0);
  EXPECT_EQ(p.derived.samples, 200);
}

TEST(ConfigDefaults, PaperCollisionParametersAndWallInheritance) {
  const Params p = parse(kMinimal, {"collision.friction=0.3"});
  EXPECT_EQ(p.collision.e_n, 0.95);
  EXPECT_EQ(p.collision.beta0, 0.95);
  EXPECT_EQ(p.collision.mu, 0.3);
  EXPECT_EQ(p.collision.t_c, 1e-6);
  // [wall_collision] defaults to [collision]'s keys, one by one.
  EXPECT_EQ(p.wall_collision, p.collision);
  const Params q = parse(kMinimal, {"wall_collision.normal_restitution=0.5"});
  EXPECT_EQ(q.wall_collision.e_n, 0.5);
  EXPECT_EQ(q.wall_collision.mu, q.collision.mu);
}

TEST(ConfigDefaults, BuiltInDefaultIsThePapersColumn) {
  const Params p = default_config();
  EXPECT_EQ(p.box.lx, 5.0);
  EXPECT_EQ(p.box.ly, 5.0);
  EXPECT_EQ(p.derived.n, 300);
  EXPECT_EQ(p.drive.amplitude, 1.0);
  EXPECT_DOUBLE_EQ(p.derived.strength, 400.0);
  EXPECT_EQ(p.drive.shape, DriveShape::biparabolic);
  EXPECT_EQ(p.collision.e_n, 0.95);
  EXPECT_EQ(p.collision.mu, 0.1);
  EXPECT_EQ(p.collision.t_c, 1e-6);
  EXPECT_TRUE(p.particles.rough);
}

TEST(ConfigRoundTrip, ResolvedTomlParsesToTheSameParameters) {
  for (const auto& sets : std::vector<std::vector<std::string>>{
           {},
           {"drive.shape=sine", "drive.omega=7.3", "collision.friction=inf", "init.z0=3.5"},
           {"run.duration=17.1", "run.transient=0.3", "run.sample_interval=0.01", "output.snapshot_interval=1.5"},
           // A path with a quote, a backslash and a tab must come back as it went (TOML escapes).
           {"init.kind=continue", "init.continue_from=\"/runs/a \\\"b\\\\c\\td\""}}) {
    const Params p = parse(kMinimal, sets);
    const std::string text = to_toml(p);
    const Params q = parse(text);
    EXPECT_EQ(p, q) << text;
    EXPECT_EQ(to_toml(q), text);
  }
  EXPECT_EQ(parse(kMinimal, {"init.kind=continue", "init.continue_from=\"/runs/a \\\"b\\\\c\\td\""}).init.continue_from, "/runs/a \"b\\c\td");
  const Params bulk = parse(kBulk);
  EXPECT_EQ(parse(to_toml(bulk)), bulk);
}

TEST(ConfigRoundTrip, JsonHoldsEveryKey) {
  const Params p = parse(kMinimal, {"collision.friction=inf"});
  const auto j = to_json(p);
  EXPECT_EQ(j["drive"]["strength"], 400.0);
  EXPECT_EQ(j["collision"]["friction"], "inf");  // JSON has no infinity
  EXPECT_EQ(j["particles"]["filling"], 12.0);
  EXPECT_EQ(derived_json(p)["n"], 300);
}

TEST(ConfigOverrides, SetReplacesExclusiveSiblings) {
  // The file gives strength; --set drive.omega replaces it instead of clashing.
  const Params p = parse(kMinimal, {"drive.omega=10"});
  EXPECT_EQ(p.drive.frequency_key, FrequencyKey::omega);
  EXPECT_EQ(p.derived.omega, 10.0);
  const Params q = parse(kMinimal, {"particles.n=42"});
  EXPECT_EQ(q.derived.n, 42);
  EXPECT_FALSE(q.particles.n_from_filling);
}

TEST(ConfigOverrides, BareWordsAreStrings) {
  const Params p = parse(kMinimal, {"drive.shape=sine", "box.x=periodic"});
  EXPECT_EQ(p.drive.shape, DriveShape::sine);
  EXPECT_EQ(p.box.x, SideBoundary::periodic);
}

// ------------------------------------------------------------------------------------------
// Every error path: one line, naming the key, the value and the allowed range.
// ------------------------------------------------------------------------------------------
TEST(ConfigErrors, UnknownKeySuggestsNearest) {
  const std::string e = error_of(std::string(kMinimal) + "\n[output]\nprofile_bins = 0.5\n");
  EXPECT_TRUE(contains(e, "unknown key 'output.profile_bins'")) << e;
  EXPECT_TRUE(contains(e, "did you mean 'output.profile_bin'")) << e;
  EXPECT_TRUE(contains(e, "test.toml")) << e;
}

TEST(ConfigErrors, UnknownSectionSuggestsNearest) {
  const std::string e = error_of(std::string(kMinimal) + "\n[colision]\nfriction = 0.5\n");
  EXPECT_TRUE(contains(e, "unknown section [colision]")) << e;
  EXPECT_TRUE(contains(e, "did you mean [collision]")) << e;
}

TEST(ConfigErrors, UnknownKeyInSet) {
  const std::string e = error_of(kMinimal, {"drive.amplitde=2"});
  EXPECT_TRUE(contains(e, "did you mean 'drive.amplitude'")) << e;
  EXPECT_TRUE(contains(error_of(kMinimal, {"amplitude=2"}), "section.key")) << "key without a section";
  EXPECT_TRUE(contains(error_of(kMinimal, {"drive.amplitude"}), "section.key=value")) << "no '='";
}

TEST(ConfigErrors, OutOfRangeNamesKeyValueAndRange) {
  struct Case { std::string set, needle; };
  for (const Case& c : std::vector<Case>{
           {"drive.amplitude=-1", "drive.amplitude = -1 is out of range: allowed > 0"},
           {"collision.normal_restitution=1.5", "collision.normal_restitution = 1.5 is out of range: allowed [0.001, 1]"},
           // Issue #25 item 7: accepted by check, then a Zeno loop at run time (e_n = 1e-9 and
           // 5e-324, q = 1e-50 measured; e_n = 1e-6, q = 1e-30 still ran), or t_c ~ T whose
           // resting guard fed the column energy without bound (114 → 4e16 within a period).
           {"collision.normal_restitution=5e-324", "collision.normal_restitution = 5e-324 is out of range: allowed [0.001, 1]"},
           {"wall_collision.normal_restitution=0", "wall_collision.normal_restitution = 0 is out of range: allowed [0.001, 1]"},
           {"particles.inertia_factor=1e-100", "particles.inertia_factor = 1e-100 is out of range: allowed [1e-06, 0.6666"},
           {"collision.tc=1e6", "collision.tc = 1000000: allowed 0 ≤ t_c ≤ 0.01 min(T, t_g) = "},
           {"wall_collision.tc=0.5", "wall_collision.tc = 0.5: allowed 0 ≤ t_c ≤ 0.01 min(T, t_g) = "},
           {"collision.tangential_restitution=-2", "allowed [-1, 1]"},
           {"collision.friction=-0.1", "collision.friction = -0.1 is out of range: allowed ≥ 0"},
           {"collision.tc=-1e-6", "collision.tc"},
           {"wall_collision.normal_restitution=2", "wall_collision.normal_restitution = 2"},
           {"particles.inertia_factor=0.8", "particles.inertia_factor = 0.8 is out of range: allowed [1e-06, 0.6666"},
           {"particles.n=0", "particles.n = 0 is out of range"},
           {"gravity.g=-1", "gravity.g = -1 is out of range"},
           {"box.lx=0.5", "box.lx = 0.5 is out of range: allowed ≥ 1"},
           {"run.periods=0", "run.periods = 0 is out of range: allowed > 0"},
           {"run.sample_interval=0", "run.sample_interval = 0 is out of range"},
           {"run.sample_interval=20", "run.sample_interval = 20 is out of range: allowed ≤ the measured window"},
           {"output.profile_bin=0", "output.profile_bin = 0 is out of range"},
           {"engine.cell_size=0.9", "engine.cell_size = 0.9 is out of range: allowed ≥ 1"},
           {"init.spacing=1.1", "init.spacing = 1.1 is too small for init.perturbation = 0.1"},
           {"init.z0=0.2", "init.z0 = 0.2 is out of range"},
           {"init.seed=-3", "init.seed = -3 is out of range"},
           {"drive.strength=nan", "drive.strength = nan is out of range"},
           {"drive.omega=inf", "drive.omega = inf is out of range"},
       }) {
    const std::string e = error_of(kMinimal, {c.set});
    EXPECT_TRUE(contains(e, c.needle)) << c.set << " → " << e;
    EXPECT_FALSE(contains(e, "\n")) << "one line: " << e;
  }
}

TEST(ConfigErrors, InputsThatOverflowOrExhaustMemoryAreRefusedNamingTheKey) {
  // Issue #12.6: each of these passed `check` and failed (or was undefined behaviour) at run time.
  // The needle names the key; every message is one line of at most ~300 characters (no 309-digit
  // numbers).
  struct Case { std::string set, needle; };
  for (const Case& c : std::vector<Case>{
           {"run.periods=1e20", "run.periods / run.sample_interval = 1e+20 / 0.05 gives 2e+21 samples"},  // was a UB cast
           {"run.sample_interval=1e-12", "run.periods / run.sample_interval = 10 / 1e-12 gives 1e+13 samples"},
           {"run.sample_interval=5e-324", "gives inf samples"},
           {"particles.filling=1e12", "particles.filling = 1e+12 gives N ="},  // N = 2.5e13
           {"particles.n=1000000000", "particles.n: the run needs"},          // ≈ 477 GiB: no machine of this project
           {"output.profile_bin=1e-308", "output.profile_bin = 1e-308 is out of range: allowed [0.001, 1000]"},
           {"output.field_bin=1e-9", "output.field_bin = 1e-09 is out of range"},
           {"drive.omega=1e308", "drive.omega and drive.amplitude give S = A²ω² = inf"},
           {"box.lx=inf", "box.lx = inf is out of range: allowed ≥ 1, finite"},
       }) {
    const std::string e = error_of(kMinimal, {c.set});
    EXPECT_TRUE(contains(e, c.needle)) << c.set << " → " << e;
    EXPECT_FALSE(contains(e, "\n")) << "one line: " << e;
    EXPECT_LT(e.size(), 400u) << e;
  }
}

TEST(ConfigErrors, PhaseObserverWindowsThatExhaustMemoryAreRefused) {
  // 65536 windows of a 2000 d wide box hold ≈ 2·40 B × 65536 × 2000 bins × ~70 rows ≈ 700 GiB:
  // refused naming output.phase_window (before, the run would have died of memory hours in).
  const std::string e = error_of(kMinimal, {"box.lx=2000", "run.periods=65536", "output.phase_window=1"});
  EXPECT_TRUE(contains(e, "output.phase_window: the run needs")) << e;
  EXPECT_FALSE(contains(e, "\n")) << e;
  // The same box with the default window (100 T: 100 windows, ≈ 1 GiB) or without the observer
  // is fine on any machine of this project (24 GiB).
  EXPECT_NO_THROW(parse(kMinimal, {"box.lx=2000", "run.periods=10000"}));
  EXPECT_NO_THROW(parse(kMinimal, {"box.lx=2000", "run.periods=10000", "output.phase_window=1", "output.phase=false"}));
}

TEST(ConfigErrors, RunsBeyondTheTimeResolutionAreRefusedForRunning) {
  // check_time_resolution (lfo-sim check/run/resume): t_end must leave 1% of t_c = 1e-6 resolved
  // in double precision, t_end ≤ 0.01 t_c 2^52 = 4.5036e7 t_g. The library alone accepts them
  // (programs advance part way), the tool refuses.
  for (const auto& [set, needle] : std::vector<std::pair<std::string, std::string>>{
           {"run.transient_periods=1e9", "run.transient_periods + run.periods ends at t = 3.141593e+08"},
           {"run.transient_periods=1e308", "allowed t_end ≤ 4.5036e+07 t_g"},
           {"drive.strength=1e-308", "run.transient_periods + run.periods ends at"}}) {
    const Params p = parse(kMinimal, {set});
    try {
      check_time_resolution(p);
      FAIL() << set << " was accepted for running";
    } catch (const ConfigError& e) {
      EXPECT_TRUE(contains(e.what(), needle)) << set << " → " << e.what();
    }
  }
  EXPECT_NO_THROW(check_time_resolution(parse(kMinimal, {"run.periods=1e7", "run.sample_interval=1000"})));  // 3.1e6 t_g: fine
}

TEST(ConfigErrors, MessagesStayShortAndSayWhatToDo) {
  // Issue #12.9: a float where an integer belongs says how to write it; a --set with a line break
  // is refused (it would end the value early or smuggle in a section); a huge value is cut at
  // 80 characters in the line; a config of more than 1 MiB is refused before it is parsed.
  EXPECT_TRUE(contains(error_of(kMinimal, {"particles.n=50.0"}), "write it without a decimal point"));
  EXPECT_TRUE(contains(error_of(kMinimal, {"drive.amplitude=1\n[box]"}), "contains a line break"));
  const std::string huge = error_of(kMinimal, {"init.kind=\"" + std::string(100000, 'a') + "\""});
  EXPECT_TRUE(contains(huge, "init.kind")) << huge.substr(0, 200);
  EXPECT_LT(huge.size(), 400u);
  const std::string unknown = error_of(kMinimal, {"drive." + std::string(100000, 'b') + "=1"});
  EXPECT_TRUE(contains(unknown, "unknown key")) << unknown.substr(0, 200);
  EXPECT_LT(unknown.size(), 400u);
  try {
    lfo::sim::load_config("/dev/zero");  // refused before a byte is read: not a regular file (issue #25)
    FAIL() << "/dev/zero was read as a config";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(contains(e.what(), "not a config file (not a regular file)")) << e.what();
  }
  // A regular file beyond 1 MiB is read no further.
  const std::string big = std::string(LFO_BINARY_DIR) + "/big-config.toml";
  {
    std::FILE* f = std::fopen(big.c_str(), "w");
    ASSERT_NE(f, nullptr);
    const std::string line(1023, '#');
    for (int k = 0; k < 1100; ++k) std::fprintf(f, "%s\n", line.c_str());
    std::fclose(f);
  }
  try {
    lfo::sim::load_config(big);
    FAIL() << "a 1.1 MiB file was read as a config";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(contains(e.what(), "larger than 1 MiB")) << e.what();
  }
  std::remove(big.c_str());
}

TEST(ConfigErrors, WrongTypesAndChoices) {
  EXPECT_TRUE(contains(error_of(kMinimal, {"drive.amplitude=\"big\""}), "drive.amplitude must be a number, got \"big\""));
  EXPECT_TRUE(contains(error_of(kMinimal, {"particles.n=3.5"}), "particles.n must be an integer"));
  EXPECT_TRUE(contains(error_of(kMinimal, {"particles.rough=1"}), "particles.rough must be true or false"));
  const std::string e = error_of(kMinimal, {"drive.shape=square"});
  EXPECT_TRUE(contains(e, "drive.shape must be one of \"biparabolic\", \"sine\", \"none\"; got \"square\"")) << e;
  EXPECT_TRUE(contains(error_of(kMinimal, {"box.z=closed"}), "box.z must be one of \"open\", \"periodic\""));
  EXPECT_TRUE(contains(error_of(kMinimal, {"collision.tc_tangential=rough"}), "\"smooth\", \"rough_elastic\", \"keep\""));
}

TEST(ConfigErrors, MissingRequiredKeys) {
  EXPECT_TRUE(contains(error_of("[particles]\nn = 3\n[drive]\namplitude=1.0\nomega=1.0\n[run]\nperiods=1.0\n"),
                       "missing required key 'box.lx'"));
  EXPECT_TRUE(contains(error_of("[box]\nlx=5.0\nly=5.0\n[drive]\namplitude=1.0\nomega=1.0\n[run]\nperiods=1.0\n"),
                       "missing required key 'particles.n' or 'particles.filling'"));
  EXPECT_TRUE(contains(error_of("[box]\nlx=5.0\nly=5.0\n[particles]\nn=3\n[drive]\nomega=1.0\n[run]\nperiods=1.0\n"),
                       "missing required key 'drive.amplitude'"));
  EXPECT_TRUE(contains(error_of("[box]\nlx=5.0\nly=5.0\n[particles]\nn=3\n[drive]\namplitude=1.0\n[run]\nperiods=1.0\n"),
                       "one of drive.omega, drive.strength"));
  EXPECT_TRUE(contains(error_of("[box]\nlx=5.0\nly=5.0\n[particles]\nn=3\n[drive]\namplitude=1.0\nomega=1.0\n"),
                       "missing required key 'run.periods'"));
  EXPECT_TRUE(contains(error_of(kMinimal, {"box.z=periodic"}), "missing required key 'box.lz'"));
}

TEST(ConfigErrors, ExclusiveAndInconsistentKeys) {
  EXPECT_EQ(error_of(kMinimal), "") << "the minimal config itself is valid";
  const std::string both = "[box]\nlx=5.0\nly=5.0\n[particles]\nn=3\nfilling=2.0\n[drive]\namplitude=1.0\nomega=1.0\n[run]\nperiods=1.0\n";
  EXPECT_TRUE(contains(error_of(both), "give only one of particles.n or particles.filling"));
  const std::string two = "[box]\nlx=5.0\nly=5.0\n[particles]\nn=3\n[drive]\namplitude=1.0\nomega=1.0\ngamma=2.0\n[run]\nperiods=1.0\n";
  EXPECT_TRUE(contains(error_of(two), "give only one of drive.omega or drive.strength or drive.gamma"));
  EXPECT_TRUE(contains(error_of(std::string(kMinimal) + "duration = 4.0\n"), "give only one of run.periods or run.duration"));
  // Two members of one group as overrides: refused naming both (issue #25 item 7; the later one
  // used to win silently). One override still replaces the file's member.
  EXPECT_TRUE(contains(error_of(kMinimal, {"run.duration=4.0", "run.periods=3.0"}), "run.duration and run.periods are both set"));
  EXPECT_TRUE(contains(error_of(kMinimal, {"drive.gamma=25", "drive.omega=5"}), "drive.gamma and drive.omega are both set"));
  EXPECT_EQ(parse(kMinimal, {"drive.gamma=25", "drive.gamma=30"}).drive.frequency_value, 30.0) << "one key twice: the later value";
  EXPECT_EQ(parse(kMinimal, {"drive.gamma=25"}).drive.frequency_key, FrequencyKey::gamma);
  EXPECT_TRUE(contains(error_of(kMinimal, {"run.transient=4.0"}), "either in periods"));
  // Periodic z is for bulk tests only.
  EXPECT_TRUE(contains(error_of(kMinimal, {"box.z=periodic", "box.lz=10.0"}), "box.z = \"periodic\" needs gravity.g = 0"));
  EXPECT_TRUE(contains(error_of(kMinimal, {"box.z=periodic", "box.lz=10.0", "gravity.g=0", "drive.omega=3"}),
                       "needs drive.shape = \"none\""));
  EXPECT_TRUE(contains(error_of(kMinimal, {"box.lz=10.0"}), "box.lz is only allowed with box.z = \"periodic\""));
  EXPECT_TRUE(contains(error_of(kMinimal, {"drive.shape=none"}), "drive.amplitude is not allowed with drive.shape = \"none\""));
  EXPECT_TRUE(contains(error_of(kMinimal, {"gravity.g=0"}), "drive.strength needs gravity.g > 0"));
  EXPECT_TRUE(contains(error_of(kMinimal, {"box.x=periodic", "box.lx=2.5"}), "box.lx = 2.5 is out of range for a periodic side"));
  // More particles than the periodic lattice holds.
  EXPECT_TRUE(contains(error_of(kBulk, {"particles.n=1000"}), "does not fit the initial lattice"));
  EXPECT_TRUE(contains(error_of("[box\nlx = 5\n"), "test.toml:1"));
  EXPECT_TRUE(contains(error_of("stray = 1\n" + std::string(kMinimal)), "unknown top-level key 'stray'"));
  EXPECT_TRUE(contains(error_of(std::string(kMinimal) + "\nbox = 1\n"), "box"));
}

TEST(ConfigErrors, MissingFileNamesThePath) {
  try {
    load_config("/nonexistent/dir/x.toml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(contains(e.what(), "/nonexistent/dir/x.toml: cannot open config file"));
  }
}

namespace {
std::string read_doc() {
  std::FILE* f = std::fopen(LFO_SOURCE_DIR "/docs/config.md", "r");
  if (!f) return {};
  std::string doc;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) doc.append(buf, n);
  std::fclose(f);
  return doc;
}

/// The cells of docs/config.md's table row of `key` ("| `key` | unit | default | allowed | meaning |").
std::vector<std::string> doc_row(const std::string& doc, std::string_view key) {
  std::string needle("| `");
  needle.append(key).append("` |");
  const auto at = doc.find(needle);
  if (at == std::string::npos) return {};
  const std::string line = doc.substr(at + needle.size(), doc.find('\n', at) - at - needle.size());
  std::vector<std::string> cells;
  std::size_t from = 0;
  for (std::size_t bar; (bar = line.find(" | ", from)) != std::string::npos; from = bar + 3) cells.push_back(line.substr(from, bar - from));
  cells.push_back(line.substr(from));
  for (auto& c : cells) {
    c.erase(0, c.find_first_not_of(' '));
    c.erase(c.find_last_not_of(" |") + 1);
  }
  return cells;
}
}  // namespace

TEST(ConfigSchema, DocsListEveryKeyWithTheSchemasUnitDefaultAndRange) {
  // One schema (config_schema.hpp) drives the parser; docs/config.md must say what it says: each
  // key's row has the schema's unit, and its default and allowed cells contain the schema's text.
  const std::string doc = read_doc();
  ASSERT_FALSE(doc.empty());
  std::size_t rows = 0;
  for (const KeySpec& k : config_schema()) {
    const auto cells = doc_row(doc, k.key);
    ASSERT_GE(cells.size(), 3u) << k.key << ": no row in docs/config.md";
    EXPECT_EQ(cells[0], k.unit) << k.key;
    EXPECT_TRUE(contains(cells[1], std::string(k.default_text))) << k.key << ": default '" << k.default_text << "' vs '" << cells[1] << "'";
    EXPECT_TRUE(contains(cells[2], std::string(k.allowed))) << k.key << ": allowed '" << k.allowed << "' vs '" << cells[2] << "'";
    ++rows;
  }
  // And nothing else: every key row of the docs is in the schema.
  std::size_t doc_rows = 0;
  for (std::size_t at = 0; (at = doc.find("\n| `", at)) != std::string::npos; ++at) {
    const auto end = doc.find('`', at + 4);
    const std::string key = doc.substr(at + 4, end - at - 4);
    if (key.find('.') == std::string::npos) continue;
    EXPECT_NE(find_key(key), nullptr) << key << " is documented but not in the schema";
    ++doc_rows;
  }
  EXPECT_EQ(doc_rows, rows);
  EXPECT_EQ(config_keys().size(), config_schema().size());
}

TEST(ConfigSchema, TheParserUsesTheSchemasDefaults) {
  // A key left out of a config gets the schema's plain default (as the resolved config writes it).
  const nlohmann::json j = to_json(parse(kMinimal));
  std::size_t checked = 0;
  for (const KeySpec& k : config_schema()) {
    if (std::isnan(k.fallback) || k.key.rfind("run.", 0) == 0) continue;  // run lengths: the column sets them
    const std::string sec(k.key.substr(0, k.key.find('.'))), name(k.key.substr(k.key.find('.') + 1));
    if (!j.contains(sec) || !j[sec].contains(name)) continue;  // written only in its mode (e.g. n or filling)
    const nlohmann::json& v = j[sec][name];
    const double got = v.is_boolean() ? (v.get<bool>() ? 1.0 : 0.0) : v.get<double>();
    EXPECT_EQ(got, k.fallback) << k.key;
    ++checked;
  }
  EXPECT_GE(checked, 20u);  // most keys have a plain default
}

TEST(ConfigSchema, ValuesJustOutsideEachRangeAreRefusedNamingTheKey) {
  // Every number key's schema range is enforced: the closest value outside it (the bound itself
  // at an open end, one part in 10⁹ beyond a closed one) exits with a ConfigError naming the key.
  std::size_t tried = 0;
  for (const KeySpec& k : config_schema()) {
    if (k.type != KeyType::number) continue;
    std::vector<double> outside;
    if (std::isfinite(k.lo)) outside.push_back(k.lo_open ? k.lo : k.lo - std::max(1e-9, std::fabs(k.lo) * 1e-9));
    if (std::isfinite(k.hi)) outside.push_back(k.hi_open ? k.hi : k.hi + std::max(1e-9, std::fabs(k.hi) * 1e-9));
    const bool periodic = k.key == "box.lz";
    for (double x : outside) {
      std::vector<std::string> sets{std::string(k.key) + "=" + format_number(x)};
      if (periodic) sets.insert(sets.begin(), {"box.z=periodic", "gravity.g=0", "drive.shape=none", "run.duration=1"});
      try {
        parse(kMinimal, sets);
        ADD_FAILURE() << k.key << " = " << x << " was accepted";
      } catch (const ConfigError& e) {
        EXPECT_TRUE(contains(e.what(), std::string(k.key))) << k.key << ": " << e.what();
      }
      ++tried;
    }
  }
  EXPECT_GE(tried, 30u);
}

TEST(ConfigFuzz, RandomMutationsAreParsedOrRefusedWithAConfigError) {
  // Issue #12 (tests): a seeded random-mutation fuzz of the parser, bounded (4000 inputs, < 1 s).
  // Each mutation of the column's TOML — flipped, inserted or deleted bytes, and random --set
  // overrides — either parses to a resolved config or throws ConfigError with a one-line message:
  // no other exception, no crash, no hang.
  std::mt19937_64 eng(2026);
  const std::string base = kMinimal;
  const char* alphabet = "=[].\"'#\n 0123456789eE+-_abcdefghijklmnopqrstuvwxyz,{}inf nan";
  int parsed = 0, refused = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::string text = base;
    std::vector<std::string> sets;
    const int edits = 1 + static_cast<int>(eng() % 6);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = eng() % (text.size() + 1);
      const char c = alphabet[eng() % std::strlen(alphabet)];
      switch (eng() % 4) {
        case 0: if (at < text.size()) text[at] = c; break;
        case 1: text.insert(at, 1, c); break;
        case 2: if (at < text.size()) text.erase(at, 1 + eng() % 8); break;
        default: {
          static const char* keys[] = {"drive.strength", "run.periods", "particles.n", "box.lx", "output.g_free",
                                       "init.seed", "collision.tc", "engine.neighbour_shell"};
          std::string v;
          for (int k = 0, n = 1 + static_cast<int>(eng() % 6); k < n; ++k) v += alphabet[eng() % std::strlen(alphabet)];
          sets.push_back(std::string(keys[eng() % 8]) + "=" + v);
        }
      }
    }
    try {
      parse(text, sets);
      ++parsed;
    } catch (const ConfigError& e) {
      ++refused;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "trial " << trial << ": " << e.what();
    }
    // Anything else (std::bad_alloc, std::out_of_range, ...) escapes and fails the test.
  }
  std::printf("[figure] config fuzz: %d parsed, %d refused of 4000\n", parsed, refused);
  EXPECT_EQ(parsed + refused, 4000);
  EXPECT_GT(refused, 1000);  // most mutations break the TOML or a range
}

TEST(ConfigByKey, SetValidatesAsSetDoesAndGetReadsBack) {
  // with_key(p, key, value) is `--set key=value` on p's resolved config: the same Params (the
  // same config.toml bytes), the same refusal and message, and an exclusive group's other members
  // give way (drive.omega replaces drive.strength).
  const Params d = default_config();
  const Params a = with_key(d, "drive.strength", 64.0);
  const std::vector<std::string> ov{"drive.strength=64"};
  EXPECT_EQ(to_toml(a), to_toml(default_config(ov)));
  EXPECT_DOUBLE_EQ(std::get<double>(get_key(a, "drive.strength")), 64.0);
  const Params w = with_key(d, "drive.omega", 10.0);
  EXPECT_DOUBLE_EQ(w.derived.omega, 10.0);
  std::string by_key, by_set;
  try { with_key(d, "drive.strength", -1.0); } catch (const ConfigError& e) { by_key = e.what(); }
  try { default_config(std::vector<std::string>{"drive.strength=-1.0"}); } catch (const ConfigError& e) { by_set = e.what(); }
  ASSERT_FALSE(by_key.empty());
  ASSERT_FALSE(by_set.empty());
  // The messages differ only in the source they name before the first ": ".
  EXPECT_EQ(by_key.substr(by_key.find(": ")), by_set.substr(by_set.find(": ")));
  EXPECT_THROW(with_key(d, "drive.strenght", 1.0), ConfigError);
  EXPECT_THROW(get_key(d, "drive.strenght"), ConfigError);
  // A string value is written escaped: quotes, backslashes and spaces survive the round trip.
  const std::string path = "/tmp/a \"quoted\" \\ folder/seed-0001";
  EXPECT_EQ(override_for("init.continue_from", path), "init.continue_from=\"/tmp/a \\\"quoted\\\" \\\\ folder/seed-0001\"");
  const std::vector<std::pair<std::string, ConfigValue>> cont{{"init.kind", std::string("continue")}, {"init.continue_from", path}};
  const Params c = with_keys(d, cont);
  EXPECT_EQ(std::get<std::string>(get_key(c, "init.continue_from")), path);
  EXPECT_EQ(c.init.continue_from, path);
}

TEST(ConfigSchema, APlainKeyIsItsRowAndItsField) {
  // A key bound to its member (LFO_FIELD) needs nothing else: the parser sets exactly that
  // member, the writer and get_key read it back. For each plain key, a value inside its range
  // other than its default is set by key and found in the member the row names, in get_key and
  // in the resolved TOML, and no other key's value moves.
  const Params base = parse(kMinimal);
  std::size_t plain = 0, set = 0;
  for (const KeySpec& k : config_schema()) {
    if (!k.field) continue;
    ++plain;
    const ConfigValue before = get_key(base, k.key);
    ConfigValue want;
    if (std::holds_alternative<bool>(before)) {
      want = !std::get<bool>(before);
    } else {
      const double v = std::get<double>(before);
      // A value in range: halfway to a finite upper bound, else 1.5x (or + 1 from 0).
      want = std::isfinite(k.hi) ? (v + k.hi) / 2 : (v == 0 ? 1.0 : 1.5 * v);
    }
    Params p;
    try {
      p = with_key(base, k.key, want);
    } catch (const ConfigError& e) {  // a cross-key limit (resolve()) may refuse the value: then it names the key
      EXPECT_NE(std::string(e.what()).find(k.key), std::string::npos) << e.what();
      continue;
    }
    const FieldRef f = k.field(p);
    if (const double* const* x = std::get_if<double*>(&f)) {
      EXPECT_EQ(**x, std::get<double>(want)) << k.key;
    }
    if (const bool* const* b = std::get_if<bool*>(&f)) {
      EXPECT_EQ(**b, std::get<bool>(want)) << k.key;
    }
    ++set;
    EXPECT_EQ(get_key(p, k.key), want) << k.key;
    for (const KeySpec& o : config_schema())
      if (o.key != k.key && o.key.rfind("run.", 0) != 0 && o.key != "output.phase_window") {  // derived from the run's keys
        std::optional<ConfigValue> a, b;
        try { a = get_key(base, o.key), b = get_key(p, o.key); } catch (const ConfigError&) { continue; }
        EXPECT_EQ(a, b) << "setting " << k.key << " moved " << o.key;
      }
  }
  EXPECT_GE(plain, 20u);
  EXPECT_GE(set, plain - 3) << "most plain keys must take a value by key (a few meet a cross-key limit)";
}

TEST(ConfigSchema, TheResolvedConfigWritesKeysInTheSchemasOrder) {
  // config.toml's bytes (and so the ensemble key) follow the schema's order, which is docs/config.md's.
  const std::string toml = to_toml(parse(kMinimal, {"output.snapshot_interval=5"}));
  std::size_t at = 0, last = 0;
  std::string section;
  for (const KeySpec& k : config_schema()) {
    const std::string sec(k.key.substr(0, k.key.find('.'))), name(k.key.substr(k.key.find('.') + 1));
    const std::size_t s = toml.find("[" + sec + "]\n");
    ASSERT_NE(s, std::string::npos) << sec;
    const std::size_t next = toml.find("\n[", s + 1);
    const std::size_t pos = toml.find("\n" + name + " = ", s);
    if (pos == std::string::npos || pos > next) continue;  // not written in this mode
    if (sec == section) {
      EXPECT_GT(pos, last) << k.key << " is written before the key above it in the schema";
    }
    section = sec, last = pos, at = pos;
  }
  EXPECT_GT(at, 0u);
}

TEST(ConfigErrors, TheGridsCapBoundsTheBoxAndTheLattice) {
  // Issue #25 item 1: a lattice of spacing 1e10 in a small box crashed in the engine (its layer
  // index overflowed); a box of 2^31 d filled the grid for seconds ignoring SIGTERM. check refuses both.
  EXPECT_TRUE(contains(error_of(kMinimal, {"box.lx=3.0", "box.ly=3.0", "particles.n=20", "init.spacing=1e10"}),
                       "init.spacing = 1e+10 puts the initial lattice's top"));
  EXPECT_TRUE(contains(error_of(kMinimal, {"init.z0=1e12"}), "init.z0 = 1e+12 puts the initial lattice's top"));
  EXPECT_TRUE(contains(error_of(kMinimal, {"particles.n=300", "box.ly=2147483648"}), "cells of"));
  EXPECT_EQ(error_of(kMinimal, {"init.spacing=3"}), "") << "a tall but reasonable lattice is fine";
}

TEST(ConfigErrors, IntervalsGivingAMillionWritesAreRefused) {
  // Issue #25 item 2: a snapshot every 1e-300 T looped inside one sample; a checkpoint every 1e-12 T never ended.
  EXPECT_TRUE(contains(error_of(kMinimal, {"output.snapshot_interval=1e-300"}), "output.snapshot_interval = 1e-300 is out of range: allowed 0, ≥ run.sample_interval"));
  EXPECT_TRUE(contains(error_of(kMinimal, {"run.checkpoint_interval=1e-12"}), "run.checkpoint_interval = 1e-12 is out of range"));
  EXPECT_TRUE(contains(error_of(kMinimal, {"engine.neighbour_shell=1e-12"}), "engine.neighbour_shell"));
  EXPECT_EQ(error_of(kMinimal, {"run.checkpoint_interval=0", "output.snapshot_interval=0.05"}), "");
}
