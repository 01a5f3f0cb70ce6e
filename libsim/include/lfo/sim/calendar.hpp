// The event calendar (physics.md §9.3–9.4): one entry per slot — one slot per particle holding its
// earliest predicted event, plus a few global slots — in a complete binary tree ("tournament
// tree", Marín, Risso & Cordero 1993). Each internal node holds the winner of its two children,
// (time, slot) together, so a match reads one cache line (the two children are adjacent) instead
// of two random entries of a time table; an update re-plays the matches from the leaf towards the
// root: O(log N), no allocation. Ties are broken by the smaller slot index, so the order of events
// is deterministic.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace lfo::sim {

class Calendar {
 public:
  Calendar() = default;
  explicit Calendar(std::uint32_t slots) { reset(slots); }

  /// `slots` slots, every time +inf.
  void reset(std::uint32_t slots) {
    leaves_ = 1;
    while (leaves_ < slots) leaves_ <<= 1;
    node_.assign(2 * static_cast<std::size_t>(leaves_), Node{});
    for (std::uint32_t s = 0; s < leaves_; ++s) node_[leaves_ + s] = {kInf, s};
    rebuild();
  }

  /// Replaces every slot's time at once (O(slots)); slots beyond `times` get +inf.
  void assign(const std::vector<double>& times) {
    for (std::uint32_t s = 0; s < leaves_; ++s) node_[leaves_ + s] = {s < times.size() ? times[s] : kInf, s};
    rebuild();
  }

  /// Sets the time of `slot` and restores the tree. The replay stops as soon as a node's winner
  /// (slot and time) comes out unchanged: nothing above it can change.
  void set(std::uint32_t slot, double t) {
    std::uint32_t p = leaves_ + slot;
    node_[p].t = t;
    while (p > 1) {
      const Node w = match(p & ~1u);
      p >>= 1;
      if (w.t == node_[p].t && w.slot == node_[p].slot) break;
      node_[p] = w;
    }
  }

  /// Starts loading the nodes an update of `slot` will read (those near the leaves fall out of
  /// the caches in large systems); a hint, no effect on the result.
  void prefetch(std::uint32_t slot) const {
    for (std::uint32_t p = leaves_ + slot; p > 1; p >>= 1) __builtin_prefetch(&node_[p & ~1u]);
  }

  std::uint32_t top() const { return node_[1].slot; }
  double top_time() const { return node_[1].t; }
  double time(std::uint32_t slot) const { return node_[leaves_ + slot].t; }
  /// Every slot's time (leaves beyond the slots in use included, +inf).
  std::vector<double> times() const {
    std::vector<double> t(leaves_);
    for (std::uint32_t s = 0; s < leaves_; ++s) t[s] = node_[leaves_ + s].t;
    return t;
  }
  std::size_t memory_bytes() const { return node_.capacity() * sizeof(Node); }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  struct Node {
    double t = kInf;
    std::uint32_t slot = 0;
  };
  /// Winner of the sibling pair (left, left + 1): every slot under the left child is smaller than
  /// every slot under the right one, so the left child wins ties.
  Node match(std::uint32_t left) const { return node_[left + 1].t < node_[left].t ? node_[left + 1] : node_[left]; }
  void rebuild() {
    // With one leaf the leaf is the root (index 1) and there is nothing to play.
    for (std::uint32_t p = leaves_ - 1; p >= 1; --p) node_[p] = match(2 * p);
  }

  std::uint32_t leaves_ = 1;
  std::vector<Node> node_;  ///< heap order: root at 1, children of p at 2p and 2p + 1, leaves from leaves_
};

}  // namespace lfo::sim
