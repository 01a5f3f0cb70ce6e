#include "lfo/sim/io/summary.hpp"

#include <cmath>

namespace lfo::sim::io {
namespace {
nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json summary_json(const Simulation& sim, const observe::Recorder& rec, double wall_seconds) {
  const Statistics s = sim.statistics();
  const observe::MomentsObserver& m = rec.moments();
  const Params& p = sim.params();
  const double n = static_cast<double>(sim.size());
  nlohmann::json j;
  j["lfo_version"] = LFO_VERSION;
  j["n"] = sim.size();
  j["events"] = s.events;
  nlohmann::json by_type = nlohmann::json::object();
  for (std::size_t k = 1; k < kEventTypes; ++k) by_type[std::string(to_string(static_cast<EventType>(k)))] = s.events_by_type[k];
  j["events_by_type"] = by_type;
  j["collisions"] = s.collisions();
  j["collisions_by_type"] = {{"pair", s.pair_collisions}, {"floor", s.floor_collisions}, {"side_wall", s.side_wall_collisions}};
  j["sim_time"] = sim.time();
  j["sim_periods"] = finite_or_null(p.derived.period > 0 ? sim.time() / p.derived.period : NAN);
  j["wall_seconds"] = wall_seconds;
  j["events_per_second"] = finite_or_null(wall_seconds > 0 ? static_cast<double>(s.events) / wall_seconds : NAN);
  j["collisions_per_second"] = finite_or_null(wall_seconds > 0 ? static_cast<double>(s.collisions()) / wall_seconds : NAN);
  j["periods_per_second"] = finite_or_null(wall_seconds > 0 && p.derived.period > 0 ? sim.time() / p.derived.period / wall_seconds : NAN);

  const double samples = static_cast<double>(m.samples());
  const double T = samples > 0 ? m.sum_v2() / (3.0 * n * samples) : NAN;
  j["samples"] = m.samples();
  j["temperature"] = finite_or_null(T);
  j["rotational_temperature"] = finite_or_null(samples > 0 ? m.sum_Iw2() / (3.0 * n * samples) : NAN);
  j["mean_z_cm"] = finite_or_null(samples > 0 ? m.z_cm_mean() : NAN);
  j["std_z_cm"] = finite_or_null(samples > 0 ? std::sqrt(m.z_cm_m2() / samples) : NAN);

  // The window's pair collisions and virial: the engine's counters now less at the first sample.
  const double window = sim.time() - p.derived.transient;
  const double virial = s.virial - m.virial_at_start();
  const double window_pairs = samples > 0 ? static_cast<double>(s.pair_collisions - m.pair_collisions_at_start()) : NAN;
  const bool bulk = p.box.x == SideBoundary::periodic && p.box.y == SideBoundary::periodic && p.box.z == ZBoundary::periodic;
  j["compressibility_factor"] =
      bulk && window > 0 && T > 0 ? finite_or_null(1.0 + virial / (3.0 * n * T * window)) : nlohmann::json(nullptr);
  // Pressure of a periodic bulk run: kinetic n T plus collisional n T (Z − 1) = Σ r_ij·Δp/(3 V t).
  if (bulk && window > 0 && T > 0) {
    const double V = p.box.lx * p.box.ly * p.box.lz, nd = n / V;
    const double collisional = virial / (3.0 * V * window);
    j["pressure"] = {{"kinetic", nd * T}, {"collisional", collisional}, {"total", nd * T + collisional}};
  } else {
    j["pressure"] = nullptr;
  }
  j["collision_rate_per_particle"] =
      finite_or_null(window > 0 ? 2.0 * window_pairs / (n * window) : NAN);
  j["max_overlap"] = s.max_overlap;
  const double coll = static_cast<double>(s.collisions());
  j["tc_elastic_fraction"] = finite_or_null(coll > 0 ? static_cast<double>(s.tc_elastic) / coll : NAN);
  j["sliding_fraction"] = finite_or_null(coll > 0 ? static_cast<double>(s.sliding) / coll : NAN);
  j["guards"] = {{"resting_contact", s.resting_guard}, {"recollision", s.recollision_guard}, {"pair_misses", s.pair_misses}};
  j["sine_floor_iterations"] = s.sine_iterations;
  if (p.engine.riding)
    j["riding"] = {{"rides", s.rides}, {"wakes", s.ride_wakes}, {"gentle_strikes", s.ride_absorbed},
                   {"search_steps", s.ride_iterations}, {"riders_at_end", sim.riders()}};

  const double e_now = sim.total_energy();
  const EnergyBudget& e = s.energy;
  const double residual = e_now - e.initial - (e.wall_work - e.dissipation + e.guard_work);
  j["energy_budget"] = {{"initial", e.initial},
                        {"final", e_now},
                        {"wall_work", e.wall_work},
                        {"dissipation", e.dissipation},
                        {"guard_work", e.guard_work},
                        {"residual", residual},
                        {"relative_residual", residual / std::fmax(1e-300, std::fabs(e.initial) + e.wall_work + e.dissipation)}};
  return j;
}

}  // namespace lfo::sim::io
