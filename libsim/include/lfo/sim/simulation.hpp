// The event-driven simulation of rough inelastic hard spheres in a vibrated box (physics.md §9).
//
// The loop pops the earliest event, checks it, advances the particles taking part (lazy update),
// applies the collision rule and re-predicts; it holds no physics formula itself — those live in
// drive.hpp, kinematics.hpp, predict.hpp and collide.hpp.
//
// State: structure of arrays, indices not pointers; one event per particle in a tournament-tree
// calendar (calendar.hpp); invalidation by per-particle collision counters; cells at least one
// diameter wide that grow upwards with the column. No virtual call or heap allocation per event.
//
// Frames and units: lab frame, z = 0 at the mean floor position; d = m = 1; times in t_g.
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string_view>
#include <vector>

#include "lfo/sim/calendar.hpp"
#include "lfo/sim/collide.hpp"
#include "lfo/sim/drive.hpp"
#include "lfo/sim/engine/cell_grid.hpp"
#include "lfo/sim/io/sections.hpp"
#include "lfo/sim/lattice.hpp"
#include "lfo/sim/params.hpp"
#include "lfo/sim/vec3.hpp"

namespace lfo::sim {

/// Kinds of events, counted in one place (Simulation::step).
enum class EventType : std::uint8_t {
  none = 0,
  pair,           ///< sphere–sphere collision
  floor,          ///< sphere–floor collision
  side_wall,      ///< sphere–side-wall collision
  cell,           ///< cell crossing (engine.neighbours = "cells")
  neighbour_list, ///< a particle moved shell/2 from its list centre: renew its list (engine.neighbours = "lists")
  floor_recheck,  ///< sine floor: no root before the search horizon; search again
  segment,        ///< global: start of a bi-parabolic half-period segment
  sample,         ///< global: a sample time
  invalid,        ///< a popped pair event whose partner collided since the prediction
  release,        ///< global (sine floor, engine.riding): the floor starts to fall away faster than g; every rider leaves
  ride_recheck,   ///< engine.riding: a free particle's search against a rider ran out of steps; search again
  count
};
inline constexpr std::size_t kEventTypes = static_cast<std::size_t>(EventType::count);
std::string_view to_string(EventType t);

/// The engine's heap memory by part [bytes] (Simulation::memory_use).
struct MemoryUse {
  std::size_t kinematics = 0;   ///< positions, velocities, local times (64 B a particle)
  std::size_t bookkeeping = 0;  ///< predicted events, collision counters, TC clocks, renumbering maps
  std::size_t spins = 0;        ///< angular velocities
  std::size_t lists = 0;        ///< neighbour lists and their centres
  std::size_t cells = 0;        ///< the cell grid
  std::size_t calendar = 0;     ///< the event calendar
  std::size_t riding = 0;       ///< riders' flags, offsets and scratch
  std::size_t total() const { return kinematics + bookkeeping + spins + lists + cells + calendar + riding; }
};

/// Energy bookkeeping (physics.md §4.5, §9.5): E(t) − E(0) = wall_work − dissipation + guard_work.
struct EnergyBudget {
  double initial = 0.0;      ///< E(0) = Σ ½ m v² + ½ I w² + m g z
  double wall_work = 0.0;    ///< Σ v_w Δp_z over wall contacts (work done by the moving box)
  double dissipation = 0.0;  ///< Σ −ΔE in the contact frames (≥ 0)
  double guard_work = 0.0;   ///< energy added by the resting-contact guard (physics.md §3.3)
};

/// Running statistics of a simulation: counters and sums over events since t = 0. The engine
/// knows no measured window; the observers (observe/) take what they need at their samples.
struct Statistics {
  std::array<std::uint64_t, kEventTypes> events_by_type{};
  std::uint64_t events = 0;           ///< every popped event, invalid ones included
  std::uint64_t pair_collisions = 0;  ///< with an impulse
  std::uint64_t floor_collisions = 0;
  std::uint64_t side_wall_collisions = 0;
  std::uint64_t tc_elastic = 0;        ///< collisions made elastic by the TC model
  std::uint64_t sliding = 0;           ///< collisions in the Coulomb (sliding) regime
  std::uint64_t pair_misses = 0;       ///< popped pair events no longer approaching (no impulse)
  std::uint64_t resting_guard = 0;     ///< physics.md §3.3 resting-contact guard firings
  std::uint64_t recollision_guard = 0; ///< physics.md §3.1 re-collision guard rejections
  std::uint64_t sine_iterations = 0;   ///< conservative-advancement steps of the sine floor search
  // Riding (engine.riding; docs/engine.md, "Riding"): particles that started to ride, riders woken by a
  // strike or by the floor falling away, gentle strikes met by a rider as part of the floor (also
  // counted in pair_collisions), and the conservative-advancement steps of free–rider searches.
  std::uint64_t rides = 0, ride_wakes = 0, ride_absorbed = 0, ride_iterations = 0;
  double max_overlap = 0.0;            ///< largest overlap seen at a collision [d]
  EnergyBudget energy;
  /// Vertical momentum the walls gave the particles since t = 0 [m d/t_g]: the floor's (its
  /// collisions and resting guard) and the side walls' (friction of the moving box). Their rate,
  /// per base area, is the bottom stress σ_b(t) of physics.md §7.1 (observe/floor_stress.hpp).
  double floor_impulse = 0.0, side_impulse = 0.0;
  /// Σ r_ij·Δp over every pair collision since t = 0 (the collisional pressure, physics.md T5;
  /// observe/moments.hpp takes its change over the measured window).
  double virial = 0.0;
  /// Energy tallies by height (output.heat_flux; empty otherwise), lab frame, on the planes
  /// z_p = heat_origin + p·heat_bin (p ≥ 0) and the bins between them [m d²/t_g²], since t = 0:
  ///  * heat_transfer[p]: Σ over pair collisions whose centres lie on either side of plane p of the
  ///    energy (½mv² + ½Iw²) carried upward across it, (ΔE_upper − ΔE_lower)/2, the collision's
  ///    loss split evenly (the Irving–Kirkwood collisional transfer);
  ///  * heat_sink[p]: the energy the grains lost in bin [z_p, z_{p+1}): pair collisions' losses at
  ///    their contact's height, and every wall collision's −ΔE at the particle's centre (the floor's
  ///    input counts negative). The resting guard's rare kicks are not tallied.
  ///  * heat_crossing[p]: Σ over the particles' free flights of the energy they carried across plane
  ///    p, + upward, − downward (exact: each crossing at its own v_z); heat_crossing_rotational its
  ///    ½Iw² part. A flight is booked when the particle is next advanced (at its next event).
  std::vector<double> heat_transfer, heat_sink, heat_crossing, heat_crossing_rotational;
  double heat_bin = 0.0, heat_origin = 0.0;

  std::uint64_t collisions() const { return pair_collisions + floor_collisions + side_wall_collisions; }
};

class Simulation {
 public:
  /// Builds the initial state of `p` (lattice.hpp) and predicts every event.
  explicit Simulation(const Params& p);
  /// The lowest plane of the heat-flux tallies (Statistics::heat_origin): on the profiles' bin
  /// grid, a bin below the floor's lowest point. The tallies and their observer share it.
  static double heat_flux_origin(const Params& p) {
    return p.output.profile_bin * std::floor(-(p.drive.amplitude + 1.0) / p.output.profile_bin);
  }
  /// Starts from given particle states at time t0 (tests, restarts).
  Simulation(const Params& p, const ParticleStates& state, double t0 = 0.0);

  /// Processes every event with time ≤ t; afterwards the state is viewed at t. With `stop`, the
  /// flag is read every 4096 events and, once set, the call returns at that event (time() < t):
  /// a signal is honoured within milliseconds however long the slice. Stopping between two
  /// events leaves a state from which a checkpoint resumes bit for bit.
  void advance_to(double t, const std::atomic<bool>* stop = nullptr);
  /// Runs to the end of the configured run (transient + window).
  void run() { advance_to(params_.derived.t_end); }

  double time() const { return now_; }
  std::size_t size() const { return k_.size(); }
  const Params& params() const { return params_; }
  const Drive& drive() const { return drive_; }
  /// The counters and sums since t = 0, at time(): the floor's work on the riders and the
  /// momentum it gives them are booked when a particle starts or stops riding and added here for
  /// the time since, so that they do not depend on how a run is sliced.
  Statistics statistics() const;
  /// Particles riding with the floor now (engine.riding).
  std::uint32_t riders() const { return n_riders_; }

  // Read-only view at time() of particle i (its index in the initial state): positions
  // extrapolated by free flight, stored state untouched.
  Vec3 position(std::size_t i) const { return pos_at(slot_of_[i]); }
  Vec3 velocity(std::size_t i) const { return vel_at(slot_of_[i]); }
  Vec3 angular_velocity(std::size_t i) const { return w_[slot_of_[i]]; }
  WallState wall() const;
  /// Σ ½ m v² + ½ I w² + m g z at time().
  double total_energy() const;
  /// Largest overlap between any two particles, or of a particle with a wall, at time() [d].
  double max_overlap_now() const;

  /// Called at every sample time (after the transient), with the state viewed at that time.
  using SampleHook = std::function<void(const Simulation&)>;
  void on_sample(SampleHook hook) { sample_hook_ = std::move(hook); }

  /// The complete dynamic state, for checkpoints: restoring it into a Simulation built from the
  /// same parameters continues the run bit for bit.
  /// Written as named sections (io/sections.hpp, "engine.*"), one array per field.
  void save_state(io::SectionWriter& w) const;
  void restore_state(const io::SectionReader& r);
  /// Samples taken so far (the index of the next one).
  std::int64_t samples_taken() const { return sample_k_; }
  /// The largest speed a state of this run may hold [d/t_g] (params.hpp speed_bound, for the
  /// grid's current top): what a restored state and the observers' sums are checked against.
  double speed_limit() const;

  /// Heap memory held by the engine's state [bytes] (particles, lists, cells, calendar), in all
  /// and by part (bench/ reports both per particle).
  std::size_t memory_bytes() const;
  MemoryUse memory_use() const;

  /// The next event's time (tests and progress reports).
  double next_event_time() const { return calendar_.top_time(); }

 private:
  struct ParticleEvent {
    EventType type = EventType::none;
    std::uint8_t face = 0;            ///< side wall or cell face: 0 −x, 1 +x, 2 −y, 3 +y, 4 −z, 5 +z
    std::int32_t partner = -1;        ///< pair partner
    std::uint32_t partner_ncoll = 0;  ///< partner's collision counter at prediction time
  };

  void init(const ParticleStates& state, double t0);
  // Internal indices: particles are renumbered now and then so that neighbours in space are
  // neighbours in memory (reorder); id_ maps internal → initial index, slot_of_ the inverse.
  Vec3 pos_at(std::uint32_t n) const;
  Vec3 vel_at(std::uint32_t n) const;
  void reorder();
  void step();
  void predict(std::uint32_t i);
  void repredict_invalid(std::uint32_t i);
  double predict_floor(std::uint32_t i, const Vec3& ri, const Vec3& vi, double horizon);
  void advance_particle(std::uint32_t i);
  void process_pair(std::uint32_t i);
  /// A wall contact: the floor (face 4) or a side wall (0 −x, 1 +x, 2 −y, 3 +y).
  void process_wall(std::uint32_t i, std::uint8_t face);
  void process_cell(std::uint32_t i, std::uint8_t face);
  void process_neighbour_list(std::uint32_t i);
  void setup_lists();
  std::uint32_t find_neighbours(std::uint32_t i);
  void build_list(std::uint32_t i);
  /// The entry by which neighbour j (of entry e in i's list) sees i: the opposite image, c ↦ 26 − c.
  static std::uint32_t mirror(std::uint32_t e, std::uint32_t i) { return i | (26u - (e >> kImageShift)) << kImageShift; }
  static constexpr unsigned kImageShift = 26;
  static constexpr std::uint32_t kIndexMask = (1u << kImageShift) - 1;
  void list_add(std::uint32_t i, std::uint32_t entry);
  /// Starts loading the kinematic records of i's list (a hint: they are read soon after).
  void prefetch_neighbours(std::uint32_t i) const {
    const std::uint32_t* list = &list_[static_cast<std::size_t>(i) * cap_];
    for (std::uint32_t k = 0, n = k_[i].list_count; k < n; ++k) __builtin_prefetch(&k_[list[k] & kIndexMask]);
  }
  void list_remove(std::uint32_t i, std::uint32_t j);
  void grow_list_capacity();
  void fit_list_capacity();
  void relayout_lists(std::uint32_t cap);
  void process_segment();
  void process_sample();
  /// Renews i's neighbour list about a list centre at r (lists mode), appending to `added` (if
  /// given) the neighbours new to it.
  void renew_list(std::uint32_t i, const Vec3& r, std::vector<std::uint32_t>* added = nullptr);
  void collide_free_pair(std::uint32_t i, std::uint32_t j, bool predict_j_on_miss);

  // Riding (engine.riding; engine/riding.cpp, docs/engine.md "Riding") [PROPOSAL].
  bool is_rider(std::uint32_t i) const { return riding_on_ && riding_[i] != 0; }
  /// A rider's position at t: its floor-frame offset carried by the floor.
  Vec3 rider_position(std::uint32_t i, double t) const {
    return Vec3{ride_[i].x, ride_[i].y, drive_.at(t).z + ride_[i].z};
  }
  /// Whether i, just advanced to now, could rest on the floor or on riders: the floor presses up
  /// (g + a_w > 0) and i moves slower than ride_speed relative to it.
  bool slow_on_pressing_floor(std::uint32_t i) const;
  bool try_ride(std::uint32_t i);
  /// After a collision of i at now whose previous collision came at `t_prev`: if that was now too
  /// and i is slow and touches a rider, it is held without play (its contacts would recur at this
  /// instant for ever) and rides. Returns whether it does.
  bool caged_ride(std::uint32_t i, double t_prev);
  bool supported(std::uint32_t i);
  void start_riding(std::uint32_t i);
  void wake(std::uint32_t i);
  void release_riders();
  void process_release();
  double next_release_time(double t) const;
  void predict_rider(std::uint32_t i);
  void process_rider_contact(std::uint32_t i, std::uint32_t j);
  void book_riders();
  /// The floor's work on the riders and the momentum it gave them since the last booking.
  void pending_riding(double& work, double& impulse) const;
  void record_contact(std::uint32_t i, const Impulse& imp);
  void check_particle(std::uint32_t i) const;
  void validate_restored(const std::vector<double>& times) const;
  void validate_schedule(const std::vector<double>& times) const;
  void validate_statistics() const;

  // Cells (physics.md §9.2; engine/cell_grid.hpp).
  void cell_setup();
  /// Gap between a centre at r and side wall `face` (0 x = a, 1 x = l_x − a, 2 y = a, 3 y = l_y − a).
  double side_gap(std::uint8_t face, const Vec3& r) const {
    return face == 0 ? r.x - 0.5 : face == 1 ? grid_.Lx - 0.5 - r.x : face == 2 ? r.y - 0.5 : grid_.Ly - 0.5 - r.y;
  }
  /// a − b between two centres, by the minimum image on periodic axes.
  /// (Defined in engine/engine_detail.hpp.)
  Vec3 separation(const Vec3& a, const Vec3& b) const;
  /// Brings a position back into the box on periodic axes (an exact shift by L).
  void wrap_into_box(Vec3& r) const {
    if (grid_.px) r.x -= r.x >= grid_.Lx ? grid_.Lx : r.x < 0.0 ? -grid_.Lx : 0.0;
    if (grid_.py) r.y -= r.y >= grid_.Ly ? grid_.Ly : r.y < 0.0 ? -grid_.Ly : 0.0;
    if (grid_.pz) r.z -= r.z >= grid_.Lz ? grid_.Lz : r.z < 0.0 ? -grid_.Lz : 0.0;
  }
  bool floor_candidate(std::uint32_t i) const {
    return has_floor_ && (lists_ ? R_[i].z <= floor_reach_ : grid_.cz[i] <= floor_rows_);
  }

  Params params_;
  Drive drive_;
  double g_ = 1.0;
  double inertia_ = 0.1;  ///< I = q m a²
  CollisionLaw pair_law_, wall_law_;
  double eps_v_ = 1e-12;
  bool has_floor_ = true;

  /// The hot part of a particle's state, one cache line: position and velocity at local time t,
  /// and what every prediction of the particle reads with them: its last partner (the
  /// re-collision guard) and its neighbour-list length. (The pair kernel reads a neighbour's
  /// record as two 32-byte halves and ignores the last word.)
  struct alignas(64) Kinematics {
    Vec3 r;
    double t = 0.0;
    Vec3 v;
    std::int32_t last_partner = -1;  ///< particle index, or kFloorPartner / kWallPartner − face
    std::uint32_t list_count = 0;    ///< entries in the neighbour list (lists mode)
  };

  // Particle state (structure of arrays), valid at each particle's own time k_[i].t.
  std::vector<Kinematics> k_;
  /// Collision counters, which validate the pair events predicted with them. A compact array of
  /// their own (4 bytes a particle: it stays in cache up to N ~ 10⁵), because every popped pair
  /// event checks its partner's before anything else is known: a cache miss there would stall the
  /// loop. 32 bits: a stale event would pass only if its partner collided exactly 2³² times
  /// before it was popped.
  std::vector<std::uint32_t> ncoll_;
  /// TC clock (physics.md §5): time of each particle's last collision. Kept only when something
  /// reads it (clock_: t_c > 0 for pairs or walls, or riding, whose caged rule asks whether a
  /// collision came at the same instant); empty otherwise, and −inf in checkpoints.
  std::vector<double> t_last_;
  bool clock_ = true;
  std::vector<Vec3> w_;
  std::vector<std::uint32_t> id_, slot_of_;
  std::uint64_t next_reorder_ = 0;  ///< pair-collision count of the next renumbering
  /// A particle's event bookkeeping, half a cache line (read and written together at its events).
  struct alignas(32) Book {
    ParticleEvent ev;   ///< the earliest event (its time is the calendar's)
    /// Second-earliest candidate and its time (lists mode): an invalidated pair event then needs
    /// only that one pair re-predicted, not the whole neighbourhood. NaN: unknown.
    ParticleEvent ev2;
    double t2 = std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<Book> book_;

  // Neighbour lists (engine.neighbours = "lists"): centres R, flat lists of capacity cap_.
  bool lists_ = true;
  double shell_ = 0.3;
  double list_radius2_ = 1.69;  ///< (1 + shell)²
  double floor_reach_ = 0.0;    ///< list centres at or below this height may reach the floor
  std::vector<Vec3> R_;
  /// A list entry holds the neighbour's index in its low kImageShift bits and, above them, the code
  /// (s_x + 1) + 3 (s_y + 1) + 9 (s_z + 1) of its periodic image s: r_ij = r_i − r_j − image_[code].
  /// The image is fixed from the list centres at the renewal (a particle's position is wrapped
  /// only then), so a prediction needs no minimum-image test.
  std::vector<std::uint32_t> list_;
  std::vector<std::uint32_t> candidates_, old_list_;  ///< find_neighbours' and renewals' scratch
  /// The 27 image shifts (x, y, z, 0), 4 doubles apart for the 4-wide pair kernel.
  alignas(32) std::array<double, 4 * 27> image_{};
  /// The last partner as a particle index for the re-collision guard (~0u: a wall or none).
  static std::uint32_t last_index(std::int32_t last_partner) {
    return last_partner >= 0 ? static_cast<std::uint32_t>(last_partner) : ~0u;
  }
  bool avx_ = false;  ///< the 4-wide pair kernel (CPU with AVX, unless LFO_SIMD=off)
  std::uint32_t cap_ = 32;  ///< list capacity, a multiple of 4 (the pair kernel reads whole blocks of 4)
  bool initial_build_ = false;

  // Cells (indexed by list centres in "lists" mode, by current positions in "cells" mode).
  engine::CellGrid grid_;
  std::int32_t floor_rows_ = 0;  ///< rows 0..floor_rows_ can reach the floor

  // Riding: a rider's kinematic record is hidden from the pair kernel (a NaN position, which no
  // contact test passes); its state is a flag and its x, y and floor-frame height z' = z − z_w.
  /// output.heat_flux: tallies the energy exchanged at each collision by height (Statistics::heat_*).
  bool heat_on_ = false;
  void tally_pair_heat(std::uint32_t i, std::uint32_t j, double dEi, double dEj);
  void tally_sink(double z, double dE);
  void tally_crossings(double z0, const Vec3& v0, double tau, const Vec3& w);
  double sphere_energy(const Vec3& v, const Vec3& w) const { return 0.5 * (dot(v, v) + inertia_ * dot(w, w)); }
  bool riding_on_ = false;
  std::vector<std::uint8_t> riding_;
  std::vector<Vec3> ride_;  ///< riders' offsets from the floor; empty unless riding_on_
  std::uint32_t n_riders_ = 0;
  double ride_book_t_ = 0.0;  ///< time up to which the floor's work on the riders is booked
  std::vector<Vec3> support_normals_;  ///< supported()'s scratch (no allocation per event)
  std::vector<std::uint32_t> added_;   ///< a rider's renewal's scratch: neighbours new to its list

  Calendar calendar_;
  Calendar::Kind calendar_kind_ = Calendar::Kind::automatic;
  double now_ = 0.0;
  std::int64_t segment_ = 0;   ///< bi-parabolic half-period counter
  std::int64_t sample_k_ = 0;  ///< index of the next sample
  double zeno_time_ = -1.0;
  std::uint64_t zeno_count_ = 0;
  Statistics stats_;
  SampleHook sample_hook_;
};

}  // namespace lfo::sim
