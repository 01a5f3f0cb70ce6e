#include "lfo/sim/config_schema.hpp"

#include <algorithm>
#include <cmath>

namespace lfo::sim {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One row per key, in docs/config.md's order, which is also the order a resolved config writes
// them (config.toml's bytes and so the ensemble key rest on it: a new key goes at the end of its
// section): key, type, unit, default, allowed, meaning, then for numbers the range the parser
// enforces [lo, hi] (open ends as flagged; hi = inf with hi_open: finite) and the plain default
// (NaN: required, derived, or another key's). A boolean's default is 1 (true) or 0 (false).
// A plain key (a number or a bool read with its range and default and written as it is) names its
// member: LFO_FIELD(section.key) is &params.section.key, and the parser, the writer and get_key
// need nothing more. Keys of a group, a choice or a condition are read and written in config.cpp.
#define LFO_FIELD(member) [](Params& p) -> FieldRef { return &p.member; }
constexpr KeySpec kSchema[] = {
    {"box.lx", KeyType::number, R"(d)", R"(required)", R"(≥ 1 (walls); periodic: ≥ 3 cells, i.e. 3·max(cell_size, 1 + neighbour_shell) with lists (4.8 by default), 3·cell_size with cells)", R"(width in x)", 1, kInf, false, true, kNaN},
    {"box.ly", KeyType::number, R"(d)", R"(required)", R"(as `lx`)", R"(depth in y)", 1, kInf, false, true, kNaN},
    {"box.lz", KeyType::number, R"(d)", R"(required with `z = "periodic"`)", R"(≥ 3 cells, as a periodic `lx`)", R"(height of a periodic box (not allowed for an open box))", 3, kInf, false, true, kNaN},
    {"box.x", KeyType::choice, R"(—)", R"(`"wall"`)", R"(`"wall"`, `"periodic"`)", R"(side boundaries in x; walls move with the box (physics.md §1.2))"},
    {"box.y", KeyType::choice, R"(—)", R"(`"wall"`)", R"(`"wall"`, `"periodic"`)", R"(side boundaries in y)"},
    {"box.z", KeyType::choice, R"(—)", R"(`"open"`)", R"(`"open"`, `"periodic"`)", R"(`open`: vibrated floor, infinitely tall; `periodic`: bulk tests, only with `gravity.g = 0` and `drive.shape = "none"`)"},
    {"particles.n", KeyType::integer, R"(—)", R"(one of `n`, `filling` required)", R"(≥ 1)", R"(number of particles N)", 1, 1099511627776.0, false, false, kNaN},
    {"particles.filling", KeyType::number, R"(d⁻²)", R"(| > 0)", R"(F = N/(l_x l_y); N = round(F l_x l_y))", R"()", 0, kInf, true, true, kNaN},
    {"particles.rough", KeyType::boolean, R"(—)", R"(`true`)", R"(bool)", R"(`false`: smooth spheres (no tangential impulse))", -kInf, kInf, false, true, 1, LFO_FIELD(particles.rough)},
    {"particles.inertia_factor", KeyType::number, R"(—)", R"(0.4)", R"([1e-6, 2/3])", R"(q = I/(m a²); below 1e-6 the spins outrun double precision)", 1e-6, 2.0 / 3.0, false, false, 0.4, LFO_FIELD(particles.inertia_factor)},
    {"drive.shape", KeyType::choice, R"(—)", R"(`"biparabolic"`)", R"(`"biparabolic"`, `"sine"`, `"none"`)", R"(wall law (physics.md §2.1, §2.2))"},
    {"drive.amplitude", KeyType::number, R"(d)", R"(required when driven)", R"(> 0)", R"(A)", 0, kInf, true, true, kNaN},
    {"drive.omega", KeyType::number, R"(rad/t_g)", R"(exactly one of the three)", R"(> 0)", R"(ω)", 0, kInf, true, true, kNaN},
    {"drive.strength", KeyType::number, R"(—)", R"(| > 0)", R"(S = A²ω²/(g d) ⇒ ω = √(S g d)/A)", R"()", 0, kInf, true, true, kNaN},
    {"drive.gamma", KeyType::number, R"(—)", R"(| > 0)", R"(Γ = Aω²/g ⇒ ω = √(Γ g/A))", R"()", 0, kInf, true, true, kNaN},
    {"collision.normal_restitution", KeyType::number, R"(—)", R"(0.95)", R"([0.001, 1])", R"(e_n; below 0.001 pairs part at round-off speeds, a Zeno loop)", 0.001, 1, false, false, 0.95},
    {"collision.tangential_restitution", KeyType::number, R"(—)", R"(0.95)", R"([−1, 1])", R"(β0 (Walton: −1 smooth, +1 perfectly rough))", -1, 1, false, false, 0.95},
    {"collision.friction", KeyType::number, R"(—)", R"(0.1)", R"(≥ 0, `inf` allowed)", R"(Coulomb μ)", 0, kInf, false, false, 0.1},
    {"collision.tc", KeyType::number, R"(t_g)", R"(1e-6)", R"(0 ≤ t_c ≤ 0.01 min(T, t_g) (0: TC model off))", R"(TC contact duration t_c)", 0, kInf, false, true, 1e-6},
    {"collision.tc_tangential", KeyType::choice, R"(—)", R"(`"smooth"`)", R"(`"smooth"`, `"rough_elastic"`, `"keep"`)", R"(tangential part of a TC-elastic collision [PROPOSAL, physics.md §5])"},
    {"wall_collision.normal_restitution", KeyType::number, R"(—)", R"(`collision`'s)", R"([0.001, 1])", R"(e_n against walls)", 0.001, 1, false, false, kNaN},
    {"wall_collision.tangential_restitution", KeyType::number, R"(—)", R"(`collision`'s)", R"([−1, 1])", R"(β0 against walls)", -1, 1, false, false, kNaN},
    {"wall_collision.friction", KeyType::number, R"(—)", R"(`collision`'s)", R"(≥ 0, `inf` allowed)", R"(μ against walls)", 0, kInf, false, false, kNaN},
    {"wall_collision.tc", KeyType::number, R"(t_g)", R"(`collision`'s)", R"(as `collision.tc`)", R"(t_c for wall contacts (particle clock only, physics.md §5))", 0, kInf, false, true, kNaN},
    {"wall_collision.tc_tangential", KeyType::choice, R"(—)", R"(`collision`'s)", R"(as above)", R"()"},
    {"gravity.g", KeyType::number, R"(d/t_g²)", R"(1)", R"(≥ 0)", R"(gravity along −z)", 0, kInf, false, true, 1, LFO_FIELD(gravity.g)},
    {"init.kind", KeyType::choice, R"(—)", R"(`"lattice"`)", R"(`"lattice"`, `"continue"` (since 0.2.0))", R"(`lattice`: a simple-cubic lattice; `continue`: the final state (positions, velocities, spins) of the finished run `init.continue_from`, at t = 0 of this run's drive — the walks of S up and down (docs/sweeps.md); the TC clocks start afresh and the lattice keys are ignored)"},
    {"init.spacing", KeyType::number, R"(d)", R"(1.25)", R"(≥ 1 + 2·perturbation)", R"(lattice spacing)", 1, kInf, false, true, 1.25, LFO_FIELD(init.spacing)},
    {"init.perturbation", KeyType::number, R"(d)", R"(0.1)", R"(≥ 0)", R"(each site displaced uniformly in [−p, p]³; sites stay p inside the walls)", 0, kInf, false, true, 0.1, LFO_FIELD(init.perturbation)},
    {"init.temperature", KeyType::number, R"(d²/t_g²)", R"(1)", R"(≥ 0)", R"(variance of each velocity component (m = 1))", 0, kInf, false, true, 1, LFO_FIELD(init.temperature)},
    {"init.rotational_temperature", KeyType::number, R"(d²/t_g²)", R"(0)", R"(≥ 0)", R"(I⟨w_k²⟩ per component; 0: no spin)", 0, kInf, false, true, 0, LFO_FIELD(init.rotational_temperature)},
    {"init.z0", KeyType::number, R"(d)", R"(A + 1)", R"(≥ A + a + perturbation)", R"(height of the lowest layer (open box; ignored when z is periodic))", -kInf, kInf, true, true, kNaN},
    {"init.seed", KeyType::integer, R"(—)", R"(1)", R"(≥ 0)", R"(random seed: the same config and seed give the same bits)", 0, 9223372036854775807.0, false, false, 1},
    {"init.continue_from", KeyType::text, R"(—)", R"(none)", R"(a finished run folder of lfo ≥ 0.2 (its `final_state.bin`), with the same N, inside this box and above the floor at t = 0; only with `kind = "continue"`; one line, ≤ 4096 characters; relative paths are taken from the working directory)", R"(the run to continue (since 0.2.0))"},
    {"run.periods", KeyType::number, R"(T)", R"(required (or `duration`))", R"(> 0)", R"(measured window after the transient (paper: 20000))", 0, kInf, true, true, kNaN},
    {"run.transient_periods", KeyType::number, R"(T)", R"(0)", R"(≥ 0)", R"(transient before measurements (paper: 1000))", 0, kInf, false, true, 0},
    {"run.duration", KeyType::number, R"(t_g)", R"(required (or `periods`))", R"(> 0)", R"(measured window in t_g)", 0, kInf, true, true, kNaN},
    {"run.transient", KeyType::number, R"(t_g)", R"(0)", R"(≥ 0)", R"(transient in t_g)", 0, kInf, false, true, 0},
    {"run.sample_interval", KeyType::number, R"(T or t_g)", R"(0.05 T (driven), 0.1 t_g)", R"(> 0, ≤ window)", R"(time between samples of z_cm and profiles (paper: 0.05 T))", 0, kInf, true, true, kNaN},
    {"run.checkpoint_interval", KeyType::number, R"(T or t_g)", R"(100 (was 0 before 0.2.0))", R"(0, ≥ `run.sample_interval`, or ≥ the run's length / 10^6)", R"(simulated time between checkpoints; 0: only on SIGINT/SIGTERM and when the final write fails)", 0, kInf, false, true, 100, LFO_FIELD(run.checkpoint_interval)},
    {"output.profile_bin", KeyType::number, R"(d)", R"(0.25)", R"([0.001, 1000] (was > 0 before 0.2.0))", R"(bin width of the z profiles (physics.md §6.5))", 1e-3, 1e3, false, false, 0.25, LFO_FIELD(output.profile_bin)},
    {"output.snapshot_interval", KeyType::number, R"(T or t_g)", R"(0)", R"(0, ≥ `run.sample_interval`, or ≥ the run's length / 10^6)", R"(time between snapshots; 0: none)", 0, kInf, false, true, 0, LFO_FIELD(output.snapshot_interval)},
    {"output.fields", KeyType::boolean, R"(—)", R"(`true`)", R"(bool)", R"(record the 2-D (x, z) fields (paper Fig. 7))", -kInf, kInf, false, true, 1, LFO_FIELD(output.fields)},
    {"output.field_bin", KeyType::number, R"(d)", R"(1)", R"([0.01, 1000] (was > 0 before 0.2.0))", R"(side of the square (x, z) bins of the fields)", 1e-2, 1e3, false, false, 1, LFO_FIELD(output.field_bin)},
    {"output.field_window", KeyType::number, R"(T or t_g)", R"(0)", R"(≥ 0)", R"(the fields average over this long a window from the transient's end; 0: the whole window (paper: 100 T))", 0, kInf, false, true, 0, LFO_FIELD(output.field_window)},
    {"output.g_free", KeyType::numbers, R"(d)", R"([1.0, 0.75, 1.5])", R"(1–8 entries, each > 0)", R"(free-flight gap criteria for m_s (physics.md §6.6) [PROPOSAL]; the first is the primary one, the others show the sensitivity)", 0, kInf, true, true, kNaN},
    {"output.phase", KeyType::boolean, R"(—)", R"(`true`)", R"(bool)", R"(record the phase-classification observer (run.h5 `/phase`, `/series/kinetic_energy`; docs/phase.md) and label the run in summary.json (since 0.2.0))", -kInf, kInf, false, true, 1, LFO_FIELD(output.phase)},
    {"output.heat_flux", KeyType::boolean, R"(—)", R"(`false`)", R"(bool)", R"(record the vertical energy flux through horizontal planes, kinetic and collisional, and where the grains lose energy (run.h5 `/profiles/heat_flux`; docs/file-formats.md; issue #22 item 4; since 0.2.0))", -kInf, kInf, false, true, 0, LFO_FIELD(output.heat_flux)},
    {"output.phase_window", KeyType::number, R"(T or t_g)", R"(100 (longer when the samples are sparser, or the window holds more than 65536 such windows))", R"(≥ max(run.sample_interval, window/65536))", R"(the phase observer's fields are summed per window of this length, so that a convective state's persistence can be checked window by window (physics.md §8); each window holds 40 B per (x, z') bin, and `check`/`run` refuse a window so short that they exceed 80% of the memory (since 0.2.0))", 0, kInf, true, true, kNaN},
    {"engine.resting_guard", KeyType::boolean, R"(—)", R"(`true`)", R"(bool)", R"(resting-contact guard (physics.md §3.3): a floor collision leaves at least u_min = |f2| t_c/4)", -kInf, kInf, false, true, 1, LFO_FIELD(engine.resting_guard)},
    {"engine.cell_size", KeyType::number, R"(d)", R"(1)", R"(≥ 1)", R"(smallest cell side of the neighbour grid)", 1, kInf, false, true, 1, LFO_FIELD(engine.cell_size)},
    {"engine.neighbours", KeyType::choice, R"(—)", R"(`"lists"`)", R"(`"lists"`, `"cells"`)", R"(neighbour search: `lists` keeps a list of the particles within 1 + shell of each particle's list centre and renews it when the particle has moved shell/2 (cells are indexed by list centres, no cell-crossing events); `cells` scans the 27 surrounding cells with cell-crossing events (physics.md §3.6). Both give the same dynamics; lists are faster)"},
    {"engine.neighbour_shell", KeyType::number, R"(d)", R"(0.6)", R"([0.05, 2])", R"(shell δ of the neighbour lists (a speed knob, no effect on the physics); the built-in column sets 0.7 (its dilute, fast layer renews lists less often: docs/performance.md); a dilute gas (free paths ≫ 1) runs faster with `neighbours = "cells"` and a larger `cell_size`)", 0.05, 2, false, false, 0.6, LFO_FIELD(engine.neighbour_shell)},
    {"engine.check_invariants", KeyType::boolean, R"(—)", R"(`false` (`true` in a `-DLFO_CHECK_INVARIANTS=ON` build))", R"(bool)", R"(after every event, check that the particles taking part overlap no neighbour and no wall by more than 1e-9 d; a violation stops the run with a message (slow: for debugging))", -kInf, kInf, false, true, kNaN},
    {"engine.riding", KeyType::choice, R"(—)", R"(`"auto"`)", R"(`true`, `false`, `"auto"`; `true` needs `neighbours = "lists"`)", R"(riding [PROPOSAL] (docs/engine.md, "Riding"): a particle that a floor or rider contact leaves slower than `ride_speed`, resting on supports that hold it against gravity, rides with the floor (no events) until the floor falls away faster than g or a strike of `ride_speed` or more wakes it; bounds the cost of a bed at rest. `"auto"`: on with a floor, dissipation and no drive or Γ < 1.6 × the lift-off Γ (π²/8 bi-parabolic, 1 sine), off otherwise; the resolved config records the choice)"},
    {"engine.ride_speed", KeyType::number, R"(√(g d))", R"(0.01)", R"((0, 1])", R"(riding: the speed relative to the floor below which a supported particle starts to ride, and the approach speed from which a strike wakes a rider (a gentler one meets the rider as part of the floor))", 0, 1, true, false, 0.01, LFO_FIELD(engine.ride_speed)},
    {"engine.ride_gap", KeyType::number, R"(d)", R"(0.01)", R"((0, 0.1])", R"(riding: a neighbour that rides, the floor or a side wall closer than this counts as a contact of the support test)", 0, 0.1, true, false, 0.01, LFO_FIELD(engine.ride_gap)},
};
}  // namespace

std::string_view to_string(KeyType t) {
  switch (t) {
    case KeyType::number: return "number";
    case KeyType::integer: return "integer";
    case KeyType::boolean: return "boolean";
    case KeyType::text: return "string";
    case KeyType::choice: return "choice";
    case KeyType::numbers: return "array of numbers";
  }
  return "?";
}

std::span<const KeySpec> config_schema() { return kSchema; }

const KeySpec* find_key(std::string_view key) {
  const auto* it = std::find_if(std::begin(kSchema), std::end(kSchema), [&](const KeySpec& s) { return s.key == key; });
  return it == std::end(kSchema) ? nullptr : it;
}

nlohmann::json config_schema_json() {
  nlohmann::json out = nlohmann::json::array();
  for (const KeySpec& k : config_schema()) {
    nlohmann::json row{{"key", k.key}, {"type", to_string(k.type)}, {"unit", k.unit}, {"default", k.default_text},
                       {"allowed", k.allowed}, {"meaning", k.meaning}};
    if (k.type == KeyType::number || k.type == KeyType::integer || k.type == KeyType::numbers) {
      row["min"] = std::isfinite(k.lo) ? nlohmann::json(k.lo) : nlohmann::json(nullptr);
      row["max"] = std::isfinite(k.hi) ? nlohmann::json(k.hi) : nlohmann::json(nullptr);
      row["min_exclusive"] = k.lo_open;
      row["max_exclusive"] = k.hi_open && std::isfinite(k.hi);
    }
    out.push_back(row);
  }
  return out;
}

}  // namespace lfo::sim
