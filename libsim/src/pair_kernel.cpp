#include "pair_kernel.hpp"

#include <cstddef>

#include "lfo/sim/kinematics.hpp"
#include "lfo/sim/predict.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LFO_X86_AVX 1
#include <immintrin.h>
#endif

namespace lfo::sim::detail {

void pair_times_scalar(const PairLoop& L, double* tau, double* b) {
  const std::uint32_t mask = (1u << L.index_bits) - 1;
  for (std::uint32_t k = 0; k < L.count; ++k) {
    const std::uint32_t e = L.list[k];
    const double* p = L.records + static_cast<std::size_t>(e & mask) * L.stride;
    const double* s = L.images + 4 * static_cast<std::size_t>(e >> L.index_bits);
    const Vec3 r{p[0], p[1], p[2]}, v{p[4], p[5], p[6]};
    const double tau_j = L.now - p[3];
    const Vec3 rj = flight_position(r, v, tau_j, L.g);
    const Vec3 rij{L.ri.x - rj.x - s[0], L.ri.y - rj.y - s[1], L.ri.z - rj.z - s[2]};
    const Vec3 vij = L.vi - flight_velocity(v, tau_j, L.g);
    tau[k] = predict_pair(rij, vij);
    b[k] = dot(rij, vij);
  }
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
}  // namespace

__attribute__((target("avx"))) void pair_times_avx(const PairLoop& L, double* tau, double* b) {
  const std::uint32_t mask = (1u << L.index_bits) - 1;
  const __m256d now = _mm256_set1_pd(L.now), g = _mm256_set1_pd(L.g), half_g = _mm256_set1_pd(0.5 * L.g);
  const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd(), never = _mm256_set1_pd(kNever);
  const __m256d rix = _mm256_set1_pd(L.ri.x), riy = _mm256_set1_pd(L.ri.y), riz = _mm256_set1_pd(L.ri.z);
  const __m256d vix = _mm256_set1_pd(L.vi.x), viy = _mm256_set1_pd(L.vi.y), viz = _mm256_set1_pd(L.vi.z);
  for (std::uint32_t k = 0; k < L.count; k += 4) {
    const double* p[4];
    const double* s[4];
    for (std::uint32_t m = 0; m < 4; ++m) {
      // Lanes past the count read the list's spare entries (valid; their results are not read).
      const std::uint32_t e = L.list[k + m];
      p[m] = L.records + static_cast<std::size_t>(e & mask) * L.stride;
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
    const __m256d hit = _mm256_and_pd(_mm256_cmp_pd(B, zero, _CMP_LT_OQ), _mm256_cmp_pd(D, zero, _CMP_GT_OQ));
    _mm256_storeu_pd(tau + k, _mm256_blendv_pd(never, tc, hit));
    _mm256_storeu_pd(b + k, B);
  }
}

bool cpu_has_avx() { return __builtin_cpu_supports("avx"); }

#else

void pair_times_avx(const PairLoop& loop, double* tau, double* b) { pair_times_scalar(loop, tau, b); }
bool cpu_has_avx() { return false; }

#endif

}  // namespace lfo::sim::detail
