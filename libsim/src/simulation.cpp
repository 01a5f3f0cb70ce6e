#include "lfo/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>
#include <stdexcept>
#include <string>

#include "lfo/sim/kinematics.hpp"
#include "lfo/sim/predict.hpp"
#include "engine/engine_detail.hpp"
#include "pair_kernel.hpp"

namespace lfo::sim {
using namespace engine_detail;
using detail::TopTwo;

std::string_view to_string(EventType t) {
  switch (t) {
    case EventType::none: return "none";
    case EventType::pair: return "pair";
    case EventType::floor: return "floor";
    case EventType::side_wall: return "side_wall";
    case EventType::cell: return "cell";
    case EventType::neighbour_list: return "neighbour_list";
    case EventType::floor_recheck: return "floor_recheck";
    case EventType::segment: return "segment";
    case EventType::sample: return "sample";
    case EventType::invalid: return "invalid";
    case EventType::release: return "release";
    case EventType::ride_recheck: return "ride_recheck";
    case EventType::count: break;
  }
  return "?";
}

Simulation::Simulation(const Params& p) : Simulation(p, initial_state(p), 0.0) {}

Simulation::Simulation(const Params& p, const ParticleStates& state, double t0) : params_(p) {
  resolve(params_);
  init(state, t0);
}

void Simulation::init(const ParticleStates& state, double t0) {
  const Params& p = params_;
  drive_ = Drive(p.drive.shape, p.drive.amplitude, p.derived.omega);
  g_ = p.gravity.g;
  inertia_ = moment_of_inertia(p);
  pair_law_ = {p.collision.e_n, p.collision.beta0, p.collision.mu, p.particles.inertia_factor, p.particles.rough};
  wall_law_ = {p.wall_collision.e_n, p.wall_collision.beta0, p.wall_collision.mu, p.particles.inertia_factor,
               p.particles.rough};
  has_floor_ = p.box.z == ZBoundary::open;
  lists_ = p.engine.neighbours == NeighbourSearch::lists;
  shell_ = p.engine.neighbour_shell;
  list_radius2_ = (1.0 + shell_) * (1.0 + shell_);
  // Velocity scale of the re-collision guard (physics.md §3.1): 1e-12 × a typical speed.
  eps_v_ = 1e-12 * std::max({1.0, drive_.max_speed(), std::sqrt(p.init.temperature)});

  const std::size_t n = state.r.size();
  if (n == 0 || state.v.size() != n || state.w.size() != n) throw std::invalid_argument("Simulation: inconsistent particle states");
  if (n >= static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) - kGlobalSlots)
    throw std::invalid_argument("Simulation: too many particles");
  if (lists_ && n > kIndexMask)
    throw std::invalid_argument("Simulation: at most " + std::to_string(kIndexMask) +
                                " particles with engine.neighbours = \"lists\" (use \"cells\")");
  k_.assign(n, Kinematics{});
  for (std::size_t i = 0; i < n; ++i) k_[i] = Kinematics{state.r[i], t0, state.v[i]};
  ncoll_.assign(n, 0);
  w_ = state.w;
  book_.assign(n, Book{});
  id_.resize(n);
  slot_of_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) id_[i] = slot_of_[i] = i;
  now_ = t0;
  segment_ = drive_.moving() ? drive_.segment_index(t0) : 0;
  riding_on_ = p.engine.riding && lists_ && has_floor_;
  riding_.assign(n, 0);
  clock_ = p.collision.t_c > 0.0 || p.wall_collision.t_c > 0.0 || riding_on_;
  t_last_.assign(clock_ ? n : 0, -std::numeric_limits<double>::infinity());
  ride_.assign(riding_on_ ? n : 0, Vec3{});  // a rider's offset: only with riding (24 B per particle)
  n_riders_ = 0;
  ride_book_t_ = t0;
  cell_setup();

  stats_ = Statistics{};
  stats_.energy.initial = total_energy();
  heat_on_ = p.output.heat_flux;
  if (heat_on_) {  // planes on the profiles' bin grid, from a bin below the floor's lowest point
    stats_.heat_bin = p.output.profile_bin;
    stats_.heat_origin = heat_flux_origin(p);
  }
  // The calendar's structure follows N (calendar.hpp); LFO_CALENDAR = "tree" or "horizon" forces
  // one (tests compare the two: the events' order, and so the bits, are the same).
  const char* kind = std::getenv("LFO_CALENDAR");
  calendar_kind_ = kind && std::string_view(kind) == "tree"      ? Calendar::Kind::tree
                   : kind && std::string_view(kind) == "horizon" ? Calendar::Kind::horizon
                                                                 : Calendar::Kind::automatic;
  calendar_.reset(static_cast<std::uint32_t>(n) + kGlobalSlots, calendar_kind_);
  if (drive_.shape() == DriveShape::biparabolic) calendar_.set(kSegmentSlot, drive_.segment_start(segment_ + 1));
  // The sine floor has no segment events: with riding, its slot holds the riders' release times.
  if (drive_.shape() == DriveShape::sine && riding_on_) calendar_.set(kSegmentSlot, next_release_time(t0));
  sample_k_ = 0;
  const double t_first = p.derived.transient;
  while (sample_k_ < p.derived.samples && t_first + static_cast<double>(sample_k_) * p.derived.sample_interval < t0)
    ++sample_k_;
  if (sample_k_ < p.derived.samples)
    calendar_.set(kSampleSlot, t_first + static_cast<double>(sample_k_) * p.derived.sample_interval);
  reorder();  // start with neighbours in space next to each other in memory
  for (std::uint32_t i = 0; i < n; ++i) predict(i);
}

// ---------------------------------------------------------------------------------------------
// Cells (physics.md §9.2): at least engine.cell_size wide, covering the centre ranges
// [a, l − a] between walls or [0, l) when periodic; in an open box layers start at the lowest
// possible centre Z0 = −A + a and grow on demand.
// ---------------------------------------------------------------------------------------------
void Simulation::cell_setup() {
  const Params& p = params_;
  // Lists: cells hold list centres and must be one list diameter wide (1 + shell).
  const double cs = lists_ ? std::max(p.engine.cell_size, 1.0 + shell_) : p.engine.cell_size;
  const engine::GridBox box{p.box.lx, p.box.ly, p.box.lz, p.box.x == SideBoundary::periodic, p.box.y == SideBoundary::periodic,
                            p.box.z == ZBoundary::periodic};
  const std::size_t n = k_.size();
  grid_.setup(box, cs, -drive_.amplitude() + kRadius, n);
  if (!box.pz) {
    // Centres (list centres within shell/2) that can reach the highest floor position A + a.
    floor_reach_ = drive_.amplitude() + kRadius + (lists_ ? 0.5 * shell_ : 0.0);
    floor_rows_ = static_cast<std::int32_t>(std::ceil((floor_reach_ - grid_.oz) / grid_.hz));
  }
  std::int32_t top = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (box.px) k_[i].r.x -= box.lx * std::floor(k_[i].r.x / box.lx);
    if (box.py) k_[i].r.y -= box.ly * std::floor(k_[i].r.y / box.ly);
    if (box.pz) k_[i].r.z -= box.lz * std::floor(k_[i].r.z / box.lz);
    grid_.locate(i, k_[i].r);
    top = std::max(top, grid_.cz[i]);
  }
  if (!box.pz) grid_.grow_layers(top + 1);
  for (std::uint32_t i = 0; i < n; ++i) grid_.insert(i);
  if (lists_) setup_lists();
}

// ---------------------------------------------------------------------------------------------
// Views
// ---------------------------------------------------------------------------------------------
Vec3 Simulation::pos_at(std::uint32_t n) const {
  return is_rider(n) ? rider_position(n, now_) : flight_position(k_[n].r, k_[n].v, now_ - k_[n].t, g_);
}
Vec3 Simulation::vel_at(std::uint32_t n) const {
  return is_rider(n) ? Vec3{0.0, 0.0, drive_.at(now_).v} : flight_velocity(k_[n].v, now_ - k_[n].t, g_);
}

WallState Simulation::wall() const {
  if (drive_.shape() == DriveShape::biparabolic) return drive_.in_segment(segment_, now_ - drive_.segment_start(segment_));
  return drive_.at(now_);
}

// ---------------------------------------------------------------------------------------------
// Prediction: the earliest event of particle i from now (physics.md §3, §9.3)
// ---------------------------------------------------------------------------------------------
void Simulation::predict(std::uint32_t i) {
  calendar_.prefetch(i + kGlobalSlots);  // the update at the end reads these nodes
  const double tau_i = now_ - k_[i].t;
  const Vec3 ri = flight_position(k_[i].r, k_[i].v, tau_i, g_);
  const Vec3 vi = flight_velocity(k_[i].v, tau_i, g_);
  // The pairs first: the earliest two of them without a branch (TopTwo), then every other
  // candidate through offer(), which keeps the earliest and the second-earliest (every candidate
  // is offered, so the second is the true runner-up: see repredict_invalid).
  TopTwo pairs;
  // One pair candidate: j's position extrapolated to now, shifted by its periodic image.
  auto consider = [&](std::int32_t j, const Vec3& rij, const Vec3& vij) {
    double tau = predict_pair(rij, vij);
    if (detail::recollision_guard(tau, static_cast<std::uint32_t>(j), last_index(k_[i].last_partner), dot(rij, vij), eps_v_))
      ++stats_.recollision_guard, tau = kNever;
    pairs.offer(tau, static_cast<std::uint32_t>(j));
  };
  if (lists_) {
    // Neighbour lists: every particle whose list centre is within 1 + shell of i's. The contact
    // times, the guard and the earliest two in list order (pair_kernel.hpp: 4 at a time with AVX).
    const std::uint32_t* list = &list_[static_cast<std::size_t>(i) * cap_];
    prefetch_neighbours(i);
    const detail::PairLoop loop{&k_[0].r.x, sizeof(Kinematics) / sizeof(double), list, k_[i].list_count, kImageShift,
                                image_.data(), now_, g_, ri, vi, last_index(k_[i].last_partner), eps_v_};
    const detail::PairBest b = avx_ ? detail::pair_best_avx(loop) : detail::pair_best_scalar(loop);
    stats_.recollision_guard += b.guarded;
    pairs.t1 = b.t1, pairs.t2 = b.t2;
    if (b.t1 < kNever) pairs.p1 = list[b.k1] & kIndexMask;
    if (b.t2 < kNever) pairs.p2 = list[b.k2] & kIndexMask;
  } else {
    // The 27 surrounding cells (fewer at walls); periodic images from the cell offset.
    grid_.for_each_neighbour(grid_.cx[i], grid_.cy[i], grid_.cz[i], [&](std::uint32_t cell, double sx, double sy, double sz, int) {
      for (std::int32_t j = grid_.head[cell]; j >= 0; j = grid_.next[j]) {
        if (static_cast<std::uint32_t>(j) == i) continue;
        const Kinematics& kj = k_[j];
        const double tau_j = now_ - kj.t;
        const Vec3 rj = flight_position(kj.r, kj.v, tau_j, g_);
        consider(j, Vec3{ri.x - rj.x - sx, ri.y - rj.y - sy, ri.z - rj.z - sz}, vi - flight_velocity(kj.v, tau_j, g_));
      }
    });
  }
  double best = pairs.t1, second = pairs.t2;
  ParticleEvent ev, ev2;
  auto pair_event = [&](std::uint32_t j) { return ParticleEvent{EventType::pair, 0, static_cast<std::int32_t>(j), ncoll_[j]}; };
  if (best < kNever) ev = pair_event(pairs.p1);
  if (second < kNever) ev2 = pair_event(pairs.p2);
  auto offer = [&](double tau, const ParticleEvent& e) {
    if (tau < best) {
      second = best, ev2 = ev;
      best = tau, ev = e;
    } else if (tau < second) {
      second = tau, ev2 = e;
    }
  };

  // Side walls (physics.md §3.5): from the boundary cells, or always with lists (four divisions).
  // The gap's rate is the velocity component along the wall's inward normal.
  const bool at_wall[4] = {!grid_.px && (lists_ || grid_.cx[i] == 0), !grid_.px && (lists_ || grid_.cx[i] == grid_.nx - 1),
                           !grid_.py && (lists_ || grid_.cy[i] == 0), !grid_.py && (lists_ || grid_.cy[i] == grid_.ny - 1)};
  const double rate[4] = {vi.x, -vi.x, vi.y, -vi.y};
  for (std::uint8_t face = 0; face < 4; ++face)
    if (at_wall[face]) offer(predict_linear(side_gap(face, ri), rate[face]), {EventType::side_wall, face, -1, 0});

  if (lists_) {
    // Neighbour-list renewal (predict.hpp): when i may have moved shell/2 from its list centre.
    const double tau = list_renewal_time(ri - R_[i], vi, 0.5 * shell_, g_);
    offer(tau, {EventType::neighbour_list, 0, -1, 0});
  } else {
    // Cell crossings (physics.md §3.6; engine/cell_grid.hpp).
    grid_.offer_crossings(i, ri, vi, g_, [&](double tau, std::uint8_t face) { offer(tau, {EventType::cell, face, -1, 0}); });
  }

  // Floor (physics.md §3.3, §3.4), only for particles in rows that can reach it.
  if (floor_candidate(i)) {
    const double horizon = std::min(second, drive_.period());
    const double tau = predict_floor(i, ri, vi, horizon);
    if (tau != kNever) {
      offer(tau, {EventType::floor, 0, -1, 0});
    } else if (drive_.shape() == DriveShape::sine) {
      // The sine search stopped at its horizon without a root: search again from there (a
      // recheck stands in for the unknown later root, so `second` stays a true lower bound).
      offer(horizon, {EventType::floor_recheck, 0, -1, 0});
    }
  }

  // Riders (engine.riding) are hidden from the pair kernel: each rider neighbour is searched here,
  // up to the earliest event so far (so the runner-up is then unknown).
  bool runner_up_known = true;
  if (n_riders_ > 0) [[unlikely]] {
    const std::uint32_t* list = &list_[static_cast<std::size_t>(i) * cap_];
    for (std::uint32_t k = 0, n = k_[i].list_count; k < n; ++k) {
      const std::uint32_t j = list[k] & kIndexMask;
      if (!riding_[j]) continue;
      const double* s = &image_[4 * static_cast<std::size_t>(list[k] >> kImageShift)];
      const Vec3 rider{ride_[j].x + s[0], ride_[j].y + s[1], ride_[j].z + s[2]};
      const RiderContact c = predict_rider_contact(drive_, now_, ri, vi, g_, rider, best, eps_v_);
      stats_.ride_iterations += static_cast<std::uint64_t>(c.iterations);
      runner_up_known = false;
      if (c.exhausted) offer(c.tau, {EventType::ride_recheck, 0, -1, 0});
      else if (c.tau < kNever) offer(c.tau, pair_event(j));
    }
  }

  book_[i].ev = ev;
  book_[i].ev2 = ev2;
  book_[i].t2 = runner_up_known ? now_ + second : std::numeric_limits<double>::quiet_NaN();
  calendar_.set(i + kGlobalSlots, now_ + best);
}

void Simulation::repredict_invalid(std::uint32_t i) {
  // i's pair event with j is stale because j collided since. Every other candidate of i is
  // unchanged or, if its partner changed too, was re-offered by that partner's own prediction,
  // so i's next event is the earlier of its runner-up and the re-predicted pair (i, j) —
  // provided the runner-up is known and still valid (lists mode only: cells need the image
  // from the cell offset, physics.md §9.2).
  calendar_.prefetch(i + kGlobalSlots);
  const ParticleEvent second = book_[i].ev2;
  const double t2 = book_[i].t2;
  const bool known = lists_ && !std::isnan(t2) && !is_rider(static_cast<std::uint32_t>(book_[i].ev.partner)) &&
                     (second.type != EventType::pair || ncoll_[second.partner] == second.partner_ncoll);
  if (!known) {
    predict(i);
    return;
  }
  const auto j = static_cast<std::uint32_t>(book_[i].ev.partner);
  const Kinematics &ki = k_[i], &kj = k_[j];
  const double tau_i = now_ - ki.t, tau_j = now_ - kj.t;
  const Vec3 ri = flight_position(ki.r, ki.v, tau_i, g_), rj = flight_position(kj.r, kj.v, tau_j, g_);
  const Vec3 rij = separation(ri, rj);
  const Vec3 vij = flight_velocity(ki.v, tau_i, g_) - flight_velocity(kj.v, tau_j, g_);
  double tau = predict_pair(rij, vij);
  if (detail::recollision_guard(tau, j, last_index(k_[i].last_partner), dot(rij, vij), eps_v_)) {
    ++stats_.recollision_guard;
    tau = kNever;
  }
  if (now_ + tau < t2) {
    // The pair stays first; the runner-up is unchanged.
    book_[i].ev = {EventType::pair, 0, static_cast<std::int32_t>(j), ncoll_[j]};
    calendar_.set(i + kGlobalSlots, now_ + tau);
  } else {
    // The runner-up moves up; the new runner-up is unknown (the next invalidation re-predicts).
    book_[i].ev = second;
    book_[i].t2 = std::numeric_limits<double>::quiet_NaN();
    calendar_.set(i + kGlobalSlots, t2);
  }
}

double Simulation::predict_floor(std::uint32_t, const Vec3& ri, const Vec3& vi, double horizon) {
  switch (drive_.shape()) {
    case DriveShape::none:  // fixed floor at z = 0
      return next_event_quadratic(ri.z - kRadius, vi.z, -g_);
    case DriveShape::biparabolic: {
      const double s = now_ - drive_.segment_start(segment_);
      const WallState w = drive_.in_segment(segment_, s);
      return predict_floor_parabolic(ri.z - kRadius - w.z, vi.z - w.v, -g_ - w.a, drive_.half_period() - s);
    }
    case DriveShape::sine: {
      const SineFloorResult res =
          predict_floor_sine(drive_, now_, ri.z, vi.z, kRadius, g_, std::min(horizon, drive_.period()));
      stats_.sine_iterations += static_cast<std::uint64_t>(res.iterations);
      return res.tau;
    }
  }
  return kNever;
}

// ---------------------------------------------------------------------------------------------
// The loop
// ---------------------------------------------------------------------------------------------
void Simulation::advance_to(double t, const std::atomic<bool>* stop) {
  if (stop) {
    for (std::uint32_t n = 1; calendar_.top_time() <= t; ++n) {
      step();
      if ((n & 4095u) == 0 && stop->load(std::memory_order_relaxed)) return;
    }
  } else {
    while (calendar_.top_time() <= t) step();
  }
  if (t > now_) now_ = t;
}

void Simulation::step() {
  // Renumber every 4 N pair collisions (large systems only: below ~10³ everything is in cache).
  if (k_.size() >= 1024 && stats_.pair_collisions >= next_reorder_) {
    if (next_reorder_ > 0) reorder();
    next_reorder_ = stats_.pair_collisions + 4 * k_.size();
  }
  const std::uint32_t slot = calendar_.top();
  const double t = calendar_.top_time();
  // Zeno guard: an endless cascade of events at one instant means a bug or a resting contact
  // without the resting-contact guard; stop with a message instead of hanging.
  if (t == zeno_time_) {
    if (++zeno_count_ > kZenoLimit) {
      // Side walls a whole number of diameters apart hold a row of touching particles from wall to
      // wall with no play: a crystalline floor layer then jams and rattles without bound
      // (docs/performance.md, "a bed at rest": the 5 × 5 column settling without drive).
      auto whole = [](double l) { return std::fabs(l - std::round(l)) < 1e-9; };
      const bool jam = (!grid_.px && whole(grid_.Lx)) || (!grid_.py && whole(grid_.Ly));
      throw std::runtime_error("more than " + std::to_string(kZenoLimit) + " events at t = " + std::to_string(t) +
                               (!params_.engine.resting_guard ? ": a Zeno loop (engine.resting_guard is off: turn it on)"
                                : jam ? ": a Zeno loop, likely a jammed row: side walls a whole number of diameters apart leave a "
                                        "crystalline floor layer no play (a width off the whole number, e.g. box.lx = " +
                                            std::to_string(std::lround(grid_.Lx)) + ".01, avoids it; docs/performance.md, \"a bed at rest\")"
                                      : ": a Zeno loop that the resting-contact guard (on) does not catch: a bed at rest? (report it)"));
    }
  } else {
    zeno_time_ = t, zeno_count_ = 0;
  }
  now_ = t;
  ++stats_.events;

  if (slot < kGlobalSlots) {
    // The segment slot holds the sine floor's release times with riding (it has no segments).
    const EventType type = slot == kSampleSlot ? EventType::sample
                           : drive_.shape() == DriveShape::sine ? EventType::release
                                                                : EventType::segment;
    ++stats_.events_by_type[static_cast<std::size_t>(type)];
    if (type == EventType::segment) process_segment();
    else if (type == EventType::release) process_release();
    else process_sample();
    return;
  }
  const std::uint32_t i = slot - kGlobalSlots;
  __builtin_prefetch(&k_[i]);  // every particle event reads it: load it with the partner's
  // Look-ahead (the horizon calendar, N ≥ 2¹⁶, where each event's records miss the caches): the
  // runner-up's records start loading now, an event before they are read. A hint only.
  if (const std::uint32_t g = calendar_.next_guess(); g != kNoGuess && g >= kGlobalSlots) {
    __builtin_prefetch(&book_[g - kGlobalSlots]);
    __builtin_prefetch(&k_[g - kGlobalSlots]);
  }
  const ParticleEvent ev = book_[i].ev;
  EventType type = ev.type;
  if (type == EventType::pair && ncoll_[ev.partner] != ev.partner_ncoll) type = EventType::invalid;
  ++stats_.events_by_type[static_cast<std::size_t>(type)];  // the one place events are counted
  if (params_.engine.check_invariants) {
    check_particle(i);
    if (type == EventType::pair) check_particle(static_cast<std::uint32_t>(ev.partner));
  }
  switch (type) {
    case EventType::pair: process_pair(i); break;
    case EventType::floor: process_wall(i, kFloorFace); break;
    case EventType::side_wall: process_wall(i, ev.face); break;
    case EventType::cell: process_cell(i, ev.face); break;
    case EventType::neighbour_list: process_neighbour_list(i); break;
    case EventType::invalid: repredict_invalid(i); break;
    case EventType::floor_recheck:
    case EventType::ride_recheck:
    case EventType::none:
      predict(i);
      break;
    default: predict(i); break;
  }
}

void Simulation::advance_particle(std::uint32_t i) {
  const double tau = now_ - k_[i].t;
  if (heat_on_) tally_crossings(k_[i].r.z, k_[i].v, tau, w_[i]);
  k_[i].r = flight_position(k_[i].r, k_[i].v, tau, g_);
  k_[i].v = flight_velocity(k_[i].v, tau, g_);
  k_[i].t = now_;
}

void Simulation::record_contact(std::uint32_t i, const Impulse& imp) {
  ++ncoll_[i];
  if (clock_) t_last_[i] = now_;
  stats_.energy.dissipation += imp.dissipated;
  if (imp.sliding) ++stats_.sliding;
}

void Simulation::process_pair(std::uint32_t i) {
  const std::uint32_t j = static_cast<std::uint32_t>(book_[i].ev.partner);
  if (is_rider(j)) [[unlikely]] {
    advance_particle(i);
    process_rider_contact(i, j);
    return;
  }
  if (lists_) {
    // Both particles re-predict below: start loading their lists and j's neighbours now, so
    // that these cache misses overlap with the collision and with i's prediction.
    __builtin_prefetch(&list_[static_cast<std::size_t>(i) * cap_]);
    __builtin_prefetch(&R_[i]);  // the renewal-time prediction reads the list centres
    __builtin_prefetch(&R_[j]);
    calendar_.prefetch(j + kGlobalSlots);  // (i's: at the start of its prediction)
    if (clock_) __builtin_prefetch(&t_last_[i]), __builtin_prefetch(&t_last_[j]);  // the TC test below
    prefetch_neighbours(j);
  }
  advance_particle(i);
  advance_particle(j);
  collide_free_pair(i, j, false);
}

void Simulation::collide_free_pair(std::uint32_t i, std::uint32_t j, bool predict_j_on_miss) {
  const Vec3 rij = separation(k_[i].r, k_[j].r);
  const double dist = norm(rij);
  const Vec3 n = (1.0 / dist) * rij;  // from j to i (physics.md §4.1)
  // TC model (physics.md §5): elastic if either partner collided less than t_c ago.
  const double tc = params_.collision.t_c;
  const bool elastic = clock_ && (tc_elastic(now_, t_last_[i], tc) || tc_elastic(now_, t_last_[j], tc));
  SphereVelocity si{k_[i].v, w_[i]}, sj{k_[j].v, w_[j]};
  const Impulse imp = collide_spheres(si, sj, n, kRadius, pair_law_, elastic, params_.collision.tc_tangential);
  if (!imp.approaching) {
    // Receding at the actual positions (round-off at a grazing contact): no impulse.
    ++stats_.pair_misses;
    predict(i);
    if (predict_j_on_miss) predict(j);
    return;
  }
  if (heat_on_)
    tally_pair_heat(i, j, sphere_energy(si.v, si.w) - sphere_energy(k_[i].v, w_[i]), sphere_energy(sj.v, sj.w) - sphere_energy(k_[j].v, w_[j]));
  k_[i].v = si.v, w_[i] = si.w;
  k_[j].v = sj.v, w_[j] = sj.w;
  constexpr double kLongAgo = -std::numeric_limits<double>::infinity();
  const double ti = clock_ ? t_last_[i] : kLongAgo, tj = clock_ ? t_last_[j] : kLongAgo;  // (for the caged rule)
  record_contact(i, imp);
  record_contact(j, Impulse{});  // its dissipation is the pair's, counted once
  k_[i].last_partner = static_cast<std::int32_t>(j);
  k_[j].last_partner = static_cast<std::int32_t>(i);
  ++stats_.pair_collisions;
  if (elastic) ++stats_.tc_elastic;
  stats_.max_overlap = std::max(stats_.max_overlap, 1.0 - dist);
  stats_.virial += dot(rij, imp.dp);
  // Riding: a slow particle held without play against a rider rides (engine/riding.cpp).
  const bool i_rides = n_riders_ > 0 && caged_ride(i, ti), j_rides = n_riders_ > 0 && caged_ride(j, tj);
  if (!i_rides) predict(i);
  if (!j_rides) predict(j);
}

void Simulation::process_wall(std::uint32_t i, std::uint8_t face) {
  // The floor (face 4) and the side walls (faces 0–3) alike: every wall moves with the box,
  // v_wall = v_w ẑ, and has its inward normal (physics.md §4.4); walls carry no TC clock (§5).
  const bool floor = face == kFloorFace;
  advance_particle(i);
  const WallState w = wall();
  const bool elastic = clock_ && tc_elastic(now_, t_last_[i], params_.wall_collision.t_c);
  SphereVelocity si{k_[i].v, w_[i]};
  const Impulse imp = collide_wall(si, wall_normal(face), Vec3{0.0, 0.0, w.v}, kRadius, wall_law_, elastic,
                                   params_.wall_collision.tc_tangential);
  stats_.max_overlap = std::max(stats_.max_overlap, floor ? w.z + kRadius - k_[i].r.z : -side_gap(face, k_[i].r));
  if (imp.approaching) {
    if (heat_on_) tally_sink(k_[i].r.z, sphere_energy(si.v, si.w) - sphere_energy(k_[i].v, w_[i]));
    k_[i].v = si.v, w_[i] = si.w;
    stats_.energy.wall_work += w.v * imp.dp.z;  // physics.md §4.5: lab-frame work of the moving wall
    (floor ? stats_.floor_impulse : stats_.side_impulse) += imp.dp.z;
    ++(floor ? stats_.floor_collisions : stats_.side_wall_collisions);
    if (elastic) ++stats_.tc_elastic;
  }
  const double t_prev = clock_ ? t_last_[i] : -std::numeric_limits<double>::infinity();
  record_contact(i, imp);
  k_[i].last_partner = floor ? kFloorPartner : kWallPartner - face;
  // Riding (docs/engine.md, "Riding"): at rest on the floor, the particle rides with it from here;
  // held without play between a side wall and a rider, too.
  if (riding_on_ && (floor ? try_ride(i) : n_riders_ > 0 && caged_ride(i, t_prev))) return;
  if (floor && params_.engine.resting_guard) {
    // Resting-contact guard (collide.hpp): leave with at least u_min relative to the floor.
    const double u_min = resting_guard_speed(g_, w.a, params_.wall_collision.t_c);
    const double u = k_[i].v.z - w.v;
    if (u < u_min) {
      const double vz_new = w.v + u_min;
      stats_.energy.guard_work += 0.5 * (vz_new * vz_new - k_[i].v.z * k_[i].v.z);
      stats_.floor_impulse += vz_new - k_[i].v.z;  // m = 1
      k_[i].v.z = vz_new;
      ++stats_.resting_guard;
    }
  }
  predict(i);
}

void Simulation::tally_crossings(double z0, const Vec3& v0, double tau, const Vec3& w) {
  // The flight z(t) = z0 + v_z t − g t²/2 over (0, τ]: up through the planes in (z0, z_top], then
  // (after its apex) down through those in (z1, z_top]; each crossing carries the particle's
  // energy there, its v_z² = v_z0² − 2g(z_p − z0) (physics.md §3.1's free flight).
  if (!(tau > 0) || !std::isfinite(z0)) return;  // (a rider's hidden record has no flight)
  const double vz0 = v0.z, vz1 = vz0 - g_ * tau, z1 = z0 + vz0 * tau - 0.5 * g_ * tau * tau;
  const double z_top = vz0 > 0 && vz1 < 0 && g_ > 0 ? z0 + 0.5 * vz0 * vz0 / g_ : std::max(z0, z1);
  const double e_side = 0.5 * (v0.x * v0.x + v0.y * v0.y), e_rot = 0.5 * inertia_ * dot(w, w);
  const double b = stats_.heat_bin, o = stats_.heat_origin;
  auto planes = [&](double lo, double hi, double sign) {  // planes p with lo < z_p ≤ hi
    if (!(hi > lo)) return;
    const auto p0 = static_cast<std::int64_t>(std::floor((lo - o) / b)) + 1, p1 = static_cast<std::int64_t>(std::floor((hi - o) / b));
    if (p1 < p0 || p1 < 0) return;
    if (static_cast<std::size_t>(p1) >= stats_.heat_crossing.size())
      stats_.heat_crossing.resize(static_cast<std::size_t>(p1) + 1, 0.0), stats_.heat_crossing_rotational.resize(static_cast<std::size_t>(p1) + 1, 0.0);
    for (std::int64_t p = std::max<std::int64_t>(p0, 0); p <= p1; ++p) {
      const double zp = o + static_cast<double>(p) * b;
      const double vz2 = std::max(0.0, vz0 * vz0 - 2.0 * g_ * (zp - z0));
      stats_.heat_crossing[static_cast<std::size_t>(p)] += sign * (e_side + 0.5 * vz2 + e_rot);
      stats_.heat_crossing_rotational[static_cast<std::size_t>(p)] += sign * e_rot;
    }
  };
  planes(z0, vz0 > 0 ? z_top : z0, 1.0);   // the rising part
  planes(z1, vz1 < 0 ? z_top : z1, -1.0);  // the falling part
}

void Simulation::tally_sink(double z, double dE) {
  if (!std::isfinite(z) || !std::isfinite(dE)) return;
  const double x = (z - stats_.heat_origin) / stats_.heat_bin;
  const auto k = static_cast<std::size_t>(std::max(0.0, std::floor(x)));
  if (k >= stats_.heat_sink.size()) stats_.heat_sink.resize(k + 1, 0.0);
  stats_.heat_sink[k] -= dE;
}

void Simulation::tally_pair_heat(std::uint32_t i, std::uint32_t j, double dEi, double dEj) {
  // The lower and the upper partner (by centre height; positions are at the collision's time).
  const bool i_low = k_[i].r.z <= k_[j].r.z;
  const double z_lo = i_low ? k_[i].r.z : k_[j].r.z, z_hi = i_low ? k_[j].r.z : k_[i].r.z;
  const double up = 0.5 * ((i_low ? dEj : dEi) - (i_low ? dEi : dEj));
  // Planes strictly between the centres: p with z_lo < origin + p·bin < z_hi.
  const double b = stats_.heat_bin, o = stats_.heat_origin;
  const auto p0 = static_cast<std::int64_t>(std::floor((z_lo - o) / b)) + 1, p1 = static_cast<std::int64_t>(std::ceil((z_hi - o) / b)) - 1;
  if (p1 >= p0 && p1 >= 0) {
    if (static_cast<std::size_t>(p1) >= stats_.heat_transfer.size()) stats_.heat_transfer.resize(static_cast<std::size_t>(p1) + 1, 0.0);
    for (std::int64_t p = std::max<std::int64_t>(p0, 0); p <= p1; ++p) stats_.heat_transfer[static_cast<std::size_t>(p)] += up;
  }
  tally_sink(0.5 * (z_lo + z_hi), dEi + dEj);  // the loss, at the contact
}

void Simulation::process_cell(std::uint32_t i, std::uint8_t face) {
  // The particle moves to the neighbour through the recorded face; its cell is never recomputed
  // from the position (physics.md §3.6). The trajectory is unchanged: no counter changes.
  advance_particle(i);
  grid_.cross(i, face, k_[i].r);
  predict(i);
}

void Simulation::process_segment() {
  // physics.md §3.3 option 1: one global event per half period; floor candidates get their floor
  // prediction for the new segment when it is earlier than their current event.
  ++segment_;
  calendar_.set(kSegmentSlot, drive_.segment_start(segment_ + 1));
  // Riders leave where the floor starts to fall away faster than g (a_w = −α < −g: the start of an
  // even segment, where a resting ball lifts off, physics.md §2.1 and its table).
  if (n_riders_ > 0 && (segment_ & 1) == 0 && drive_.alpha() > g_) release_riders();
  for (std::int32_t z = 0; z <= std::min(floor_rows_, grid_.nz - 1); ++z)
    for (std::int32_t y = 0; y < grid_.ny; ++y)
      for (std::int32_t x = 0; x < grid_.nx; ++x)
        for (std::int32_t j = grid_.head[grid_.index(x, y, z)]; j >= 0; j = grid_.next[j]) {
          const auto i = static_cast<std::uint32_t>(j);
          if (!floor_candidate(i) || is_rider(i)) continue;
          const double tau_i = now_ - k_[i].t;
          const double tau = predict_floor(i, flight_position(k_[i].r, k_[i].v, tau_i, g_), flight_velocity(k_[i].v, tau_i, g_), kNever);
          const double t_floor = now_ + tau, t_best = calendar_.time(i + kGlobalSlots);
          if (t_floor < t_best) {
            book_[i].ev2 = book_[i].ev, book_[i].t2 = t_best;
            book_[i].ev = {EventType::floor, 0, -1, 0};
            calendar_.set(i + kGlobalSlots, t_floor);
          } else if (t_floor < book_[i].t2) {
            book_[i].ev2 = {EventType::floor, 0, -1, 0}, book_[i].t2 = t_floor;
          }
        }
}

void Simulation::process_sample() {
  if (sample_hook_) sample_hook_(*this);
  ++sample_k_;
  const auto& d = params_.derived;
  calendar_.set(kSampleSlot, sample_k_ < d.samples ? d.transient + static_cast<double>(sample_k_) * d.sample_interval : kNever);
}

}  // namespace lfo::sim
