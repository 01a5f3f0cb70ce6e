// The cell grid of the engine (physics.md §9.2): cells at least engine.cell_size wide that cover
// the centre ranges [a, l − a] between walls or [0, l) along a periodic side; in an open box the
// layers start at the lowest possible centre Z0 = −A + a and grow upwards on demand. Each cell
// holds a doubly linked list of particle indices (head/next/prev); a particle's cell coordinates
// (cx, cy, cz) are stored, never recomputed from its position in flight (§3.6).
//
// What it indexes is the engine's choice: list centres with neighbour lists, current positions
// with cell crossings. The grid knows geometry and membership only — no time, no events.
#pragma once

#include <cstdint>
#include <vector>

#include "lfo/sim/io/sections.hpp"
#include "lfo/sim/predict.hpp"
#include "lfo/sim/vec3.hpp"

namespace lfo::sim::engine {

/// The grid's cap: at most 2^26 cells (512 MiB of heads), checked by resolve() for the box and the
/// initial lattice, and by grow_layers() for a particle that rises above it.
inline constexpr std::int64_t kMaxGridCells = std::int64_t{1} << 26;

/// The box as the grid sees it: side lengths and which axes are periodic.
struct GridBox {
  double lx = 0, ly = 0, lz = 0;
  bool px = false, py = false, pz = false;
};

struct CellGrid {
  std::int32_t nx = 1, ny = 1, nz = 1;
  double hx = 1, hy = 1, hz = 1, ox = 0, oy = 0, oz = 0;
  bool px = false, py = false, pz = false;
  double Lx = 0, Ly = 0, Lz = 0;
  std::vector<std::int32_t> head;  ///< first particle of each cell (−1: empty)
  std::vector<std::int32_t> next, prev;
  std::vector<std::int32_t> cx, cy, cz;

  /// Lays out the cells (no particle yet): `cell_size` the smallest width, `z0` the lowest layer's
  /// lower edge in an open box (ignored when z is periodic); n particles, none inserted.
  void setup(const GridBox& box, double cell_size, double z0, std::size_t n);
  /// Empties every cell and inserts particles n−1 … 0, so that each cell's list ascends.
  void rebuild();

  std::uint32_t index(std::int32_t x, std::int32_t y, std::int32_t z) const {
    return static_cast<std::uint32_t>(x + nx * (y + ny * z));
  }
  /// Sets particle i's cell coordinates from position r (clamped to the grid; in an open box the
  /// layer is not clamped from above — the caller grows the grid).
  void locate(std::uint32_t i, const Vec3& r);
  void insert(std::uint32_t i);
  void remove(std::uint32_t i);
  /// At least nz layers (open box). Throws when the grid would pass its cap of 2^26 cells.
  void grow_layers(std::int32_t nz_wanted);
  /// Moves particle i to the neighbouring cell through `face` (0 −x, 1 +x, 2 −y, 3 +y, 4 −z, 5 +z),
  /// wrapping its position r by a box length across a periodic face and growing an open top.
  void cross(std::uint32_t i, std::uint8_t face, Vec3& r);

  /// Calls f(cell, sx, sy, sz, k) for the up to 27 cells around (x, y, z), in z, y, x order; (sx,
  /// sy, sz) is the periodic image shift of that cell's particles (0 without a wrap) and
  /// k = (dx + 1) + 3 (dy + 1) + 9 (dz + 1) its place in the 3×3×3 block.
  template <class F>
  void for_each_neighbour(std::int32_t x, std::int32_t y, std::int32_t z, F&& f) const;

  /// Offers particle i's earliest crossing of each axis's faces of its cell to offer(τ, face)
  /// (physics.md §3.6): linear in x and y, with gravity g in z. A face that is a wall is never
  /// crossed (the wall event comes first); an open box has no lower face below layer 0.
  template <class Offer>
  void offer_crossings(std::uint32_t i, const Vec3& r, const Vec3& v, double g, Offer&& offer) const;

  /// The particles in Morton (Z-curve) order of their cells, each cell's list in its order: the
  /// renumbering that keeps neighbours in space next to each other in memory.
  std::vector<std::uint32_t> morton_order() const;
  /// Permutes the per-particle coordinates with the renumbering new k ← old order[k].
  void permute(const std::vector<std::uint32_t>& order);

  void save(io::SectionWriter& w) const;
  void restore(const io::SectionReader& r);
  /// Checks sizes, coordinates and the linked lists of a restored grid against n particles: every
  /// particle in exactly one list, the one of its own cell, with consistent back links (a forged
  /// cycle would loop the neighbour search forever). Returns an empty string or what is wrong.
  std::string validate(std::size_t n) const;
  /// Whether a centre c lies in its recorded cell of particle i, to `tol` at a face (the last layer
  /// of an open box has no top).
  bool holds(std::uint32_t i, const Vec3& c, double tol) const;
  std::size_t memory_bytes() const;
};

template <class F>
void CellGrid::for_each_neighbour(std::int32_t x0, std::int32_t y0, std::int32_t z0, F&& f) const {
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
    const std::int32_t z = wrap(z0 + dz, nz, pz, Lz, sz);
    if (z < 0) continue;
    for (std::int32_t dy = -1; dy <= 1; ++dy) {
      double sy;
      const std::int32_t y = wrap(y0 + dy, ny, py, Ly, sy);
      if (y < 0) continue;
      for (std::int32_t dx = -1; dx <= 1; ++dx) {
        double sx;
        const std::int32_t x = wrap(x0 + dx, nx, px, Lx, sx);
        if (x < 0) continue;
        f(index(x, y, z), sx, sy, sz, (dx + 1) + 3 * (dy + 1) + 9 * (dz + 1));
      }
    }
  }
}

template <class Offer>
void CellGrid::offer_crossings(std::uint32_t i, const Vec3& r, const Vec3& v, double g, Offer&& offer) const {
  const std::int32_t x = cx[i], y = cy[i], z = cz[i];
  const double x0 = ox + x * hx, y0 = oy + y * hy, z0 = oz + z * hz;
  // One axis in x or y: position r, velocity v, the cell [lo, lo + h), cell c of n; the faces are
  // `low` (towards −) and low + 1.
  auto linear_faces = [&](double p, double u, double lo, double h, bool periodic, std::int32_t c, std::int32_t n,
                          std::uint8_t low) {
    if (u > 0.0 && (periodic || c < n - 1)) offer(nonneg((lo + h - p) / u), static_cast<std::uint8_t>(low + 1));
    else if (u < 0.0 && (periodic || c > 0)) offer(nonneg((p - lo) / -u), low);
  };
  linear_faces(r.x, v.x, x0, hx, px, x, nx, 0);
  linear_faces(r.y, v.y, y0, hy, py, y, ny, 2);
  const ZCrossing zc = predict_z_faces(r.z, v.z, z0, z0 + hz, pz ? 0.0 : g, pz || z > 0);
  offer(zc.tau, static_cast<std::uint8_t>(zc.up ? 5 : 4));
}

}  // namespace lfo::sim::engine
