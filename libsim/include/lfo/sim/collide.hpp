// Collision rule: Walton's three-parameter rough-sphere model (physics.md §4; Walton 1993;
// Luding et al. PRE 58, 3416 (1998)) and its TC-elastic variants (§5). The only place
// restitution and friction appear. Pure functions: contact data in, impulse out.
#pragma once

#include <cmath>

#include "lfo/sim/params.hpp"
#include "lfo/sim/vec3.hpp"

namespace lfo::sim {

/// The collision law of one kind of contact (particle–particle or particle–wall).
struct CollisionLaw {
  double e_n = 1.0;    ///< normal restitution
  double beta0 = -1.0; ///< tangential restitution of sticking contacts (Walton; −1 = smooth)
  double mu = 0.0;     ///< Coulomb friction
  double q = 0.4;      ///< I/(m a²)
  bool rough = false;  ///< false: no tangential impulse at all
};

/// Result of one contact: the impulse on particle i (j receives −dp) and the bookkeeping.
struct Impulse {
  Vec3 dp;                 ///< impulse on i
  double beta = -1.0;      ///< tangential restitution used (β0 sticking, smaller when sliding)
  double dissipated = 0.0; ///< −ΔE ≥ 0 in the frame of the contact (physics.md §4.5)
  bool sliding = false;
  bool approaching = false;  ///< false: v_c·n ≥ 0, no impulse applied
};

/// Impulse for a contact with unit normal n (from j to i), contact velocity
/// v_c = (v_i − v_j) − (a_i w_i + a_j w_j) × n and reduced mass m_ij (physics.md §4.1–4.3):
///   Δp = −m_ij (1 + e_n) v_c^n − (q m_ij/(1 + q)) (1 + β) v_c^t,
///   β = min(β0, −1 + μ (1 + e_n)(1 + 1/q) |v_c^n|/|v_c^t|)   (β = β0 when |v_c^t| = 0).
/// `elastic` applies the TC model's non-dissipative collision (e_n → 1) with the tangential
/// treatment `tc` [PROPOSAL, physics.md §5].
inline Impulse contact_impulse(const Vec3& n, const Vec3& vc, double m_ij, const CollisionLaw& law, bool elastic,
                               TcTangential tc) {
  Impulse out;
  const double vn = dot(vc, n);
  if (vn >= 0.0) return out;
  out.approaching = true;
  const double e_n = elastic ? 1.0 : law.e_n;
  const Vec3 vcn = vn * n;
  const Vec3 vct = vc - vcn;
  double beta = -1.0;  // smooth: no tangential impulse
  if (law.rough) {
    if (elastic && tc == TcTangential::smooth) {
      beta = -1.0;
    } else if (elastic && tc == TcTangential::rough_elastic) {
      beta = 1.0;
    } else {
      const double ct = norm(vct);
      beta = law.beta0;
      if (ct > 0.0) {
        const double slide = -1.0 + law.mu * (1.0 + e_n) * (1.0 + 1.0 / law.q) * (-vn) / ct;
        if (slide < beta) beta = slide, out.sliding = true;
      }
    }
  }
  const double kt = law.q * m_ij / (1.0 + law.q) * (1.0 + beta);
  out.dp = (-m_ij * (1.0 + e_n)) * vcn - kt * vct;
  out.beta = beta;
  // physics.md §4.5: ΔE = −(m_ij/2)[(1 − e_n²)|v_c^n|² + (q/(1+q))(1 − β²)|v_c^t|²].
  out.dissipated = 0.5 * m_ij * ((1.0 - e_n * e_n) * vn * vn + law.q / (1.0 + law.q) * (1.0 - beta * beta) * norm2(vct));
  return out;
}

/// Contact velocity of two spheres (physics.md §4.1); for a wall: v_j = wall velocity, w_j = 0.
inline Vec3 contact_velocity(const Vec3& v_i, const Vec3& w_i, double a_i, const Vec3& v_j, const Vec3& w_j,
                             double a_j, const Vec3& n) {
  return (v_i - v_j) - cross(a_i * w_i + a_j * w_j, n);
}

/// Spin change of either partner (physics.md §4.2): w' = w − (1/(q m a)) n × Δp, with Δp the
/// impulse on particle i and the same sign for both partners (the contact point is −a n from i's
/// centre and +a n from j's, and j receives −Δp).
inline Vec3 spin_change(const Vec3& n, const Vec3& dp, double q, double m, double a) {
  return (-1.0 / (q * m * a)) * cross(n, dp);
}

}  // namespace lfo::sim

namespace lfo::sim {

/// Translational and angular velocity of one sphere.
struct SphereVelocity {
  Vec3 v, w;
};

/// Collision of two equal spheres (m = 1, radius a) with unit normal n from j to i (physics.md
/// §4.1–4.2): m_ij = 1/2, v_i' = v_i + Δp, v_j' = v_j − Δp, w' = w − (1/(q a)) n × Δp for both.
/// Returns the impulse; the velocities are updated only when the spheres approach.
inline Impulse collide_spheres(SphereVelocity& i, SphereVelocity& j, const Vec3& n, double a, const CollisionLaw& law,
                               bool elastic, TcTangential tc) {
  const Vec3 vc = contact_velocity(i.v, i.w, a, j.v, j.w, a, n);
  const Impulse imp = contact_impulse(n, vc, 0.5, law, elastic, tc);
  if (!imp.approaching) return imp;
  i.v += imp.dp;
  j.v -= imp.dp;
  const Vec3 dw = spin_change(n, imp.dp, law.q, 1.0, a);
  i.w += dw;
  j.w += dw;
  return imp;
}

/// Collision of a sphere (m = 1, radius a) with an infinitely massive, non-rotating wall moving
/// with velocity v_wall; n is the wall normal into the box (physics.md §4.4): m_ij → m_i.
inline Impulse collide_wall(SphereVelocity& s, const Vec3& n, const Vec3& v_wall, double a, const CollisionLaw& law,
                            bool elastic, TcTangential tc) {
  const Vec3 vc = contact_velocity(s.v, s.w, a, v_wall, Vec3{}, 0.0, n);
  const Impulse imp = contact_impulse(n, vc, 1.0, law, elastic, tc);
  if (!imp.approaching) return imp;
  s.v += imp.dp;
  s.w += spin_change(n, imp.dp, law.q, 1.0, a);
  return imp;
}

/// TC model (physics.md §5; Luding & McNamara, Granular Matter 1, 113 (1998)): a collision at
/// `now` of a particle whose last collision was at `t_last` is non-dissipative when the time
/// between them is shorter than t_c. A pair is elastic when either partner's test holds; walls carry
/// no clock.
inline bool tc_elastic(double now, double t_last, double t_c) { return now - t_last < t_c; }

/// Resting-contact guard (physics.md §3.3) [PROPOSAL]: the smallest speed u_min = |f2| t_c/4 of a
/// particle leaving the floor, f2 = −g − a_w its relative acceleration, so that the next contact
/// falls inside the TC window (t_c/2 later) and a resting ball cannot make a Zeno cascade.
inline double resting_guard_speed(double g, double wall_acceleration, double t_c) {
  return std::fabs(-g - wall_acceleration) * t_c * 0.25;
}

/// The inward unit normal of a box wall by face: 0 x = 0, 1 x = l_x, 2 y = 0, 3 y = l_y, 4 the floor
/// (physics.md §4.4).
inline Vec3 wall_normal(std::uint8_t face) {
  if (face >= 4) return Vec3{0.0, 0.0, 1.0};
  const double sign = (face & 1) ? -1.0 : 1.0;
  return face < 2 ? Vec3{sign, 0.0, 0.0} : Vec3{0.0, sign, 0.0};
}

}  // namespace lfo::sim
