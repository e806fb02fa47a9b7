// The coupled column (physics/coupled_column.hpp) against an independent solution of the same
// two-point problem: the model's equations written out here from docs/model.md in the variables
// (u, l, tau_f), not (u, sqrt(l), tau_f); the closure's root in its textbook form (with its series
// where that cancels), not the rationalised one; an adaptive Dormand-Prince 5(4) integrator in long
// double at a relative tolerance of 1e-13, not RK4 on the nodes; and bisection on the bottom stress,
// not Newton on the tangent equations. The column carries a prescribed drag, piecewise linear in u
// per cell as the coupling linearises it: a bed at rest (a large drag slope) below the surface, a
// volume fraction decaying above it, grains moving downwind faster with height.
//
// What it shows: ripples' solution converges to the independent one at fourth order in the node
// spacing (RK4), and on the default grid (dz = 0.1 d) it is within 2e-6 of the wind and 5e-5 of
// the stress of the exact profile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "ripples/physics/coupled_column.hpp"

using namespace ripples;

namespace {

using ld = long double;
constexpr ld kPi = 3.141592653589793238462643383279502884L;

// The paper's s = 500, R = 22 in grain units: rho_f = (6/pi)/s (a grain of diameter d has mass
// 1), nu = sqrt(s - 1)/R.
constexpr ld kS = 500, kR = 22;
const ld kRho = (6 / kPi) / kS, kNu = std::sqrt(kS - 1) / kR;
constexpr ld kKappa = 0.4L, kRc = 7, kSeed = 1e-6L;
constexpr ld kArea = 40;  // L_x = 40 d

// The drag of the grains per unit height, S u + B with B = -S v_p, which the fluid stress takes up: resting grains below the surface at 3 d, phi = 0.58 e^{-zeta/0.3} + 2e-3 e^{-zeta/8} above
// it, grains at v_p = 15 (1 - e^{-zeta/5}), each with the drag law's slope at zero slip, the Stokes
// 3 pi rho_f nu d (C_d -> 24 / R_u: physics/drag_law.hpp), which is the slope of the resting bed,
// where the coupling is stiffest (u decays into the bed over ~0.2 d). No grains above 25 d.
constexpr ld kSurface = 3, kGrainsTop = 25;
struct CellDrag {
  ld slope_per_height, intercept_per_height, phi;  // S/h, B/h, phi
};
CellDrag drag_at(ld zc) {
  if (zc > kGrainsTop) return {0, 0, 0};
  const ld zeta = zc - kSurface;
  const ld phi = zeta < 0 ? 0.58L : 0.58L * std::exp(-zeta / 0.3L) + 2e-3L * std::exp(-zeta / 8);
  const ld vp = zeta < 0 ? 0 : 15 * (1 - std::exp(-zeta / 5));
  const ld grains_per_height = phi * kArea / (kPi / 6);
  // The fluid stress grows upward by the momentum the grains take: d(tau_f)/dz = S (u - v_p) / (A (1 - phi)).
  const ld s = grains_per_height * 3 * kPi * kRho * kNu;
  return {s, -s * vp, phi};
}

// The closure: tau_f / rho_f = (nu + l^2 |g|) g, solved for g = du/dz.
ld closure_gradient(ld tau, ld l) {
  const ld a = std::fabs(tau) / kRho, L = l * l;
  const ld x = L * a / (kNu * kNu);
  ld g;
  if (x > 1e-4L) {
    g = (std::sqrt(kNu * kNu + 4 * L * a) - kNu) / (2 * L);
  } else {  // (sqrt(1 + 4x) - 1) / (2x) = 1 - x + 2x^2 - 5x^3 + 14x^4 - ... (error 42 x^5 < 1e-19)
    g = a / kNu * (1 - x * (1 - x * (2 - x * (5 - 14 * x))));
  }
  return tau >= 0 ? g : -g;
}

// The right-hand side in one cell: y = (u, l, tau).
struct Y {
  ld u, l, tau;
};
Y rhs(const Y& y, const CellDrag& c) {
  const ld dl = kKappa * -std::expm1(-std::sqrt(std::max<ld>(y.u, 0) * y.l / (kRc * kNu)));
  return {closure_gradient(y.tau, y.l), dl, (c.slope_per_height * y.u + c.intercept_per_height) / (kArea * (1 - c.phi))};
}

Y axpy(const Y& y, ld h, const Y& k) { return {y.u + h * k.u, y.l + h * k.l, y.tau + h * k.tau}; }

// Dormand-Prince 5(4) with step control from z0 to z1 (one cell: the drag is constant in it).
Y integrate_cell(Y y, ld z0, ld z1, const CellDrag& c) {
  static const ld a21 = 1.0L / 5, a31 = 3.0L / 40, a32 = 9.0L / 40, a41 = 44.0L / 45, a42 = -56.0L / 15,
                  a43 = 32.0L / 9, a51 = 19372.0L / 6561, a52 = -25360.0L / 2187, a53 = 64448.0L / 6561,
                  a54 = -212.0L / 729, a61 = 9017.0L / 3168, a62 = -355.0L / 33, a63 = 46732.0L / 5247,
                  a64 = 49.0L / 176, a65 = -5103.0L / 18656, b1 = 35.0L / 384, b3 = 500.0L / 1113,
                  b4 = 125.0L / 192, b5 = -2187.0L / 6784, b6 = 11.0L / 84, e1 = 71.0L / 57600,
                  e3 = -71.0L / 16695, e4 = 71.0L / 1920, e5 = -17253.0L / 339200, e6 = 22.0L / 525,
                  e7 = -1.0L / 40;
  ld z = z0, h = (z1 - z0) / 64;
  while (z < z1) {
    if (z + h > z1) h = z1 - z;
    const Y k1 = rhs(y, c);
    const Y k2 = rhs(axpy(y, h * a21, k1), c);
    const Y k3 = rhs({y.u + h * (a31 * k1.u + a32 * k2.u), y.l + h * (a31 * k1.l + a32 * k2.l),
                      y.tau + h * (a31 * k1.tau + a32 * k2.tau)}, c);
    auto comb4 = [&](ld c1, ld c2, ld c3, auto f) { return f(k1) * c1 + f(k2) * c2 + f(k3) * c3; };
    auto st = [&](ld c1, ld c2, ld c3, ld c4, ld c5, const Y& K4, const Y& K5) {
      auto one = [&](auto f) { return comb4(c1, c2, c3, f) + c4 * f(K4) + c5 * f(K5); };
      return Y{y.u + h * one([](const Y& k) { return k.u; }), y.l + h * one([](const Y& k) { return k.l; }),
               y.tau + h * one([](const Y& k) { return k.tau; })};
    };
    const Y zero{0, 0, 0};
    const Y k4 = rhs(st(a41, a42, a43, 0, 0, zero, zero), c);
    const Y k5 = rhs(st(a51, a52, a53, a54, 0, k4, zero), c);
    const Y k6 = rhs(st(a61, a62, a63, a64, a65, k4, k5), c);
    const Y y5 = st(b1, 0, b3, b4, b5, k4, k5);
    const Y yn{y5.u + h * b6 * k6.u, y5.l + h * b6 * k6.l, y5.tau + h * b6 * k6.tau};
    const Y k7 = rhs(yn, c);
    auto err = [&](auto f) {
      return h * (e1 * f(k1) + e3 * f(k3) + e4 * f(k4) + e5 * f(k5) + e6 * f(k6) + e7 * f(k7));
    };
    // Relative tolerance 1e-13 on each variable, with floors: 1e-12 sqrt(g d) for u, the seed for
    // l, 1e-12 of the imposed stress for tau.
    const ld eu = std::fabs(err([](const Y& k) { return k.u; })) / (1e-13L * std::fabs(yn.u) + 1e-12L);
    const ld el = std::fabs(err([](const Y& k) { return k.l; })) / (1e-13L * std::fabs(yn.l) + 1e-13L * kSeed);
    const ld et = std::fabs(err([](const Y& k) { return k.tau; })) / (1e-13L * std::fabs(yn.tau) + 1e-15L);
    const ld e = std::max({eu, el, et});
    if (e <= 1) {
      z += h;
      y = yn;
    }
    h *= std::clamp<ld>(0.9L * std::pow(e > 0 ? e : 1e-10L, -0.2L), 0.2L, 5);
  }
  return y;
}

struct Grid {
  std::vector<real> z;      // nodes
  std::vector<ld> centre;   // per cell: the centre of the default cell it is part of (its drag's)
  std::size_t top = 0;      // the last node with grains below it
};

// The default grid of the wind (dz 0.1 d, uniform to 20 d, stretched by 1.02 above) on a 120 d
// column, with each cell split into `split` equal cells. The drag is constant over each default
// cell (per unit height), so that every split solves the same continuous problem.
Grid make_grid(int split) {
  const real height = 120;
  const std::size_t n = fluid_grid_size(0.1, 20, 1.02, height);
  std::vector<real> coarse(n);
  fill_fluid_grid(0.1, 20, 1.02, height, coarse.data(), n);
  Grid g;
  for (std::size_t k = 0; k + 1 < n; ++k)
    for (int j = 0; j < split; ++j) {
      g.z.push_back(coarse[k] + (coarse[k + 1] - coarse[k]) * j / split);
      g.centre.push_back(0.5L * (ld(coarse[k]) + ld(coarse[k + 1])));
      if (g.centre.back() <= kGrainsTop) g.top = g.z.size();
    }
  g.z.push_back(coarse[n - 1]);
  return g;
}

// The independent profile at the nodes of grid for a bottom stress tau0; returns tau at grid.top.
ld shoot_independent(const Grid& g, ld tau0, std::vector<Y>* profile) {
  Y y{0, kSeed, tau0};
  if (profile) profile->assign(1, y);
  for (std::size_t k = 0; k + 1 < g.z.size(); ++k) {
    if (!profile && k >= g.top) break;
    y = integrate_cell(y, g.z[k], g.z[k + 1], drag_at(g.centre[k]));
    if (profile) profile->push_back(y);
    if (!(std::fabs(y.tau) < 1e6L)) return y.tau > 0 || y.tau != y.tau ? 1e30L : -1e30L;
  }
  return profile ? (*profile)[g.top].tau : y.tau;
}

// ripples' solution on grid: u, l, tau at the nodes.
struct Solution {
  std::vector<real> u, l, tau;
  int shots = 0;
};
Solution solve_ripples(const Grid& g, real u_star) {
  const std::size_t n = g.z.size();
  std::vector<real> slope(n, 0), intercept(n, 0), phi(n, 0);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const CellDrag c = drag_at(g.centre[k]);
    const real h = g.z[k + 1] - g.z[k];
    slope[k] = static_cast<real>(c.slope_per_height) * h;
    intercept[k] = static_cast<real>(c.intercept_per_height) * h;
    phi[k] = static_cast<real>(c.phi);
  }
  FluidParams p;
  p.rho_f = static_cast<real>(kRho);
  p.nu = static_cast<real>(kNu);
  p.kappa = static_cast<real>(kKappa);
  p.Rc = static_cast<real>(kRc);
  p.l_seed = static_cast<real>(kSeed);
  const ColumnDrag d{slope.data(), intercept.data(), phi.data(), static_cast<real>(kArea)};
  Solution s;
  s.u.assign(n, 0);
  s.l.assign(n, 0);
  s.tau.assign(n, 0);
  s.shots = solve_coupled_column(p, u_star, d, g.z.data(), n, g.top, s.u.data(), s.l.data(), s.tau.data(),
                                 p.rho_f * u_star * u_star);
  return s;
}

// The largest difference of u over the column's nodes [sqrt(g d)], and of tau_f over the imposed
// stress, between ripples' solution on grid `g` (nodes every `stride` of the reference grid) and
// the independent reference.
struct Errors {
  ld u = 0, tau = 0;
};
Errors compare(const Solution& s, const std::vector<Y>& ref, std::size_t stride, ld target) {
  Errors e;
  for (std::size_t k = 0; k * stride < ref.size() && k < s.u.size(); ++k) {
    e.u = std::max(e.u, std::fabs(ld(s.u[k]) - ref[k * stride].u));
    e.tau = std::max(e.tau, std::fabs(ld(s.tau[k]) - ref[k * stride].tau) / target);
  }
  return e;
}

TEST(CoupledColumnIndependent, ConvergesAtFourthOrderToTheIndependentSolution) {
  for (const real u_star : {real(2.5), real(6)}) {
    const ld target = kRho * u_star * u_star;
    // The reference on the finest grid (each default cell in 4): bisection on tau0 to 1e-18 of it
    // (long double's 64-bit mantissa; the bed amplifies a change of tau0 some 1e4 times on its
    // way up), from a bracket of 0 and 1e3 times the imposed stress.
    const Grid fine = make_grid(4);
    ld lo = 0, hi = 1e3L * target;
    ASSERT_LT(shoot_independent(fine, lo, nullptr), target);
    ASSERT_GT(shoot_independent(fine, hi, nullptr), target);
    for (int i = 0; i < 200 && hi - lo > 1e-18L * hi; ++i) {
      const ld mid = 0.5L * (lo + hi);
      (shoot_independent(fine, mid, nullptr) < target ? lo : hi) = mid;
    }
    std::vector<Y> ref;
    shoot_independent(fine, 0.5L * (lo + hi), &ref);
    // (The root's stress at the top: to the integrator's 1e-13 a step, summed over the cells.)
    ASSERT_NEAR(double(ref[fine.top].tau / target), 1.0, 1e-10);
    ASSERT_GT(double(ref.back().u), 10.0);  // a real wind: u at 120 d well above u_*

    std::vector<Errors> errors;
    for (const int split : {1, 2, 4}) {
      const Grid g = make_grid(split);
      const Solution s = solve_ripples(g, u_star);
      ASSERT_GT(s.shots, 0) << "no root at split " << split;
      errors.push_back(compare(s, ref, 4 / split, target));
      std::printf("u_* = %.1f, dz = %.3f d: max |u - u_ref| = %.3Le sqrt(g d) (%.2Le of u at the top), "
                  "max |tau - tau_ref| / rho u*^2 = %.3Le (%d shots)\n", u_star, 0.1 / split, errors.back().u,
                  errors.back().u / ref.back().u, errors.back().tau, s.shots);
    }
    // The default grid (dz = 0.1 d) against the exact profile. Measured (2026-12-22): u within
    // 6e-5 (u_* = 2.5) and 2.2e-4 sqrt(g d) (u_* = 6) of it, 1.5-2e-6 of the wind at the top; the
    // stress within 3-5e-5 of rho u*^2. The bounds are 5 and 2 times those: a regression of the column's numerics
    // (a lost order, a wrong cell) shows at once; that size of error is far below the model's other
    // numerical errors (the coupling's time averaging: docs/coupling_convergence.md).
    const ld u_top = ref.back().u;
    EXPECT_LT(errors[0].u / u_top, 1e-5L) << "u_* = " << u_star;
    EXPECT_LT(errors[0].tau, 1e-4L) << "u_* = " << u_star;
    // Fourth order: halving dz divides the error by 16 (measured 13-15); by more than 8 asked here.
    for (std::size_t i = 0; i + 1 < errors.size(); ++i) {
      EXPECT_GT(errors[i].u / errors[i + 1].u, 8) << "u_* = " << u_star << ", split " << i;
      EXPECT_GT(errors[i].tau / errors[i + 1].tau, 8) << "u_* = " << u_star << ", split " << i;
    }
  }
}

}  // namespace
