// The hot loop of a prediction in lists mode (physics.md §3.2, §9.3): the contact time of
// particle i with every neighbour of its list, the re-collision guard (§3.1), and the earliest and
// second-earliest of them — without a branch on the data.
//
// Two implementations compute the same IEEE operations in the same order — no fused multiply-add
// — and select the same two neighbours, so they give the same bits: a scalar one (SSE2 selects,
// any x86-64; plain C++ elsewhere) and a 4-wide AVX one, chosen once at run time (cpu_has_avx).
// The AVX kernel loads each neighbour's 64-byte record as two 32-byte halves, transposes four of
// them into components, and keeps the earliest two of each of its four lanes; the lanes are merged
// at the end. The order is (time, position in the list): the neighbour listed first wins a tie,
// exactly as a sequence of strict-< offers in list order keeps them.
#pragma once

#include <cstdint>

#include "lfo/sim/predict.hpp"
#include "lfo/sim/vec3.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace lfo::sim::detail {

/// Inputs of one prediction's pair loop. `records` points at the particles' kinematic records,
/// `stride` doubles apart, each laid out r.x r.y r.z t v.x v.y v.z (and one word the kernel does
/// not read); `images` at 27 periodic image shifts, 4 doubles apart (x y z 0).
struct PairLoop {
  const double* records;
  std::uint32_t stride;
  /// Entries: index in the low `index_bits`, image code above. The list must be readable, with
  /// valid entries, up to `count` rounded up to a multiple of 4 (the AVX kernel reads whole blocks).
  const std::uint32_t* list;
  std::uint32_t count;
  unsigned index_bits;
  const double* images;
  double now, g;
  Vec3 ri, vi;  ///< particle i at now
  /// Re-collision guard: a contact at τ = 0 with neighbour `last` (i's last partner; any value
  /// above the index bits for none) is dropped unless r_ij·v_ij < −eps_v.
  std::uint32_t last;
  double eps_v;
};

/// The earliest and second-earliest pair contacts of one prediction: times from now (+inf: none)
/// and positions in the list (~0u when the time is +inf); `guarded`: contacts the re-collision
/// guard dropped.
struct PairBest {
  double t1, t2;
  std::uint32_t k1, k2;
  std::uint32_t guarded;
};

/// The earliest two of a stream of (time, payload) candidates, exactly as a sequence of strict-<
/// offers keeps them (the first offered wins a tie), but without a branch: in a dense fluid
/// whether a pair enters the top two is unpredictable, and the mispredictions cost more than the
/// selects.
struct TopTwo {
  double t1 = kNever, t2 = kNever;
  std::uint32_t p1 = ~0u, p2 = ~0u;
  void offer(double t, std::uint32_t p) {
    const std::uint32_t m1 = 0u - static_cast<std::uint32_t>(t < t1), m2 = 0u - static_cast<std::uint32_t>(t < t2);
#if defined(__SSE2__)
    const __m128d T = _mm_set_sd(t), T1 = _mm_set_sd(t1), lt1 = _mm_cmplt_sd(T, T1);
    t2 = _mm_cvtsd_f64(_mm_or_pd(_mm_and_pd(lt1, T1), _mm_andnot_pd(lt1, _mm_min_sd(T, _mm_set_sd(t2)))));
    t1 = _mm_cvtsd_f64(_mm_min_sd(T, T1));
#else
    t2 = t < t1 ? t1 : (t < t2 ? t : t2);
    t1 = t < t1 ? t : t1;
#endif
    p2 = (m1 & p1) | (~m1 & ((m2 & p) | (~m2 & p2)));
    p1 = (m1 & p) | (~m1 & p1);
  }
};

/// The re-collision guard (physics.md §3.1) [PROPOSAL] on one candidate: a contact at τ = 0 with
/// the last partner (`last`; any value above the index bits for none) is dropped unless clearly
/// approaching, r·v < −eps_v. The one rule for both kernels and the engine's other predictions.
inline bool recollision_guard(double tau, std::uint32_t j, std::uint32_t last, double rv, double eps_v) {
  return tau == 0.0 && j == last && rv > -eps_v;
}

PairBest pair_best_scalar(const PairLoop& loop);
PairBest pair_best_avx(const PairLoop& loop);
bool cpu_has_avx();

}  // namespace lfo::sim::detail
