// Event-time prediction: pure functions (physics.md §3). Each returns the time τ ≥ 0 from "now"
// until the event, or +inf when there is none. Root-finding (linear, quadratic, iterative) is
// kept apart from geometry so that the combinations compose (STYLE.md, on DynamO).
#pragma once

#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "lfo/sim/drive.hpp"
#include "lfo/sim/vec3.hpp"

namespace lfo::sim {

inline constexpr double kNever = std::numeric_limits<double>::infinity();

/// max(0, x) without a libm call (NaN → 0, as std::fmax(0, NaN)).
inline double nonneg(double x) { return x > 0.0 ? x : 0.0; }

/// First τ ≥ 0 at which the signed gap f(τ) = f0 + f1 τ + (f2/2) τ² becomes negative while
/// f' < 0 (physics.md §3.1; Bannerman, Strobl, Formella & Pöschel, arXiv:1211.6718). An
/// overlapped, approaching state gives τ = 0; overlapped and receding gives no event; right after
/// a bounce (f0 ≈ 0, f1 > 0, f2 < 0) it returns the far root. Cancellation-free root forms.
inline double next_event_quadratic(double f0, double f1, double f2) {
  if (f2 == 0.0) {
    if (f1 >= 0.0) return kNever;
    return nonneg(-f0 / f1);
  }
  const double D = f1 * f1 - 2.0 * f2 * f0;
  if (f2 > 0.0) {
    if (f1 >= 0.0 || D <= 0.0) return kNever;
    return nonneg(2.0 * f0 / (-f1 + std::sqrt(D)));
  }
  // f2 < 0: the gap is concave and eventually closes.
  if (D <= 0.0) return nonneg(-f1 / f2);
  if (f1 > 0.0) return nonneg((-f1 - std::sqrt(D)) / f2);
  return nonneg(2.0 * f0 / (-f1 + std::sqrt(D)));
}

/// Sphere–sphere contact at distance σ (physics.md §3.2): gravity cancels in the relative motion
/// r_ij(τ) = r_ij + v_ij τ. With b = r_ij·v_ij, c = |r_ij|² − σ², disc = b² − |v_ij|² c:
/// τ = c/(−b + √disc) for b < 0 and disc > 0 (τ = 0 when already overlapped and approaching).
inline double predict_pair(const Vec3& r_ij, const Vec3& v_ij, double sigma2 = 1.0) {
  const double b = dot(r_ij, v_ij);
  const double v2 = norm2(v_ij);
  const double c = norm2(r_ij) - sigma2;
  const double disc = b * b - v2 * c;
  // A hit needs b < 0 and disc > 0 (round-off may make a grazing disc < 0: a miss). In a dense
  // fluid the sign of b is a coin flip and a mispredicted branch costs more than the square root,
  // so the root is always computed and selected away for a miss — with SSE2 selects, which the
  // compiler would otherwise turn back into branches. Same bits either way.
#if defined(__SSE2__)
  const __m128d zero = _mm_setzero_pd(), B = _mm_set_sd(b), D = _mm_set_sd(disc);
  const __m128d root = _mm_sqrt_sd(zero, _mm_max_sd(D, zero));
  const __m128d tau = _mm_max_sd(_mm_div_sd(_mm_set_sd(c), _mm_sub_sd(root, B)), zero);  // nonneg
  const __m128d hit = _mm_and_pd(_mm_cmplt_sd(B, zero), _mm_cmpgt_sd(D, zero));
  return _mm_cvtsd_f64(_mm_or_pd(_mm_and_pd(hit, tau), _mm_andnot_pd(hit, _mm_set_sd(kNever))));
#else
  if (!(b < 0.0) || !(disc > 0.0)) return kNever;  // (a NaN, a hidden rider's record: no hit)
  return nonneg(c / (-b + std::sqrt(disc)));
#endif
}

/// Plane crossing of a coordinate moving linearly (physics.md §3.5): the gap f0 = distance to the
/// plane, f1 = its rate of change. Used for side walls (distance to x = a, etc.) and the x, y
/// faces of cells.
inline double predict_linear(double f0, double f1) { return next_event_quadratic(f0, f1, 0.0); }

/// Crossing of the upper and lower z faces of a cell by a particle under gravity
/// (physics.md §3.6; DynamO gravity.cpp): z(τ) = z + v τ − g τ²/2.
struct ZCrossing {
  double tau = kNever;
  bool up = false;
};
inline ZCrossing predict_z_faces(double z, double v, double z_low, double z_high, double g, bool has_lower = true) {
  ZCrossing out;
  const double du = z_high - z;
  if (v > 0.0) {
    const double arg = v * v - 2.0 * g * du;
    if (du <= 0.0) return {0.0, true};
    if (arg >= 0.0) return {2.0 * du / (v + std::sqrt(arg)), true};
  } else if (g == 0.0 && v == 0.0) {
    return out;
  }
  if (!has_lower) return out;
  const double dl = nonneg(z - z_low);
  if (g == 0.0) {
    if (v < 0.0) out = {dl / -v, false};
    return out;
  }
  const double arg = v * v + 2.0 * g * dl;
  if (v < 0.0) out = {2.0 * dl / (-v + std::sqrt(arg)), false};
  else out = {(v + std::sqrt(arg)) / g, false};
  return out;
}

/// Sphere of radius a against the bi-parabolic floor within one segment (physics.md §3.3):
/// f0 = z_p − a − z_w, f1 = v_pz − v_w, f2 = −g − a_w, all at now; the root counts only if it lies
/// before the segment ends (`horizon` = time left in the segment).
inline double predict_floor_parabolic(double f0, double f1, double f2, double horizon) {
  const double tau = next_event_quadratic(f0, f1, f2);
  return tau < horizon ? tau : kNever;
}

/// Sphere against the sine floor (physics.md §3.4) by conservative advancement: the gap
/// h(τ) = z + v τ − g τ²/2 − a − z_w(t0 + τ) has |h''| ≤ M = g + A ω², so its lower bound
/// h + h' δ − (M/2) δ² has a first root δ* before which h cannot vanish; step by δ* until the gap
/// closes to eps (with h' < 0) or τ passes `horizon`. Right after a bounce (h ≈ 0, h' > 0) the first
/// step is 2h'/M, so the same root is not found again (DynamO frenkelRootSearch).
/// Returns the root, kNever if none before the horizon (the caller re-checks at the horizon).
struct SineFloorResult {
  double tau = kNever;
  int iterations = 0;
};
SineFloorResult predict_floor_sine(const Drive& drive, double t0, double z, double vz, double radius, double g,
                                   double horizon);

/// A free sphere against a rider (engine.riding; docs/engine.md, "Riding") [PROPOSAL]: a sphere carried by
/// the floor, at (x, y, z_w(t) + z'). Their relative acceleration −(g + a_w(t)) ẑ is not constant
/// (the sine floor) or changes at segment starts (bi-parabolic), so the contact is found by
/// conservative advancement on the gap h(τ) = |r(τ)| − 1, as for the sine floor (§3.4): h'' ≥ −M
/// with M = g + max |a_w| (the centripetal part of h'' is never negative), so h cannot fall below
/// −1e-12 d before the first root of h + h' δ − (M/2) δ² = −1e-12. A contact is reported where
/// h ≤ 1e-10 d and the pair approaches (h' < −eps_v), or touches without approaching while h''
/// < 0 (a resting contact, which the engine turns into riding or a guard kick). `ri`, `vi`: the
/// free sphere at t0; `rider`: x, y and z' of the rider, shifted by the periodic image.
/// Returns τ, or kNever when none before `horizon`; `exhausted` when the step cap ended the
/// search at τ (the caller searches again from there).
struct RiderContact {
  double tau = kNever;
  int iterations = 0;
  bool exhausted = false;
};
RiderContact predict_rider_contact(const Drive& drive, double t0, const Vec3& ri, const Vec3& vi, double g, const Vec3& rider,
                                   double horizon, double eps_v);

/// A rider's list renewal (engine.riding): the first time τ at which the floor, and with it every
/// rider, may have moved h (= shell/2) from where it was at t0, by conservative advancement on
/// |z_w(t0 + τ) − z_w(t0)| with |a_w| ≤ max |a_w| (early is harmless, late is not). No drive: never.
double rider_renewal_time(const Drive& drive, double t0, double h);

/// Neighbour-list renewal (engine.neighbours = "lists"; physics.md §9.2) [PROPOSAL]: the first time
/// τ ≥ 0 at which the displacement d(τ) = d0 + v τ − (g τ²/2) ẑ from the list centre can reach h
/// (= shell/2). Without gravity exactly: |d0 + v τ|² = h², the positive root in stable form. With
/// gravity by steps of the bound |d(τ + s)| ≤ |d(τ)| + |v(τ)| s + g s²/2, each safe (renewing a
/// little early is harmless, late would not be): conservative advancement, as for the sine floor
/// (§3.4); at most four steps, stopping when a step is below 5% of τ. Already at or beyond h: 0.
inline double list_renewal_time(const Vec3& d0, const Vec3& v, double h, double g) {
  const double c = norm2(d0) - h * h;
  double tau = 0.0;
  if (c < 0.0) {
    const double a2 = norm2(v);
    if (g == 0.0) {
      const double b = dot(d0, v);
      const double D = std::sqrt(b * b - a2 * c);
      tau = b <= 0.0 ? (a2 > 0.0 ? (D - b) / a2 : kNever) : -c / (b + D);
    } else {
      for (int it = 0; it < 4; ++it) {
        const Vec3 d = d0 + tau * v - Vec3{0.0, 0.0, 0.5 * g * tau * tau};
        const double room = h - norm(d);
        if (room <= 0.0) break;
        const double vz = v.z - g * tau;
        const double speed2 = v.x * v.x + v.y * v.y + vz * vz;
        const double step = 2.0 * room / (std::sqrt(speed2) + std::sqrt(speed2 + 2.0 * g * room));
        tau += step;
        if (step < 0.05 * tau) break;
      }
    }
  }
  return tau;
}

}  // namespace lfo::sim
