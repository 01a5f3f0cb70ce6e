#include "lfo/sim/engine/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "lfo/sim/params.hpp"  // kRadius

namespace lfo::sim::engine {
namespace {
constexpr std::int64_t kMaxCells = kMaxGridCells;
}

void CellGrid::setup(const GridBox& box, double cs, double z0, std::size_t n) {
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
  px = box.px, py = box.py, pz = box.pz;
  Lx = box.lx, Ly = box.ly, Lz = box.lz;
  axis(Lx, px, nx, hx, ox);
  axis(Ly, py, ny, hy, oy);
  if (pz) {
    axis(Lz, true, nz, hz, oz);
  } else {
    hz = cs;
    oz = z0;
    nz = 1;
  }
  next.assign(n, -1);
  prev.assign(n, -1);
  cx.assign(n, 0);
  cy.assign(n, 0);
  cz.assign(n, 0);
  head.assign(static_cast<std::size_t>(nx) * ny * nz, -1);
}

void CellGrid::rebuild() {
  std::fill(head.begin(), head.end(), -1);
  for (auto k = static_cast<std::uint32_t>(cx.size()); k-- > 0;) insert(k);  // descending: each cell's list ascends
}

void CellGrid::locate(std::uint32_t i, const Vec3& r) {
  auto clamped = [](double x, double o, double h, std::int32_t nc) {
    return static_cast<std::int32_t>(std::clamp(std::floor((x - o) / h), 0.0, static_cast<double>(nc - 1)));
  };
  cx[i] = clamped(r.x, ox, hx, nx);
  cy[i] = clamped(r.y, oy, hy, ny);
  cz[i] = pz ? clamped(r.z, oz, hz, nz) : static_cast<std::int32_t>(std::max(0.0, std::floor((r.z - oz) / hz)));
}

void CellGrid::grow_layers(std::int32_t nz_wanted) {
  if (nz_wanted <= nz && !head.empty()) return;
  const std::int64_t cells = static_cast<std::int64_t>(nx) * ny * nz_wanted;
  if (cells > kMaxCells)
    throw std::runtime_error("a particle rose to z = " + std::to_string(oz + nz_wanted * hz) +
                             " d, above the cell grid's cap of " + std::to_string(kMaxCells) + " cells");
  nz = std::max(nz, nz_wanted);
  head.resize(static_cast<std::size_t>(cells), -1);
}

void CellGrid::insert(std::uint32_t i) {
  const std::uint32_t c = index(cx[i], cy[i], cz[i]);
  const std::int32_t h = head[c];
  next[i] = h;
  prev[i] = -1;
  if (h >= 0) prev[h] = static_cast<std::int32_t>(i);
  head[c] = static_cast<std::int32_t>(i);
}

void CellGrid::remove(std::uint32_t i) {
  const std::int32_t nx_i = next[i], pv = prev[i];
  if (pv >= 0) next[pv] = nx_i;
  else head[index(cx[i], cy[i], cz[i])] = nx_i;
  if (nx_i >= 0) prev[nx_i] = pv;
}

void CellGrid::cross(std::uint32_t i, std::uint8_t face, Vec3& r) {
  remove(i);
  switch (face) {
    case 0: if (--cx[i] < 0) cx[i] += nx, r.x += Lx; break;
    case 1: if (++cx[i] >= nx) cx[i] -= nx, r.x -= Lx; break;
    case 2: if (--cy[i] < 0) cy[i] += ny, r.y += Ly; break;
    case 3: if (++cy[i] >= ny) cy[i] -= ny, r.y -= Ly; break;
    case 4: if (--cz[i] < 0) cz[i] += nz, r.z += Lz; break;
    case 5:
      if (++cz[i] >= nz) {
        if (pz) cz[i] -= nz, r.z -= Lz;
        else grow_layers(cz[i] + 1);
      }
      break;
    default: break;
  }
  insert(i);
}

std::vector<std::uint32_t> CellGrid::morton_order() const {
  // (Axes beyond 2^21 cells — a column risen past ~3·10⁶ d — lose locality, not correctness: the
  // sort key is (code, cell).)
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
  cells.reserve(head.size());
  const auto ux = static_cast<std::uint32_t>(nx), uy = static_cast<std::uint32_t>(ny);
  for (std::uint32_t c = 0; c < head.size(); ++c) {
    if (head[c] < 0) continue;
    const std::uint32_t x = c % ux, y = c / ux % uy, z = c / (ux * uy);
    cells.emplace_back(spread(x) | spread(y) << 1 | spread(z) << 2, c);
  }
  std::sort(cells.begin(), cells.end());
  std::vector<std::uint32_t> order;
  order.reserve(cx.size());
  for (const auto& [key, c] : cells)
    for (std::int32_t j = head[c]; j >= 0; j = next[j]) order.push_back(static_cast<std::uint32_t>(j));
  return order;
}

void CellGrid::permute(const std::vector<std::uint32_t>& order) {
  for (auto* v : {&cx, &cy, &cz}) {
    const std::vector<std::int32_t> old = *v;
    for (std::size_t k = 0; k < order.size(); ++k) (*v)[k] = old[order[k]];
  }
}

// The checkpoint layout of the grid (checkpoint format 8): nz, then the arrays.
void CellGrid::save(io::SectionWriter& w) const {
  w.put("engine.cells.nz", nz), w.put("engine.cells.head", head), w.put("engine.cells.next", next), w.put("engine.cells.prev", prev);
  w.put("engine.cells.cx", cx), w.put("engine.cells.cy", cy), w.put("engine.cells.cz", cz);
}

void CellGrid::restore(const io::SectionReader& r) {
  r.get("engine.cells.nz", nz), r.get("engine.cells.head", head), r.get("engine.cells.next", next), r.get("engine.cells.prev", prev);
  r.get("engine.cells.cx", cx), r.get("engine.cells.cy", cy), r.get("engine.cells.cz", cz);
}

std::string CellGrid::validate(std::size_t n) const {
  for (std::size_t m : {next.size(), prev.size(), cx.size(), cy.size(), cz.size()})
    if (m != n) return "an array of " + std::to_string(m) + " entries for " + std::to_string(n) + " particles";
  if (nz < 1 || nz > (1 << 24) || head.size() != static_cast<std::size_t>(nx) * ny * nz) return "the cell grid";
  const auto link = [n](std::int32_t j) { return j >= -1 && (j < 0 || static_cast<std::size_t>(j) < n); };
  for (std::size_t i = 0; i < n; ++i)
    if (cx[i] < 0 || cx[i] >= nx || cy[i] < 0 || cy[i] >= ny || cz[i] < 0 || cz[i] >= nz || !link(next[i]) || !link(prev[i]))
      return "particle " + std::to_string(i) + "'s cell";
  std::vector<char> listed(n, 0);
  std::size_t visited = 0;
  for (std::size_t c = 0; c < head.size(); ++c) {
    if (!link(head[c])) return "a cell's head";
    std::int32_t before = -1;
    for (std::int32_t j = head[c]; j >= 0; before = j, j = next[static_cast<std::size_t>(j)]) {
      const auto u = static_cast<std::size_t>(j);
      if (listed[u]++ || ++visited > n || prev[u] != before || index(cx[u], cy[u], cz[u]) != c)
        return "the cell lists (particle " + std::to_string(j) + ")";
    }
  }
  if (visited != n) return "the cell lists hold " + std::to_string(visited) + " of " + std::to_string(n) + " particles";
  return {};
}

bool CellGrid::holds(std::uint32_t i, const Vec3& c, double tol) const {
  auto in = [tol](double x, double o, double h, std::int32_t ci, std::int32_t nc, bool open_top) {
    const double lo = o + ci * h, hi = o + (ci + 1) * h;
    return (ci == 0 || x >= lo - tol) && ((ci == nc - 1 && !open_top) || x <= hi + tol);
  };
  return in(c.x, ox, hx, cx[i], nx, false) && in(c.y, oy, hy, cy[i], ny, false) && in(c.z, oz, hz, cz[i], nz, !pz);
}

std::size_t CellGrid::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(head) + bytes(next) + bytes(prev) + bytes(cx) + bytes(cy) + bytes(cz);
}

}  // namespace lfo::sim::engine
