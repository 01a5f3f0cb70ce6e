// Issue #12 (tests): lfo-model's reader of run.h5 on damaged files. A run written by libsim is
// damaged at random places (seeded; 300 files of 1–16 random bytes) and read by libmodel:
// read_run either returns (the bytes hit padding or metadata that the checksums do not cover:
// the datasets' values carry Fletcher-32, the attributes and object headers do not in the
// default file format — lfo's in-memory image of the 1.8 format, whose metadata has checksums,
// fails its superblock check, so that is left for later) or throws InputError with one line:
// no other exception, no crash. A dataspace that claims more values than the file holds used
// to end in std::bad_alloc.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "lfo/model/models.hpp"
#include "lfo/model/run_data.hpp"
#include "lfo/sim/config.hpp"
#include "lfo/sim/io/run_folder.hpp"
#include "lfo/sim/observe/recorder.hpp"
#include "lfo/sim/simulation.hpp"

namespace fs = std::filesystem;

TEST(RunFileFuzz, DamagedRunFilesAreReadOrRefusedWithAnInputError) {
  using namespace lfo::sim;
  const Params p = default_config(std::vector<std::string>{"run.periods=30", "run.transient_periods=5"});
  Simulation sim(p);
  observe::Recorder rec(p);
  sim.on_sample([&rec](const Simulation& s) { rec.sample(s); });
  sim.run();
  const fs::path good = fs::path(LFO_BINARY_DIR) / "tests" / "run_fuzz" / "good", bad = good.parent_path() / "bad";
  fs::create_directories(good);
  fs::create_directories(bad);
  io::write_outputs(good, sim, rec, 0.0, to_toml(p));
  EXPECT_NO_THROW(lfo::model::read_run(good));
  std::string bytes;
  {
    std::ifstream in(good / "run.h5", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::mt19937_64 eng(7);
  int read = 0, refused = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string damaged = bytes;
    std::uniform_int_distribution<std::size_t> where(0, damaged.size() - 1);
    for (int c = 0, n = 1 + static_cast<int>(eng() % 16); c < n; ++c) damaged[where(eng)] = static_cast<char>(eng() & 0xff);
    {
      std::ofstream out(bad / "run.h5", std::ios::binary | std::ios::trunc);
      out.write(damaged.data(), static_cast<std::streamsize>(damaged.size()));
    }
    try {
      lfo::model::read_run(bad);
      ++read;
    } catch (const lfo::model::InputError& e) {
      ++refused;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  std::printf("[figure] damaged run.h5: %d read, %d refused of 300\n", read, refused);
  EXPECT_EQ(read + refused, 300);
  EXPECT_GT(refused, 150);  // most of the file is checksummed data chunks
}
