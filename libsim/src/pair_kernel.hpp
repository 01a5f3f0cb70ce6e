// The hot loop of a prediction in lists mode (physics.md §3.2, §9.3): the contact time of
// particle i with every neighbour of its list, written to an array, without a branch.
//
// Two implementations compute the same IEEE operations in the same order — no fused multiply-add
// — and so give the same bits: a scalar one (SSE2 selects, any x86-64; plain C++ elsewhere) and a
// 4-wide AVX one, chosen once at run time (cpu_has_avx). The AVX kernel loads each neighbour's
// 64-byte record as two 32-byte halves and transposes four of them into components.
#pragma once

#include <cstdint>

#include "lfo/sim/vec3.hpp"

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
};

/// For k < loop.count: tau[k] = time from now to contact with the k-th neighbour (+inf: none),
/// b[k] = r_ij · v_ij (the re-collision guard's test). Both arrays hold count rounded up to 4.
void pair_times_scalar(const PairLoop& loop, double* tau, double* b);
void pair_times_avx(const PairLoop& loop, double* tau, double* b);
bool cpu_has_avx();

}  // namespace lfo::sim::detail
