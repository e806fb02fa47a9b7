// Contact law: linear spring-dashpot normal force and a tangential spring-dashpot with Coulomb
// friction (Cundall & Strack 1979; the DAC12 values of docs/model.md, "Contact forces").
//
//   F_n = max(0, k_n delta + gamma_n d(delta)/dt)                       (never attractive)
//   xi  <- xi + v_t dt                  (tangential spring elongation: the contact's history)
//   F_t = -k_t xi - gamma_t v_t, and if |F_t| > mu F_n: F_t = mu F_n sign(F_t), with xi set so
//         that -k_t xi - gamma_t v_t = F_t (the spring slips; LAMMPS gran/hooke/history does the same)
//
// In the x-z plane the tangential direction is a single vector, so the history is one scalar per
// contact. Pure functions with no dependencies: callable from host and CUDA code alike.
#pragma once

#include <cmath>

#include "ripples/core/real.hpp"

namespace ripples {

struct ContactParams {
  real kn = 5000;       // normal stiffness [m g/d]
  real gamma_n = 4.7;   // normal damping coefficient [m sqrt(g/d)]
  real kt = 5000.0 * 2 / 7;  // tangential stiffness [m g/d]
  real gamma_t = 4.7 / 2;    // tangential damping coefficient [m sqrt(g/d)]
  real mu = 0.5;             // Coulomb friction coefficient
  // contact.damping = "restitution": every pair gets the damping of one damping ratio zeta =
  // gamma_n / (2 sqrt(k_n m_eff)), so every pair has the same restitution whatever its grains' sizes
  // (pair_contact, physics/pair_interaction.hpp); gamma_n and gamma_t above are then not used.
  // 0: gamma_n and gamma_t as given, for every pair (the default, DAC12's).
  real damping_ratio = 0;
  real tangential_damping = 0.5;  // gamma_t / gamma_n of each pair when damping_ratio > 0
};

struct ContactForce {
  real fn;  // normal force magnitude along n (from the other body towards this one), >= 0
  real ft;  // tangential force along t
  real xi;  // updated tangential spring elongation
};

// overlap > 0: delta; vn: normal relative velocity (v_rel . n, negative when approaching);
// vt: tangential relative velocity of the contact points (v_rel . t); xi: spring elongation.
RIPPLES_HD inline ContactForce contact_force(const ContactParams& p, real overlap, real vn,
                                              real vt, real xi, real dt) {
  real fn = p.kn * overlap - p.gamma_n * vn;
  fn = fn > 0 ? fn : 0;
  xi += vt * dt;
  real ft = -p.kt * xi - p.gamma_t * vt;
  const real ft_max = p.mu * fn;
  if (std::fabs(ft) > ft_max) {
    ft = std::copysign(ft_max, ft);
    xi = p.kt > 0 ? -(ft + p.gamma_t * vt) / p.kt : 0;
  }
  return {fn, ft, xi};
}

// Elastic energy stored in a contact (for energy bookkeeping).
RIPPLES_HD inline real contact_energy(const ContactParams& p, real overlap, real xi) {
  return real(0.5) * (p.kn * overlap * overlap + p.kt * xi * xi);
}

// Duration of a binary contact of the linear spring-dashpot without the clamp (docs/model.md):
// t_c = pi / sqrt(k/m_eff - (gamma/(2 m_eff))^2). Used to choose the time step.
RIPPLES_HD inline real binary_contact_time(real kn, real gamma_n, real m_eff) {
  const real beta = gamma_n / (2 * m_eff);
  const real w2 = kn / m_eff - beta * beta;
  return w2 > 0 ? real(M_PI) / std::sqrt(w2) : real(0);
}

// The restitution of a binary normal impact under this law (the clamp F_n >= 0 included: the
// contact ends when the force, not the overlap, returns to zero) as a function of the damping ratio
// zeta = gamma_n / (2 sqrt(k_n m_eff)) < 1 alone: with w = sqrt(1 - zeta^2),
//   e = exp(-(zeta / w) (pi - atan2(2 zeta w, w^2 - zeta^2)))
// (Schwager & Poeschel, Granular Matter 9, 465 (2007), its two branches in one atan2). Above e(1-),
// ~0.135, no damping ratio gives it.
RIPPLES_HD inline real clamped_restitution(real zeta) {
  const real w = std::sqrt(1 - zeta * zeta);
  return std::exp(-(zeta / w) * (real(M_PI) - std::atan2(2 * zeta * w, w * w - zeta * zeta)));
}

// The damping ratio whose restitution is e (bisection on clamped_restitution, which falls
// monotonically from 1 at zeta = 0); 0 for e >= 1, and just below 1 for an e no ratio reaches.
inline real damping_ratio_for_restitution(real e) {
  if (!(e < 1)) return 0;
  real lo = 0, hi = 1 - real(1e-12);
  for (int k = 0; k < 200 && hi - lo > real(1e-15); ++k) {
    const real mid = real(0.5) * (lo + hi);
    (clamped_restitution(mid) > e ? lo : hi) = mid;
  }
  return real(0.5) * (lo + hi);
}

// Geometry of a grain pair in the x-z plane. Given the separation (dx, dz) = x_i - x_j (minimum
// image), returns the unit normal n from j to i and the overlap. Tangent t = (-n_z, n_x).
struct PairGeometry {
  real nx, nz, overlap;
};

RIPPLES_HD inline PairGeometry pair_geometry(real dx, real dz, real dist, real ri, real rj) {
  const real inv = 1 / dist;
  return {dx * inv, dz * inv, ri + rj - dist};
}

// Relative velocity of the contact point of i with respect to that of j, projected on n and t.
// Contact point of i: -r_i n from its centre; of j: +r_j n. With omega about y,
// omega x r = (omega r_z, -omega r_x), so the spin contributes (r_i omega_i + r_j omega_j) along t.
struct RelativeVelocity {
  real vn, vt;
};

RIPPLES_HD inline RelativeVelocity relative_velocity(real nx, real nz, real dvx, real dvz, real ri,
                                                     real wi, real rj, real wj) {
  return {dvx * nx + dvz * nz, -dvx * nz + dvz * nx + ri * wi + rj * wj};
}

}  // namespace ripples
