// A consumer of an installed (and copied) lfo built with pkg-config alone (issue #24 item 6): the
// simulator (lfo::sim) and the studies (lfo::run) link from lfo.pc, not only libmodel. It runs the
// built-in column for two drive periods and prints its events, and an ensemble member's folder name.
#include <cstdio>

#include "lfo/run/folder.hpp"
#include "lfo/run/runner.hpp"
#include "lfo/sim/simulation.hpp"

int main() {
  const lfo::sim::Params p = lfo::run::load_params("", {"run.periods=2", "run.transient_periods=0"});
  lfo::sim::Simulation sim(p);
  sim.advance_to(2 * p.derived.period);
  std::printf("events %llu, %s\n", static_cast<unsigned long long>(sim.statistics().events), lfo::run::seed_folder(7).c_str());
  return sim.statistics().events > 0 ? 0 : 1;
}
