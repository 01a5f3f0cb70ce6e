#include "pair_kernel.hpp"

#include <cstddef>

#include "lfo/sim/kinematics.hpp"
#include "lfo/sim/predict.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LFO_X86_AVX 1
#include <immintrin.h>
#endif

namespace lfo::sim::detail {

namespace {
bool guarded(double tau, std::uint32_t j, double b, const PairLoop& L) { return recollision_guard(tau, j, L.last, b, L.eps_v); }

/// Positions are reported only with a contact.
PairBest finish(double t1, std::uint32_t k1, double t2, std::uint32_t k2, std::uint32_t guards) {
  return {t1, t2, t1 < kNever ? k1 : ~0u, t2 < kNever ? k2 : ~0u, guards};
}
}  // namespace

PairBest pair_best_scalar(const PairLoop& L) {
  const std::uint32_t mask = (1u << L.index_bits) - 1;
  TopTwo best;
  std::uint32_t guards = 0;
  for (std::uint32_t k = 0; k < L.count; ++k) {
    const std::uint32_t e = L.list[k];
    const double* p = L.records + static_cast<std::size_t>(e & mask) * L.stride;
    const double* s = L.images + 4 * static_cast<std::size_t>(e >> L.index_bits);
    const Vec3 r{p[0], p[1], p[2]}, v{p[4], p[5], p[6]};
    const double tau_j = L.now - p[3];
    const Vec3 rj = flight_position(r, v, tau_j, L.g);
    const Vec3 rij{L.ri.x - rj.x - s[0], L.ri.y - rj.y - s[1], L.ri.z - rj.z - s[2]};
    const Vec3 vij = L.vi - flight_velocity(v, tau_j, L.g);
    double tau = predict_pair(rij, vij);
    if (guarded(tau, e & mask, dot(rij, vij), L)) tau = kNever, ++guards;
    best.offer(tau, k);
  }
  return finish(best.t1, best.p1, best.t2, best.p2, guards);
}

#if defined(LFO_X86_AVX)

namespace {
/// (a, b, c, d) rows → (a0 b0 c0 d0), (a1 b1 c1 d1), (a2 b2 c2 d2), (a3 b3 c3 d3) columns.
__attribute__((target("avx"))) inline void transpose4(__m256d& a, __m256d& b, __m256d& c, __m256d& d) {
  const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b);
  const __m256d t2 = _mm256_unpacklo_pd(c, d), t3 = _mm256_unpackhi_pd(c, d);
  a = _mm256_permute2f128_pd(t0, t2, 0x20);
  b = _mm256_permute2f128_pd(t1, t3, 0x20);
  c = _mm256_permute2f128_pd(t0, t2, 0x31);
  d = _mm256_permute2f128_pd(t1, t3, 0x31);
}
/// m ? b : a per lane, m all ones or all zeros (bitwise, so that the compiler keeps it a vector op).
__attribute__((target("avx"))) inline __m256d select(__m256d m, __m256d a, __m256d b) {
  return _mm256_or_pd(_mm256_and_pd(m, b), _mm256_andnot_pd(m, a));
}
/// The minimum of the four lanes, in every lane.
__attribute__((target("avx"))) inline __m256d hmin(__m256d x) {
  const __m256d y = _mm256_min_pd(x, _mm256_permute2f128_pd(x, x, 1));
  return _mm256_min_pd(y, _mm256_permute_pd(y, 0b0101));
}
}  // namespace

__attribute__((target("avx"))) PairBest pair_best_avx(const PairLoop& L) {
  const std::uint32_t mask = (1u << L.index_bits) - 1;
  const __m256d now = _mm256_set1_pd(L.now), g = _mm256_set1_pd(L.g), half_g = _mm256_set1_pd(0.5 * L.g);
  const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd(), never = _mm256_set1_pd(kNever);
  const __m256d rix = _mm256_set1_pd(L.ri.x), riy = _mm256_set1_pd(L.ri.y), riz = _mm256_set1_pd(L.ri.z);
  const __m256d vix = _mm256_set1_pd(L.vi.x), viy = _mm256_set1_pd(L.vi.y), viz = _mm256_set1_pd(L.vi.z);
  const __m256d count = _mm256_set1_pd(static_cast<double>(L.count)), four = _mm256_set1_pd(4.0);
  // Per lane: the earliest two (time T, list position K; positions are exact in a double).
  __m256d T1 = never, T2 = never, K1 = never, K2 = never;
  __m256d kv = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
  std::uint32_t guards = 0;
  for (std::uint32_t k = 0; k < L.count; k += 4, kv = _mm256_add_pd(kv, four)) {
    const double* p[4];
    const double* s[4];
    std::uint32_t j[4];
    for (std::uint32_t m = 0; m < 4; ++m) {
      // Lanes past the count read the list's spare entries (valid; masked out below).
      const std::uint32_t e = L.list[k + m];
      j[m] = e & mask;
      p[m] = L.records + static_cast<std::size_t>(j[m]) * L.stride;
      s[m] = L.images + 4 * static_cast<std::size_t>(e >> L.index_bits);
    }
    __m256d rx = _mm256_loadu_pd(p[0]), ry = _mm256_loadu_pd(p[1]), rz = _mm256_loadu_pd(p[2]), t = _mm256_loadu_pd(p[3]);
    transpose4(rx, ry, rz, t);
    __m256d vx = _mm256_loadu_pd(p[0] + 4), vy = _mm256_loadu_pd(p[1] + 4), vz = _mm256_loadu_pd(p[2] + 4),
            unused = _mm256_loadu_pd(p[3] + 4);
    transpose4(vx, vy, vz, unused);
    __m256d sx = _mm256_loadu_pd(s[0]), sy = _mm256_loadu_pd(s[1]), sz = _mm256_loadu_pd(s[2]), s3 = _mm256_loadu_pd(s[3]);
    transpose4(sx, sy, sz, s3);
    // The operations of flight_position, flight_velocity and predict_pair, in their order.
    const __m256d tj = _mm256_sub_pd(now, t);
    const __m256d rjx = _mm256_add_pd(rx, _mm256_mul_pd(vx, tj));
    const __m256d rjy = _mm256_add_pd(ry, _mm256_mul_pd(vy, tj));
    const __m256d rjz = _mm256_add_pd(rz, _mm256_mul_pd(tj, _mm256_sub_pd(vz, _mm256_mul_pd(half_g, tj))));
    const __m256d dx = _mm256_sub_pd(_mm256_sub_pd(rix, rjx), sx);
    const __m256d dy = _mm256_sub_pd(_mm256_sub_pd(riy, rjy), sy);
    const __m256d dz = _mm256_sub_pd(_mm256_sub_pd(riz, rjz), sz);
    const __m256d ux = _mm256_sub_pd(vix, vx), uy = _mm256_sub_pd(viy, vy);
    const __m256d uz = _mm256_sub_pd(viz, _mm256_sub_pd(vz, _mm256_mul_pd(g, tj)));
    const __m256d B = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, ux), _mm256_mul_pd(dy, uy)), _mm256_mul_pd(dz, uz));
    const __m256d V2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ux, ux), _mm256_mul_pd(uy, uy)), _mm256_mul_pd(uz, uz));
    const __m256d C = _mm256_sub_pd(
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz)), one);
    const __m256d D = _mm256_sub_pd(_mm256_mul_pd(B, B), _mm256_mul_pd(V2, C));
    const __m256d root = _mm256_sqrt_pd(_mm256_max_pd(D, zero));
    const __m256d tc = _mm256_max_pd(_mm256_div_pd(C, _mm256_sub_pd(root, B)), zero);
    const __m256d hit = _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(B, zero, _CMP_LT_OQ), _mm256_cmp_pd(D, zero, _CMP_GT_OQ)),
                                      _mm256_cmp_pd(kv, count, _CMP_LT_OQ));
    __m256d tau = select(hit, never, tc);
    // The guard can only drop a contact at τ = 0 (touching and approaching): rare, so lanes are
    // checked one by one only then.
    if (const int at_zero = _mm256_movemask_pd(_mm256_cmp_pd(tau, zero, _CMP_EQ_OQ)); at_zero != 0) {
      alignas(32) double tl[4], bl[4];
      _mm256_store_pd(tl, tau);
      _mm256_store_pd(bl, B);
      for (std::uint32_t m = 0; m < 4; ++m)
        if ((at_zero >> m & 1) && guarded(tl[m], j[m], bl[m], L)) tl[m] = kNever, ++guards;
      tau = _mm256_load_pd(tl);
    }
    // Strict <: within a lane the positions ascend, so the earlier position wins a tie. (min and
    // max return their second operand on equal inputs; all times are +0 or above.)
    const __m256d lt1 = _mm256_cmp_pd(tau, T1, _CMP_LT_OQ), lt2 = _mm256_cmp_pd(tau, T2, _CMP_LT_OQ);
    K2 = select(lt1, select(lt2, K2, kv), K1);
    K1 = select(lt1, K1, kv);
    T2 = _mm256_min_pd(_mm256_max_pd(tau, T1), T2);
    T1 = _mm256_min_pd(tau, T1);
  }
  // Merge the lanes. The earliest time is the smallest lane's T1 and the second the smallest of
  // the other lanes' T1 and that lane's T2; when a minimum is shared by lanes (a tie between
  // positions of different lanes, rare), the eight candidates are merged in (time, position) order.
  alignas(32) double k1[4], k2[4];
  const __m256d m1 = hmin(T1);
  const double best = _mm256_cvtsd_f64(m1);
  if (best == kNever) return finish(kNever, ~0u, kNever, ~0u, guards);
  const int at1 = _mm256_movemask_pd(_mm256_cmp_pd(T1, m1, _CMP_EQ_OQ));
  if ((at1 & (at1 - 1)) == 0) {
    const int lane = __builtin_ctz(static_cast<unsigned>(at1));
    const __m256d own = _mm256_castsi256_pd(_mm256_set_epi64x(-(lane == 3), -(lane == 2), -(lane == 1), -(lane == 0)));
    const __m256d rest = select(own, T1, T2), m2 = hmin(rest);
    const double second = _mm256_cvtsd_f64(m2);
    const int at2 = _mm256_movemask_pd(_mm256_cmp_pd(rest, m2, _CMP_EQ_OQ));
    if (second == kNever || (at2 & (at2 - 1)) == 0) {
      _mm256_store_pd(k1, K1);
      _mm256_store_pd(k2, select(own, K1, K2));
      const std::uint32_t p1 = static_cast<std::uint32_t>(k1[lane]);
      if (second == kNever) return finish(best, p1, kNever, ~0u, guards);
      return finish(best, p1, second, static_cast<std::uint32_t>(k2[__builtin_ctz(static_cast<unsigned>(at2))]), guards);
    }
  }
  alignas(32) double t1[4], t2[4];
  _mm256_store_pd(t1, T1), _mm256_store_pd(t2, T2), _mm256_store_pd(k1, K1), _mm256_store_pd(k2, K2);
  double bt1 = kNever, bt2 = kNever, bk1 = kNever, bk2 = kNever;
  auto offer = [&](double t, double k) {
    const bool before1 = t < bt1 || (t == bt1 && k < bk1);
    const bool before2 = t < bt2 || (t == bt2 && k < bk2);
    bt2 = before1 ? bt1 : before2 ? t : bt2;
    bk2 = before1 ? bk1 : before2 ? k : bk2;
    bt1 = before1 ? t : bt1;
    bk1 = before1 ? k : bk1;
  };
  for (int m = 0; m < 4; ++m) offer(t1[m], k1[m]), offer(t2[m], k2[m]);
  auto position = [](double k) { return k < kNever ? static_cast<std::uint32_t>(k) : ~0u; };
  return finish(bt1, position(bk1), bt2, position(bk2), guards);
}

bool cpu_has_avx() { return __builtin_cpu_supports("avx"); }

#else

PairBest pair_best_avx(const PairLoop& loop) { return pair_best_scalar(loop); }
bool cpu_has_avx() { return false; }

#endif

}  // namespace lfo::sim::detail
