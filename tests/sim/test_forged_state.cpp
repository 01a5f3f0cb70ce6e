// Issue #25 items 3 and 4: forged checkpoints and continued states that are self-consistent
// enough to pass a checksum are refused at restore (CheckpointError: exit 2 from lfo-sim resume
// and run), never run on to exit 0 with wrong results. Each case is one of the hostile user's
// forgeries: a section of a real mid-run checkpoint replaced, the file re-framed with a valid
// checksum (docs/file-formats.md: magic, version, payload size, FNV-1a of the payload), and read
// back through io::read_checkpoint, the function lfo-sim resume calls.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "lfo/sim/config.hpp"
#include "lfo/sim/io/blob.hpp"
#include "lfo/sim/io/run_folder.hpp"
#include "lfo/sim/observe/recorder.hpp"
#include "lfo/sim/simulation.hpp"

namespace fs = std::filesystem;
using namespace lfo::sim;

namespace {

constexpr std::size_t kHead = 8 + 4 + 8 + 8;  // magic, version, payload size, checksum
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<unsigned char> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& path, const std::vector<unsigned char>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

/// A checkpoint written mid-run (past the transient: series, profiles and lists populated), and
/// the forger's tools: every section by name, each replaced as an array of T, re-framed.
class Forgery : public ::testing::Test {
 protected:
  void SetUp() override {
    p_ = default_config(std::vector<std::string>{"run.periods=20", "run.transient_periods=5"});
    Simulation sim(p_);
    observe::Recorder rec(p_);
    sim.on_sample([&rec](const Simulation& s) { rec.sample(s); });
    sim.advance_to(0.6137 * p_.derived.t_end);  // (not at a segment boundary: there two segments hold the clock)
    dir_ = fs::path(LFO_BINARY_DIR) / "tests" / "forged_state" / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
    io::write_checkpoint(dir_, sim, rec, 0.0, to_toml(p_));
    original_ = read_bytes(dir_ / "checkpoint.bin");
  }

  /// The checkpoint with section `name` (elements of T) changed by `change`; the others as written.
  template <class T>
  void forge(const std::string& name, const std::function<void(std::vector<T>&)>& change) {
    io::BlobReader r(original_.data() + kHead, original_.size() - kHead);
    io::BlobWriter w;
    bool found = false;
    while (!r.done()) {
      std::string section, type;
      std::vector<unsigned char> bytes;
      r.get(section), r.get(type), r.get(bytes);
      if (section == name) {
        std::vector<T> v(bytes.size() / sizeof(T));
        std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
        change(v);
        bytes.assign(reinterpret_cast<const unsigned char*>(v.data()), reinterpret_cast<const unsigned char*>(v.data()) + v.size() * sizeof(T));
        found = true;
      }
      w.put(section), w.put(type), w.put_bytes(bytes.data(), bytes.size());
    }
    ASSERT_TRUE(found) << name;
    std::vector<unsigned char> file(original_.begin(), original_.begin() + 12);  // magic and version
    const std::uint64_t size = w.bytes().size(), sum = io::checksum(w.bytes().data(), w.bytes().size());
    file.insert(file.end(), reinterpret_cast<const unsigned char*>(&size), reinterpret_cast<const unsigned char*>(&size) + 8);
    file.insert(file.end(), reinterpret_cast<const unsigned char*>(&sum), reinterpret_cast<const unsigned char*>(&sum) + 8);
    file.insert(file.end(), w.bytes().begin(), w.bytes().end());
    write_bytes(dir_ / "checkpoint.bin", file);
  }

  /// The message of the CheckpointError resume gives, or "restored" when it accepts the file.
  std::string resume_message() {
    Simulation sim(p_);
    observe::Recorder rec(p_);
    try {
      io::read_checkpoint(dir_, sim, rec, to_toml(p_));
    } catch (const io::CheckpointError& e) {
      return e.what();
    }
    return "restored";
  }

  Params p_;
  fs::path dir_;
  std::vector<unsigned char> original_;
};

#define EXPECT_REFUSED(needle)                                                   \
  do {                                                                           \
    const std::string m = resume_message();                                      \
    EXPECT_NE(m.find("checkpoint state is inconsistent"), std::string::npos) << m; \
    EXPECT_NE(m.find(needle), std::string::npos) << m;                           \
  } while (0)

TEST_F(Forgery, TheUnchangedCheckpointRestores) {
  forge<double>("engine.now", [](std::vector<double>&) {});
  EXPECT_EQ(resume_message(), "restored");  // the control: re-framing alone changes nothing
}

TEST_F(Forgery, ASegmentThatDoesNotHoldTheClockIsRefused) {
  // ±1: the floor would follow another segment's parabola (wall_z spanned −8 … 5.8 at A = 1).
  forge<std::int64_t>("engine.segment", [](auto& v) { v[0] += 1; });
  EXPECT_REFUSED("engine.segment");
  forge<std::int64_t>("engine.segment", [](auto& v) { v[0] -= 1; });
  EXPECT_REFUSED("engine.segment");
}

TEST_F(Forgery, ACalendarThatNeverFiresIsRefused) {
  // Every slot inf: no event again, 35602 of 60000 samples, summary.json claimed the whole run.
  forge<double>("engine.calendar", [](auto& v) { std::fill(v.begin(), v.end(), kInf); });
  EXPECT_REFUSED("segment");
  // The global slots kept, every particle's event at inf or far beyond its list shell.
  forge<double>("engine.calendar", [](auto& v) { std::fill(v.begin() + 2, v.end(), kInf); });
  EXPECT_REFUSED("next event lies beyond");
  forge<double>("engine.calendar", [](auto& v) { v[7] += 1e6; });
  EXPECT_REFUSED("particle");
  // The next sample moved: samples would be lost or taken twice.
  forge<double>("engine.calendar", [](auto& v) { v[1] += 0.37; });
  EXPECT_REFUSED("next sample");
}

TEST_F(Forgery, ASampleCounterThatDisagreesWithTheSeriesIsRefused) {
  for (std::int64_t d : {-5, -1, 1, 5}) {
    forge<std::int64_t>("engine.sample_k", [d](auto& v) { v[0] += d; });
    EXPECT_REFUSED("sample");
  }
}

TEST_F(Forgery, SeriesValuesTheRunCannotHaveRecordedAreRefused) {
  // n_below = −1 made lfo-model report ρ_g 0.051 for 0.146 without a word.
  forge<std::int32_t>("series.n_below", [](auto& v) { v[3] = -1; });
  EXPECT_REFUSED("out of range");
  forge<std::int32_t>("series.n_below", [](auto& v) { v[3] = 100000; });  // N = 300
  EXPECT_REFUSED("out of range");
  for (double x : {kNaN, 1e300, -50.0}) {
    forge<double>("series.z_cm", [x](auto& v) { v[2] = x; });
    EXPECT_REFUSED("sample 2");
  }
  forge<double>("series.wall_z", [](auto& v) { v[0] = 3.0; });  // A = 1
  EXPECT_REFUSED("sample 0");
  forge<double>("series.time", [](auto& v) { v[4] += 1e-3; });
  EXPECT_REFUSED("not at its time");
  forge<std::int32_t>("series.n_solid", [](auto& v) { v[0] = -7; });
  EXPECT_REFUSED("cluster count");
}

TEST_F(Forgery, ObserverSumsThatAreNotFiniteOrOutOfRangeAreRefused) {
  for (double x : {kNaN, kInf, -1.0, 1e300}) {
    forge<double>("profiles.lab.count", [x](auto& v) { v[v.size() / 3] = x; });
    EXPECT_REFUSED("a profile's sums");
  }
  for (double x : {kNaN, 1e300, -1.0}) {
    forge<double>("profiles.centred.v2", [x](auto& v) { v[v.size() / 2] = x; });
    EXPECT_REFUSED("a profile's sums");
  }
  forge<double>("profiles.floor.Iw2", [](auto& v) { v[v.size() / 2] = kNaN; });
  EXPECT_REFUSED("a profile's sums");
  forge<double>("fields.bins.vx", [](auto& v) { v[v.size() / 2] = 1e300; });
  EXPECT_REFUSED("a 2-D field's sums");
  forge<double>("moments.sum_v2", [](auto& v) { v[0] = kInf; });
  EXPECT_REFUSED("moments");
  forge<double>("floor_stress.floor_impulse", [](auto& v) { v[1] = kNaN; });
  EXPECT_REFUSED("floor-stress");
}

TEST_F(Forgery, StatisticsThatAreNotFiniteOrBeyondTheEventsAreRefused) {
  // NaN or 2^62 in engine.stats.* were copied into summary.json.
  forge<std::uint64_t>("engine.stats.events", [](auto& v) { v[0] = std::uint64_t{1} << 62; });
  EXPECT_REFUSED("event counts");
  forge<std::uint64_t>("engine.stats.pair_collisions", [](auto& v) { v[0] = std::uint64_t{1} << 62; });
  EXPECT_REFUSED("statistics");
  forge<std::uint64_t>("engine.stats.events_by_type", [](auto& v) { v[1] += 1; });
  EXPECT_REFUSED("event counts");
  for (const char* name : {"engine.stats.max_overlap", "engine.stats.virial", "engine.stats.energy.dissipation", "engine.stats.floor_impulse"}) {
    SCOPED_TRACE(name);
    forge<double>(name, [](auto& v) { v[0] = kNaN; });
    EXPECT_REFUSED("statistics");
  }
}

/// A finished run's final state, then the same file with its states changed: what a continued
/// run (init.kind = "continue") starts from is checked as a checkpoint is.
class ContinuedState : public ::testing::Test {
 protected:
  void SetUp() override {
    p_ = default_config(std::vector<std::string>{"run.periods=4", "run.transient_periods=1"});
    Simulation sim(p_);
    sim.advance_to(p_.derived.t_end);
    source_ = fs::path(LFO_BINARY_DIR) / "tests" / "forged_state" / "continued" /
              ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(source_);
    states_ = io::read_final_state(write(io::final_state_bytes(sim)));
    q_ = default_config(std::vector<std::string>{"run.periods=4", "init.kind=continue", "init.continue_from=\"" + source_.string() + "\""});
  }
  fs::path write(const std::string& bytes) {
    std::ofstream(source_ / "final_state.bin", std::ios::binary | std::ios::trunc) << bytes;
    return source_;
  }
  std::string start_message(const ParticleStates& st) {
    write(io::final_state_bytes(st, 10.0));
    try {
      (void)io::starting_state(q_);
    } catch (const io::CheckpointError& e) {
      return e.what();
    }
    return "accepted";
  }
  Params p_, q_;
  fs::path source_;
  ParticleStates states_;
};

TEST_F(ContinuedState, ARealFinalStateIsAccepted) { EXPECT_EQ(start_message(states_), "accepted"); }

TEST_F(ContinuedState, OverlapsHeightsAndSpeedsTheEngineCannotRunFromAreRefused) {
  // Every particle at one point ran to exit 0 (max_overlap 0.99 d, "unclassified"); two at one
  // point gave "leidenfrost". The tolerance is 1e-6 d: a real final state overlaps by < 1e-12 d.
  ParticleStates st = states_;
  for (Vec3& r : st.r) r = st.r[0];
  EXPECT_NE(start_message(st).find("overlap by"), std::string::npos) << start_message(st);
  st = states_;
  st.r[17] = st.r[5];
  const std::string two = start_message(st);
  EXPECT_NE(two.find("overlap by 1.0"), std::string::npos) << two;
  st = states_;
  st.r[9] = st.r[8] + Vec3{0.0, 0.0, 1.0 - 1e-5};  // a pair 1e-5 d deep, above others
  st.r[9].z += 50.0, st.r[8].z += 50.0;
  EXPECT_NE(start_message(st).find("overlap by"), std::string::npos);
  // z = 1e12 failed later with exit 1; speeds of 1e10 crawled, 1e300 blamed a jammed row.
  st = states_;
  st.r[3].z = 1e12;
  EXPECT_NE(start_message(st).find("above the cell grid's cap"), std::string::npos) << start_message(st);
  for (double v : {1e10, 1e300}) {
    st = states_;
    st.v[4].z = v;
    EXPECT_NE(start_message(st).find("particle 4 moves at"), std::string::npos) << start_message(st);
  }
  st = states_;
  st.w[4].x = 1e20;
  EXPECT_NE(start_message(st).find("particle 4 moves at"), std::string::npos) << start_message(st);
}

TEST(Overlap, DeepestOverlapFindsPairsAcrossPeriodicSidesInLinearTime) {
  // The O(N) search against the pair loop it replaced: a periodic box, pairs across each face.
  Params p = default_config(std::vector<std::string>{"box.x=periodic", "box.y=periodic", "box.lx=6.0", "box.ly=6.0"});
  std::vector<Vec3> r = {{0.1, 2.0, 3.0}, {5.95, 2.0, 3.0}, {2.0, 0.2, 7.0}, {2.0, 5.5, 7.0}, {2.5, 2.5, 10.0}};
  // l_x = 6: 0.1 and 5.95 are 0.15 apart through the side; l_y = 6: 0.2 and 5.5 are 0.7 apart.
  const PairOverlap o = deepest_overlap(r, p);
  EXPECT_NEAR(o.depth, 0.85, 1e-12);
  EXPECT_EQ(o.i, 0u);
  EXPECT_EQ(o.j, 1u);
  r.erase(r.begin(), r.begin() + 2);
  EXPECT_NEAR(deepest_overlap(r, p).depth, 0.3, 1e-12);
  r.pop_back(), r.pop_back();
  EXPECT_LT(deepest_overlap(r, p).depth, 0.0);  // one sphere: no pair
}

}  // namespace
