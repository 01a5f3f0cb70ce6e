// summary.json of a run: the engine's statistics and the run's averages. The key names are a
// public contract (issue "libsim: the event-driven engine"); new keys are added, none renamed.
#pragma once

#include <nlohmann/json.hpp>

#include "lfo/sim/observe/recorder.hpp"
#include "lfo/sim/simulation.hpp"

namespace lfo::sim::io {

/// Summary of `sim` at its current time with the window moments of `rec` (observe/moments.hpp);
/// `wall_seconds` is the wall-clock time it took.
///   temperature             m⟨|v|²⟩/3 over particles and samples after the transient (lab frame)
///   rotational_temperature  I⟨|w|²⟩/3, same average
///   mean_z_cm, std_z_cm     of the sampled z_cm(t) (lab frame, mean floor at z = 0; population std)
///   compressibility_factor  Z = P/(nT) = 1 + Σ r_ij·Δp / (3 N T t) over the window (periodic boxes; else null)
///   pressure                {kinetic: n T, collisional: Σ r_ij·Δp/(3 V t), total} (periodic boxes; else null)
///   collision_rate_per_particle  2 N_pair/(N t) over the window
///   energy_budget           E(0), E(t), wall work, dissipation, guard work and the residual
nlohmann::json summary_json(const Simulation& sim, const observe::Recorder& rec, double wall_seconds);

}  // namespace lfo::sim::io
