// Observers against configurations whose answers are known by hand, the checkpoint round trip,
// and the HDF5 layout read back (issue: lfo-sim run, "Tests").
#include <gtest/gtest.h>

#include <algorithm>
#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <filesystem>
#include <numbers>
#include <string>

#include "lfo/base/h5.hpp"
#include "lfo/sim/config.hpp"
#include "lfo/sim/io/blob.hpp"
#include "lfo/sim/io/h5_write.hpp"
#include "lfo/sim/io/run_folder.hpp"
#include "lfo/sim/observe/recorder.hpp"
#include "lfo/sim/simulation.hpp"

using namespace lfo::sim;
namespace fs = std::filesystem;

namespace {

// A still box: no gravity, no drive, open top; particles placed by hand stay where they are.
const char* kStill = R"(
[box]
lx = 4.0
ly = 4.0
[particles]
n = 4
[drive]
shape = "none"
[gravity]
g = 0.0
[run]
duration = 10.0
sample_interval = 1.0
[output]
profile_bin = 0.25
g_free = [1.0, 2.5]
)";

ParticleStates states(const std::vector<Vec3>& r, const std::vector<Vec3>& v = {}) {
  ParticleStates s;
  s.r = r;
  s.v = v.empty() ? std::vector<Vec3>(r.size()) : v;
  s.w.assign(r.size(), Vec3{});
  return s;
}

}  // namespace

namespace {
/// A 1-D dataset of a written run.h5.
std::vector<double> read_h5(const fs::path& file, const char* name) {
  using lfo::base::h5::Handle;
  const Handle f(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "open run.h5");
  const Handle ds(H5Dopen2(f, name, H5P_DEFAULT), H5Dclose, name);
  const Handle sp(H5Dget_space(ds), H5Sclose, "dataspace");
  std::vector<double> out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
  lfo::base::h5::check(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), name);
  return out;
}

/// Samples `sim` k times into a recorder and writes the run folder `name` (the code users read).
fs::path write_sampled(const char* name, const Params& p, const Simulation& sim, int k) {
  observe::Recorder rec(p);
  for (int i = 0; i < k; ++i) rec.sample(sim);
  const fs::path dir = fs::path(LFO_BINARY_DIR) / "tests" / name;
  fs::create_directories(dir);
  io::write_outputs(dir, sim, rec, 1.0, to_toml(p));
  return dir / "run.h5";
}
}  // namespace

TEST(Observers, LatticeAtRestGivesExactPackingFraction) {
  // Four spheres at rest with centres at z = 5 (one layer): in the bins [4.5, 4.75) and
  // [5.25, 5.5) each sphere has π∫(a² − u²)du over u ∈ [0.25, 0.5] = π(5/192) of its volume,
  // in [4.75, 5) and [5, 5.25) π(11/192); φ = 4 V/(lx ly h). Read back from run.h5's
  // /profiles/lab, as users read it (the writer's normalisation, not a copy of it).
  const Params p = parse_config(kStill);
  Simulation sim(p, states({{1, 1, 5}, {3, 1, 5}, {1, 3, 5}, {3, 3, 5}}));
  const fs::path h5 = write_sampled("observe_phi", p, sim, 3);
  const std::vector<double> lo = read_h5(h5, "/profiles/lab/z_lower"), phi = read_h5(h5, "/profiles/lab/packing_fraction");
  const std::vector<double> vz = read_h5(h5, "/profiles/lab/velocity_z"), T = read_h5(h5, "/profiles/lab/temperature");
  ASSERT_EQ(lo.size(), phi.size());
  const double pi = std::numbers::pi;
  double total = 0;
  int hit = 0;
  for (std::size_t k = 0; k < lo.size(); ++k) {
    total += phi[k] * 16 * 0.25;  // φ × base area × bin height: the spheres' volume in the bin
    if (std::fabs(lo[k] - 4.5) < 1e-12 || std::fabs(lo[k] - 5.25) < 1e-12) {
      EXPECT_NEAR(phi[k], 4 * pi * 5 / 192 / 4, 1e-14);
      ++hit;
    }
    if (std::fabs(lo[k] - 4.75) < 1e-12 || std::fabs(lo[k] - 5.0) < 1e-12) {
      EXPECT_NEAR(phi[k], 4 * pi * 11 / 192 / 4, 1e-14);
      ++hit;
    }
  }
  EXPECT_EQ(hit, 4);
  EXPECT_NEAR(total, 4 * pi / 6, 1e-13) << "all the spheres' volume is binned";
  // At rest: zero mean velocity and zero temperature wherever there are particles.
  for (std::size_t k = 0; k < lo.size(); ++k)
    if (std::isfinite(T[k])) {
      EXPECT_EQ(vz[k], 0.0);
      EXPECT_EQ(T[k], 0.0);
    }
}

TEST(Observers, OneMovingParticleHasZeroTemperature) {
  // T_g = (m/3)⟨|v − V|²⟩ vanishes for a single particle: V is its own velocity. Two particles
  // at one height moving ±u in x: V = 0 and T_g = u²/3 exactly. Both read back from run.h5.
  const Params one = parse_config(kStill, std::vector<std::string>{"particles.n=1"});
  Simulation a(one, states({{2, 2, 5}}, {{0.3, -0.2, 0.0}}));
  const fs::path h1 = write_sampled("observe_t1", one, a, 5);
  const std::vector<double> T1 = read_h5(h1, "/profiles/lab/temperature"), vx = read_h5(h1, "/profiles/lab/velocity_x");
  int filled = 0;
  for (std::size_t k = 0; k < T1.size(); ++k)
    if (std::isfinite(T1[k])) {
      EXPECT_NEAR(T1[k], 0.0, 1e-16);  // round-off of 0.13 − 0.13
      EXPECT_NEAR(vx[k], 0.3, 1e-15);
      ++filled;
    }
  EXPECT_EQ(filled, 1);
  const Params two = parse_config(kStill, std::vector<std::string>{"particles.n=2"});
  Simulation b(two, states({{1, 2, 5.1}, {3, 2, 5.1}}, {{0.4, 0.0, 0.0}, {-0.4, 0.0, 0.0}}));
  const fs::path h2 = write_sampled("observe_t2", two, b, 1);
  const std::vector<double> T2 = read_h5(h2, "/profiles/lab/temperature"), lit = read_h5(h2, "/profiles/lab/temperature_literal");
  filled = 0;
  for (std::size_t k = 0; k < T2.size(); ++k)
    if (std::isfinite(T2[k])) {
      EXPECT_NEAR(T2[k], 0.16 / 3, 1e-16);
      EXPECT_NEAR(lit[k], 2 * 0.16 / 3, 1e-16);  // the paper's printed (2/3)⟨|v − V|²⟩ (physics.md §6.5)
      ++filled;
    }
  EXPECT_EQ(filled, 1);
}

TEST(Observers, ZcmAndTwoPhaseCountsOfAConstructedColumn) {
  // Heights 1, 2, 3, 4.5, 8: z_cm = 3.7. Below it: 3 particles. Walking up from z_cm: 4.5 is 0.8
  // above (≤ 1), then a gap of 3.5 > 1 → n_solid(g_free = 1) = 1; with g_free = 2.5 also 1
  // (3.5 > 2.5). Wall at rest at 0.
  const Params p = parse_config(kStill, std::vector<std::string>{"particles.n=5", "box.lx=12.0"});
  Simulation sim(p, states({{1, 2, 1}, {3, 2, 2}, {5, 2, 3}, {7, 2, 4.5}, {9, 2, 8}}));
  observe::Recorder rec(p);
  rec.sample(sim);
  ASSERT_EQ(rec.samples(), 1);
  EXPECT_NEAR(rec.series().z_cm()[0], 3.7, 1e-15);
  EXPECT_EQ(rec.series().n_below()[0], 3);
  ASSERT_EQ(rec.series().n_solid().size(), 2u);
  EXPECT_EQ(rec.series().n_solid()[0], 1);
  EXPECT_EQ(rec.series().n_solid()[1], 1);
  EXPECT_EQ(rec.series().wall_z()[0], 0.0);
  // The centred profile holds the same particles, shifted by z_cm.
  double count = 0;
  for (const auto& b : rec.profiles().centred().bins()) count += b.count;
  EXPECT_EQ(count, 5.0);
}

TEST(Observers, SolidCountsEqualTheSortedScanOnHardColumns) {
  // n_solid (physics.md §6.6) is computed from buckets of the smallest gap's width instead of a
  // sort (series.cpp): it must equal the definition — the heights above z_cm in order, counted up
  // to the first step > gap — exactly, for every gap. 3000 columns of 1–300 heights: uniform ones,
  // ones on lattices of 0.25 and 0.75 d (steps exactly equal to a gap, ties, heights on the
  // buckets' edges) and sparse ones, z_cm drawn among and between them; an exact count, so no
  // tolerance.
  const Params p = parse_config(kStill, std::vector<std::string>{"output.g_free=[1.0, 0.75, 1.5]"});
  ASSERT_EQ(p.output.g_free, (std::vector<double>{1.0, 0.75, 1.5}));
  observe::SeriesObserver series(p);
  std::mt19937_64 rng(2026);
  const Statistics stats;
  std::vector<std::int32_t> expected;
  for (int trial = 0; trial < 3000; ++trial) {
    const auto n = std::uniform_int_distribution<int>(1, 300)(rng);
    const int kind = trial % 4;
    std::vector<Vec3> r(static_cast<std::size_t>(n)), v(r.size()), w(r.size());
    for (Vec3& x : r) {
      const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
      // 0: a column 40 d high; 1, 2: lattices of 0.25 and 0.75 d; 3: spread over 10⁴ d (more
      // buckets than the counting allows: the sorted scan itself).
      x.z = kind == 0 ? 40.0 * u : kind == 1 ? 0.25 * std::floor(120.0 * u) : kind == 2 ? 0.75 * std::floor(40.0 * u) : 1e4 * u;
    }
    const double z_cm = (trial / 4) % 2 ? r[static_cast<std::size_t>(trial) % r.size()].z : std::uniform_real_distribution<double>(0.0, 20.0)(rng);
    series.sample(observe::SampleView{0.0, {}, r, v, w, z_cm, false, stats});
    std::vector<double> above;
    for (const Vec3& x : r)
      if (x.z > z_cm) above.push_back(x.z);
    std::sort(above.begin(), above.end());
    for (double gap : p.output.g_free) {
      double prev = z_cm;
      std::int32_t solid = 0;
      for (double h : above) {
        if (h - prev > gap) break;
        prev = h, ++solid;
      }
      expected.push_back(solid);
    }
  }
  EXPECT_EQ(series.n_solid(), expected);
}

TEST(Observers, UniformGasGivesFlatProfiles) {
  // An elastic gas in a periodic box without gravity: n(z) is flat. With N = 500 over 20 bins
  // of 1 d and 400 samples the relative scatter per bin is ≈ √(20/(500·400·τ_c/Δt)) ≲ 3%; 10%
  // catches any systematic slope.
  const Params p = parse_config(
      "[box]\nlx=10.0\nly=10.0\nlz=20.0\nx='periodic'\ny='periodic'\nz='periodic'\n[particles]\nn=500\nrough=false\n"
      "[drive]\nshape='none'\n[gravity]\ng=0.0\n[collision]\nnormal_restitution=1.0\nfriction=0.0\n"
      "[run]\ntransient=10.0\nduration=40.0\nsample_interval=0.1\n[output]\nprofile_bin=1.0\n");
  Simulation sim(p);
  observe::Recorder rec(p);
  sim.on_sample([&](const Simulation& s) { rec.sample(s); });
  sim.run();
  const double expect = 500.0 / 20.0 * static_cast<double>(rec.samples());
  int checked = 0;
  for (std::size_t k = 0; k < rec.profiles().lab().bins().size(); ++k) {
    const double lo = rec.profiles().lab().edge(k);
    if (lo < 0 || lo >= 20) continue;
    EXPECT_NEAR(rec.profiles().lab().bins()[k].count / expect, 1.0, 0.1) << "bin at " << lo;
    ++checked;
  }
  EXPECT_EQ(checked, 20);
}

namespace {
/// A run of `p` stopped halfway, with its checkpoint sections (engine, then recorder) in w;
/// `setup` may add observers to the recorder first.
struct Halfway {
  explicit Halfway(const Params& p, const std::function<void(observe::Recorder&)>& setup = {}) : sim(p), rec(p) {
    if (setup) setup(rec);
    sim.on_sample([this](const Simulation& s) { rec.sample(s); });
    sim.advance_to(0.5 * p.derived.t_end);
    sim.save_state(w);
    rec.save(w);
  }
  Simulation sim;
  observe::Recorder rec;
  io::SectionWriter w;
};

/// Restores checkpoint sections into a fresh engine and recorder (of the same config) and has
/// the recorder sample the engine from there on.
void resume_into(Simulation& sim, observe::Recorder& rec, const io::SectionWriter& w) {
  const io::SectionReader r(w.bytes().data(), w.bytes().size());
  sim.restore_state(r);
  rec.restore(r, sim);
  sim.on_sample([&rec](const Simulation& s) { rec.sample(s); });
}
}  // namespace

namespace {
void round_trip(const Params& p);
}  // namespace

TEST(Checkpoint, RoundTripContinuesBitForBit) {
  // Save engine and recorder mid-run, restore into fresh objects, continue both: same bits. Also
  // without the TC model and riding, where the engine keeps no TC clock (its checkpoint holds −inf).
  for (const bool clock : {true, false}) {
    SCOPED_TRACE(clock ? "with the TC clock" : "without the TC clock");
    std::vector<std::string> sets{"run.periods=60", "run.transient_periods=10"};
    if (!clock) sets.insert(sets.end(), {"collision.tc=0", "engine.riding=false"});
    round_trip(default_config(sets));
  }
}

namespace {
void round_trip(const Params& p) {
  Halfway h(p);
  Simulation& a = h.sim;
  observe::Recorder& ra = h.rec;
  const io::SectionWriter& w = h.w;
  Simulation b(p);
  observe::Recorder rb(p);
  resume_into(b, rb, w);
  a.run();
  b.run();
  EXPECT_EQ(a.statistics().events, b.statistics().events);
  // Every observer continues: the floor stress (recomputed from the impulses on restore) and the
  // summary moments too, bit for bit.
  EXPECT_EQ(ra.floor_stress().floor_stress(), rb.floor_stress().floor_stress());
  EXPECT_EQ(ra.floor_stress().side_wall_stress(), rb.floor_stress().side_wall_stress());
  EXPECT_EQ(ra.moments().sum_v2(), rb.moments().sum_v2());
  EXPECT_EQ(ra.moments().z_cm_m2(), rb.moments().z_cm_m2());
  EXPECT_EQ(ra.moments().virial_at_start(), rb.moments().virial_at_start());
  ASSERT_EQ(ra.series().z_cm().size(), rb.series().z_cm().size());
  for (std::size_t k = 0; k < ra.series().z_cm().size(); ++k) ASSERT_EQ(ra.series().z_cm()[k], rb.series().z_cm()[k]) << k;
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.position(i), b.position(i));
}
}  // namespace

TEST(RunFolder, Hdf5LayoutReadsBack) {
  const Params p = default_config(std::vector<std::string>{"run.periods=20", "run.transient_periods=5"});
  Simulation sim(p);
  observe::Recorder rec(p);
  sim.on_sample([&](const Simulation& s) { rec.sample(s); });
  sim.run();
  const fs::path dir = fs::path(LFO_BINARY_DIR) / "tests" / "observe_hdf5";
  fs::create_directories(dir);
  io::write_outputs(dir, sim, rec, 1.0, to_toml(p));
  for (const char* f : {"run.h5", "summary.json", "profile_lab.csv", "profile_floor.csv", "profile_centred.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const hid_t file = H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  auto length = [&](const char* name) {
    const hid_t ds = H5Dopen2(file, name, H5P_DEFAULT);
    if (ds < 0) return hsize_t{0};
    const hid_t sp = H5Dget_space(ds);
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(sp, dims, nullptr);
    H5Sclose(sp);
    H5Dclose(ds);
    return dims[0];
  };
  // 20 periods sampled every 0.05 T: 400 samples; every 20th at the wall's maximum.
  EXPECT_EQ(length("/series/time"), 400u);
  EXPECT_EQ(length("/series/z_cm"), 400u);
  EXPECT_EQ(length("/series/n_solid"), 400u);
  EXPECT_EQ(length("/series/stroboscopic_time"), 20u);
  EXPECT_GT(length("/profiles/lab/packing_fraction"), 40u);
  EXPECT_GT(length("/profiles/centred/number_density"), 10u);
  EXPECT_GT(length("/fields/number_density"), 10u);
  // Units are attributes of each dataset.
  const hid_t ds = H5Dopen2(file, "/series/z_cm", H5P_DEFAULT);
  EXPECT_GT(H5Aexists(ds, "units"), 0);
  H5Dclose(ds);
  H5Fclose(file);
  // Reading z_cm back gives the recorder's series.
  const std::vector<double> z = read_h5(dir / "run.h5", "/series/z_cm");
  ASSERT_EQ(z.size(), 400u);
  for (std::size_t k = 0; k < 400; ++k) ASSERT_EQ(z[k], rec.series().z_cm()[k]);
}

TEST(RunFolder, CorruptCheckpointIsRefusedWithAClearMessage) {
  const Params p = default_config(std::vector<std::string>{"run.periods=20", "run.transient_periods=5"});
  Simulation sim(p);
  observe::Recorder rec(p);
  sim.advance_to(1.0);
  const fs::path dir = fs::path(LFO_BINARY_DIR) / "tests" / "observe_ckpt";
  fs::create_directories(dir);
  io::write_checkpoint(dir, sim, rec, 0.0, to_toml(p));
  Simulation s2(p);
  observe::Recorder r2(p);
  EXPECT_NO_THROW(io::read_checkpoint(dir, s2, r2, to_toml(p)));
  EXPECT_EQ(s2.time(), sim.time());
  // Another configuration: refused.
  const Params q = default_config(std::vector<std::string>{"run.periods=21", "run.transient_periods=5"});
  Simulation s3(q);
  observe::Recorder r3(q);
  try {
    io::read_checkpoint(dir, s3, r3, to_toml(q));
    FAIL() << "a checkpoint of another config was accepted";
  } catch (const io::CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("another configuration"), std::string::npos) << e.what();
  }
  // One flipped byte: the checksum catches it.
  {
    std::FILE* f = std::fopen((dir / "checkpoint.bin").c_str(), "r+b");
    ASSERT_NE(f, nullptr);
    std::fseek(f, 4000, SEEK_SET);
    const int c = std::fgetc(f);
    std::fseek(f, 4000, SEEK_SET);
    std::fputc(c ^ 0x5a, f);
    std::fclose(f);
  }
  try {
    io::read_checkpoint(dir, s2, r2, to_toml(p));
    FAIL() << "a corrupt checkpoint was accepted";
  } catch (const io::CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum mismatch"), std::string::npos) << e.what();
  }
  // Truncated: refused too.
  fs::resize_file(dir / "checkpoint.bin", 100);
  EXPECT_THROW(io::read_checkpoint(dir, s2, r2, to_toml(p)), io::CheckpointError);
}

TEST(RunFolder, ForgedCheckpointsAreRefusedOrSafe) {
  // Issue #12.7: checkpoints changed at random and given a valid checksum (a forgery, or a bug
  // that writes garbage) must never crash resume or run on a broken state: each is refused with a
  // CheckpointError (exit 2) or, when the change is indistinguishable from a real state (a
  // mantissa bit of a velocity, an event time), restores into a state that runs without a crash,
  // with finite energy. What restore cannot check is the event schedule itself: a forged event
  // time or tag can let a particle miss a wall (trial 19 of this seed did) — wrong, not unsafe;
  // counted and printed. 400 seeded forgeries of 1–8 random bytes each.
  const Params p = default_config(std::vector<std::string>{"run.periods=20", "run.transient_periods=5"});
  Simulation sim(p);
  observe::Recorder rec(p);
  sim.on_sample([&rec](const Simulation& s) { rec.sample(s); });
  sim.advance_to(3.0);  // past the transient: series, profiles and lists are populated
  const fs::path dir = fs::path(LFO_BINARY_DIR) / "tests" / "forged_ckpt";
  fs::create_directories(dir);
  io::write_checkpoint(dir, sim, rec, 0.0, to_toml(p));
  std::string bytes;
  {
    std::ifstream in(dir / "checkpoint.bin", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  constexpr std::size_t kHead = 8 + 4 + 8 + 8;  // magic, version, payload size, checksum
  ASSERT_GT(bytes.size(), kHead + 1000);
  const std::size_t config_end = kHead + 8 + to_toml(p).size();  // mutations past the config text
  std::mt19937_64 eng(12);
  int refused = 0, accepted = 0, escaped = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string forged = bytes;
    std::uniform_int_distribution<std::size_t> where(config_end, forged.size() - 1);
    const int changes = 1 + static_cast<int>(eng() % 8);
    for (int c = 0; c < changes; ++c) forged[where(eng)] = static_cast<char>(eng() & 0xff);
    const std::uint64_t sum = io::checksum(reinterpret_cast<const unsigned char*>(forged.data()) + kHead, forged.size() - kHead);
    std::memcpy(forged.data() + 8 + 4 + 8, &sum, sizeof sum);
    {
      std::ofstream out(dir / "checkpoint.bin", std::ios::binary | std::ios::trunc);
      out.write(forged.data(), static_cast<std::streamsize>(forged.size()));
    }
    Simulation s2(p);
    observe::Recorder r2(p);
    try {
      io::read_checkpoint(dir, s2, r2, to_toml(p));
    } catch (const io::CheckpointError&) {
      ++refused;
      continue;
    }
    ++accepted;
    s2.on_sample([&r2](const Simulation& s) { r2.sample(s); });
    try {
      s2.advance_to(s2.time() + 0.3);
    } catch (const std::runtime_error&) {
      continue;  // the engine stopped with a message (e.g. its Zeno guard): not a crash
    }
    EXPECT_TRUE(std::isfinite(s2.total_energy())) << "trial " << trial;
    for (std::size_t i = 0; i < s2.size(); ++i) {
      const Vec3 r = s2.position(i);
      if (!(r.x >= 0.5 - 1e-6 && r.x <= 5 - 0.5 + 1e-6 && r.y >= 0.5 - 1e-6 && r.y <= 5 - 0.5 + 1e-6)) {
        ++escaped;
        break;
      }
    }
  }
  std::printf("[figure] forged checkpoints: %d refused, %d accepted and ran without a crash (%d of them with a particle "
              "outside the box: a forged event schedule) of 400\n", refused, accepted, escaped);
  EXPECT_LE(escaped, 10);  // rare: most forgeries of the schedule are caught by the time checks
  EXPECT_EQ(refused + accepted, 400);
  EXPECT_GT(refused, 200);  // most random bytes land in indices, counts and tags: the checks see them
}

TEST(FloorStress, WallImpulsesBalanceGravityAndTheColumnsMomentum) {
  // Newton for the whole column (physics.md §7.4 item 1: d/dt ∫ρw dz = P_b − gM/η): between two
  // times, the change of the total vertical momentum equals the floor's impulse plus the side
  // walls' minus N g Δt. Pair collisions conserve momentum exactly, so this holds to round-off
  // (1e-9 of the impulse, which sums ~10⁵ terms of order 1).
  const Params p = default_config(std::vector<std::string>{"run.periods=200", "run.transient_periods=10"});
  Simulation sim(p);
  sim.advance_to(20.0);
  auto momentum = [&] {
    double s = 0;
    for (std::size_t i = 0; i < sim.size(); ++i) s += sim.velocity(i).z;
    return s;
  };
  const double p0 = momentum(), f0 = sim.statistics().floor_impulse, s0 = sim.statistics().side_impulse;
  sim.advance_to(60.0);
  const double dp = momentum() - p0, df = sim.statistics().floor_impulse - f0, ds = sim.statistics().side_impulse - s0;
  const double weight = static_cast<double>(sim.size()) * p.gravity.g * 40.0;
  EXPECT_NEAR(dp, df + ds - weight, 1e-9 * (std::fabs(df) + weight));
  EXPECT_GT(df, 0.9 * weight);  // the floor carries the column (the side walls' friction a little)
}

TEST(FloorStress, RecordedSeriesAveragesToTheWeightPerArea) {
  // /series/floor_stress + /series/side_wall_stress, averaged over the window, is the weight per
  // base area N g/(l_x l_y) = 12, up to the column's momentum change over the window,
  // N Δv_cm/(η t_w) ≲ 300 · 2/(25 · 63) ≈ 0.4 (3%).
  const Params p = default_config(std::vector<std::string>{"run.periods=200", "run.transient_periods=20"});
  Simulation sim(p);
  observe::Recorder rec(p);
  sim.on_sample([&rec](const Simulation& s) { rec.sample(s); });
  sim.run();
  const fs::path dir = fs::path(LFO_BINARY_DIR) / "tests" / "floor_stress";
  fs::create_directories(dir);
  io::write_outputs(dir, sim, rec, 0.0, to_toml(p));
  const hid_t file = H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  auto read = [&](const char* name) {
    const hid_t ds = H5Dopen2(file, name, H5P_DEFAULT);
    const hid_t sp = H5Dget_space(ds);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(sp, &n, nullptr);
    std::vector<double> v(n);
    H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(sp), H5Dclose(ds);
    return v;
  };
  const auto floor = read("/series/floor_stress"), side = read("/series/side_wall_stress");
  H5Fclose(file);
  ASSERT_EQ(floor.size(), rec.series().z_cm().size() - 1);
  double m = 0;
  for (std::size_t k = 0; k < floor.size(); ++k) m += (floor[k] + side[k]) / static_cast<double>(floor.size());
  EXPECT_NEAR(m / 12.0, 1.0, 0.03);
  std::printf("[figure] floor stress: <sigma_b + side> = %.4f (N g/eta = 12)\n", m);
}

TEST(Sections, NamedTypedSectionsReadBackAndRefuseWhatDoesNotFit) {
  // io/sections.hpp: a section is found by name and its type is checked; a missing, retyped,
  // duplicated or truncated one is refused with a line that names it.
  io::SectionWriter w;
  w.put("a.doubles", std::vector<double>{1.5, -2.0});
  w.put("a.vectors", std::vector<Vec3>{{1, 2, 3}});
  w.put("a.count", std::uint64_t{7});
  w.put("a.text", std::string("hello"));
  w.put("a.empty", std::vector<std::int32_t>{});
  const io::SectionReader r(w.bytes().data(), w.bytes().size());
  std::vector<double> d;
  std::vector<Vec3> v;
  std::uint64_t n = 0;
  std::string t;
  std::vector<std::int32_t> e{1};
  r.get("a.doubles", d), r.get("a.vectors", v), r.get("a.count", n), r.get("a.text", t), r.get("a.empty", e);
  EXPECT_EQ(d, (std::vector<double>{1.5, -2.0}));
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], (Vec3{1, 2, 3}));
  EXPECT_EQ(n, 7u);
  EXPECT_EQ(t, "hello");
  EXPECT_TRUE(e.empty());
  auto message = [&](auto&& f) {
    try {
      f();
    } catch (const std::runtime_error& x) {
      return std::string(x.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([&] { r.get("a.missing", d); }), "checkpoint has no section 'a.missing'");
  EXPECT_EQ(message([&] { std::vector<std::int64_t> x; r.get("a.doubles", x); }), "checkpoint section 'a.doubles' holds f64, expected i64");
  EXPECT_NE(message([&] { double x; r.get("a.doubles", x); }).find("holds 2 values, expected 1"), std::string::npos);
  io::SectionWriter twice;
  twice.put("x", 1.0), twice.put("x", 2.0);
  EXPECT_NE(message([&] { io::SectionReader(twice.bytes().data(), twice.bytes().size()); }).find("appears twice"), std::string::npos);
  EXPECT_NE(message([&] { io::SectionReader(w.bytes().data(), w.bytes().size() - 3); }).find("truncated"), std::string::npos);
}

TEST(Checkpoint, AMissingObserverSectionIsRefusedByName) {
  // A checkpoint without one observer's section (an older writer, or a forgery) is refused with
  // the section's name, not misread: here the summary moments' Σ|v|².
  const Params p = default_config(std::vector<std::string>{"run.periods=20", "run.transient_periods=5"});
  const Halfway h(p);
  const io::SectionWriter& w = h.w;
  {
    const io::SectionReader whole(w.bytes().data(), w.bytes().size());
    Simulation b(p);
    observe::Recorder rb(p);
    b.restore_state(whole);
    EXPECT_NO_THROW(rb.restore(whole, b));  // the whole checkpoint restores
  }
  std::vector<unsigned char> bytes = w.bytes();
  const std::string name = "moments.sum_v2";
  const auto at = std::search(bytes.begin(), bytes.end(), name.begin(), name.end());
  ASSERT_NE(at, bytes.end());
  *(at + 8) = '_';  // moments.sum_v2 -> moments._um_v2: that name is no longer there
  const io::SectionReader r(bytes.data(), bytes.size());
  Simulation b(p);
  observe::Recorder rb(p);
  b.restore_state(r);
  try {
    rb.restore(r, b);
    FAIL() << "a checkpoint without moments.sum_v2 was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "checkpoint has no section 'moments.sum_v2'");
  }
}

namespace {
/// An analysis code's own observer: the highest particle's height at each sample, with its own
/// checkpoint section and run.h5 dataset (docs/engine.md, "Observers").
class TopObserver final : public observe::Observer {
 public:
  void sample(const observe::SampleView& s) override {
    double top = -1e300;
    for (const Vec3& r : s.r) top = std::max(top, r.z);
    top_.push_back(top);
  }
  void save(io::SectionWriter& w) const override { w.put("top.z", top_); }
  void restore(const io::SectionReader& r, const observe::RestoreContext& c) override {
    r.get("top.z", top_);
    if (top_.size() != c.samples) throw std::runtime_error("top.z does not fit the samples");
  }
  void write(const io::H5Group& file) const override {
    file.group("top").dataset("z", top_, {top_.size()}, "d", "the highest particle centre at each sample");
  }
  const std::vector<double>& z() const { return top_; }

 private:
  std::vector<double> top_;
};
}  // namespace

TEST(Observers, AnAnalysisCodesOwnObserverIsSampledCheckpointedAndWritten) {
  // Recorder::add_observer: sampled with the built-in ones, continued bit for bit across a
  // checkpoint, written to run.h5 by write_outputs; the top is at least z_cm at every sample.
  const Params p = default_config(std::vector<std::string>{"run.periods=20", "run.transient_periods=5"});
  TopObserver* top = nullptr;
  Halfway h(p, [&top](observe::Recorder& rec) { top = &rec.add_observer(std::make_unique<TopObserver>()); });
  Simulation& a = h.sim;
  observe::Recorder& ra = h.rec;
  const TopObserver& ta = *top;
  Simulation b(p);
  observe::Recorder rb(p);
  TopObserver& tb = rb.add_observer(std::make_unique<TopObserver>());
  resume_into(b, rb, h.w);
  a.run();
  b.run();
  ASSERT_EQ(ta.z().size(), ra.series().z_cm().size());
  EXPECT_EQ(ta.z(), tb.z());
  for (std::size_t k = 0; k < ta.z().size(); ++k) ASSERT_GE(ta.z()[k], ra.series().z_cm()[k]);
  const fs::path dir = fs::path(LFO_BINARY_DIR) / "tests" / "own_observer";
  fs::create_directories(dir);
  io::write_outputs(dir, b, rb, 0.0, to_toml(p));
  EXPECT_EQ(read_h5(dir / "run.h5", "/top/z"), tb.z());
}

TEST(HeatFlux, TheFluxThroughEveryPlaneIsTheEnergyLostAboveIt) {
  // output.heat_flux on the paper's column (A = 1, S = 400): in a steady state the energy that
  // crosses a plane upward, kinetic plus collisional, is what the grains lose above it. Over a
  // window W the two differ by the energy content's change above the plane (≲ the column's kinetic
  // energy, ~2e4 m d²/t_g², over W q₀ A ≈ 1e6: 2%) and by the flights still pending at the window's
  // ends (smaller): each plane must balance within 2% of the floor's flux (measured: 0.2%). Both
  // parts matter, so the test fails if either is dropped or mis-signed: the gas under the cluster
  // carries the energy in flight (kinetic > collisional at the floor), the cluster passes it on by
  // collisions (collisional > kinetic higher up). Heights: 1.5 d above the floor's top to z = 30.
  const Params p = default_config(std::vector<std::string>{"run.periods=600", "run.transient_periods=50", "output.heat_flux=true"});
  Simulation sim(p);
  observe::Recorder rec(p);
  sim.on_sample([&rec](const Simulation& s) { rec.sample(s); });
  sim.run();
  ASSERT_NE(rec.heat_flux(), nullptr);
  const auto c = rec.heat_flux()->columns();
  ASSERT_GT(c.window, 0.0);
  // The floor's flux: the largest total flux (just above the floor).
  std::size_t k0 = 0;
  for (std::size_t k = 0; k < c.z.size(); ++k)
    if (c.total[k] > c.total[k0]) k0 = k;
  const double q0 = c.total[k0];
  ASSERT_GT(q0, 0.0);
  EXPECT_GT(c.kinetic[k0], c.collisional[k0]);
  bool collisional_leads = false;
  for (std::size_t k = k0; k < c.z.size(); ++k) collisional_leads = collisional_leads || (c.collisional[k] > c.kinetic[k] && c.total[k] > 0.05 * q0);
  EXPECT_TRUE(collisional_leads);
  int checked = 0;
  double worst = 0;
  for (std::size_t k = 0; k < c.z.size(); ++k) {
    if (c.z[k] < p.drive.amplitude + 1.5 || c.z[k] > 30.0) continue;
    worst = std::max(worst, std::fabs(c.total[k] - c.sink_above[k]) / q0);
    ++checked;
  }
  EXPECT_GT(checked, 80);
  EXPECT_LT(worst, 0.02) << "the worst plane's imbalance, over the floor's flux " << q0;
  // Far above the column nothing crosses: the flux and the sinks above vanish.
  EXPECT_LT(std::fabs(c.total.back()), 1e-3 * q0);
  std::printf("figure: heat flux balance, A = 1, S = 400: floor flux %.4g m/t_g^3, worst plane |q - sink_above|/q0 = %.4f over %d planes\n",
              q0, worst, checked);
}

TEST(HeatFlux, TalliesChangeNoTrajectoryAndResumeBitForBit) {
  // The tallies only read the collisions: a run with them has the same trajectory bit for bit;
  // and a checkpoint in the middle resumes their sums exactly.
  const Params on = default_config(std::vector<std::string>{"run.periods=60", "run.transient_periods=10", "output.heat_flux=true"});
  const Params off = default_config(std::vector<std::string>{"run.periods=60", "run.transient_periods=10"});
  Simulation a(on), b(off);
  a.run(), b.run();
  EXPECT_EQ(a.statistics().events, b.statistics().events);
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.position(i), b.position(i));
  EXPECT_FALSE(a.statistics().heat_transfer.empty());
  EXPECT_TRUE(b.statistics().heat_transfer.empty());
  Halfway h(on);
  Simulation c(on);
  observe::Recorder rc(on);
  resume_into(c, rc, h.w);
  h.sim.run(), c.run();
  EXPECT_EQ(h.sim.statistics().heat_transfer, c.statistics().heat_transfer);
  EXPECT_EQ(h.sim.statistics().heat_sink, c.statistics().heat_sink);
  const auto x = h.rec.heat_flux()->columns(), y = rc.heat_flux()->columns();
  EXPECT_EQ(x.kinetic, y.kinetic);
  EXPECT_EQ(x.collisional, y.collisional);
  EXPECT_EQ(x.sink_above, y.sink_above);
}
