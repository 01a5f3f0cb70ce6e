#include "lfo/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>
#include <stdexcept>
#include <string>
#include <utility>

#include "lfo/sim/kinematics.hpp"
#include "lfo/sim/predict.hpp"
#include "pair_kernel.hpp"

namespace lfo::sim {
namespace {

using detail::TopTwo;

constexpr std::uint32_t kSegmentSlot = 0;
constexpr std::uint32_t kSampleSlot = 1;
constexpr std::uint32_t kGlobalSlots = 2;
constexpr std::int32_t kFloorPartner = -2;
constexpr std::int32_t kWallPartner = -10;  // − face
constexpr std::int32_t kMaxCells = 1 << 26;
constexpr std::uint64_t kZenoLimit = 10'000'000;  // events at one instant before we call it a Zeno loop

double min_image(double d, bool periodic, double L) {
  if (!periodic) return d;
  if (d > 0.5 * L) return d - L;
  if (d < -0.5 * L) return d + L;
  return d;
}

}  // namespace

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
  inertia_ = p.particles.inertia_factor * kRadius * kRadius;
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
  t_last_.assign(n, -std::numeric_limits<double>::infinity());
  w_ = state.w;
  book_.assign(n, Book{});
  id_.resize(n);
  slot_of_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) id_[i] = slot_of_[i] = i;
  now_ = t0;
  segment_ = drive_.moving() ? drive_.segment_index(t0) : 0;
  cell_setup();

  stats_ = Statistics{};
  stats_.energy.initial = total_energy();
  calendar_.reset(static_cast<std::uint32_t>(n) + kGlobalSlots);
  if (drive_.shape() == DriveShape::biparabolic) calendar_.set(kSegmentSlot, drive_.segment_start(segment_ + 1));
  sample_k_ = 0;
  const double t_first = p.derived.transient;
  while (sample_k_ < p.derived.samples && t_first + static_cast<double>(sample_k_) * p.derived.sample_interval < t0)
    ++sample_k_;
  if (sample_k_ < p.derived.samples)
    calendar_.set(kSampleSlot, t_first + static_cast<double>(sample_k_) * p.derived.sample_interval);
  reorder();  // start with neighbours in space next to each other in memory
  for (std::uint32_t i = 0; i < n; ++i) predict(i);
}

void Simulation::reorder() {
  // Renumber the particles in cell order, so that the particles a prediction reads are close in
  // memory (the engine's cost per event then stays flat in N). Everything that holds an index is
  // permuted or remapped; the calendar keeps every slot's time. Deterministic: the same run
  // renumbers at the same collisions in the same way.
  const auto n = static_cast<std::uint32_t>(k_.size());
  std::vector<std::uint32_t> order;
  order.reserve(n);
  // Cells in Morton (Z-curve) order: neighbours in all three directions stay close in memory.
  // (Axes beyond 2^21 cells — a column risen past ~3·10⁶ d — lose locality, not correctness:
  // the sort key is (code, cell).)
  auto spread = [](std::uint64_t v) {  // the low 21 bits of v, two zeros between each
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> cells;
  cells.reserve(head_.size());
  for (std::uint32_t c = 0; c < head_.size(); ++c) {
    if (head_[c] < 0) continue;
    const std::uint32_t x = c % static_cast<std::uint32_t>(nx_), y = c / static_cast<std::uint32_t>(nx_) % static_cast<std::uint32_t>(ny_),
                        z = c / static_cast<std::uint32_t>(nx_ * ny_);
    cells.emplace_back(spread(x) | spread(y) << 1 | spread(z) << 2, c);
  }
  std::sort(cells.begin(), cells.end());
  for (const auto& [key, c] : cells)
    for (std::int32_t j = head_[c]; j >= 0; j = next_[j]) order.push_back(static_cast<std::uint32_t>(j));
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
  permute(t_last_);
  permute(w_);
  permute(book_);
  permute(id_);
  permute(cx_);
  permute(cy_);
  permute(cz_);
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
  }
  std::fill(head_.begin(), head_.end(), -1);
  for (std::uint32_t k = n; k-- > 0;) cell_insert(k);  // descending: each cell's list ascends
  calendar_.assign(times);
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
  auto axis = [&](double l, bool periodic, std::int32_t& nc, double& h, double& o) {
    if (periodic) {
      nc = static_cast<std::int32_t>(std::floor(l / cs));
      h = l / nc;
      o = 0.0;
    } else {
      const double span = l - 2.0 * kRadius;
      nc = std::max(1, static_cast<std::int32_t>(std::floor(span / cs)));
      h = span / nc;
      o = kRadius;
    }
  };
  px_ = p.box.x == SideBoundary::periodic;
  py_ = p.box.y == SideBoundary::periodic;
  pz_ = p.box.z == ZBoundary::periodic;
  Lx_ = p.box.lx;
  Ly_ = p.box.ly;
  Lz_ = p.box.lz;
  axis(Lx_, px_, nx_, hx_, ox_);
  axis(Ly_, py_, ny_, hy_, oy_);
  if (pz_) {
    axis(Lz_, true, nz_, hz_, oz_);
  } else {
    hz_ = cs;
    oz_ = -drive_.amplitude() + kRadius;
    nz_ = 1;
    // Centres (list centres within shell/2) that can reach the highest floor position A + a.
    floor_reach_ = drive_.amplitude() + kRadius + (lists_ ? 0.5 * shell_ : 0.0);
    floor_rows_ = static_cast<std::int32_t>(std::ceil((floor_reach_ - oz_) / hz_));
  }
  const std::size_t n = k_.size();
  next_.assign(n, -1);
  prev_.assign(n, -1);
  cx_.assign(n, 0);
  cy_.assign(n, 0);
  cz_.assign(n, 0);
  std::int32_t top = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (px_) k_[i].r.x -= Lx_ * std::floor(k_[i].r.x / Lx_);
    if (py_) k_[i].r.y -= Ly_ * std::floor(k_[i].r.y / Ly_);
    if (pz_) k_[i].r.z -= Lz_ * std::floor(k_[i].r.z / Lz_);
    locate_cell(i, k_[i].r);
    top = std::max(top, cz_[i]);
  }
  head_.assign(static_cast<std::size_t>(nx_) * ny_ * nz_, -1);
  if (!pz_) grow_layers(top + 1);
  for (std::uint32_t i = 0; i < n; ++i) cell_insert(i);
  if (lists_) {
    R_.resize(n);
    for (std::size_t i = 0; i < n; ++i) R_[i] = k_[i].r;
    for (Kinematics& k : k_) k.list_count = 0;
    list_.assign(n * cap_, 0);
    for (std::uint32_t c = 0; c < 27; ++c) {
      const double s[3] = {-1.0, 0.0, 1.0};
      image_[4 * c] = s[c % 3] * (px_ ? Lx_ : 0.0);
      image_[4 * c + 1] = s[c / 3 % 3] * (py_ ? Ly_ : 0.0);
      image_[4 * c + 2] = s[c / 9] * (pz_ ? Lz_ : 0.0);
      image_[4 * c + 3] = 0.0;
    }
    const char* simd = std::getenv("LFO_SIMD");
    avx_ = detail::cpu_has_avx() && !(simd && std::string_view(simd) == "off");
    initial_build_ = true;
    for (std::uint32_t i = 0; i < n; ++i) build_list(i);
    initial_build_ = false;
  }
}

void Simulation::locate_cell(std::uint32_t i, const Vec3& r) {
  auto clamped = [](double x, double o, double h, std::int32_t nc) {
    return static_cast<std::int32_t>(std::clamp(std::floor((x - o) / h), 0.0, static_cast<double>(nc - 1)));
  };
  cx_[i] = clamped(r.x, ox_, hx_, nx_);
  cy_[i] = clamped(r.y, oy_, hy_, ny_);
  cz_[i] = pz_ ? clamped(r.z, oz_, hz_, nz_) : static_cast<std::int32_t>(std::max(0.0, std::floor((r.z - oz_) / hz_)));
}

void Simulation::grow_layers(std::int32_t nz) {
  if (nz <= nz_ && !head_.empty()) return;
  const std::int64_t cells = static_cast<std::int64_t>(nx_) * ny_ * nz;
  if (cells > kMaxCells)
    throw std::runtime_error("a particle rose to z = " + std::to_string(oz_ + nz * hz_) +
                             " d, above the cell grid's cap of " + std::to_string(kMaxCells) + " cells");
  nz_ = std::max(nz_, nz);
  head_.resize(static_cast<std::size_t>(cells), -1);
}

void Simulation::cell_insert(std::uint32_t i) {
  const std::uint32_t c = cell_index(cx_[i], cy_[i], cz_[i]);
  const std::int32_t h = head_[c];
  next_[i] = h;
  prev_[i] = -1;
  if (h >= 0) prev_[h] = static_cast<std::int32_t>(i);
  head_[c] = static_cast<std::int32_t>(i);
}

void Simulation::cell_remove(std::uint32_t i) {
  const std::int32_t nx = next_[i], pv = prev_[i];
  if (pv >= 0) next_[pv] = nx;
  else head_[cell_index(cx_[i], cy_[i], cz_[i])] = nx;
  if (nx >= 0) prev_[nx] = pv;
}

template <class F>
void Simulation::for_each_neighbour_cell(std::int32_t cx, std::int32_t cy, std::int32_t cz, F&& f) const {
  // Wraps a periodic axis (with the image shift) and skips cells beyond a wall or the top layer.
  auto wrap = [](std::int32_t c, std::int32_t n, bool periodic, double L, double& shift) {
    shift = 0.0;
    if (!periodic) return (c < 0 || c >= n) ? -1 : c;
    if (c < 0) {
      shift = -L;
      return c + n;
    }
    if (c >= n) {
      shift = L;
      return c - n;
    }
    return c;
  };
  for (std::int32_t dz = -1; dz <= 1; ++dz) {
    double sz;
    const std::int32_t z = wrap(cz + dz, nz_, pz_, Lz_, sz);
    if (z < 0) continue;
    for (std::int32_t dy = -1; dy <= 1; ++dy) {
      double sy;
      const std::int32_t y = wrap(cy + dy, ny_, py_, Ly_, sy);
      if (y < 0) continue;
      for (std::int32_t dx = -1; dx <= 1; ++dx) {
        double sx;
        const std::int32_t x = wrap(cx + dx, nx_, px_, Lx_, sx);
        if (x < 0) continue;
        f(cell_index(x, y, z), sx, sy, sz, (dx + 1) + 3 * (dy + 1) + 9 * (dz + 1));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Views
// ---------------------------------------------------------------------------------------------
Vec3 Simulation::pos_at(std::uint32_t n) const { return flight_position(k_[n].r, k_[n].v, now_ - k_[n].t, g_); }
Vec3 Simulation::vel_at(std::uint32_t n) const { return flight_velocity(k_[n].v, now_ - k_[n].t, g_); }

WallState Simulation::wall() const {
  if (drive_.shape() == DriveShape::biparabolic) return drive_.in_segment(segment_, now_ - drive_.segment_start(segment_));
  return drive_.at(now_);
}

void Simulation::save_state(io::BlobWriter& w) const {
  w.put(static_cast<std::uint64_t>(k_.size()));
  w.put(now_), w.put(segment_), w.put(sample_k_), w.put(zeno_time_), w.put(zeno_count_), w.put(next_reorder_);
  w.put(stats_);
  w.put(k_), w.put(ncoll_), w.put(t_last_), w.put(w_), w.put(book_);
  w.put(id_), w.put(slot_of_), w.put(R_), w.put(list_), w.put(cap_);
  w.put(nz_), w.put(head_), w.put(next_), w.put(prev_), w.put(cx_), w.put(cy_), w.put(cz_);
  w.put(calendar_.times());
}

void Simulation::restore_state(io::BlobReader& r) {
  std::uint64_t n = 0;
  r.get(n);
  if (n != k_.size()) throw std::runtime_error("checkpoint holds " + std::to_string(n) + " particles, the config " + std::to_string(k_.size()));
  r.get(now_), r.get(segment_), r.get(sample_k_), r.get(zeno_time_), r.get(zeno_count_), r.get(next_reorder_);
  r.get(stats_);
  r.get(k_), r.get(ncoll_), r.get(t_last_), r.get(w_), r.get(book_);
  r.get(id_), r.get(slot_of_), r.get(R_), r.get(list_), r.get(cap_);
  r.get(nz_), r.get(head_), r.get(next_), r.get(prev_), r.get(cx_), r.get(cy_), r.get(cz_);
  std::vector<double> times;
  r.get(times);
  const std::size_t slots = k_.size() + kGlobalSlots;
  validate_restored(times);
  times.resize(slots);
  calendar_.reset(static_cast<std::uint32_t>(slots));
  calendar_.assign(times);
}

/// Every size, index, count and number of a restored state is checked against the config before
/// the engine touches it: a forged checkpoint with a valid checksum is refused, never followed
/// out of bounds or run on garbage (issue #12.7).
void Simulation::validate_restored(const std::vector<double>& times) const {
  const std::size_t n = k_.size();
  auto bad = [](const std::string& what) { throw std::runtime_error("checkpoint state is inconsistent: " + what); };
  for (std::size_t m : {ncoll_.size(), t_last_.size(), w_.size(), book_.size(), id_.size(), slot_of_.size(), next_.size(),
                        prev_.size(), cx_.size(), cy_.size(), cz_.size()})
    if (m != n) bad("an array of " + std::to_string(m) + " entries for " + std::to_string(n) + " particles");
  // The calendar stores its leaves padded to a power of two.
  if (times.size() < n + kGlobalSlots || times.size() > 2 * (n + kGlobalSlots) + 64)
    bad("the calendar holds " + std::to_string(times.size()) + " slots");
  if (!(std::isfinite(now_) && now_ >= 0) || segment_ < 0 || sample_k_ < 0 || sample_k_ > params_.derived.samples + 1)
    bad("clock, segment or sample counter out of range");
  if (nz_ < 1 || nz_ > (1 << 24) || head_.size() != static_cast<std::size_t>(nx_) * ny_ * nz_) bad("the cell grid");
  if (lists_ ? (cap_ < 4 || cap_ % 4 != 0 || cap_ > n + 64 || R_.size() != n || list_.size() != n * cap_)
             : (!R_.empty() || !list_.empty()))
    bad("the neighbour lists' sizes");
  const auto particle = [n](std::int64_t j) { return j >= 0 && static_cast<std::size_t>(j) < n; };
  const auto cell_link = [n](std::int32_t j) { return j >= -1 && (j < 0 || static_cast<std::size_t>(j) < n); };
  std::vector<char> seen(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Kinematics& k = k_[i];
    for (double x : {k.r.x, k.r.y, k.r.z, k.v.x, k.v.y, k.v.z, k.t, w_[i].x, w_[i].y, w_[i].z})
      if (!std::isfinite(x)) bad("a non-finite position, velocity, spin or time of particle " + std::to_string(i));
    if (k.t > now_ || !(t_last_[i] <= now_)) bad("particle " + std::to_string(i) + " has a time after the clock");
    if (!(particle(k.last_partner) || k.last_partner == -1 || k.last_partner == kFloorPartner ||
          (k.last_partner <= kWallPartner && k.last_partner > kWallPartner - 4)))
      bad("particle " + std::to_string(i) + "'s last partner");
    if (lists_ && k.list_count > cap_) bad("particle " + std::to_string(i) + "'s list count");
    if (!particle(id_[i]) || seen[id_[i]]++ || slot_of_[id_[i]] != i) bad("the particle numbering is not a permutation");
    if (cx_[i] < 0 || cx_[i] >= nx_ || cy_[i] < 0 || cy_[i] >= ny_ || cz_[i] < 0 || cz_[i] >= nz_ || !cell_link(next_[i]) ||
        !cell_link(prev_[i]))
      bad("particle " + std::to_string(i) + "'s cell");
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
    const Vec3 c = lists_ ? R_[i] : k.r;
    auto in_cell = [](double x, double o, double h, std::int32_t ci, std::int32_t nc, bool open_top) {
      const double lo = o + ci * h, hi = o + (ci + 1) * h;
      return (ci == 0 || x >= lo - 1e-6) && ((ci == nc - 1 && !open_top) || x <= hi + 1e-6);
    };
    if (!in_cell(c.x, ox_, hx_, cx_[i], nx_, false) || !in_cell(c.y, oy_, hy_, cy_[i], ny_, false) ||
        !in_cell(c.z, oz_, hz_, cz_[i], nz_, !pz_) || (lists_ && norm(k.r - R_[i]) > 0.5 * shell_ + 1e-6))
      bad("particle " + std::to_string(i) + " is not where its cell or list centre says");
    // Speeds: far above anything the drive and a fall from the grid's top can give (a forged
    // 1e300 would carry a particle out of every range before its next event).
    const double top = oz_ + (nz_ + 1) * hz_ + params_.drive.amplitude;
    const double v_max = 1e4 + 100.0 * params_.derived.max_wall_speed + 10.0 * std::sqrt(2.0 * g_ * std::max(top, 0.0));
    if (!(norm(k.v) <= v_max) || !(norm(w_[i]) <= 1e3 * v_max)) bad("particle " + std::to_string(i) + " moves faster than " + std::to_string(v_max));
    // Inside the box at its own time (walls exactly; the floor with the drive's reach).
    if ((!px_ && (k.r.x < 0.5 - 1e-6 || k.r.x > Lx_ - 0.5 + 1e-6)) || (!py_ && (k.r.y < 0.5 - 1e-6 || k.r.y > Ly_ - 0.5 + 1e-6)) ||
        (has_floor_ && k.r.z < -params_.drive.amplitude + 0.5 - 1e-6))
      bad("particle " + std::to_string(i) + " lies outside the box");
  }
  // The cells' linked lists: every particle in exactly one list, the one of its own cell, with
  // consistent back links (a forged cycle would loop the neighbour search forever).
  std::vector<char> listed(n, 0);
  std::size_t visited = 0;
  for (std::size_t c = 0; c < head_.size(); ++c) {
    if (!cell_link(head_[c])) bad("a cell's head");
    std::int32_t prev = -1;
    for (std::int32_t j = head_[c]; j >= 0; prev = j, j = next_[static_cast<std::size_t>(j)]) {
      const auto u = static_cast<std::size_t>(j);
      if (listed[u]++ || ++visited > n || prev_[u] != prev || cell_index(cx_[u], cy_[u], cz_[u]) != c)
        bad("the cell lists (particle " + std::to_string(j) + ")");
    }
  }
  if (visited != n) bad("the cell lists hold " + std::to_string(visited) + " of " + std::to_string(n) + " particles");
  for (std::size_t s = 0; s < n + kGlobalSlots; ++s)
    if (std::isnan(times[s]) || times[s] < now_ - 1e-9 * (1.0 + now_)) bad("an event time before the clock");
}

std::size_t Simulation::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(k_) + bytes(ncoll_) + bytes(t_last_) + bytes(w_) + bytes(book_) + bytes(R_) + bytes(list_) + bytes(head_) + bytes(next_) + bytes(prev_) +
         bytes(cx_) + bytes(cy_) + bytes(cz_) + calendar_.memory_bytes();
}

double Simulation::total_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < size(); ++i) {
    const Vec3 v = vel_at(static_cast<std::uint32_t>(i));
    e += 0.5 * norm2(v) + 0.5 * inertia_ * norm2(w_[i]) + (pz_ ? 0.0 : g_ * pos_at(static_cast<std::uint32_t>(i)).z);
  }
  return e;
}

double Simulation::max_overlap_now() const {
  double worst = 0.0;
  const WallState w = wall();
  for (std::size_t i = 0; i < size(); ++i) {
    const Vec3 ri = pos_at(static_cast<std::uint32_t>(i));
    if (has_floor_) worst = std::max(worst, w.z + kRadius - ri.z);
    if (!px_) worst = std::max({worst, kRadius - ri.x, ri.x - (Lx_ - kRadius)});
    if (!py_) worst = std::max({worst, kRadius - ri.y, ri.y - (Ly_ - kRadius)});
    for (std::size_t j = 0; j < i; ++j) {
      const Vec3 rj = pos_at(static_cast<std::uint32_t>(j));
      const Vec3 d{min_image(ri.x - rj.x, px_, Lx_), min_image(ri.y - rj.y, py_, Ly_), min_image(ri.z - rj.z, pz_, Lz_)};
      worst = std::max(worst, 1.0 - norm(d));
    }
  }
  return worst;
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
    for_each_neighbour_cell(cx_[i], cy_[i], cz_[i], [&](std::uint32_t cell, double sx, double sy, double sz, int) {
      for (std::int32_t j = head_[cell]; j >= 0; j = next_[j]) {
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
  const bool at_wall[4] = {!px_ && (lists_ || cx_[i] == 0), !px_ && (lists_ || cx_[i] == nx_ - 1),
                           !py_ && (lists_ || cy_[i] == 0), !py_ && (lists_ || cy_[i] == ny_ - 1)};
  const double rate[4] = {vi.x, -vi.x, vi.y, -vi.y};
  for (std::uint8_t face = 0; face < 4; ++face)
    if (at_wall[face]) offer(predict_linear(side_gap(face, ri), rate[face]), {EventType::side_wall, face, -1, 0});

  if (lists_) {
    // Neighbour-list renewal: the first time the displacement d(τ) from the list centre can reach
    // h = shell/2. Without gravity exactly: |d0 + v τ|² = h², the positive root in stable form.
    // With gravity by steps of the bound |d(τ + s)| ≤ |d(τ)| + |v(τ)| s + g s²/2, each safe
    // (renewing a little early is harmless, late would not be).
    const double h = 0.5 * shell_;
    const Vec3 d0 = ri - R_[i];
    const double c = norm2(d0) - h * h;
    double tau = 0.0;
    if (c < 0.0) {
      const double a2 = norm2(vi);
      if (g_ == 0.0) {
        const double b = dot(d0, vi);
        const double D = std::sqrt(b * b - a2 * c);
        tau = b <= 0.0 ? (a2 > 0.0 ? (D - b) / a2 : kNever) : -c / (b + D);
      } else {
        // Conservative advancement: from any point of the parabola the bound gives a safe step;
        // a few steps approach the true crossing (physics.md §3.4 uses the same idea).
        for (int it = 0; it < 4; ++it) {
          const Vec3 d = d0 + tau * vi - Vec3{0.0, 0.0, 0.5 * g_ * tau * tau};
          const double room = h - norm(d);
          if (room <= 0.0) break;
          const double vz = vi.z - g_ * tau;
          const double speed2 = vi.x * vi.x + vi.y * vi.y + vz * vz;
          const double step = 2.0 * room / (std::sqrt(speed2) + std::sqrt(speed2 + 2.0 * g_ * room));
          tau += step;
          if (step < 0.05 * tau) break;
        }
      }
    }
    offer(tau, {EventType::neighbour_list, 0, -1, 0});
  } else {
    // Cell crossings (physics.md §3.6): linear in x and y, with gravity in z. A face that is a
    // wall is never crossed (the wall event comes first).
    const std::int32_t cx = cx_[i], cy = cy_[i], cz = cz_[i];
    const double x0 = ox_ + cx * hx_, y0 = oy_ + cy * hy_, z0 = oz_ + cz * hz_;
    // One axis in x or y: position r, velocity v, the cell [lo, lo + h), cell c of n; the faces
    // are `low` (towards −) and low + 1.
    auto linear_faces = [&](double r, double v, double lo, double h, bool periodic, std::int32_t c, std::int32_t n,
                            std::uint8_t low) {
      if (v > 0.0 && (periodic || c < n - 1)) offer(nonneg((lo + h - r) / v), {EventType::cell, static_cast<std::uint8_t>(low + 1), -1, 0});
      else if (v < 0.0 && (periodic || c > 0)) offer(nonneg((r - lo) / -v), {EventType::cell, low, -1, 0});
    };
    linear_faces(ri.x, vi.x, x0, hx_, px_, cx, nx_, 0);
    linear_faces(ri.y, vi.y, y0, hy_, py_, cy, ny_, 2);
    const ZCrossing zc = predict_z_faces(ri.z, vi.z, z0, z0 + hz_, pz_ ? 0.0 : g_, pz_ || cz > 0);
    offer(zc.tau, {EventType::cell, static_cast<std::uint8_t>(zc.up ? 5 : 4), -1, 0});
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

  book_[i].ev = ev;
  book_[i].ev2 = ev2;
  book_[i].t2 = now_ + second;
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
  const bool known = lists_ && !std::isnan(t2) &&
                     (second.type != EventType::pair || ncoll_[second.partner] == second.partner_ncoll);
  if (!known) {
    predict(i);
    return;
  }
  const auto j = static_cast<std::uint32_t>(book_[i].ev.partner);
  const Kinematics &ki = k_[i], &kj = k_[j];
  const double tau_i = now_ - ki.t, tau_j = now_ - kj.t;
  const Vec3 ri = flight_position(ki.r, ki.v, tau_i, g_), rj = flight_position(kj.r, kj.v, tau_j, g_);
  const Vec3 rij{min_image(ri.x - rj.x, px_, Lx_), min_image(ri.y - rj.y, py_, Ly_), min_image(ri.z - rj.z, pz_, Lz_)};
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
    if (++zeno_count_ > kZenoLimit)
      throw std::runtime_error("more than " + std::to_string(kZenoLimit) + " events at t = " + std::to_string(t) +
                               (params_.engine.resting_guard ? ": a Zeno loop that the resting-contact guard (on) does not catch: a bed at rest? (report it)"
                                                             : ": a Zeno loop (engine.resting_guard is off: turn it on)"));
  } else {
    zeno_time_ = t, zeno_count_ = 0;
  }
  now_ = t;
  ++stats_.events;

  if (slot < kGlobalSlots) {
    const EventType type = slot == kSegmentSlot ? EventType::segment : EventType::sample;
    ++stats_.events_by_type[static_cast<std::size_t>(type)];
    if (slot == kSegmentSlot) process_segment();
    else process_sample();
    return;
  }
  const std::uint32_t i = slot - kGlobalSlots;
  __builtin_prefetch(&k_[i]);  // every particle event reads it: load it with the partner's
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
    case EventType::floor: process_floor(i); break;
    case EventType::side_wall: process_side_wall(i, ev.face); break;
    case EventType::cell: process_cell(i, ev.face); break;
    case EventType::neighbour_list: process_neighbour_list(i); break;
    case EventType::invalid: repredict_invalid(i); break;
    case EventType::floor_recheck:
    case EventType::none:
      predict(i);
      break;
    default: predict(i); break;
  }
}

void Simulation::check_particle(std::uint32_t i) const {
  // Invariants (engine issue): no overlap beyond 1e-9 d with a neighbour or a wall, no particle
  // outside the box. Checked before the event is applied, at the event time.
  constexpr double kTol = 1e-9;
  const Vec3 ri = pos_at(i);
  auto fail = [&](const std::string& what) {
    throw std::logic_error("invariant violated at t = " + std::to_string(now_) + ", particle " + std::to_string(i) + ": " + what);
  };
  if (has_floor_) {
    const double gap = ri.z - kRadius - wall().z;
    if (gap < -kTol) fail("below the floor by " + std::to_string(-gap));
  }
  if (!px_ && (ri.x < kRadius - kTol || ri.x > Lx_ - kRadius + kTol)) fail("outside the side walls in x");
  if (!py_ && (ri.y < kRadius - kTol || ri.y > Ly_ - kRadius + kTol)) fail("outside the side walls in y");
  auto check = [&](std::int32_t j) {
    if (static_cast<std::uint32_t>(j) == i) return;
    const Vec3 rj = pos_at(static_cast<std::uint32_t>(j));
    const Vec3 d{min_image(ri.x - rj.x, px_, Lx_), min_image(ri.y - rj.y, py_, Ly_), min_image(ri.z - rj.z, pz_, Lz_)};
    if (1.0 - norm(d) > kTol) fail("overlaps particle " + std::to_string(j) + " by " + std::to_string(1.0 - norm(d)));
  };
  if (lists_) {
    for (std::uint32_t k = 0; k < k_[i].list_count; ++k)
      check(static_cast<std::int32_t>(list_[static_cast<std::size_t>(i) * cap_ + k] & kIndexMask));
  } else {
    for_each_neighbour_cell(cx_[i], cy_[i], cz_[i], [&](std::uint32_t cell, double, double, double, int) {
      for (std::int32_t j = head_[cell]; j >= 0; j = next_[j]) check(j);
    });
  }
}

void Simulation::advance_particle(std::uint32_t i) {
  const double tau = now_ - k_[i].t;
  k_[i].r = flight_position(k_[i].r, k_[i].v, tau, g_);
  k_[i].v = flight_velocity(k_[i].v, tau, g_);
  k_[i].t = now_;
}

void Simulation::record_contact(std::uint32_t i, const Impulse& imp) {
  ++ncoll_[i];
  t_last_[i] = now_;
  stats_.energy.dissipation += imp.dissipated;
  if (imp.sliding) ++stats_.sliding;
}

void Simulation::process_pair(std::uint32_t i) {
  const std::uint32_t j = static_cast<std::uint32_t>(book_[i].ev.partner);
  if (lists_) {
    // Both particles re-predict below: start loading their lists and j's neighbours now, so
    // that these cache misses overlap with the collision and with i's prediction.
    __builtin_prefetch(&list_[static_cast<std::size_t>(i) * cap_]);
    __builtin_prefetch(&R_[i]);  // the renewal-time prediction reads the list centres
    __builtin_prefetch(&R_[j]);
    calendar_.prefetch(j + kGlobalSlots);  // (i's: at the start of its prediction)
    __builtin_prefetch(&t_last_[i]), __builtin_prefetch(&t_last_[j]);  // the TC test below
    prefetch_neighbours(j);
  }
  advance_particle(i);
  advance_particle(j);
  const Vec3 rij{min_image(k_[i].r.x - k_[j].r.x, px_, Lx_), min_image(k_[i].r.y - k_[j].r.y, py_, Ly_),
                 min_image(k_[i].r.z - k_[j].r.z, pz_, Lz_)};
  const double dist = norm(rij);
  const Vec3 n = (1.0 / dist) * rij;  // from j to i (physics.md §4.1)
  // TC model (physics.md §5): elastic if either partner collided less than t_c ago.
  const double tc = params_.collision.t_c;
  const bool elastic = now_ - t_last_[i] < tc || now_ - t_last_[j] < tc;
  SphereVelocity si{k_[i].v, w_[i]}, sj{k_[j].v, w_[j]};
  const Impulse imp = collide_spheres(si, sj, n, kRadius, pair_law_, elastic, params_.collision.tc_tangential);
  if (!imp.approaching) {
    // Receding at the actual positions (round-off at a grazing contact): no impulse.
    ++stats_.pair_misses;
    predict(i);
    return;
  }
  k_[i].v = si.v, w_[i] = si.w;
  k_[j].v = sj.v, w_[j] = sj.w;
  record_contact(i, imp);
  record_contact(j, Impulse{});  // its dissipation is the pair's, counted once
  k_[i].last_partner = static_cast<std::int32_t>(j);
  k_[j].last_partner = static_cast<std::int32_t>(i);
  ++stats_.pair_collisions;
  if (elastic) ++stats_.tc_elastic;
  stats_.max_overlap = std::max(stats_.max_overlap, 1.0 - dist);
  if (now_ >= params_.derived.transient) {
    ++stats_.window_pair_collisions;
    stats_.virial += dot(rij, imp.dp);
  }
  predict(i);
  predict(j);
}

void Simulation::process_floor(std::uint32_t i) {
  advance_particle(i);
  const WallState w = wall();
  const bool elastic = now_ - t_last_[i] < params_.wall_collision.t_c;
  SphereVelocity si{k_[i].v, w_[i]};
  const Impulse imp = collide_wall(si, Vec3{0.0, 0.0, 1.0}, Vec3{0.0, 0.0, w.v}, kRadius, wall_law_, elastic,
                                   params_.wall_collision.tc_tangential);
  stats_.max_overlap = std::max(stats_.max_overlap, w.z + kRadius - k_[i].r.z);
  if (imp.approaching) {
    k_[i].v = si.v, w_[i] = si.w;
    stats_.energy.wall_work += w.v * imp.dp.z;  // physics.md §4.5: lab-frame work of the moving wall
    stats_.floor_impulse += imp.dp.z;
    ++stats_.floor_collisions;
    if (elastic) ++stats_.tc_elastic;
  }
  // Resting-contact guard (physics.md §3.3) [PROPOSAL]: leave with at least
  // u_min = |f2| t_c/4, f2 = −g − a_w, so the next contact falls inside the TC window.
  if (params_.engine.resting_guard) {
    const double u_min = std::fabs(-g_ - w.a) * params_.wall_collision.t_c * 0.25;
    const double u = k_[i].v.z - w.v;
    if (u < u_min) {
      const double vz_new = w.v + u_min;
      stats_.energy.guard_work += 0.5 * (vz_new * vz_new - k_[i].v.z * k_[i].v.z);
      stats_.floor_impulse += vz_new - k_[i].v.z;  // m = 1
      k_[i].v.z = vz_new;
      ++stats_.resting_guard;
    }
  }
  record_contact(i, imp);
  k_[i].last_partner = kFloorPartner;
  predict(i);
}

void Simulation::process_side_wall(std::uint32_t i, std::uint8_t face) {
  advance_particle(i);
  const WallState w = wall();
  // Normal into the box (physics.md §4.4); the side walls move with the box: v_wall = v_w ẑ.
  const double sign = (face & 1) ? -1.0 : 1.0;
  const Vec3 n = face < 2 ? Vec3{sign, 0.0, 0.0} : Vec3{0.0, sign, 0.0};
  const bool elastic = now_ - t_last_[i] < params_.wall_collision.t_c;
  SphereVelocity si{k_[i].v, w_[i]};
  const Impulse imp = collide_wall(si, n, Vec3{0.0, 0.0, w.v}, kRadius, wall_law_, elastic,
                                   params_.wall_collision.tc_tangential);
  stats_.max_overlap = std::max(stats_.max_overlap, -side_gap(face, k_[i].r));
  if (imp.approaching) {
    k_[i].v = si.v, w_[i] = si.w;
    stats_.energy.wall_work += w.v * imp.dp.z;
    stats_.side_impulse += imp.dp.z;
    ++stats_.side_wall_collisions;
    if (elastic) ++stats_.tc_elastic;
  }
  record_contact(i, imp);
  k_[i].last_partner = kWallPartner - face;
  predict(i);
}

void Simulation::process_cell(std::uint32_t i, std::uint8_t face) {
  // The particle moves to the neighbour through the recorded face; its cell is never recomputed
  // from the position (physics.md §3.6). The trajectory is unchanged: no counter changes.
  advance_particle(i);
  cell_remove(i);
  switch (face) {
    case 0: if (--cx_[i] < 0) cx_[i] += nx_, k_[i].r.x += Lx_; break;
    case 1: if (++cx_[i] >= nx_) cx_[i] -= nx_, k_[i].r.x -= Lx_; break;
    case 2: if (--cy_[i] < 0) cy_[i] += ny_, k_[i].r.y += Ly_; break;
    case 3: if (++cy_[i] >= ny_) cy_[i] -= ny_, k_[i].r.y -= Ly_; break;
    case 4: if (--cz_[i] < 0) cz_[i] += nz_, k_[i].r.z += Lz_; break;
    case 5:
      if (++cz_[i] >= nz_) {
        if (pz_) cz_[i] -= nz_, k_[i].r.z -= Lz_;
        else grow_layers(cz_[i] + 1);
      }
      break;
    default: break;
  }
  cell_insert(i);
  predict(i);
}

// ---------------------------------------------------------------------------------------------
// Neighbour lists (engine.neighbours = "lists") [PROPOSAL; Verlet lists as in Smallenburg's
// EDMD]: j is in i's list, and i in j's, exactly when their list centres are closer than
// 1 + shell. A particle renews its list when it may have moved shell/2 from its centre, so two
// particles that touch are always in each other's lists. Cells index the list centres, which
// move only at renewals: no cell-crossing events.
// ---------------------------------------------------------------------------------------------
void Simulation::list_add(std::uint32_t i, std::uint32_t entry) {
  if (k_[i].list_count == cap_) grow_list_capacity();
  list_[static_cast<std::size_t>(i) * cap_ + k_[i].list_count++] = entry;
}

void Simulation::list_remove(std::uint32_t i, std::uint32_t j) {
  std::uint32_t* list = &list_[static_cast<std::size_t>(i) * cap_];
  const std::uint32_t n = k_[i].list_count;
  for (std::uint32_t k = 0; k < n; ++k)
    if ((list[k] & kIndexMask) == j) {
      list[k] = list[n - 1];
      --k_[i].list_count;
      return;
    }
}

void Simulation::grow_list_capacity() {
  // Rare (a dense pocket beyond the capacity): double it and re-lay the lists.
  const std::uint32_t cap = 2 * cap_;
  std::vector<std::uint32_t> grown(k_.size() * cap, 0);
  for (std::size_t i = 0; i < k_.size(); ++i)
    std::copy_n(&list_[i * cap_], k_[i].list_count, &grown[i * cap]);
  list_.swap(grown);
  cap_ = cap;
}

std::uint32_t Simulation::find_neighbours(std::uint32_t i) {
  // Every j in the 27 cells around i's centre whose centre is within 1 + shell, as list entries
  // (index and image code) in candidates_[0, count); j > i only during the initial build (i's
  // list is then still partial). The distance test is a coin flip (about 1 candidate in 5 is
  // kept), so the candidates are written unconditionally and the kept ones counted, without a branch.
  const Vec3 Ri = R_[i];
  // Squared gaps from i's centre to the slabs of the neighbouring cells (below, own, above, per
  // axis): a cell whose nearest point lies beyond the list radius holds no neighbour — in a
  // narrow column the cells are wide and such corner and edge cells hold many particles. A margin
  // of 1e-6 d covers centres clamped into the grid's end cells.
  const std::int32_t cx = cx_[i], cy = cy_[i], cz = cz_[i];
  auto slabs = [](double x, double o, double h, std::int32_t c, double* g2) {
    const double lo = std::max(0.0, x - (o + c * h)), hi = std::max(0.0, o + (c + 1) * h - x);
    g2[0] = lo * lo, g2[1] = 0.0, g2[2] = hi * hi;
  };
  double gx[3], gy[3], gz[3];
  slabs(Ri.x, ox_, hx_, cx, gx);
  slabs(Ri.y, oy_, hy_, cy, gy);
  slabs(Ri.z, oz_, hz_, cz, gz);
  const double reach = std::sqrt(list_radius2_) + 1e-6, reach2 = reach * reach;
  const std::uint32_t first = initial_build_ ? i + 1 : 0;  // the initial build takes j > i only
  std::uint32_t kept = 0;
  for_each_neighbour_cell(cx, cy, cz, [&](std::uint32_t cell, double sx, double sy, double sz, int k) {
    if (gx[k % 3] + gy[k / 3 % 3] + gz[k / 9] >= reach2) return;
    // The cell's periodic image is the pair's minimum image: a periodic side holds at least 3
    // cells of at least 1 + shell, so only one image of j can be within 1 + shell of i.
    auto sign = [](double v) { return (v > 0.0) - (v < 0.0); };
    const auto code = static_cast<std::uint32_t>((sign(sx) + 1) + 3 * (sign(sy) + 1) + 9 * (sign(sz) + 1));
    const Vec3 Rs{Ri.x - sx, Ri.y - sy, Ri.z - sz};
    for (std::int32_t j = head_[cell]; j >= 0; j = next_[j]) {
      const auto uj = static_cast<std::uint32_t>(j);
      if (kept == candidates_.size()) candidates_.resize(2 * candidates_.size() + 64);
      candidates_[kept] = uj | code << kImageShift;
      kept += static_cast<std::uint32_t>(norm2(Rs - R_[j]) < list_radius2_) & static_cast<std::uint32_t>(uj != i) &
              static_cast<std::uint32_t>(uj >= first);
    }
  });
  return kept;
}

void Simulation::build_list(std::uint32_t i) {
  // The initial build: i's entries, and i in each new neighbour's list.
  const std::uint32_t kept = find_neighbours(i);
  for (std::uint32_t m = 0; m < kept; ++m) {
    const std::uint32_t e = candidates_[m];
    list_add(i, e);
    list_add(e & kIndexMask, mirror(e, i));
  }
}

void Simulation::process_neighbour_list(std::uint32_t i) {
  advance_particle(i);
  Vec3& r = k_[i].r;
  // Periodic sides: bring the position back into the box (an exact shift by L).
  if (px_) r.x -= r.x >= Lx_ ? Lx_ : r.x < 0.0 ? -Lx_ : 0.0;
  if (py_) r.y -= r.y >= Ly_ ? Ly_ : r.y < 0.0 ? -Ly_ : 0.0;
  if (pz_) r.z -= r.z >= Lz_ ? Lz_ : r.z < 0.0 ? -Lz_ : 0.0;
  cell_remove(i);
  R_[i] = r;
  locate_cell(i, r);
  if (!pz_) grow_layers(cz_[i] + 1);
  cell_insert(i);
  // The new list replaces the old one; a neighbour's own list changes only where the membership
  // (or the image, after a wrap) changed — most neighbours stay, and their lists, at random
  // places in memory, are not touched.
  const std::uint32_t n_old = k_[i].list_count;
  old_list_.assign(&list_[static_cast<std::size_t>(i) * cap_], &list_[static_cast<std::size_t>(i) * cap_] + n_old);
  const std::uint32_t kept = find_neighbours(i);
  k_[i].list_count = 0;
  for (std::uint32_t m = 0; m < kept; ++m) list_add(i, candidates_[m]);
  auto contains = [](const std::uint32_t* first, std::uint32_t n, std::uint32_t e) {
    bool found = false;  // no early exit: a fixed, predictable loop
    for (std::uint32_t k = 0; k < n; ++k) found |= first[k] == e;
    return found;
  };
  for (std::uint32_t k = 0; k < n_old; ++k)
    if (!contains(candidates_.data(), kept, old_list_[k])) list_remove(old_list_[k] & kIndexMask, i);
  for (std::uint32_t m = 0; m < kept; ++m)
    if (!contains(old_list_.data(), n_old, candidates_[m])) list_add(candidates_[m] & kIndexMask, mirror(candidates_[m], i));
  predict(i);
}

void Simulation::process_segment() {
  // physics.md §3.3 option 1: one global event per half period; floor candidates get their floor
  // prediction for the new segment when it is earlier than their current event.
  ++segment_;
  calendar_.set(kSegmentSlot, drive_.segment_start(segment_ + 1));
  for (std::int32_t z = 0; z <= std::min(floor_rows_, nz_ - 1); ++z)
    for (std::int32_t y = 0; y < ny_; ++y)
      for (std::int32_t x = 0; x < nx_; ++x)
        for (std::int32_t j = head_[cell_index(x, y, z)]; j >= 0; j = next_[j]) {
          const auto i = static_cast<std::uint32_t>(j);
          if (!floor_candidate(i)) continue;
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
  // Summary accumulators (lab frame): ⟨|v|²⟩, ⟨I|w|²⟩, z_cm mean and variance (Welford).
  double v2 = 0.0, w2 = 0.0, z = 0.0;
  for (std::size_t i = 0; i < size(); ++i) {
    v2 += norm2(vel_at(static_cast<std::uint32_t>(i)));
    w2 += inertia_ * norm2(w_[i]);
    z += pos_at(static_cast<std::uint32_t>(i)).z;
  }
  const double zcm = z / static_cast<double>(size());
  ++stats_.samples;
  stats_.sum_v2 += v2;
  stats_.sum_Iw2 += w2;
  const double delta = zcm - stats_.zcm_mean;
  stats_.zcm_mean += delta / static_cast<double>(stats_.samples);
  stats_.zcm_m2 += delta * (zcm - stats_.zcm_mean);
  if (sample_hook_) sample_hook_(*this);
  ++sample_k_;
  const auto& d = params_.derived;
  calendar_.set(kSampleSlot, sample_k_ < d.samples ? d.transient + static_cast<double>(sample_k_) * d.sample_interval : kNever);
}

}  // namespace lfo::sim
