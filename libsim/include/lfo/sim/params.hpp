// Validated run parameters of libsim: one plain struct per concern.
//
// Units (physics.md §1.1): particle diameter d = 1, mass m = 1, time t_g = sqrt(d/g) for the
// unit gravity g = 1. Lengths in d, times in t_g, angular frequencies in rad/t_g.
// Frames: z is the lab frame; z = 0 is the mean floor position.
//
// These structs are filled and checked by lfo::sim::parse_config (config.hpp); code that builds
// them by hand calls lfo::sim::resolve() to check them and compute the derived quantities.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lfo::sim {

enum class SideBoundary { wall, periodic };
/// The particle radius a = d/2 in units of the diameter d (physics.md §1.1): its one home.
inline constexpr double kRadius = 0.5;

enum class ZBoundary { open, periodic };
enum class DriveShape { biparabolic, sine, none };
/// Treatment of the tangential part of a TC-elastic collision (physics.md §5) [PROPOSAL].
enum class TcTangential { smooth, rough_elastic, keep };
/// lattice: a perturbed lattice (lattice.hpp); continue_run: the final state of a finished run
/// (init.continue_from), for walks in S up and down (hysteresis).
enum class InitKind { lattice, continue_run };
/// Neighbour search of the engine (physics.md §9.2) [PROPOSAL: lists are this project's choice].
enum class NeighbourSearch { lists, cells };
/// Which of omega, strength (S), gamma (Γ) set the drive frequency in the config.
enum class FrequencyKey { omega, strength, gamma };
/// Whether the run length was given in drive periods or in t_g.
enum class RunUnit { periods, time };

struct BoxParams {
  double lx = 5.0;  ///< box width in x [d]
  double ly = 5.0;  ///< box depth in y [d]
  double lz = 0.0;  ///< box height [d], only for a periodic z
  SideBoundary x = SideBoundary::wall;
  SideBoundary y = SideBoundary::wall;
  ZBoundary z = ZBoundary::open;

  bool operator==(const BoxParams&) const = default;
};

struct ParticleParams {
  std::int64_t n = 0;      ///< number of particles N (derived from filling if that was given)
  double filling = 0.0;    ///< F = N/(l_x l_y); 0 when n was given
  bool n_from_filling = false;
  bool rough = true;       ///< false: smooth spheres (no tangential impulse, spins constant)
  double inertia_factor = 0.4;  ///< q = I/(m a²), 2/5 for a solid sphere

  bool operator==(const ParticleParams&) const = default;
};

struct DriveParams {
  DriveShape shape = DriveShape::biparabolic;
  double amplitude = 0.0;  ///< A [d]
  double omega = 0.0;      ///< ω [rad/t_g] (derived when S or Γ was given)
  FrequencyKey frequency_key = FrequencyKey::omega;
  double frequency_value = 0.0;  ///< the value of that key as given (for writing the config back)

  bool operator==(const DriveParams&) const = default;
};

/// Walton's rough-sphere collision parameters (physics.md §4) and the TC model (§5).
struct CollisionParams {
  double e_n = 0.95;    ///< normal restitution e_n
  double beta0 = 0.95;  ///< tangential restitution β0 of sticking contacts (Walton: −1 smooth, +1 rough elastic)
  double mu = 0.1;      ///< Coulomb friction μ (may be +inf: no sliding)
  double t_c = 1e-6;    ///< TC contact duration [t_g]; 0 switches the TC model off
  TcTangential tc_tangential = TcTangential::smooth;

  bool operator==(const CollisionParams&) const = default;
};

struct GravityParams {
  double g = 1.0;  ///< gravitational acceleration [d/t_g²], acting along −z

  bool operator==(const GravityParams&) const = default;
};

/// Initial state (physics.md §1.3) [PROPOSAL: details of the perturbed low-density crystal].
struct InitParams {
  InitKind kind = InitKind::lattice;
  double spacing = 1.25;          ///< simple-cubic lattice spacing [d]
  double perturbation = 0.1;      ///< each site displaced uniformly in [−p, p]³ [d]
  double temperature = 1.0;       ///< variance of each velocity component [d²/t_g²] (m = 1)
  double rotational_temperature = 0.0;  ///< I ⟨w_k²⟩ per component; 0: no initial spin
  std::optional<double> z0;       ///< lowest layer height [d]; unset: A + 1 (open box), a (periodic z)
  std::uint64_t seed = 1;
  std::string continue_from;      ///< with kind = continue_run: the run folder whose final_state.bin starts this run

  bool operator==(const InitParams&) const = default;
};

/// Run length and sampling, in the unit the config used (`unit`): drive periods T when the run
/// is given in periods, t_g otherwise. Derived holds the same times in t_g.
struct RunParams {
  RunUnit unit = RunUnit::periods;
  double duration = 0.0;             ///< measured window after the transient
  double transient = 0.0;            ///< transient before measurements start
  double sample_interval = 0.0;      ///< time between samples
  double checkpoint_interval = 100.0;  ///< simulated time between checkpoints (T or t_g); 0: only on signals and failures

  bool operator==(const RunParams&) const = default;
};

struct OutputParams {
  double profile_bin = 0.25;       ///< bin width of the z profiles [d]
  double snapshot_interval = 0.0;  ///< time between snapshots, in the run's unit; 0: none
  bool fields = true;              ///< record the 2-D (x, z) fields
  double field_bin = 1.0;          ///< bin side of the 2-D fields [d]
  double field_window = 0.0;       ///< averaging window of the fields from the transient's end, in the run's unit; 0: all
  bool phase = true;               ///< record the phase-classification observer (physics.md §8)
  bool heat_flux = false;          ///< record the vertical energy flux through horizontal planes (observe/heat_flux.hpp)
  double phase_window = 100.0;     ///< window of the phase observer's fields, in the run's unit
  /// Free-flight gap criteria g_free [d] for m_s (physics.md §6.6) [PROPOSAL]; the first is primary.
  std::vector<double> g_free = {1.0, 0.75, 1.5};

  bool operator==(const OutputParams&) const = default;
};

/// Engine settings (physics.md §3.1, §3.3, §9) [PROPOSAL].
struct EngineParams {
  bool resting_guard = true;   ///< physics.md §3.3 resting-contact guard
  double cell_size = 1.0;      ///< minimum cell side [d], ≥ 1
  /// lists: Verlet-style neighbour lists of radius 1 + shell around each particle's list centre,
  /// renewed when it has moved shell/2 (no cell-crossing events); cells: the 27 surrounding
  /// cells with cell-crossing events (physics.md §3.6, §9.2).
  NeighbourSearch neighbours = NeighbourSearch::lists;
  /// Check after every event that the particles taking part overlap no neighbour and no wall by
  /// more than 1e-9 d (slow; on by default in an LFO_CHECK_INVARIANTS build).
#ifdef LFO_CHECK_INVARIANTS
  bool check_invariants = true;
#else
  bool check_invariants = false;
#endif
  double neighbour_shell = 0.6;  ///< shell δ of the neighbour lists [d] (tuned with bench/bench_engine)
  /// Riding (docs/engine.md, "Riding") [PROPOSAL]: a particle at rest on the floor, or on particles that
  /// ride, rides with the floor until the floor falls away faster than g or a particle strikes
  /// it at ride_speed or more; a bed at rest then costs no events (docs/engine.md, "Riding").
  bool riding = false;
  double ride_speed = 0.01;  ///< speed [√(g d)] below which a supported particle rides, and above which a strike wakes a rider
  double ride_gap = 0.01;    ///< gap [d] within which a neighbour, the floor or a wall counts as a support
  /// How `riding` was chosen: given (true/false), or "auto" (engine.riding's default), which
  /// resolve() turns into `riding` (riding_auto_decision). It compares equal always: two configs
  /// that run the same engine are the same run, however `riding` was chosen.
  struct RidingChoice {
    bool automatic = false;
    bool operator==(const RidingChoice&) const { return true; }
  };
  RidingChoice riding_choice;

  bool operator==(const EngineParams&) const = default;
};

/// Quantities derived from the parameters (physics.md §1.1, §2.1).
struct Derived {
  std::int64_t n = 0;         ///< particles
  double omega = 0.0;         ///< ω [rad/t_g]
  double frequency = 0.0;     ///< f = ω/2π [1/t_g]
  double period = 0.0;        ///< T = 2π/ω [t_g]
  double strength = 0.0;      ///< S = A²ω²/(g d)
  double gamma = 0.0;         ///< Γ = Aω²/g
  double v0 = 0.0;            ///< bi-parabolic maximum wall speed 8A/T [d/t_g]
  double alpha = 0.0;         ///< bi-parabolic |wall acceleration| 32A/T² [d/t_g²]
  double max_wall_speed = 0.0;
  double max_wall_acceleration = 0.0;
  double filling = 0.0;       ///< N/(l_x l_y)
  double time_unit = 1.0;     ///< t_g per unit of the [run] times (T or 1)
  double transient = 0.0;     ///< [t_g]
  double duration = 0.0;      ///< measured window [t_g]
  double t_end = 0.0;         ///< transient + duration [t_g]
  double sample_interval = 0.0;      ///< [t_g]
  double checkpoint_interval = 0.0;  ///< [t_g]
  double snapshot_interval = 0.0;    ///< [t_g]
  double field_window = 0.0;         ///< [t_g]; 0: the whole measured window
  double phase_window = 0.0;         ///< [t_g]
  std::int64_t samples = 0;   ///< samples in the measured window
  double memory_bytes = 0;    ///< estimated memory of the run (engine + recorded series) [bytes]

  bool operator==(const Derived&) const = default;
};

struct Params {
  BoxParams box;
  ParticleParams particles;
  DriveParams drive;
  CollisionParams collision;
  CollisionParams wall_collision;
  GravityParams gravity;
  InitParams init;
  RunParams run;
  OutputParams output;
  EngineParams engine;
  Derived derived;  ///< filled by resolve()

  bool operator==(const Params&) const = default;
};

/// Checks cross-parameter constraints and fills `p.derived`. Throws ConfigError (config.hpp)
/// naming the key and the allowed range when something is inconsistent.
void resolve(Params& p);

/// engine.riding = "auto" [PROPOSAL, docs/engine.md "Riding"]: on where a bed comes to rest on the
/// floor, off where it flies. On when there is a floor under gravity, neighbour lists (riding's
/// engine), dissipation (e_n < 1 for particles or walls: an elastic gas never rests), and no drive
/// or Γ < kRidingAutoMargin × the lift-off Γ (π²/8 bi-parabolic, 1 sine; physics.md §2). The
/// margin 1.6 is measured (docs/performance.md, "Riding"): at Γ = 1.5 (1.2× lift-off) riding
/// cuts the column's events 35-48×, at Γ = 2 (1.6×) only 1.5-1.7×, at Γ = 3 it costs 0.8×.
/// `why` is one line for lfo-sim check.
inline constexpr double kRidingAutoMargin = 1.6;
/// The Γ above which a ball resting on the floor leaves it: π²/8 on the bi-parabolic floor (its
/// downward acceleration 32A/T² exceeds g), 1 on the sine floor (physics.md §2.1, §2.2;
/// validation.md T8). No drive: infinite (nothing leaves).
double lift_off_gamma(DriveShape shape);
struct RidingDecision {
  bool on = false;
  std::string why;
};
RidingDecision riding_auto_decision(const Params& p);

/// The highest centre the engine's cell grid holds in an open box [d]: the lowest floor position
/// plus the layers that 2^26 cells allow over this box (engine/cell_grid.hpp); +inf when periodic.
double grid_height_cap(const Params& p);
/// The largest speed [d/t_g] a restored or continued state may hold when its highest centre is at
/// `top`: far above what the drive and a fall from `top` give (a forged 10^300 would carry a
/// particle out of every range before its next event). Spins: 10^3 times this, in 1/t_g.
double speed_bound(const Params& p, double top);
/// A sphere's moment of inertia I = q m a² [m d²] (q = particles.inertia_factor, m = 1).
inline double moment_of_inertia(const Params& p) { return p.particles.inertia_factor * kRadius * kRadius; }

/// For running the configured window to its end (lfo-sim check, run, resume): refuses a t_end at
/// which double precision no longer resolves 1% of collision.tc (physics.md §5). Not part of
/// resolve(): a program that only advances part way (duration = 1e9 as "open-ended") may.
void check_time_resolution(const Params& p);

std::string_view to_string(SideBoundary b);
std::string_view to_string(ZBoundary b);
std::string_view to_string(DriveShape s);
std::string_view to_string(TcTangential t);
std::string_view to_string(InitKind k);
std::string_view to_string(NeighbourSearch n);

}  // namespace lfo::sim
