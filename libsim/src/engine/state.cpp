// The engine's state as a whole (Simulation's members): checkpoints (save, restore and the
// validation of a restored state), memory, and the renumbering of particles in cell order.
#include "lfo/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/engine_detail.hpp"
#include "lfo/sim/kinematics.hpp"
#include "lfo/sim/predict.hpp"
#include "lfo/sim/io/sections.hpp"

namespace lfo::sim {
using namespace engine_detail;

void Simulation::reorder() {
  // Renumber the particles in cell order, so that the particles a prediction reads are close in
  // memory (the engine's cost per event then stays flat in N). Everything that holds an index is
  // permuted or remapped; the calendar keeps every slot's time. Deterministic: the same run
  // renumbers at the same collisions in the same way.
  const auto n = static_cast<std::uint32_t>(k_.size());
  // Cells in Morton (Z-curve) order: neighbours in all three directions stay close in memory.
  const std::vector<std::uint32_t> order = grid_.morton_order();
  std::vector<std::int32_t> newidx(n);
  for (std::uint32_t k = 0; k < n; ++k) newidx[order[k]] = static_cast<std::int32_t>(k);
  auto permute = [&](auto& v) {
    auto old = v;
    for (std::uint32_t k = 0; k < n; ++k) v[k] = old[order[k]];
  };
  std::vector<double> times(n + kGlobalSlots);
  for (std::uint32_t g = 0; g < kGlobalSlots; ++g) times[g] = calendar_.time(g);
  for (std::uint32_t k = 0; k < n; ++k) times[k + kGlobalSlots] = calendar_.time(order[k] + kGlobalSlots);
  permute(k_);
  permute(ncoll_);
  if (clock_) permute(t_last_);
  permute(w_);
  permute(book_);
  permute(id_);
  permute(riding_);
  if (!ride_.empty()) permute(ride_);
  grid_.permute(order);
  for (std::uint32_t k = 0; k < n; ++k) {
    if (k_[k].last_partner >= 0) k_[k].last_partner = newidx[k_[k].last_partner];
    if (book_[k].ev.partner >= 0) book_[k].ev.partner = newidx[book_[k].ev.partner];
    if (book_[k].ev2.partner >= 0) book_[k].ev2.partner = newidx[book_[k].ev2.partner];
    slot_of_[id_[k]] = k;
  }
  if (lists_) {
    permute(R_);
    std::vector<std::uint32_t> lists(list_.size(), 0);
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t old = order[k];
      for (std::uint32_t m = 0; m < k_[k].list_count; ++m) {
        const std::uint32_t e = list_[static_cast<std::size_t>(old) * cap_ + m];
        lists[static_cast<std::size_t>(k) * cap_ + m] = static_cast<std::uint32_t>(newidx[e & kIndexMask]) | (e & ~kIndexMask);
      }
    }
    list_.swap(lists);
    fit_list_capacity();
  }
  grid_.rebuild();
  calendar_.assign(times);
}

namespace {
/// The engine's statistics, field by field (the checkpoint's "engine.stats.*" sections): one list
/// serves save and restore.
template <class S, class F>
void statistics_fields(S& s, F&& f) {
  f("events", s.events), f("pair_collisions", s.pair_collisions), f("floor_collisions", s.floor_collisions);
  f("side_wall_collisions", s.side_wall_collisions), f("tc_elastic", s.tc_elastic), f("sliding", s.sliding);
  f("pair_misses", s.pair_misses), f("resting_guard", s.resting_guard), f("recollision_guard", s.recollision_guard);
  f("sine_iterations", s.sine_iterations), f("max_overlap", s.max_overlap), f("energy.initial", s.energy.initial);
  f("energy.wall_work", s.energy.wall_work), f("energy.dissipation", s.energy.dissipation);
  f("energy.guard_work", s.energy.guard_work), f("floor_impulse", s.floor_impulse), f("side_impulse", s.side_impulse);
  f("virial", s.virial);
}
}  // namespace

void Simulation::save_state(io::SectionWriter& w) const {
  w.put("engine.n", static_cast<std::uint64_t>(k_.size()));
  w.put("engine.now", now_), w.put("engine.segment", segment_), w.put("engine.sample_k", sample_k_);
  w.put("engine.zeno_time", zeno_time_), w.put("engine.zeno_count", zeno_count_), w.put("engine.next_reorder", next_reorder_);
  std::vector<std::uint64_t> by_type(stats_.events_by_type.begin(), stats_.events_by_type.end());
  w.put("engine.stats.events_by_type", by_type);
  statistics_fields(stats_, [&](const char* name, const auto& x) { w.put(std::string("engine.stats.") + name, x); });
  w.put("engine.r", io::member_values(k_, &Kinematics::r)), w.put("engine.t", io::member_values(k_, &Kinematics::t));
  w.put("engine.v", io::member_values(k_, &Kinematics::v)), w.put("engine.last_partner", io::member_values(k_, &Kinematics::last_partner));
  w.put("engine.list_count", io::member_values(k_, &Kinematics::list_count));
  // Without a clock the checkpoint holds −inf for every particle (the same arrays either way).
  w.put("engine.ncoll", ncoll_), w.put("engine.w", w_);
  w.put("engine.t_last", clock_ ? t_last_ : std::vector<double>(k_.size(), -std::numeric_limits<double>::infinity()));
  for (auto [name, ev] : {std::pair{"engine.event", &Book::ev}, std::pair{"engine.event2", &Book::ev2}}) {
    const std::vector<ParticleEvent> e = io::member_values(book_, ev);
    std::vector<std::uint8_t> type, face;
    for (const ParticleEvent& x : e) type.push_back(static_cast<std::uint8_t>(x.type)), face.push_back(x.face);
    w.put(std::string(name) + ".type", type), w.put(std::string(name) + ".face", face);
    w.put(std::string(name) + ".partner", io::member_values(e, &ParticleEvent::partner));
    w.put(std::string(name) + ".partner_ncoll", io::member_values(e, &ParticleEvent::partner_ncoll));
  }
  w.put("engine.event2.time", io::member_values(book_, &Book::t2));
  w.put("engine.id", id_), w.put("engine.slot_of", slot_of_), w.put("engine.list_centre", R_), w.put("engine.list", list_);
  w.put("engine.list_capacity", cap_);
  grid_.save(w);
  w.put("engine.calendar", calendar_.times());
  if (heat_on_) {  // output.heat_flux: sections of its own, so that runs without it keep their checkpoints
    w.put("engine.stats.heat_transfer", stats_.heat_transfer), w.put("engine.stats.heat_sink", stats_.heat_sink);
    w.put("engine.stats.heat_crossing", stats_.heat_crossing), w.put("engine.stats.heat_crossing_rotational", stats_.heat_crossing_rotational);
  }
  if (riding_on_) {
    // Riding (engine.riding): sections of its own, so that runs without it keep their checkpoints.
    w.put("engine.riding", riding_), w.put("engine.ride", ride_), w.put("engine.ride_book_time", ride_book_t_);
    w.put("engine.stats.rides", stats_.rides), w.put("engine.stats.ride_wakes", stats_.ride_wakes);
    w.put("engine.stats.ride_absorbed", stats_.ride_absorbed), w.put("engine.stats.ride_iterations", stats_.ride_iterations);
  }
}

void Simulation::restore_state(const io::SectionReader& r) {
  std::uint64_t n = 0;
  r.get("engine.n", n);
  if (n != k_.size()) throw std::runtime_error("checkpoint holds " + std::to_string(n) + " particles, the config " + std::to_string(k_.size()));
  r.get("engine.now", now_), r.get("engine.segment", segment_), r.get("engine.sample_k", sample_k_);
  r.get("engine.zeno_time", zeno_time_), r.get("engine.zeno_count", zeno_count_), r.get("engine.next_reorder", next_reorder_);
  std::vector<std::uint64_t> by_type;
  r.get("engine.stats.events_by_type", by_type);
  // (Older checkpoints count fewer types: the event types added since start at zero.)
  if (by_type.size() > kEventTypes || by_type.size() < static_cast<std::size_t>(EventType::release))
    throw std::runtime_error("checkpoint state is inconsistent: the event counts by type");
  stats_.events_by_type.fill(0);
  std::copy(by_type.begin(), by_type.end(), stats_.events_by_type.begin());
  statistics_fields(stats_, [&](const char* name, auto& x) { r.get(std::string("engine.stats.") + name, x); });
  auto restore_field = [&](const char* name, auto member) {
    std::vector<std::remove_reference_t<decltype(k_[0].*member)>> v;
    r.get(name, v);
    io::set_member_values(k_, member, v, name);
  };
  restore_field("engine.r", &Kinematics::r), restore_field("engine.t", &Kinematics::t), restore_field("engine.v", &Kinematics::v);
  restore_field("engine.last_partner", &Kinematics::last_partner), restore_field("engine.list_count", &Kinematics::list_count);
  r.get("engine.ncoll", ncoll_), r.get("engine.t_last", t_last_), r.get("engine.w", w_);
  book_.assign(n, Book{});
  for (auto [name, ev] : {std::pair{"engine.event", &Book::ev}, std::pair{"engine.event2", &Book::ev2}}) {
    std::vector<std::uint8_t> type, face;
    std::vector<std::int32_t> partner;
    std::vector<std::uint32_t> partner_ncoll;
    r.get(std::string(name) + ".type", type), r.get(std::string(name) + ".face", face);
    r.get(std::string(name) + ".partner", partner), r.get(std::string(name) + ".partner_ncoll", partner_ncoll);
    if (type.size() != n || face.size() != n || partner.size() != n || partner_ncoll.size() != n)
      throw std::runtime_error(std::string("checkpoint state is inconsistent: the sizes of ") + name);
    for (std::size_t i = 0; i < n; ++i)
      book_[i].*ev = ParticleEvent{static_cast<EventType>(type[i]), face[i], partner[i], partner_ncoll[i]};
  }
  std::vector<double> t2;
  r.get("engine.event2.time", t2);
  io::set_member_values(book_, &Book::t2, t2, "engine.event2.time");
  r.get("engine.id", id_), r.get("engine.slot_of", slot_of_), r.get("engine.list_centre", R_), r.get("engine.list", list_);
  r.get("engine.list_capacity", cap_);
  grid_.restore(r);
  if (heat_on_) {
    r.get("engine.stats.heat_transfer", stats_.heat_transfer), r.get("engine.stats.heat_sink", stats_.heat_sink);
    r.get("engine.stats.heat_crossing", stats_.heat_crossing), r.get("engine.stats.heat_crossing_rotational", stats_.heat_crossing_rotational);
    // A tally covers the heights the particles reached: far above the cell grid's top only in a
    // forged file (a flight's apex is bounded by the floor's speed; 1e7 d is generous).
    const double reach = (std::max(grid_.Lz, 0.0) + 1e7) / stats_.heat_bin + 64;
    if (static_cast<double>(stats_.heat_transfer.size()) > reach || static_cast<double>(stats_.heat_sink.size()) > reach)
      throw std::runtime_error("checkpoint state is inconsistent: the heat-flux tallies are longer than the box is high");
    if (stats_.heat_crossing.size() != stats_.heat_crossing_rotational.size() || static_cast<double>(stats_.heat_crossing.size()) > reach)
      throw std::runtime_error("checkpoint state is inconsistent: the heat-flux crossing tallies");
    for (const auto* v : {&stats_.heat_transfer, &stats_.heat_sink, &stats_.heat_crossing, &stats_.heat_crossing_rotational})
      for (double x : *v)
        if (!std::isfinite(x)) throw std::runtime_error("checkpoint state is inconsistent: a heat-flux tally is not finite");
  }
  if (riding_on_) {
    r.get("engine.riding", riding_), r.get("engine.ride", ride_), r.get("engine.ride_book_time", ride_book_t_);
    r.get("engine.stats.rides", stats_.rides), r.get("engine.stats.ride_wakes", stats_.ride_wakes);
    r.get("engine.stats.ride_absorbed", stats_.ride_absorbed), r.get("engine.stats.ride_iterations", stats_.ride_iterations);
    if (riding_.size() != n || ride_.size() != n) throw std::runtime_error("checkpoint state is inconsistent: the riders' arrays");
    n_riders_ = static_cast<std::uint32_t>(std::count_if(riding_.begin(), riding_.end(), [](std::uint8_t x) { return x != 0; }));
  }
  std::vector<double> times;
  r.get("engine.calendar", times);
  const std::size_t slots = k_.size() + kGlobalSlots;
  validate_restored(times);
  if (!clock_) std::vector<double>().swap(t_last_);  // (checked like the rest, then dropped: nothing reads it)
  times.resize(slots);
  calendar_.reset(static_cast<std::uint32_t>(slots), calendar_kind_);
  calendar_.assign(times);
}

/// Every size, index, count and number of a restored state is checked against the config before
/// the engine touches it: a forged checkpoint with a valid checksum is refused, never followed
/// out of bounds or run on garbage (issue #12.7).
void Simulation::validate_restored(const std::vector<double>& times) const {
  const std::size_t n = k_.size();
  auto bad = [](const std::string& what) { throw std::runtime_error("checkpoint state is inconsistent: " + what); };
  for (std::size_t m : {ncoll_.size(), t_last_.size(), w_.size(), book_.size(), id_.size(), slot_of_.size()})
    if (m != n) bad("an array of " + std::to_string(m) + " entries for " + std::to_string(n) + " particles");
  if (const std::string grid = grid_.validate(n); !grid.empty()) bad(grid);
  // The calendar's tree stores its leaves padded to a power of two (its horizon queue does not).
  if (times.size() < n + kGlobalSlots || times.size() > 2 * (n + kGlobalSlots) + 64)
    bad("the calendar holds " + std::to_string(times.size()) + " slots");
  if (!(std::isfinite(now_) && now_ >= 0) || segment_ < 0 || sample_k_ < 0 || sample_k_ > params_.derived.samples + 1)
    bad("clock, segment or sample counter out of range");
  if (lists_ ? (cap_ < 4 || cap_ % 4 != 0 || cap_ > n + 64 || R_.size() != n || list_.size() != n * cap_)
             : (!R_.empty() || !list_.empty()))
    bad("the neighbour lists' sizes");
  const auto particle = [n](std::int64_t j) { return j >= 0 && static_cast<std::size_t>(j) < n; };
  std::vector<char> seen(n, 0);
  if (!(ride_book_t_ <= now_) || !std::isfinite(ride_book_t_)) bad("the riders' booking time");
  for (std::size_t i = 0; i < n; ++i) {
    if (riding_[i] > 1) bad("particle " + std::to_string(i) + "'s riding flag");
    // A rider's record is hidden (a NaN position); its state is its offset from the floor.
    const bool rider = riding_[i] != 0;
    Kinematics k = k_[i];
    if (rider) {
      for (double x : {ride_[i].x, ride_[i].y, ride_[i].z})
        if (!std::isfinite(x)) bad("a non-finite rider offset of particle " + std::to_string(i));
      if (ride_[i].z < kRadius - 1e-6) bad("particle " + std::to_string(i) + " rides below the floor");
      k.r = rider_position(static_cast<std::uint32_t>(i), now_);
    }
    for (double x : {k.r.x, k.r.y, k.r.z, k.v.x, k.v.y, k.v.z, k.t, w_[i].x, w_[i].y, w_[i].z})
      if (!std::isfinite(x)) bad("a non-finite position, velocity, spin or time of particle " + std::to_string(i));
    if (k.t > now_ || !(t_last_[i] <= now_)) bad("particle " + std::to_string(i) + " has a time after the clock");
    if (!(particle(k.last_partner) || k.last_partner == -1 || k.last_partner == kFloorPartner ||
          (k.last_partner <= kWallPartner && k.last_partner > kWallPartner - 4)))
      bad("particle " + std::to_string(i) + "'s last partner");
    if (lists_ && k.list_count > cap_) bad("particle " + std::to_string(i) + "'s list count");
    if (!particle(id_[i]) || seen[id_[i]]++ || slot_of_[id_[i]] != i) bad("the particle numbering is not a permutation");
    for (const ParticleEvent* e : {&book_[i].ev, &book_[i].ev2})
      if (static_cast<std::size_t>(e->type) >= kEventTypes || e->face > 5 || !(e->partner == -1 || particle(e->partner)))
        bad("particle " + std::to_string(i) + "'s event");
    if (lists_) {
      const std::uint32_t* list = &list_[i * cap_];
      for (std::uint32_t m = 0; m < cap_; ++m)  // the spare entries too: the 4-wide kernel reads them
        if ((list[m] & kIndexMask) >= n || (list[m] >> kImageShift) > 26u) bad("particle " + std::to_string(i) + "'s list");
      for (double x : {R_[i].x, R_[i].y, R_[i].z})
        if (!std::isfinite(x)) bad("particle " + std::to_string(i) + "'s list centre");
    }
    // The cell holds what indexes it: the list centre (lists) or the position (cells), to 1e-6 d
    // at a face; and a position stays within shell/2 of its list centre (the renewal's trigger).
    // This also bounds every height by the grid (a forged z = 1e300 would size the profiles).
    if (!grid_.holds(static_cast<std::uint32_t>(i), lists_ ? R_[i] : k.r, 1e-6) || (lists_ && norm(k.r - R_[i]) > 0.5 * shell_ + 1e-6))
      bad("particle " + std::to_string(i) + " is not where its cell or list centre says");
    // Speeds: far above anything the drive and a fall from the grid's top can give (a forged
    // 1e300 would carry a particle out of every range before its next event).
    const double v_max = speed_limit();
    if (!(norm(k.v) <= v_max) || !(norm(w_[i]) <= 1e3 * v_max)) bad("particle " + std::to_string(i) + " moves faster than " + std::to_string(v_max));
    // Inside the box at its own time (walls exactly; the floor with the drive's reach).
    if ((!grid_.px && (k.r.x < 0.5 - 1e-6 || k.r.x > grid_.Lx - 0.5 + 1e-6)) || (!grid_.py && (k.r.y < 0.5 - 1e-6 || k.r.y > grid_.Ly - 0.5 + 1e-6)) ||
        (has_floor_ && k.r.z < -params_.drive.amplitude + 0.5 - 1e-6))
      bad("particle " + std::to_string(i) + " lies outside the box");
  }
  for (std::size_t s = 0; s < n + kGlobalSlots; ++s)
    if (std::isnan(times[s]) || times[s] < now_ - 1e-9 * (1.0 + now_)) bad("an event time before the clock");
  validate_schedule(times);
  validate_statistics();
}

/// What is a function of the clock is re-derived, and what can be re-predicted is bounded
/// (issue #25 item 3: a forged engine.segment moved the floor to another segment, a forged
/// sample counter lost samples, a calendar of inf stopped every event while summary.json claimed
/// the whole run). Tolerances: 1e-9 relative, far above the round-off of k T/2 and t_0 + k Δt.
void Simulation::validate_schedule(const std::vector<double>& times) const {
  auto bad = [](const std::string& what) { throw std::runtime_error("checkpoint state is inconsistent: " + what); };
  auto near = [](double a, double b) { return std::fabs(a - b) <= 1e-9 * (1.0 + std::fabs(b)); };
  // The floor: segment k spans [k T/2, (k+1) T/2), and its slot holds the next segment's start.
  if (drive_.shape() == DriveShape::biparabolic) {
    const double start = drive_.segment_start(segment_), end = drive_.segment_start(segment_ + 1);
    if (drive_.moving() && !(start <= now_ + 1e-9 * (1.0 + now_) && now_ <= end + 1e-9 * (1.0 + now_)))
      bad("engine.segment " + std::to_string(segment_) + " does not hold the clock t = " + std::to_string(now_));
    if (!near(times[kSegmentSlot], end)) bad("the next segment's time");
  } else if (riding_on_ && drive_.shape() == DriveShape::sine) {  // the riders' next release, within a period
    if (!(times[kSegmentSlot] <= now_ + drive_.period() * (1.0 + 1e-9))) bad("the riders' next release time");
  } else if (times[kSegmentSlot] != kNever) {
    bad("an event in the unused segment slot");
  }
  // Samples: sample k at t_first + k Δt; the counter is the first sample not yet taken.
  const Derived& d = params_.derived;
  auto sample_time = [&](std::int64_t k) { return d.transient + static_cast<double>(k) * d.sample_interval; };
  if (sample_k_ < d.samples ? !near(times[kSampleSlot], sample_time(sample_k_)) : times[kSampleSlot] != kNever)
    bad("the next sample's time (engine.sample_k " + std::to_string(sample_k_) + ")");
  if (sample_k_ > 0 && !(sample_time(sample_k_ - 1) <= now_ + 1e-9 * (1.0 + now_)))
    bad("engine.sample_k " + std::to_string(sample_k_) + " counts a sample after the clock");
  // Particles: a free particle's next event comes no later than its leaving its list shell (or
  // its cell): every prediction includes that one, and a particle that has moved `reach` has
  // left it. Under gravity |Δz| ≥ g τ²/2 − |v_z| τ; without, |Δr| = |v| τ. Twice that is the bound.
  const double reach = lists_ ? shell_ : std::sqrt(grid_.hx * grid_.hx + grid_.hy * grid_.hy + grid_.hz * grid_.hz);
  for (std::size_t i = 0; i < k_.size(); ++i) {
    if (riding_[i] != 0) continue;  // a rider's slot holds no event of its own
    const Kinematics& k = k_[i];
    const double vz = std::fabs(k.v.z), speed = norm(k.v);
    const double tau = g_ > 0 ? (vz + std::sqrt(vz * vz + 2.0 * g_ * reach)) / g_ : speed > 0 ? reach / speed : kNever;
    if (!(times[i + kGlobalSlots] <= k.t + 2.0 * tau + 1e-9 * (1.0 + now_)))
      bad("particle " + std::to_string(i) + "'s next event lies beyond its leaving its " + (lists_ ? "list shell" : "cell"));
  }
}

/// The statistics are sums over the run's events: finite, within the event count, each count at
/// most 2^53 (a forged NaN or 2^62 was copied into summary.json).
void Simulation::validate_statistics() const {
  auto bad = [](const std::string& what) { throw std::runtime_error("checkpoint state is inconsistent: the statistics' " + what); };
  const Statistics& s = stats_;
  constexpr std::uint64_t kMax = std::uint64_t{1} << 53;
  std::uint64_t typed = 0;
  for (std::uint64_t c : s.events_by_type) typed += std::min(c, kMax);
  if (s.events > kMax || typed != s.events) bad("event counts by type (they must sum to engine.stats.events)");
  for (std::uint64_t c : {s.pair_collisions, s.floor_collisions, s.side_wall_collisions, s.pair_misses, s.resting_guard, s.rides, s.ride_wakes,
                          s.ride_absorbed})
    if (c > s.events) bad("counters (one exceeds the events)");
  if (s.pair_collisions + s.floor_collisions + s.side_wall_collisions > s.events || s.tc_elastic > s.collisions() || s.sliding > s.collisions())
    bad("collision counters");
  for (std::uint64_t c : {s.recollision_guard, s.sine_iterations, s.ride_iterations})
    if (c > kMax) bad("search counters");
  if (!(s.max_overlap >= 0 && s.max_overlap < 1)) bad("max_overlap");
  for (double x : {s.energy.initial, s.energy.wall_work, s.energy.dissipation, s.energy.guard_work, s.floor_impulse, s.side_impulse, s.virial})
    if (!std::isfinite(x)) bad("energy, impulse or virial sums (not finite)");
  if (next_reorder_ > s.pair_collisions + 4 * k_.size() || zeno_count_ > kZenoLimit || !(zeno_time_ <= now_))
    bad("engine bookkeeping (next_reorder, zeno)");
}

double Simulation::speed_limit() const { return speed_bound(params_, grid_.oz + (grid_.nz + 1) * grid_.hz); }

MemoryUse Simulation::memory_use() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  MemoryUse m;
  m.kinematics = bytes(k_);
  m.bookkeeping = bytes(book_) + bytes(ncoll_) + bytes(t_last_) + bytes(id_) + bytes(slot_of_);
  m.spins = bytes(w_);
  m.lists = bytes(R_) + bytes(list_) + bytes(candidates_) + bytes(old_list_);
  m.cells = grid_.memory_bytes();
  m.calendar = calendar_.memory_bytes();
  m.riding = bytes(riding_) + bytes(ride_) + bytes(added_) + bytes(support_normals_);
  return m;
}

std::size_t Simulation::memory_bytes() const { return memory_use().total(); }

}  // namespace lfo::sim
