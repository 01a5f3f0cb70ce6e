#include "lfo/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/engine_detail.hpp"
#include "lfo/sim/kinematics.hpp"
#include "lfo/sim/predict.hpp"
#include "pair_kernel.hpp"

namespace lfo::sim {
using namespace engine_detail;

// ---------------------------------------------------------------------------------------------
// Neighbour lists (engine.neighbours = "lists") [PROPOSAL; Verlet lists as in Smallenburg's
// EDMD]: j is in i's list, and i in j's, exactly when their list centres are closer than
// 1 + shell. A particle renews its list when it may have moved shell/2 from its centre, so two
// particles that touch are always in each other's lists. Cells index the list centres, which
// move only at renewals: no cell-crossing events.
// ---------------------------------------------------------------------------------------------
void Simulation::setup_lists() {
  // Every list from scratch, after the grid holds the particles (the list centres are the
  // positions); the 27 periodic image shifts; the pair kernel's width.
  const std::size_t n = k_.size();
  const double Lx = grid_.Lx, Ly = grid_.Ly, Lz = grid_.Lz;
  R_.resize(n);
  for (std::size_t i = 0; i < n; ++i) R_[i] = k_[i].r;
  for (Kinematics& k : k_) k.list_count = 0;
  list_.assign(n * cap_, 0);
  for (std::uint32_t c = 0; c < 27; ++c) {
    const double s[3] = {-1.0, 0.0, 1.0};
    image_[4 * c] = s[c % 3] * (grid_.px ? Lx : 0.0);
    image_[4 * c + 1] = s[c / 3 % 3] * (grid_.py ? Ly : 0.0);
    image_[4 * c + 2] = s[c / 9] * (grid_.pz ? Lz : 0.0);
    image_[4 * c + 3] = 0.0;
  }
  const char* simd = std::getenv("LFO_SIMD");
  avx_ = detail::cpu_has_avx() && !(simd && std::string_view(simd) == "off");
  initial_build_ = true;
  for (std::uint32_t i = 0; i < n; ++i) build_list(i);
  initial_build_ = false;
  fit_list_capacity();
}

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

void Simulation::relayout_lists(std::uint32_t cap) {
  std::vector<std::uint32_t> lists(k_.size() * cap, 0);
  for (std::size_t i = 0; i < k_.size(); ++i) std::copy_n(&list_[i * cap_], k_[i].list_count, &lists[i * cap]);
  list_.swap(lists);
  cap_ = cap;
}

void Simulation::grow_list_capacity() {
  // Rare (a dense pocket beyond the capacity): a quarter more and re-lay the lists.
  relayout_lists((cap_ + cap_ / 4 + 4 + 3) & ~3u);
}

void Simulation::fit_list_capacity() {
  // The lists' memory is N × capacity while the lists hold ~15 entries at φ = 0.45: the capacity
  // follows the longest list with a quarter to spare (issue #26, memory), at the start and at each
  // renumbering. Only the layout changes: every list keeps its entries in their order.
  std::uint32_t longest = 0;
  for (const Kinematics& k : k_) longest = std::max(longest, k.list_count);
  const std::uint32_t cap = std::max<std::uint32_t>(8, (longest + longest / 4 + 4 + 3) & ~3u);
  if (cap < cap_) relayout_lists(cap);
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
  const std::int32_t cx = grid_.cx[i], cy = grid_.cy[i], cz = grid_.cz[i];
  auto slabs = [](double x, double o, double h, std::int32_t c, double* g2) {
    const double lo = std::max(0.0, x - (o + c * h)), hi = std::max(0.0, o + (c + 1) * h - x);
    g2[0] = lo * lo, g2[1] = 0.0, g2[2] = hi * hi;
  };
  double gx[3], gy[3], gz[3];
  slabs(Ri.x, grid_.ox, grid_.hx, cx, gx);
  slabs(Ri.y, grid_.oy, grid_.hy, cy, gy);
  slabs(Ri.z, grid_.oz, grid_.hz, cz, gz);
  const double reach = std::sqrt(list_radius2_) + 1e-6, reach2 = reach * reach;
  const std::uint32_t first = initial_build_ ? i + 1 : 0;  // the initial build takes j > i only
  std::uint32_t kept = 0;
  grid_.for_each_neighbour(cx, cy, cz, [&](std::uint32_t cell, double sx, double sy, double sz, int k) {
    if (gx[k % 3] + gy[k / 3 % 3] + gz[k / 9] >= reach2) return;
    // The cell's periodic image is the pair's minimum image: a periodic side holds at least 3
    // cells of at least 1 + shell, so only one image of j can be within 1 + shell of i.
    auto sign = [](double v) { return (v > 0.0) - (v < 0.0); };
    const auto code = static_cast<std::uint32_t>((sign(sx) + 1) + 3 * (sign(sy) + 1) + 9 * (sign(sz) + 1));
    const Vec3 Rs{Ri.x - sx, Ri.y - sy, Ri.z - sz};
    for (std::int32_t j = grid_.head[cell]; j >= 0; j = grid_.next[j]) {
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
  if (is_rider(i)) {
    // A rider's list follows the floor (docs/engine.md, "Riding"): free particles new to it have not
    // searched against it yet.
    added_.clear();
    renew_list(i, rider_position(i, now_), &added_);
    for (const std::uint32_t j : added_)
      if (!riding_[j]) predict(j);
    predict_rider(i);
    return;
  }
  advance_particle(i);
  wrap_into_box(k_[i].r);
  renew_list(i, k_[i].r);
  predict(i);
}

void Simulation::renew_list(std::uint32_t i, const Vec3& r, std::vector<std::uint32_t>* added) {
  grid_.remove(i);
  R_[i] = r;
  grid_.locate(i, r);
  if (!grid_.pz) grid_.grow_layers(grid_.cz[i] + 1);
  grid_.insert(i);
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
    if (!contains(old_list_.data(), n_old, candidates_[m])) {
      list_add(candidates_[m] & kIndexMask, mirror(candidates_[m], i));
      if (added) added->push_back(candidates_[m] & kIndexMask);
    }
}

}  // namespace lfo::sim
