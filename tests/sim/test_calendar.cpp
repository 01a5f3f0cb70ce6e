// The event calendar (calendar.hpp): after any sequence of updates its top is the slot with the
// smallest (time, slot) — checked against a brute-force scan, with ties and +inf on purpose.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "lfo/sim/calendar.hpp"

using lfo::sim::Calendar;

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

TEST(Calendar, TopIsTheEarliestSmallestSlotAfterRandomUpdates) {
  // Sizes around powers of two (padding leaves), one slot, and a large tree. Times drawn from a
  // handful of values so that ties are common; every 7th update is +inf (a particle without an event).
  for (const std::uint32_t slots : {1u, 2u, 3u, 5u, 8u, 9u, 100u, 1025u}) {
    std::mt19937_64 rng(slots);
    std::uniform_int_distribution<int> value(0, 9);
    std::uniform_int_distribution<std::uint32_t> pick(0, slots - 1);
    Calendar cal(slots);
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
    Calendar copy(slots);
    copy.assign(cal.times());
    EXPECT_EQ(copy.top(), cal.top());
    for (std::uint32_t s = 0; s < slots; ++s) EXPECT_EQ(copy.time(s), t[s]);
  }
}

TEST(Calendar, PopsInTimeOrder) {
  // Draining the calendar (setting the top to +inf) yields the times sorted, ties by slot.
  const std::vector<double> times = {3.0, 1.0, 2.0, 1.0, kInf, 0.0, 2.0};
  Calendar cal(static_cast<std::uint32_t>(times.size()));
  cal.assign(times);
  const std::vector<std::uint32_t> order = {5, 1, 3, 2, 6, 0};
  for (const std::uint32_t s : order) {
    ASSERT_EQ(cal.top(), s);
    cal.set(s, kInf);
  }
  EXPECT_EQ(cal.top_time(), kInf);
}
