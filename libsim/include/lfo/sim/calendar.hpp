// The event calendar (physics.md §9.3–9.4): one entry per slot — one slot per particle holding its
// earliest predicted event, plus a few global slots — in a complete binary tree ("tournament
// tree", Marín, Risso & Cordero 1993). Each internal node holds the winner of its two children,
// (time, slot) together, so a match reads one cache line (the two children are adjacent) instead
// of two random entries of a time table; the leaves are the slots' times alone (a leaf's slot is
// its index): 24 bytes a leaf instead of 32 (issue #26: 25 MB instead of 33.5 MB at N = 10⁶). An
// update re-plays the matches from the leaf towards the root: O(log N), no allocation. Ties are
// broken by the smaller slot index, so the order of events is deterministic.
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
    leaves_ = 2;  // at least one match: the root is always an internal node
    while (leaves_ < slots) leaves_ <<= 1;
    leaf_.assign(leaves_, kInf);
    node_.assign(leaves_, Node{});
    rebuild();
  }

  /// Replaces every slot's time at once (O(slots)); slots beyond `times` get +inf.
  void assign(const std::vector<double>& times) {
    for (std::uint32_t s = 0; s < leaves_; ++s) leaf_[s] = s < times.size() ? times[s] : kInf;
    rebuild();
  }

  /// Sets the time of `slot` and restores the tree. The replay stops as soon as a node's winner
  /// (slot and time) comes out unchanged: nothing above it can change.
  void set(std::uint32_t slot, double t) {
    leaf_[slot] = t;
    std::uint32_t p = (leaves_ + slot) >> 1;
    Node w = leaf_match(slot & ~1u);
    while (true) {
      if (w.t == node_[p].t && w.slot == node_[p].slot) break;
      node_[p] = w;
      if (p == 1) break;
      w = match(p & ~1u);
      p >>= 1;
    }
  }

  /// Starts loading the nodes an update of `slot` will read (those near the leaves fall out of
  /// the caches in large systems); a hint, no effect on the result.
  void prefetch(std::uint32_t slot) const {
    __builtin_prefetch(&leaf_[slot]);
    for (std::uint32_t p = (leaves_ + slot) >> 1; p > 1; p >>= 1) __builtin_prefetch(&node_[p & ~1u]);
  }

  std::uint32_t top() const { return node_[1].slot; }
  double top_time() const { return node_[1].t; }
  double time(std::uint32_t slot) const { return leaf_[slot]; }
  /// Every slot's time (leaves beyond the slots in use included, +inf).
  std::vector<double> times() const { return leaf_; }
  std::size_t memory_bytes() const { return leaf_.capacity() * sizeof(double) + node_.capacity() * sizeof(Node); }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  struct Node {
    double t = kInf;
    std::uint32_t slot = 0;
  };
  /// Winners of the sibling pairs (left, left + 1): every slot under the left child is smaller
  /// than every slot under the right one, so the left child wins ties. Internal nodes, and leaves.
  Node match(std::uint32_t left) const { return node_[left + 1].t < node_[left].t ? node_[left + 1] : node_[left]; }
  Node leaf_match(std::uint32_t left) const {
    return leaf_[left + 1] < leaf_[left] ? Node{leaf_[left + 1], left + 1} : Node{leaf_[left], left};
  }
  void rebuild() {
    for (std::uint32_t p = leaves_ - 1; p >= 1; --p) node_[p] = 2 * p >= leaves_ ? leaf_match(2 * p - leaves_) : match(2 * p);
  }

  std::uint32_t leaves_ = 2;
  std::vector<double> leaf_ = std::vector<double>(2, kInf);  ///< each slot's time (beyond the slots in use: +inf)
  std::vector<Node> node_ = std::vector<Node>(2);  ///< internal nodes in heap order: root at 1, children of p at 2p and 2p + 1 (≥ leaves_: the leaves)
};

}  // namespace lfo::sim
