// The event calendar (physics.md §9.3–9.4): one entry per slot — one slot per particle holding its
// earliest predicted event, plus a few global slots. top() is the slot with the smallest
// (time, slot): ties go to the smaller slot, so the order of events is deterministic and the same
// whichever of the two structures below holds it (the bits of a run do not depend on it).
//
// * TournamentTree (below 2^16 slots; Marín, Risso & Cordero 1993): a complete binary tree whose
//   internal nodes hold the winner of their two children, (time, slot) together, so a match reads
//   one cache line; the leaves are the slots' times alone (24 bytes a leaf). An update re-plays
//   the matches from the leaf towards the root, O(log N), and stops at the first unchanged winner.
// * HorizonQueue (from 2^16 slots; a bounded-horizon queue after Paul 2007, issue #26): the near
//   future [base, base + M Δ) is cut into M bins of width Δ; the current bin's entries sit in a
//   small binary heap, later bins in chunked lists, and events beyond the window are not held at
//   all — only their slot's time is kept, and the next window is filed from the slots' times when
//   this one runs out. An update is O(1): it writes the slot's time and appends one entry to a bin
//   (or pushes it on the small heap), where the tree's lower levels miss the caches at N ≳ 10⁵.
//   Entries are never removed when a slot's time changes: an entry is live while its time equals
//   its slot's; stale entries are dropped when their bin comes up or at a rebuild. Two live entries
//   of one slot and time are harmless: the first to come up is the slot's event, and processing it
//   changes the slot's time. The heap also knows the runner-up, which the engine loads ahead.
// No allocation per update once the pools have grown.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace lfo::sim {

/// No guess at the next slot (Calendar::next_guess).
inline constexpr std::uint32_t kNoGuess = std::numeric_limits<std::uint32_t>::max();

/// The tournament tree (below 2¹⁶ slots): see the file's comment.
class TournamentTree {
 public:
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
  const std::vector<double>& times() const { return leaf_; }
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

/// The bounded-horizon queue (from 2¹⁶ slots): see the file's comment.
class HorizonQueue {
 public:
  /// `slots` slots, every time +inf.
  void reset(std::uint32_t slots);
  /// Replaces every slot's time at once (O(slots)); slots beyond `times` get +inf.
  void assign(const std::vector<double>& times);

  /// Sets the time of `slot` (any time, +inf: no event).
  void set(std::uint32_t slot, double t) {
    time_[slot] = t;
    if (t < kInf) insert(slot, t), idle_ = false;
    settle();
  }

  /// Starts loading what an update of `slot` writes; a hint, no effect on the result.
  void prefetch(std::uint32_t slot) const { __builtin_prefetch(&time_[slot]); }

  /// The runner-up on the heap (kNoGuess when none): a guess at the slot after the top.
  std::uint32_t next_guess() const {
    const std::size_t n = heap_.size();
    if (n < 2) return kNoGuess;
    return n == 2 || later(heap_[2], heap_[1]) ? heap_[1].slot : heap_[2].slot;
  }
  std::uint32_t top() const { return heap_.empty() ? 0u : heap_.front().slot; }
  double top_time() const { return heap_.empty() ? kInf : heap_.front().t; }
  double time(std::uint32_t slot) const { return time_[slot]; }
  /// Every slot's time.
  const std::vector<double>& times() const { return time_; }
  std::size_t memory_bytes() const {
    return time_.capacity() * sizeof(double) + heap_.capacity() * sizeof(Entry) + chunk_.capacity() * sizeof(Chunk) +
           (first_.capacity() + last_.capacity()) * sizeof(std::int32_t) + sample_.capacity() * sizeof(double);
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  struct Entry {
    double t;
    std::uint32_t slot;
  };
  /// Later-first order for std::push_heap/pop_heap: the heap's front is the smallest (t, slot).
  static bool later(const Entry& a, const Entry& b) { return a.t > b.t || (a.t == b.t && a.slot > b.slot); }
  static constexpr auto later_ = [](const Entry& a, const Entry& b) { return later(a, b); };
  /// A bin's entries, 10 to a chunk of two cache lines; a bin is a singly linked list of chunks.
  static constexpr std::uint32_t kChunk = 10;
  struct alignas(64) Chunk {
    double t[kChunk];
    std::uint32_t slot[kChunk];
    std::int32_t next;
    std::uint32_t count;
  };

  bool live(const Entry& e) const { return time_[e.slot] == e.t; }
  /// Files a live entry: on the heap if its bin is the current one or earlier, in its bin if that
  /// lies in the window, nowhere if beyond it (the next window's filing finds it in time_).
  void insert(std::uint32_t slot, double t) {
    const double x = (t - base_) * inv_width_;  // the bin's index, as a real number
    if (!(x >= static_cast<double>(cur_ + 1))) {
      push({t, slot});
    } else if (x < static_cast<double>(bins_)) {
      append(static_cast<std::uint32_t>(x), slot, t);
    }
  }
  void push(const Entry& e);
  void append(std::uint32_t bin, std::uint32_t slot, double t);
  /// Restores the invariant: the heap's front is live, or the calendar holds no finite time.
  void settle() {
    if (heap_.empty() ? !idle_ : !live(heap_.front())) advance();
  }
  /// Drops stale fronts; when the heap runs dry, takes the next non-empty bin, and when the
  /// window runs out, rebuilds it.
  void advance();
  /// Moves bin b's live entries onto the (empty) heap and frees its chunks.
  void drain(std::uint32_t b);
  /// A new window from the slots' times: base = the earliest, the width from three quarters of
  /// the lead times (sampled), every slot in the window filed.
  void rebuild();
  /// The next window, when this one has run out: it starts where this one ended, with the same
  /// bins (one pass over the slots' times); rebuild() instead when the bins' load was far off.
  void roll();
  /// Files every slot whose time is before `end` (the limits' checks off), then sets the limits
  /// from what was filed. Returns whether any was.
  bool file_before(double end);
  std::int32_t new_chunk();

  std::vector<double> time_ = std::vector<double>(1, kInf);  ///< each slot's time (the truth)
  std::vector<Entry> heap_;        ///< the current bin's entries (and any earlier), a binary min-heap
  std::vector<Chunk> chunk_;       ///< the chunk pool
  std::int32_t free_ = -1;         ///< free chunks, linked through next
  std::uint32_t chunks_used_ = 0;  ///< chunks in the bins
  std::vector<std::int32_t> first_, last_;  ///< each bin's first and last chunk (−1: empty)
  std::vector<double> sample_;     ///< rebuild()'s scratch
  double base_ = 0.0, inv_width_ = 0.0;  ///< the window's start and 1/Δ
  std::uint32_t bins_ = 0;         ///< M (0: no window yet; everything goes on the heap)
  std::uint32_t cur_ = 0;          ///< the current bin
  std::size_t heap_limit_ = 64;    ///< a heap larger than this (stale entries) triggers a rebuild
  std::uint32_t chunk_limit_ = 16; ///< as many chunks in use trigger a rebuild
  bool idle_ = true;               ///< no finite time since the last rebuild found none
  std::uint64_t drained_ = 0;      ///< entries taken from the bins in this window (its load)
};

/// The calendar the engine uses: the tree below kHorizonSlots slots (everything is in cache and
/// its matches are cheaper than the heap's), the horizon queue from there (docs/performance.md,
/// "The bounded-horizon calendar"). `Kind` forces one (tests).
class Calendar {
 public:
  enum class Kind : std::uint8_t { automatic, tree, horizon };
  static constexpr std::uint32_t kHorizonSlots = 1u << 16;
  Calendar() = default;
  explicit Calendar(std::uint32_t slots, Kind kind = Kind::automatic) { reset(slots, kind); }

  /// `slots` slots, every time +inf.
  void reset(std::uint32_t slots, Kind kind = Kind::automatic) {
    horizon_ = kind == Kind::horizon || (kind == Kind::automatic && slots >= kHorizonSlots);
    if (horizon_) tree_ = TournamentTree{}, queue_.reset(slots);
    else queue_ = HorizonQueue{}, tree_.reset(slots);
  }
  /// Replaces every slot's time at once (O(slots)); slots beyond `times` get +inf.
  void assign(const std::vector<double>& times) { horizon_ ? queue_.assign(times) : tree_.assign(times); }
  /// Sets the time of `slot` (any time; +inf: no event).
  void set(std::uint32_t slot, double t) { horizon_ ? queue_.set(slot, t) : tree_.set(slot, t); }
  /// Starts loading what an update of `slot` reads and writes; a hint, no effect on the result.
  void prefetch(std::uint32_t slot) const { horizon_ ? queue_.prefetch(slot) : tree_.prefetch(slot); }
  std::uint32_t top() const { return horizon_ ? queue_.top() : tree_.top(); }
  double top_time() const { return horizon_ ? queue_.top_time() : tree_.top_time(); }
  /// A guess at the slot whose event follows the top's (the horizon queue's runner-up), to load
  /// ahead while the top's is processed; kNoGuess with the tree. A hint only.
  std::uint32_t next_guess() const { return horizon_ ? queue_.next_guess() : kNoGuess; }
  double time(std::uint32_t slot) const { return horizon_ ? queue_.time(slot) : tree_.time(slot); }
  /// Every slot's time (the tree's padding leaves beyond the slots in use included, +inf).
  const std::vector<double>& times() const { return horizon_ ? queue_.times() : tree_.times(); }
  std::size_t memory_bytes() const { return horizon_ ? queue_.memory_bytes() : tree_.memory_bytes(); }

 private:
  bool horizon_ = false;
  TournamentTree tree_;
  HorizonQueue queue_;
};

}  // namespace lfo::sim
