#include "lfo/sim/lattice.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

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
  const double inertia = p.particles.inertia_factor * kRadius * kRadius;  // I = q m a²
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

}  // namespace lfo::sim
