// The event calendar (physics.md §9.3–9.4): one entry per slot — one slot per particle holding its
// earliest predicted event, plus a few global slots — in a complete binary tree ("tournament
// tree", Marín, Risso & Cordero 1993). Each internal node holds the winner of its two children;
// an update re-plays the matches from the leaf to the root: O(log N), branch-light, no allocation.
// Ties are broken by the smaller slot index, so the order of events is deterministic.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace lfo::sim {

class Calendar {
 public:
  Calendar() = default;
  explicit Calendar(std::uint32_t slots) { reset(slots); }

  void reset(std::uint32_t slots) {
    leaves_ = 1;
    while (leaves_ < slots) leaves_ <<= 1;
    time_.assign(leaves_, std::numeric_limits<double>::infinity());
    tree_.assign(leaves_, 0);
    // Build bottom-up: every leaf time is +inf, the winner of a subtree is its leftmost leaf.
    for (std::uint32_t node = leaves_ - 1; node >= 1; --node) tree_[node] = winner(child(2 * node), child(2 * node + 1));
  }

  /// Replaces every slot's time at once (O(slots)).
  void assign(const std::vector<double>& times) {
    std::fill(time_.begin(), time_.end(), std::numeric_limits<double>::infinity());
    std::copy(times.begin(), times.end(), time_.begin());
    for (std::uint32_t node = leaves_ - 1; node >= 1; --node) tree_[node] = winner(child(2 * node), child(2 * node + 1));
  }

  /// Sets the time of `slot` and restores the tree. The replay stops as soon as a node keeps a
  /// winner other than `slot`: nothing above it can change.
  void set(std::uint32_t slot, double t) {
    time_[slot] = t;
    std::uint32_t node = (leaves_ + slot) >> 1;
    while (node >= 1) {
      const std::uint32_t w = winner(child(2 * node), child(2 * node + 1));
      if (w == tree_[node] && w != slot) break;
      tree_[node] = w;
      node >>= 1;
    }
  }

  std::uint32_t top() const { return leaves_ > 1 ? tree_[1] : 0; }
  double top_time() const { return time_[top()]; }
  double time(std::uint32_t slot) const { return time_[slot]; }
  const std::vector<double>& times() const { return time_; }
  std::size_t memory_bytes() const { return time_.capacity() * sizeof(double) + tree_.capacity() * sizeof(std::uint32_t); }

 private:
  std::uint32_t child(std::uint32_t node) const { return node >= leaves_ ? node - leaves_ : tree_[node]; }
  std::uint32_t winner(std::uint32_t a, std::uint32_t b) const {
    // (time, slot) order: a < b always holds for the left/right children of one node.
    return time_[b] < time_[a] ? b : a;
  }

  std::uint32_t leaves_ = 1;
  std::vector<double> time_;
  std::vector<std::uint32_t> tree_;
};

}  // namespace lfo::sim
