// The event calendar (calendar.hpp): after any sequence of updates its top is the slot with the
// smallest (time, slot) — checked against a brute-force scan, with ties and +inf on purpose — for
// both of its structures (the tournament tree and the bounded-horizon queue).
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "lfo/sim/calendar.hpp"

using lfo::sim::Calendar;
using Kind = Calendar::Kind;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The slot a correct calendar must return: the earliest time, the smallest slot among equals.
std::uint32_t reference_top(const std::vector<double>& t) {
  std::uint32_t best = 0;
  for (std::uint32_t s = 1; s < t.size(); ++s)
    if (t[s] < t[best]) best = s;
  return best;
}
}  // namespace

class CalendarKinds : public ::testing::TestWithParam<Kind> {};
INSTANTIATE_TEST_SUITE_P(Both, CalendarKinds, ::testing::Values(Kind::tree, Kind::horizon));

TEST_P(CalendarKinds, TopIsTheEarliestSmallestSlotAfterRandomUpdates) {
  // Sizes around powers of two (padding leaves), one slot, and a large tree. Times drawn from a
  // handful of values so that ties are common; every 7th update is +inf (a particle without an event).
  for (const std::uint32_t slots : {1u, 2u, 3u, 5u, 8u, 9u, 100u, 1025u}) {
    std::mt19937_64 rng(slots);
    std::uniform_int_distribution<int> value(0, 9);
    std::uniform_int_distribution<std::uint32_t> pick(0, slots - 1);
    Calendar cal(slots, GetParam());
    std::vector<double> t(slots, kInf);
    EXPECT_EQ(cal.top(), 0u);
    EXPECT_EQ(cal.top_time(), kInf);
    for (int k = 0; k < 20000; ++k) {
      const std::uint32_t s = pick(rng);
      t[s] = k % 7 == 0 ? kInf : 0.5 * value(rng);
      cal.set(s, t[s]);
      const std::uint32_t ref = reference_top(t);
      ASSERT_EQ(cal.top(), ref) << slots << " slots, update " << k;
      ASSERT_EQ(cal.top_time(), t[ref]);
      ASSERT_EQ(cal.time(s), t[s]);
    }
    // assign() and times() round-trip, and rebuild the same top.
    Calendar copy(slots, GetParam());
    copy.assign(cal.times());
    EXPECT_EQ(copy.top(), cal.top());
    for (std::uint32_t s = 0; s < slots; ++s) EXPECT_EQ(copy.time(s), t[s]);
  }
}

TEST_P(CalendarKinds, PopsInTimeOrder) {
  // Draining the calendar (setting the top to +inf) yields the times sorted, ties by slot.
  const std::vector<double> times = {3.0, 1.0, 2.0, 1.0, kInf, 0.0, 2.0};
  Calendar cal(static_cast<std::uint32_t>(times.size()), GetParam());
  cal.assign(times);
  const std::vector<std::uint32_t> order = {5, 1, 3, 2, 6, 0};
  for (const std::uint32_t s : order) {
    ASSERT_EQ(cal.top(), s);
    cal.set(s, kInf);
  }
  EXPECT_EQ(cal.top_time(), kInf);
}

TEST_P(CalendarKinds, FollowsAnEventLoop) {
  // What the engine does: pop the top, give it a new time a random lead ahead (exponential, the
  // free flights), and now and then move a second slot (the partner's re-prediction), with a far
  // slot (the next sample), lulls in which every lead is 10⁴ times longer and a gap in which
  // every event jumps far ahead — the horizon queue's window rolls, re-tunes and rebuilds
  // through them. The reference is an ordered set of
  // (time, slot). 4000 slots, 200000 events; same-instant re-predictions (lead 0) included.
  const std::uint32_t slots = 4000;
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> lead(1.0);
  std::uniform_int_distribution<std::uint32_t> pick(0, slots - 1);
  Calendar cal(slots, GetParam());
  std::vector<double> t(slots);
  std::set<std::pair<double, std::uint32_t>> ref;
  auto put = [&](std::uint32_t s, double v) {
    if (t[s] < kInf) ref.erase({t[s], s});
    t[s] = v;
    if (v < kInf) ref.insert({v, s});
    cal.set(s, v);
  };
  for (std::uint32_t s = 0; s < slots; ++s) t[s] = kInf;
  for (std::uint32_t s = 0; s < slots; ++s) put(s, s == 0 ? 1e9 : lead(rng));
  for (int k = 0; k < 200000; ++k) {
    ASSERT_FALSE(ref.empty());
    ASSERT_EQ(cal.top(), ref.begin()->second) << "event " << k;
    ASSERT_EQ(cal.top_time(), ref.begin()->first);
    const double now = cal.top_time();
    const std::uint32_t s = cal.top();
    const double scale = (k / 20000) % 3 == 2 ? 1e4 : 1.0;  // every third stretch is a lull
    put(s, k % 97 == 0 ? now : now + scale * lead(rng));
    if (k % 3 == 0) {
      const std::uint32_t p = pick(rng);
      if (p != 0) put(p, now + scale * lead(rng));
    }
    if (k % 50000 == 0) put(pick(rng) | 1u, kInf);  // a slot without an event
    if (k == 110000)  // a gap: every event a long way ahead (the window finds nothing near)
      for (std::uint32_t q = 1; q < slots; ++q) put(q, now + 1e7 + lead(rng));
  }
}
