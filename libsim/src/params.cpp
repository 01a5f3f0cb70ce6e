#include "lfo/sim/params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <limits>
#include <numbers>
#include <utility>
#include <unistd.h>

#include "lfo/sim/errors.hpp"
#include "lfo/sim/drive.hpp"
#include "lfo/sim/lattice.hpp"
#include "lfo/sim/engine/cell_grid.hpp"

namespace lfo::sim {
namespace {

/// Bytes in GiB, three significant digits.
std::string gib(double bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", bytes / 1073741824.0);
  return b;
}

/// The machine's physical memory [bytes]; 0 when unknown (then nothing is refused for it).
double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0.0;
}

[[noreturn]] void fail(const std::string& msg) { throw ConfigError(msg); }
/// Seven significant digits: an error line stays one short line whatever the value (a full
/// round-trip print of 1e308 or of a ratio is noise there).
std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.7g", x);
  return b;
}

/// Angular frequency from whichever of ω, S, Γ was given (physics.md §1.1):
/// S = A²ω²/(g d), Γ = Aω²/g  ⇒  ω = sqrt(S g d)/A = sqrt(Γ g/A).
double omega_from(const DriveParams& d, double g) {
  switch (d.frequency_key) {
    case FrequencyKey::omega: return d.frequency_value;
    case FrequencyKey::strength:
      if (!(g > 0)) fail("drive.strength needs gravity.g > 0 (S = A²ω²/(g d)); give drive.omega instead");
      return std::sqrt(d.frequency_value * g) / d.amplitude;
    case FrequencyKey::gamma:
      if (!(g > 0)) fail("drive.gamma needs gravity.g > 0 (Γ = Aω²/g); give drive.omega instead");
      return std::sqrt(d.frequency_value * g / d.amplitude);
  }
  return 0.0;
}

/// One layer of the engine's cell grid over p's box: its cells and their edge [d].
struct GridLayer {
  double cells = 0, edge = 0;
};
GridLayer grid_layer(const Params& p) {
  const double shell = p.engine.neighbour_shell;
  const double cs = p.engine.neighbours == NeighbourSearch::lists ? std::max(p.engine.cell_size, 1.0 + shell) : p.engine.cell_size;
  auto across = [&](double l, bool periodic) { return std::max(1.0, std::floor((periodic ? l : l - 1.0) / cs)); };
  return {across(p.box.lx, p.box.x == SideBoundary::periodic) * across(p.box.ly, p.box.y == SideBoundary::periodic) *
              (p.box.z == ZBoundary::periodic ? std::max(1.0, std::floor(p.box.lz / cs)) : 1.0),
          cs};
}

}  // namespace

void resolve(Params& p) {
  Derived& d = p.derived;
  d = Derived{};
  const double g = p.gravity.g;

  // Box and boundaries.
  if (p.box.z == ZBoundary::periodic) {
    if (g != 0.0) fail("box.z = \"periodic\" needs gravity.g = 0 (got " + num(g) + "); it is for bulk tests");
    if (p.drive.shape != DriveShape::none) fail("box.z = \"periodic\" needs drive.shape = \"none\"; it is for bulk tests");
  }
  if (p.engine.riding && p.engine.neighbours != NeighbourSearch::lists)
    fail("engine.riding = true needs engine.neighbours = \"lists\" (riders are hidden from the neighbour lists' pair kernel)");
  // Cells must be at least one diameter (cells) or one neighbour-list diameter (lists) wide.
  const double cell = p.engine.neighbours == NeighbourSearch::lists ? std::max(p.engine.cell_size, 1.0 + p.engine.neighbour_shell)
                                                                     : p.engine.cell_size;
  auto check_extent = [&](const char* key, double l, bool periodic) {
    if (periodic && l < 3.0 * cell)
      fail(std::string(key) + " = " + num(l) + " is out of range for a periodic side: allowed ≥ 3 cells = " +
           num(3.0 * cell) + " (engine.cell_size, or 1 + engine.neighbour_shell with neighbour lists)");
    if (!periodic && l < 1.0) fail(std::string(key) + " = " + num(l) + " is out of range: allowed ≥ 1 (one diameter)");
  };
  check_extent("box.lx", p.box.lx, p.box.x == SideBoundary::periodic);
  check_extent("box.ly", p.box.ly, p.box.y == SideBoundary::periodic);
  if (p.box.z == ZBoundary::periodic) check_extent("box.lz", p.box.lz, true);

  // Particles: N = F l_x l_y (physics.md §1.2).
  const double base = p.box.lx * p.box.ly;
  if (p.particles.n_from_filling) {
    const double n = std::round(p.particles.filling * base);
    if (!(n <= static_cast<double>(std::int64_t{1} << 40)))
      fail("particles.filling = " + num(p.particles.filling) + " gives N = " + num(n) + " particles: allowed N ≤ 2^40");
    if (n < 1.0)
      fail("particles.filling = " + num(p.particles.filling) + " gives no particle in a " + num(p.box.lx) + " × " +
           num(p.box.ly) + " box: allowed ≥ " + num(0.5 / base));
    p.particles.n = static_cast<std::int64_t>(n);
  }
  d.n = p.particles.n;
  d.filling = static_cast<double>(d.n) / base;

  // Drive (physics.md §1.1, §2.1).
  if (p.drive.shape != DriveShape::none) {
    d.omega = omega_from(p.drive, g);
    const char* fkey = p.drive.frequency_key == FrequencyKey::omega ? "drive.omega"
                       : p.drive.frequency_key == FrequencyKey::strength ? "drive.strength" : "drive.gamma";
    if (!std::isfinite(d.omega) || !(d.omega > 0))
      fail(std::string(fkey) + " gives ω = " + num(d.omega) + ": allowed a finite ω > 0");
    const double S = p.drive.amplitude * p.drive.amplitude * d.omega * d.omega;
    if (!std::isfinite(S) || !std::isfinite(2.0 * std::numbers::pi / d.omega) || !(2.0 * std::numbers::pi / d.omega > 0))
      fail(std::string(fkey) + " and drive.amplitude give S = A²ω² = " + num(S) + ", T = 2π/ω = " + num(2.0 * std::numbers::pi / d.omega) +
           ": allowed finite, non-zero values");
    const Drive drive(p.drive.shape, p.drive.amplitude, d.omega);
    const double A = p.drive.amplitude;
    d.frequency = d.omega / (2.0 * std::numbers::pi);
    d.period = drive.period();
    d.strength = g > 0 ? A * A * d.omega * d.omega / g : std::numeric_limits<double>::infinity();
    d.gamma = g > 0 ? A * d.omega * d.omega / g : std::numeric_limits<double>::infinity();
    d.v0 = drive.v0();  // physics.md §2.1 (drive.cpp: the one home of v0 and α)
    d.alpha = drive.alpha();
    d.max_wall_speed = drive.max_speed();
    d.max_wall_acceleration = drive.max_acceleration();
  }
  p.drive.omega = d.omega;
  // The lattice's speeds and spins stay far below the bound a restored state is held to
  // (speed_bound; 10 standard deviations): init.rotational_temperature = 1e300 passed check and
  // ended in a Zeno loop at the first collisions (tests/fuzz).
  {
    const double v_cap = 0.1 * speed_bound(p, 0.0), inertia = moment_of_inertia(p);
    if (!(p.init.temperature <= v_cap * v_cap))
      fail("init.temperature = " + num(p.init.temperature) + ": allowed ≤ " + num(v_cap * v_cap) +
           " d²/t_g² (speeds far below the engine's bound " + num(10 * v_cap) + " d/t_g)");
    const double w_cap = 1e3 * v_cap;  // spins: 10³ × the speed bound (speed_bound's note)
    if (!(p.init.rotational_temperature <= inertia * w_cap * w_cap))
      fail("init.rotational_temperature = " + num(p.init.rotational_temperature) + ": allowed ≤ " + num(inertia * w_cap * w_cap) +
           " d²/t_g² (spins far below the engine's bound)");
  }
  // The TC window (physics.md §5) must be short against the drive's period and a fall: the
  // resting-contact guard kicks a resting ball to (g + α) t_c/4 (collide.hpp), which for
  // t_c ~ T gives the column energy without bound (issue #25 item 7: t_c = 1e6 took the
  // energy from 114 to 4e16 within a period and then crawled).
  if (g > 0 || p.drive.shape != DriveShape::none) {
    const double limit = 0.01 * (p.drive.shape == DriveShape::none ? 1.0 : std::min(d.period, 1.0));
    for (const auto& [key, tc] : {std::pair{"collision.tc", p.collision.t_c}, std::pair{"wall_collision.tc", p.wall_collision.t_c}})
      if (!(tc <= limit))
        fail(std::string(key) + " = " + num(tc) + ": allowed 0 ≤ t_c ≤ 0.01 min(T, t_g) = " + num(limit) +
             " t_g (the TC window must be short against the drive's period and a fall)");
  }

  // Initial lattice (physics.md §1.3) [PROPOSAL].
  const double min_spacing = 1.0 + 2.0 * p.init.perturbation;
  if (p.init.spacing < min_spacing)
    fail("init.spacing = " + num(p.init.spacing) + " is too small for init.perturbation = " + num(p.init.perturbation) +
         ": allowed init.spacing ≥ 1 + 2 × perturbation = " + num(min_spacing) + " (no initial overlaps)");
  const LatticeShape shape = lattice_shape(p);
  if (shape.nx < 1 || shape.ny < 1)
    fail("init.perturbation = " + num(p.init.perturbation) + " leaves no room for a lattice site across the box: allowed ≤ " +
         num(0.5 * (std::min(p.box.lx, p.box.ly) - 1.0)));
  if (p.box.z == ZBoundary::periodic && shape.nx * shape.ny * shape.nz_max < d.n) {
    // Largest spacing whose lattice holds N: k sites per side with k³ ≥ N (cubic boxes).
    const double per_side = std::ceil(std::cbrt(static_cast<double>(d.n)) - 1e-9);
    const double fit = std::min({p.box.lx, p.box.ly, p.box.lz}) / per_side;
    fail("particles: N = " + std::to_string(d.n) + " does not fit the initial lattice of the periodic box (at most " +
         std::to_string(shape.nx * shape.ny * shape.nz_max) + " sites with init.spacing = " + num(p.init.spacing) +
         "): allowed init.spacing ≤ " + num(std::floor(fit * 1000.0) / 1000.0) +
         " with init.perturbation ≤ (spacing − 1)/2");
  }
  if (p.box.z == ZBoundary::open && p.init.z0) {
    const double lowest = p.drive.amplitude + 0.5 + p.init.perturbation;
    if (*p.init.z0 < lowest)
      fail("init.z0 = " + num(*p.init.z0) + " is out of range: allowed ≥ A + a + init.perturbation = " + num(lowest) +
           " (above the highest floor position)");
  }
  // Times: [run] and output intervals are in periods when the run is given in periods.
  if (p.run.unit == RunUnit::periods && p.drive.shape == DriveShape::none)
    fail("run.periods needs a drive; with drive.shape = \"none\" give run.duration in t_g");
  d.time_unit = p.run.unit == RunUnit::periods ? d.period : 1.0;
  d.transient = p.run.transient * d.time_unit;
  d.duration = p.run.duration * d.time_unit;
  d.t_end = d.transient + d.duration;
  d.sample_interval = p.run.sample_interval * d.time_unit;
  d.checkpoint_interval = p.run.checkpoint_interval * d.time_unit;
  d.snapshot_interval = p.output.snapshot_interval * d.time_unit;
  d.field_window = p.output.field_window * d.time_unit;
  d.phase_window = p.output.phase_window * d.time_unit;
  // The phase observer's windows: at least one sample each, at most 65536 of them.
  if (const double lo = std::max(p.run.sample_interval, p.run.duration / 65536.0); p.output.phase && p.output.phase_window < lo)
    fail("output.phase_window = " + num(p.output.phase_window) + " is out of range: allowed ≥ " + num(lo) +
         " (run.sample_interval, and the measured window / 65536), in the run's unit");
  // More than one checkpoint or snapshot per sample and more than 10^6 of them make a run
  // practically endless (issue #25 item 2: a
  // snapshot every 1e-300 looped inside one sample; a checkpoint every 1e-12 never ended).
  {
    const double length = p.run.transient + p.run.duration;
    for (auto [key, v, span] : {std::tuple{"run.checkpoint_interval", p.run.checkpoint_interval, length},
                                std::tuple{"output.snapshot_interval", p.output.snapshot_interval, length}})
      if (v != 0.0 && v < p.run.sample_interval && !(span / v <= 1e6))
        fail(std::string(key) + " = " + num(v) + " is out of range: allowed 0, ≥ run.sample_interval = " + num(p.run.sample_interval) +
             ", or ≥ the run's length / 10^6 = " + num(span / 1e6) + " (in the run's unit)");
  }
  if (p.run.sample_interval > p.run.duration)
    fail("run.sample_interval = " + num(p.run.sample_interval) + " is out of range: allowed ≤ the measured window (" +
         num(p.run.duration) + ")");
  // Samples at t_k = transient + k Δt, t_k < t_end; a window that is a whole number of intervals
  // (20000 T / 0.05 T) gives exactly that number.
  // Counted in double first: a cast of a count beyond int64 is undefined behaviour.
  const char* window_key = p.run.unit == RunUnit::periods ? "run.periods" : "run.duration";
  if (!std::isfinite(d.t_end))
    fail(std::string(p.run.unit == RunUnit::periods ? "run.transient_periods + run.periods" : "run.transient + run.duration") +
         " = " + num(p.run.transient + p.run.duration) + " gives an infinite end time: allowed a finite run");
  const double samples = std::floor(p.run.duration / p.run.sample_interval * (1.0 + 1e-12));
  if (!(samples <= static_cast<double>(std::int64_t{1} << 34)))
    fail(std::string(window_key) + " / run.sample_interval = " + num(p.run.duration) + " / " + num(p.run.sample_interval) +
         " gives " + num(samples) + " samples: allowed at most 2^34");
  d.samples = static_cast<std::int64_t>(samples);
  // Memory (check and run refuse what this machine cannot hold): the engine's ≈ 340 B per particle
  // (docs/performance.md) rounded up to 512 for lists and calendar, and the recorded series —
  // z_cm, wall_z, time, n_below and one n_solid per g_free, 8 B each per sample — held three times
  // while a checkpoint or run.h5 is built.
  const double per_sample = 8.0 * (4.0 + static_cast<double>(p.output.g_free.size()) + (p.output.phase ? 1.0 : 0.0));
  // The phase observer's windowed fields: 40 B per (x, z') bin per window, the column's height
  // taken as N/(l_x l_y)/0.3 + 2A + 30 d (a dilute layer, the stroke and a hot top), held twice.
  double phase_bytes = 0.0;
  if (p.output.phase) {
    const double windows = std::ceil(p.run.duration / p.output.phase_window);
    const double nx = std::ceil(p.box.lx / p.output.field_bin);
    const double A = p.drive.shape == DriveShape::none ? 0.0 : p.drive.amplitude;
    const double rows = (static_cast<double>(d.n) / (p.box.lx * p.box.ly) / 0.3 + 2.0 * A + 30.0) / p.output.field_bin;
    phase_bytes = 2.0 * 40.0 * windows * nx * rows;
  }
  d.memory_bytes = 512.0 * static_cast<double>(d.n) + 3.0 * per_sample * samples + phase_bytes;
  const double ram = physical_memory_bytes();
  if (ram > 0 && d.memory_bytes > 0.8 * ram) {
    const double series = 3.0 * per_sample * samples, engine = 512.0 * static_cast<double>(d.n);
    // The phase windows' rows grow with the stroke 2A: a huge amplitude is named, not the window.
    const double stroke = p.drive.shape == DriveShape::none ? 0.0 : 2.0 * p.drive.amplitude;
    const bool by_stroke = stroke > static_cast<double>(d.n) / (p.box.lx * p.box.ly) / 0.3 + 30.0;
    const std::string key = phase_bytes > std::max(series, engine) ? std::string(by_stroke ? "drive.amplitude" : "output.phase_window")
                            : engine > series ? std::string(p.particles.n_from_filling ? "particles.filling" : "particles.n")
                                              : std::string(window_key) + " / run.sample_interval";
    fail(key + ": the run needs ≈ " + gib(d.memory_bytes) + " GiB (N = " + std::to_string(d.n) + ", " + num(samples) +
         " samples" + (phase_bytes > 0 ? ", " + gib(phase_bytes) + " GiB of phase-observer windows" : std::string()) +
         "): allowed at most 80% of this machine's " + gib(ram) + " GiB (a longer output.phase_window or output.phase = false needs less)");
  }
  // The cell grid's cap (engine/cell_grid.hpp): the box's cells per layer, and in an open box the
  // initial lattice's top (init.z0 and init.spacing), must fit 2^26 cells of the engine's cell
  // edge (issue #25 item 1: a lattice of spacing 1e10 overflowed the grid's layer index).
  {
    const GridLayer layer = grid_layer(p);
    if (!(layer.cells <= static_cast<double>(engine::kMaxGridCells)))
      fail("box.lx × box.ly = " + num(p.box.lx) + " × " + num(p.box.ly) + (p.box.z == ZBoundary::periodic ? " × " + num(p.box.lz) : std::string()) +
           " gives " + num(layer.cells) + " cells of " + num(layer.edge) + " d: allowed at most 2^26 cells (a smaller box, or a larger engine.cell_size)");
    if (p.box.z == ZBoundary::open && d.n > 0 && shape.nx > 0 && shape.ny > 0) {
      const double layers = std::ceil(static_cast<double>(d.n) / static_cast<double>(shape.nx * shape.ny));
      const double top = shape.z0 + (layers - 1.0) * shape.dz + p.init.perturbation;
      const double cap = grid_height_cap(p);
      if (!(top < cap))
        fail(std::string(p.init.z0 && std::abs(*p.init.z0) * 2 > (layers - 1.0) * shape.dz ? "init.z0 = " + num(*p.init.z0)
                                                                                           : "init.spacing = " + num(p.init.spacing)) +
             " puts the initial lattice's top (" + num(layers) + " layers) at z = " + num(top) + " d: allowed below z = " +
             num(cap) + " d, the cell grid's cap of 2^26 cells over this box");
    }
  }

  if (p.engine.riding_choice.automatic) p.engine.riding = riding_auto_decision(p).on;
}


double grid_height_cap(const Params& p) {
  if (p.box.z == ZBoundary::periodic) return std::numeric_limits<double>::infinity();
  const GridLayer layer = grid_layer(p);
  const double floor_low = p.drive.shape == DriveShape::none ? 0.0 : -p.drive.amplitude;
  return floor_low + std::floor(static_cast<double>(engine::kMaxGridCells) / layer.cells) * layer.edge;
}

double speed_bound(const Params& p, double top) {
  const double A = p.drive.shape == DriveShape::none ? 0.0 : p.drive.amplitude;
  return 1e4 + 100.0 * p.derived.max_wall_speed + 10.0 * std::sqrt(2.0 * p.gravity.g * std::max(top + A, 0.0));
}

double lift_off_gamma(DriveShape shape) {
  switch (shape) {
    case DriveShape::biparabolic: return std::numbers::pi * std::numbers::pi / 8.0;
    case DriveShape::sine: return 1.0;
    case DriveShape::none: return std::numeric_limits<double>::infinity();
  }
  return std::numeric_limits<double>::infinity();
}

RidingDecision riding_auto_decision(const Params& p) {
  const Derived& d = p.derived;
  if (p.box.z != ZBoundary::open || !(p.gravity.g > 0)) return {false, "off: no floor under gravity, nothing rests on one"};
  if (p.engine.neighbours != NeighbourSearch::lists) return {false, "off: riding needs engine.neighbours = \"lists\""};
  if (!(p.collision.e_n < 1) && !(p.wall_collision.e_n < 1)) return {false, "off: every collision is elastic, nothing comes to rest"};
  if (p.drive.shape == DriveShape::none) return {true, "on: no drive, the bed comes to rest on the floor"};
  const double lift_off = lift_off_gamma(p.drive.shape);
  const double limit = kRidingAutoMargin * lift_off;
  if (d.gamma < limit)
    return {true, "on: Gamma = " + num(d.gamma) + " < " + num(limit) + " (1.6 x the lift-off Gamma " + num(lift_off) +
                      "): the bed rests on the floor for much of each cycle"};
  return {false, "off: Gamma = " + num(d.gamma) + " >= " + num(limit) + " (1.6 x the lift-off Gamma " + num(lift_off) + "): the bed flies"};
}

void check_time_resolution(const Params& p) {
  const Derived& d = p.derived;
  // Times are doubles from t = 0: at t the resolution is t·2⁻⁵², and the TC model compares
  // intervals with t_c (physics.md §5). Runs whose end leaves less than 1% of t_c resolved are
  // refused (for t_c = 1e-6: t_end ≤ 4.5e7 t_g, 1.4e7 periods at S = 400).
  double tc = 0;
  for (double c : {p.collision.t_c, p.wall_collision.t_c})
    if (c > 0) tc = tc > 0 ? std::min(tc, c) : c;
  const double resolution = std::ldexp(d.t_end, -52);
  if (tc > 0 && resolution > 0.01 * tc)
    throw ConfigError(std::string(p.run.unit == RunUnit::periods ? "run.transient_periods + run.periods" : "run.transient + run.duration") +
                      " ends at t = " + num(d.t_end) + " t_g, where double precision resolves only " + num(resolution) +
                      " t_g: allowed t_end ≤ " + num(0.01 * tc * std::ldexp(1.0, 52)) + " t_g (1% of collision.tc resolved)");
}

std::string_view to_string(SideBoundary b) { return b == SideBoundary::wall ? "wall" : "periodic"; }
std::string_view to_string(ZBoundary b) { return b == ZBoundary::open ? "open" : "periodic"; }
std::string_view to_string(DriveShape s) {
  switch (s) {
    case DriveShape::biparabolic: return "biparabolic";
    case DriveShape::sine: return "sine";
    case DriveShape::none: return "none";
  }
  return "?";
}
std::string_view to_string(TcTangential t) {
  switch (t) {
    case TcTangential::smooth: return "smooth";
    case TcTangential::rough_elastic: return "rough_elastic";
    case TcTangential::keep: return "keep";
  }
  return "?";
}
std::string_view to_string(InitKind k) { return k == InitKind::continue_run ? "continue" : "lattice"; }
std::string_view to_string(NeighbourSearch n) { return n == NeighbourSearch::lists ? "lists" : "cells"; }

}  // namespace lfo::sim
