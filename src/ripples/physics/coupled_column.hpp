// The fluid column solved together with the grain drag (two-way coupling that stays stable).
//
// Solving the column for a given tau_p and then recomputing tau_p from the drag at the new
// velocity (a fixed-point iteration, explicit in time) diverges: inside the bed the drag of the
// resting grains reacts to the velocity with a gain that grows like exp(depth / 0.3 d), so any
// explicit coupling needs a relaxation below 1/gain. Instead, each cell k of the column carries the
// linearised horizontal drag of the grains in it, F_k(u) = S_k u + B_k (S_k = sum of dF/du), and
// their volume fraction phi_k, and the column equations are integrated with that drag inside:
//   d(tau_f)/dz = (S_k u + B_k) / (A dz_k (1 - phi_k))   (drag, and the Archimedes stress-gradient
//                                                           force phi_k A dz_k d(tau_f)/dz)
//   du/dz from the closure, d sqrt(l)/dz from the mixing length (physics/fluid_column.hpp),
//   u(0) = 0, l(0) = l_seed, and tau_f(top of the grains) = rho_f u_*^2.
// This two-point problem is solved by shooting on tau_f(0): the stress reaching the top grows
// monotonically with it, so a bracketing root finder (Illinois) always converges.
// Pure functions, no allocation: callable from host and CUDA code.
#pragma once

#include <cmath>
#include <cstddef>

#include "ripples/physics/fluid_column.hpp"

namespace ripples {

struct ColumnDrag {
  const real* slope;      // S_k [m / (d sqrt(d/g))... force per velocity]
  const real* intercept;  // B_k [force]
  const real* phi;        // grain volume fraction of the cell
  real area;              // A = L_x * 1 d
};

namespace coupled_detail {

// Integrates (u, w = sqrt(l), tau) from node 0 to node `last` for a bottom stress tau0; writes the
// profile; returns tau at `last`, or a huge value of the right sign once it runs away.
RIPPLES_HD inline real shoot(const FluidParams& p, const ColumnDrag& d, const real* z, std::size_t last,
                             real tau0, real limit, real* u, real* l, real* tau) {
  real uk = 0, wk = std::sqrt(p.l_seed), tk = tau0;
  u[0] = 0;
  l[0] = p.l_seed;
  tau[0] = tau0;
  const real inv_rho = 1 / p.rho_f;
  for (std::size_t k = 0; k < last; ++k) {
    const real h = z[k + 1] - z[k];
    const real c = 1 / (d.area * h * (1 - d.phi[k]));
    const real s = d.slope[k] * c, b = d.intercept[k] * c;
    auto rhs = [&](real uu, real ww, real tt, real& du, real& dw, real& dt) {
      du = velocity_gradient(tt * inv_rho, ww * ww, p.nu);
      dw = sqrt_mixing_length_gradient(uu, ww, p.kappa, p.Rc, p.nu);
      dt = s * uu + b;
    };
    // The first cell in graded sub-steps (the wall singularity, as in solve_fluid_column).
    const int subs = k == 0 ? fluid_detail::kWallSubsteps : 0;
    real x0 = 0;
    for (int j = subs; j >= 0; --j) {
      const real x1 = j == 0 ? h : std::ldexp(h, -j), hs = x1 - x0, hh = real(0.5) * hs;
      real du1, dw1, dt1, du2, dw2, dt2, du3, dw3, dt3, du4, dw4, dt4;
      rhs(uk, wk, tk, du1, dw1, dt1);
      rhs(uk + hh * du1, wk + hh * dw1, tk + hh * dt1, du2, dw2, dt2);
      rhs(uk + hh * du2, wk + hh * dw2, tk + hh * dt2, du3, dw3, dt3);
      rhs(uk + hs * du3, wk + hs * dw3, tk + hs * dt3, du4, dw4, dt4);
      uk += hs / 6 * (du1 + 2 * (du2 + du3) + du4);
      wk += hs / 6 * (dw1 + 2 * (dw2 + dw3) + dw4);
      tk += hs / 6 * (dt1 + 2 * (dt2 + dt3) + dt4);
      x0 = x1;
    }
    u[k + 1] = uk;
    l[k + 1] = wk * wk;
    tau[k + 1] = tk;
    if (!(std::fabs(tk) < limit)) return tk > 0 || tk != tk ? limit : -limit;  // ran away
  }
  return tk;
}

}  // namespace coupled_detail

// Solves the coupled column on nodes z[0..n-1]; writes u, l and tau_f. `top` is the last node
// with grains below it (tau_f is rho_f u_*^2 from there up). `guess`: a bottom stress to start
// from (the previous solution: the bracket then starts narrow). Returns the number of shots, or
// minus it when no root was found (no bracket, or no convergence): the profile is then not valid.
RIPPLES_HD inline int solve_coupled_column(const FluidParams& p, real u_star, const ColumnDrag& d,
                                           const real* z, std::size_t n, std::size_t top, real* u,
                                           real* l, real* tau_f, real guess) {
  const real target = p.rho_f * u_star * u_star;
  // The stress scale: the imposed stress, or the grains' drag when that is larger (u_* = 0 with
  // moving grains), or the guess; never zero.
  if (top >= n) top = n - 1;
  real drag_scale = 0;
  for (std::size_t k = 0; k < top; ++k) drag_scale += std::fabs(d.intercept[k]) / d.area;
  if (!(guess == guess) || std::fabs(guess) > real(1e30)) guess = target;  // NaN or runaway
  real scale = std::fmax(std::fmax(target, drag_scale), std::fabs(guess));
  if (!(scale > 0)) scale = real(1e-12);
  const real limit = 1e8 * scale;
  auto mismatch = [&](real tau0) {
    return coupled_detail::shoot(p, d, z, top, tau0, limit, u, l, tau_f) - target;
  };
  // Bracket the root around the guess, widening geometrically: the mismatch grows with tau0.
  const real step = 1e-3 * scale;
  real lo = guess - step, hi = guess + step;
  real mlo = mismatch(lo), mhi = mismatch(hi);
  int shots = 2;
  for (int e = 1; e < 200 && mlo > 0; ++e, ++shots) {
    hi = lo, mhi = mlo;
    lo -= step * std::ldexp(real(1), e);
    mlo = mismatch(lo);
  }
  for (int e = 1; e < 200 && mhi < 0; ++e, ++shots) {
    lo = hi, mlo = mhi;
    hi += step * std::ldexp(real(1), e);
    mhi = mismatch(hi);
  }
  if (mlo > 0 || mhi < 0 || !(mlo == mlo) || !(mhi == mhi)) return -shots;  // no bracket
  // Illinois (regula falsi that halves the stale end's weight).
  real root = mlo == 0 ? lo : hi;
  bool converged = mlo == 0 || mhi == 0;
  int side = 0;
  for (int it = 0; it < 200 && mlo != 0 && mhi != 0; ++it, ++shots) {
    real c = (lo * mhi - hi * mlo) / (mhi - mlo);
    if (!(c > lo && c < hi)) c = real(0.5) * (lo + hi);
    const real mc = mismatch(c);
    root = c;
    if (std::fabs(mc) <= 1e-7 * scale || hi - lo <= 1e-15 * (std::fabs(lo) + std::fabs(hi))) {
      converged = true;
      break;
    }
    if ((mc > 0) == (mhi > 0)) {
      hi = c, mhi = mc;
      if (side == 1) mlo *= real(0.5);
      side = 1;
    } else {
      lo = c, mlo = mc;
      if (side == -1) mhi *= real(0.5);
      side = -1;
    }
  }
  // The profile of the root, over the whole column: no grains above `top`.
  coupled_detail::shoot(p, d, z, n - 1, root, real(1e300), u, l, tau_f);
  return converged && tau_f[n - 1] == tau_f[n - 1] ? shots : -shots;
}

}  // namespace ripples
