#include "lfo/sim/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "lfo/sim/rng.hpp"

namespace lfo::sim {
namespace {

/// Sites across one side: walls keep every site `margin` inside [a, l − a]; periodic sides
/// spread floor(l/spacing) sites evenly.
void axis(double l, bool periodic, double spacing, double margin, std::int64_t& n, double& first, double& step) {
  if (periodic) {
    n = static_cast<std::int64_t>(std::floor(l / spacing));
    step = n > 0 ? l / static_cast<double>(n) : 0.0;
    first = 0.5 * step;
    return;
  }
  const double span = l - 2.0 * kRadius - 2.0 * margin;
  if (span < 0.0) {
    n = 0;
    return;
  }
  n = static_cast<std::int64_t>(std::floor(span / spacing)) + 1;
  step = spacing;
  first = kRadius + margin + 0.5 * (span - static_cast<double>(n - 1) * spacing);
}

}  // namespace

LatticeShape lattice_shape(const Params& p) {
  LatticeShape s;
  const double sp = p.init.spacing, m = p.init.perturbation;
  axis(p.box.lx, p.box.x == SideBoundary::periodic, sp, m, s.nx, s.x0, s.dx);
  axis(p.box.ly, p.box.y == SideBoundary::periodic, sp, m, s.ny, s.y0, s.dy);
  if (p.box.z == ZBoundary::periodic) {
    axis(p.box.lz, true, sp, m, s.nz_max, s.z0, s.dz);
  } else {
    s.nz_max = std::numeric_limits<std::int64_t>::max();
    s.z0 = p.init.z0.value_or(p.drive.amplitude + 1.0);
    s.dz = sp;
  }
  return s;
}

ParticleStates initial_state(const Params& p) {
  if (p.init.kind == InitKind::continue_run)
    throw std::invalid_argument("initial_state: init.kind = \"continue\" starts from a run's final state (io::starting_state)");
  const LatticeShape s = lattice_shape(p);
  const std::int64_t n = p.derived.n;
  const std::int64_t per_layer = s.nx * s.ny;
  const bool periodic = p.box.z == ZBoundary::periodic;
  const std::int64_t sites = periodic ? per_layer * s.nz_max : n;
  Rng rng(p.init.seed);
  ParticleStates st;
  st.r.resize(static_cast<std::size_t>(n));
  st.v.resize(st.r.size());
  st.w.resize(st.r.size());
  const double pert = p.init.perturbation;
  for (std::int64_t i = 0; i < n; ++i) {
    // Periodic: spread N over all sites; open: fill the lowest layers first.
    // site = floor(i · sites / n) without overflow: i (sites/n) + floor(i (sites mod n) / n).
    const std::int64_t site = periodic ? i * (sites / n) + (i * (sites % n)) / n : i;
    const std::int64_t layer = site / per_layer, in_layer = site % per_layer;
    const std::int64_t iy = in_layer / s.nx, ix = in_layer % s.nx;
    Vec3 r{s.x0 + static_cast<double>(ix) * s.dx, s.y0 + static_cast<double>(iy) * s.dy,
           s.z0 + static_cast<double>(layer) * s.dz};
    r += Vec3{rng.uniform(-pert, pert), rng.uniform(-pert, pert), rng.uniform(-pert, pert)};
    st.r[static_cast<std::size_t>(i)] = r;
  }
  const double sv = std::sqrt(p.init.temperature);  // m = 1: variance T per component
  for (auto& v : st.v) v = Vec3{sv * rng.normal(), sv * rng.normal(), sv * rng.normal()};
  const double inertia = moment_of_inertia(p);
  const double sw = std::sqrt(p.init.rotational_temperature / inertia);
  for (auto& w : st.w) w = Vec3{sw * rng.normal(), sw * rng.normal(), sw * rng.normal()};

  const bool all_periodic = periodic && p.box.x == SideBoundary::periodic && p.box.y == SideBoundary::periodic;
  if (all_periodic && n > 1) {
    Vec3 mean{};
    for (const auto& v : st.v) mean += v;
    mean *= 1.0 / static_cast<double>(n);
    double sum2 = 0.0;
    for (auto& v : st.v) {
      v -= mean;
      sum2 += norm2(v);
    }
    if (sum2 > 0.0) {
      const double scale = std::sqrt(3.0 * static_cast<double>(n) * p.init.temperature / sum2);
      for (auto& v : st.v) v *= scale;
    }
  }
  return st;
}

PairOverlap deepest_overlap(const std::vector<Vec3>& r, const Params& p, double stop_above) {
  // Cells of at least 1 d: a touching pair lies in neighbouring cells. A periodic axis of length l
  // has floor(l) cells that wrap (at least 3, else every pair is compared across it); other axes
  // are unbounded (a forged state may lie anywhere) and hashed.
  const bool periodic[3] = {p.box.x == SideBoundary::periodic, p.box.y == SideBoundary::periodic, p.box.z == ZBoundary::periodic};
  const double length[3] = {p.box.lx, p.box.ly, p.box.lz};
  std::int64_t wrap[3];
  double edge[3];
  for (int a = 0; a < 3; ++a) {
    wrap[a] = periodic[a] ? std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(length[a]))) : 0;
    edge[a] = periodic[a] ? length[a] / static_cast<double>(wrap[a]) : 1.0;
  }
  auto coordinate = [&](const Vec3& x, int a) { return a == 0 ? x.x : a == 1 ? x.y : x.z; };
  auto cell_of = [&](const Vec3& x, int a) {
    double c = std::floor(coordinate(x, a) / edge[a]);
    if (periodic[a]) c -= static_cast<double>(wrap[a]) * std::floor(c / static_cast<double>(wrap[a]));
    return static_cast<std::int64_t>(std::clamp(c, -1e15, 1e15));
  };
  auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^
           static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull;
  };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  cells.reserve(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) cells[key(cell_of(r[i], 0), cell_of(r[i], 1), cell_of(r[i], 2))].push_back(static_cast<std::uint32_t>(i));
  auto image = [&](double d, int a) { return periodic[a] ? d - length[a] * std::nearbyint(d / length[a]) : d; };
  PairOverlap worst{-std::numeric_limits<double>::infinity(), 0, 0};
  for (std::size_t i = 0; i < r.size(); ++i) {
    const std::int64_t c[3] = {cell_of(r[i], 0), cell_of(r[i], 1), cell_of(r[i], 2)};
    std::int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      const bool all = periodic[a] && wrap[a] < 3;  // every cell of the axis is a neighbour
      lo[a] = all ? 0 : c[a] - 1, hi[a] = all ? wrap[a] - 1 : c[a] + 1;
    }
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
        for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
          auto wrapped = [&](std::int64_t v, int a) { return periodic[a] ? (v % wrap[a] + wrap[a]) % wrap[a] : v; };
          const auto it = cells.find(key(wrapped(x, 0), wrapped(y, 1), wrapped(z, 2)));
          if (it == cells.end()) continue;
          for (std::uint32_t j : it->second) {
            if (j <= i) continue;  // each pair once
            const Vec3 d{image(r[i].x - r[j].x, 0), image(r[i].y - r[j].y, 1), image(r[i].z - r[j].z, 2)};
            const double depth = 1.0 - norm(d);
            if (depth > worst.depth) worst = {depth, i, j};
            if (worst.depth > stop_above) return worst;  // (all N at one point: not N² pairs)
          }
        }
  }
  return worst;
}

}  // namespace lfo::sim
