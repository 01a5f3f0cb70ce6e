// Engine invariants over long runs (engine issue, "Correctness"): with engine.check_invariants
// every event checks that the particles taking part overlap no neighbour and no wall by more
// than 1e-9 d; a violation throws. The paper's column at S = 400 and S = 10⁴, both wall laws and
// both neighbour searches, a few million events each.
#include <gtest/gtest.h>

#include "helpers.hpp"

using namespace lfo::sim;
using namespace lfo::sim::validation;

TEST(ValidationInvariants, NoOverlapAtAnyEventUpToS1e4) {
  struct Case { const char* shape; const char* S; const char* search; };
  for (const Case& c : {Case{"biparabolic", "400.0", "lists"}, Case{"biparabolic", "10000.0", "lists"},
                        Case{"sine", "400.0", "lists"}, Case{"biparabolic", "10000.0", "cells"},
                        Case{"sine", "10000.0", "cells"}}) {
    const std::vector<std::string> sets = {std::string("drive.shape=") + c.shape, std::string("drive.strength=") + c.S,
                                           std::string("engine.neighbours=") + c.search, "engine.check_invariants=true",
                                           "run.periods=1e6", "run.transient_periods=0", "run.sample_interval=1000"};
    const Params p = default_config(sets);
    Simulation sim(p);
    ASSERT_NO_THROW({
      while (sim.statistics().events < 3'000'000) sim.advance_to(sim.time() + 10 * p.derived.period);
    }) << c.shape << " S = " << c.S << " " << c.search;
    figure("invariants", std::string(c.shape) + " S=" + c.S + " " + c.search + " events=" +
                             std::to_string(sim.statistics().events) + " periods=" + fmt(sim.time() / p.derived.period, 5) +
                             " max_overlap=" + fmt(sim.statistics().max_overlap, 3) +
                             " guard=" + std::to_string(sim.statistics().resting_guard));
    EXPECT_LT(sim.statistics().max_overlap, 1e-9);
    EXPECT_LT(sim.max_overlap_now(), 1e-9);
  }
}

TEST(ValidationInvariants, NoOverlapAtAnyEventWithRiding) {
  // Riding (docs/engine.md, "Riding") where beds rest and fly: both floors, A = 1 and 4, the
  // whole-number 5 × 5 box (zero-play cages next to riders), periodic sides (riders' images),
  // each to 2·10⁶ events with the invariants checked at every event, and riders seen.
  struct Case { std::vector<std::string> sets; };
  const Case cases[] = {{{"drive.strength=1.2"}},
                        {{"drive.strength=2.0"}},
                        {{"drive.shape=sine", "drive.strength=1.5"}},
                        {{"drive.amplitude=4", "drive.strength=8"}},
                        {{"drive.strength=1.5", "box.x=periodic", "box.y=periodic", "box.lx=6", "box.ly=6"}}};
  for (const Case& c : cases) {
    std::vector<std::string> sets = c.sets;
    for (const char* s : {"engine.riding=true", "engine.check_invariants=true", "run.periods=1e6", "run.transient_periods=0",
                          "run.sample_interval=1000"})
      sets.emplace_back(s);
    const Params p = default_config(sets);
    Simulation sim(p);
    std::uint32_t most = 0;
    ASSERT_NO_THROW({
      while (sim.statistics().events < 2'000'000) {
        sim.advance_to(sim.time() + 0.25 * p.derived.period);
        most = std::max(most, sim.riders());
      }
    }) << c.sets.back();
    std::string name;
    for (const std::string& s : c.sets) name += s + " ";
    figure("invariants", "riding " + name + "events=" + std::to_string(sim.statistics().events) + " periods=" +
                             fmt(sim.time() / p.derived.period, 4) + " rides=" + std::to_string(sim.statistics().rides) +
                             " most riders=" + std::to_string(most) + " max_overlap=" + fmt(sim.statistics().max_overlap, 3));
    EXPECT_GT(sim.statistics().rides, 0u) << name;
    EXPECT_LT(sim.statistics().max_overlap, 1e-9) << name;
    EXPECT_LT(sim.max_overlap_now(), 1e-9) << name;
  }
}
