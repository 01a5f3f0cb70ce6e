#include "lfo/sim/calendar.hpp"

#include <algorithm>
#include <cmath>

namespace lfo::sim {

void HorizonQueue::reset(std::uint32_t slots) {
  time_.assign(std::max<std::uint32_t>(slots, 1), kInf);
  rebuild();
}

void HorizonQueue::assign(const std::vector<double>& times) {
  for (std::size_t s = 0; s < time_.size(); ++s) time_[s] = s < times.size() ? times[s] : kInf;
  rebuild();
}

void HorizonQueue::push(const Entry& e) {
  if (heap_.size() >= heap_limit_) {
    rebuild();  // the heap is mostly stale entries (a window too wide for the events): start afresh
    return;
  }
  heap_.push_back(e);
  std::push_heap(heap_.begin(), heap_.end(), later_);
}

std::int32_t HorizonQueue::new_chunk() {
  std::int32_t c = free_;
  if (c >= 0) {
    free_ = chunk_[static_cast<std::size_t>(c)].next;
  } else {
    c = static_cast<std::int32_t>(chunk_.size());
    chunk_.emplace_back();
  }
  Chunk& ch = chunk_[static_cast<std::size_t>(c)];
  ch.next = -1, ch.count = 0;
  ++chunks_used_;
  return c;
}

void HorizonQueue::append(std::uint32_t bin, std::uint32_t slot, double t) {
  std::int32_t c = last_[bin];
  if (c < 0 || chunk_[static_cast<std::size_t>(c)].count == kChunk) {
    if (chunks_used_ >= chunk_limit_) {
      rebuild();  // the bins hold many stale entries: drop them (time_ already holds t)
      return;
    }
    const std::int32_t n = new_chunk();
    (c < 0 ? first_[bin] : chunk_[static_cast<std::size_t>(c)].next) = n;
    last_[bin] = c = n;
  }
  Chunk& ch = chunk_[static_cast<std::size_t>(c)];
  ch.t[ch.count] = t;
  ch.slot[ch.count] = slot;
  ++ch.count;
}

void HorizonQueue::drain(std::uint32_t b) {
  for (std::int32_t c = first_[b]; c >= 0;) {
    Chunk& ch = chunk_[static_cast<std::size_t>(c)];
    for (std::uint32_t k = 0; k < ch.count; ++k)
      if (time_[ch.slot[k]] == ch.t[k]) heap_.push_back({ch.t[k], ch.slot[k]});
    drained_ += ch.count;
    const std::int32_t next = ch.next;
    ch.next = free_, free_ = c;
    --chunks_used_;
    c = next;
  }
  first_[b] = last_[b] = -1;
  std::make_heap(heap_.begin(), heap_.end(), later_);
}

void HorizonQueue::advance() {
  while (true) {
    while (!heap_.empty() && !live(heap_.front())) {
      std::pop_heap(heap_.begin(), heap_.end(), later_);
      heap_.pop_back();
    }
    if (!heap_.empty()) return;
    while (++cur_ < bins_ && first_[cur_] < 0) {
    }
    if (cur_ >= bins_) {
      roll();  // the window ran out: leaves a live front, or finds no finite time (idle)
      return;
    }
    drain(cur_);
  }
}

void HorizonQueue::roll() {
  // ~8 entries a bin on average: keep the bins while the load is within a factor 4 of that.
  const bool tuned = bins_ > 0 && drained_ >= 2 * std::uint64_t{bins_} && drained_ <= 32 * std::uint64_t{bins_};
  drained_ = 0;
  if (!tuned) {
    rebuild();
    return;
  }
  const double span = static_cast<double>(bins_) / inv_width_;
  base_ += span;
  cur_ = 0;
  if (!file_before(base_ + span)) {
    rebuild();  // nothing in the next window (a lull): start the window at the earliest time
    return;
  }
  if (heap_.empty()) advance();  // the first bins may be empty: on to the first filled one
}

bool HorizonQueue::file_before(double end) {
  heap_limit_ = static_cast<std::size_t>(-1), chunk_limit_ = static_cast<std::uint32_t>(-1);
  bool any = false;
  const auto slots = static_cast<std::uint32_t>(time_.size());
  for (std::uint32_t s = 0; s < slots; ++s)
    if (const double t = time_[s]; t < end) insert(s, t), any = true;
  // At least as many pushes and appends again before the next rebuild (no thrashing), so its
  // O(slots) cost is amortised over O(slots) updates.
  heap_limit_ = std::max<std::size_t>(64 + slots / 4, 2 * heap_.size() + 64);
  chunk_limit_ = std::max<std::uint32_t>(16 + slots / (2 * kChunk) + bins_ / 2, 2 * chunks_used_ + 16);
  return any;
}

void HorizonQueue::rebuild() {
  heap_.clear();
  chunk_.clear();
  free_ = -1, chunks_used_ = 0;
  const auto slots = static_cast<std::uint32_t>(time_.size());
  double t_min = kInf;
  for (const double t : time_)
    if (t < t_min) t_min = t;
  bins_ = 0, cur_ = 0, base_ = 0.0, inv_width_ = 0.0;
  first_.clear(), last_.clear();
  idle_ = !(t_min < kInf);
  if (!idle_) {
    // The window: from the earliest time over about three quarters of the lead times (a sample
    // of ~1024 slots, robust to a few far events such as the next sample), in bins of ~8 entries.
    sample_.clear();
    const std::uint32_t stride = std::max<std::uint32_t>(1, slots / 1024);
    for (std::uint32_t s = 0; s < slots; s += stride)
      if (time_[s] < kInf) sample_.push_back(time_[s] - t_min);
    double span = 0.0;
    if (!sample_.empty()) {
      const auto q = sample_.begin() + static_cast<std::ptrdiff_t>(3 * sample_.size() / 4);
      std::nth_element(sample_.begin(), q, sample_.end());
      span = *q > 0.0 ? *q : *std::max_element(sample_.begin(), sample_.end());
    }
    bins_ = std::max<std::uint32_t>(4, 3 * (slots / 32));
    base_ = t_min;
    inv_width_ = span > 0.0 && std::isfinite(static_cast<double>(bins_) / span) ? static_cast<double>(bins_) / span : 0.0;
    first_.assign(bins_, -1), last_.assign(bins_, -1);
  }
  drained_ = 0;
  file_before(kInf);
}

}  // namespace lfo::sim
