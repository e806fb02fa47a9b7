// Unit tests of the wind column (physics/fluid_column.hpp): the closure inverted exactly, the
// grid and its interpolation, the grain-free boundary layer (viscous sublayer, log law, z0),
// independence from the mixing-length seed, grid convergence, a step of grain-borne stress, and
// the O(N_z) cost of one sweep. docs/fluid.md records the numbers these tests print.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <random>
#include <vector>

#include "ripples/physics/fluid_column.hpp"

using namespace ripples;

namespace {

constexpr real kPi = 3.14159265358979323846;

// The control parameters of the paper: s = rho_p / rho_f, R = (d/nu) sqrt((s-1) g d).
struct Case {
  real s, R, u_star;
};

FluidParams params_for(const Case& c, real l_seed = 1e-6) {
  FluidParams p;
  p.rho_f = (6 / kPi) / c.s;  // grain density 6/pi m/d^3
  p.nu = std::sqrt(c.s - 1) / c.R;
  p.l_seed = l_seed;
  return p;
}

// s = 500 with R = 22 (the paper), 11 and 1 (ten and twenty times more viscous in wall units),
// and u_* = 2, 5, 10 sqrt(g d).
std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (real R : {22.0, 11.0, 1.0})
    for (real us : {2.0, 5.0, 10.0}) cases.push_back({500, R, us});
  return cases;
}

struct Column {
  std::vector<real> z, tau_p, u, l, tau_f;
};

// Solves on the documented grid (uniform dz0 up to z_uniform, then stretched) with tau_p(z).
Column solve(const FluidParams& p, real u_star, real dz0, real z_uniform, real stretch, real height,
             const std::function<real(real)>& tau_p = nullptr) {
  Column c;
  const std::size_t n = fluid_grid_size(dz0, z_uniform, stretch, height);
  c.z.resize(n);
  fill_fluid_grid(dz0, z_uniform, stretch, height, c.z.data(), n);
  c.tau_p.assign(n, 0);
  if (tau_p)
    for (std::size_t k = 0; k < n; ++k) c.tau_p[k] = tau_p(c.z[k]);
  c.u.assign(n, 0);
  c.l.assign(n, 0);
  c.tau_f.assign(n, 0);
  solve_fluid_column(p, u_star, c.z.data(), c.tau_p.data(), c.u.data(), c.l.data(), c.tau_f.data(),
                     n);
  return c;
}

// du/dz at node k, from the closure with the node's l and tau_f (the slope the sweep integrates).
real slope_at(const FluidParams& p, const Column& c, std::size_t k) {
  return velocity_gradient(c.tau_f[k] / p.rho_f, c.l[k], p.nu);
}

}  // namespace

// ---- The closure ----------------------------------------------------------------------------

TEST(FluidColumn, VelocityGradientInvertsTheClosureExactly) {
  // Plugging du/dz back into tau_f/rho_f = (nu + l^2 |du/dz|) du/dz must return tau_f to 1e-12
  // relative: the rationalised root is accurate to a few ulp (1e-15) for every l, so 1e-12 leaves
  // a factor 1000 of margin while still catching the cancellation of the textbook root (which
  // loses up to 8 digits where 4 l^2 tau/rho ~ 1e-8 nu^2, just above its old viscous switch).
  const std::vector<real> ls = {0, 1e-8, 1e-6, 1e-4, 1e-3, 1e-2, 0.1, 1, 10, 100, 1e3};
  const std::vector<real> taus = {1e-12, 1e-8, 1e-5, 1e-3, 0.01, 0.1, 1, 10, 100, 1e4};
  const std::vector<real> nus = {1e-3, 0.01, 0.1, 1.01538, 22.34, 100};
  int checked = 0;
  for (real l : ls)
    for (real tau : taus)
      for (real nu : nus) {
        const real g = velocity_gradient(tau, l, nu);
        ASSERT_GT(g, 0);
        const real back = (nu + l * l * std::fabs(g)) * g;
        EXPECT_NEAR(back / tau, 1, 1e-12) << "l " << l << " tau " << tau << " nu " << nu;
        // Sign symmetry, exactly: the closure is odd in du/dz.
        EXPECT_EQ(velocity_gradient(-tau, l, nu), -g);
        ++checked;
      }
  EXPECT_EQ(checked, 11 * 10 * 6);
  // The same root as the header's formula where that formula has no cancellation (4 l^2 tau
  // comparable to nu^2): (-nu + sqrt(nu^2 + 4 l^2 a)) / (2 l^2), here to 1e-13 (a few ulp of
  // that formula's own rounding, amplified by at most ~10 in this regime).
  for (real l : {0.3, 1.0, 3.0})
    for (real tau : {0.1, 1.0, 10.0}) {
      const real nu = 1.01538;
      const real textbook = (-nu + std::sqrt(nu * nu + 4 * l * l * tau)) / (2 * l * l);
      EXPECT_NEAR(velocity_gradient(tau, l, nu) / textbook, 1, 1e-13);
    }
  EXPECT_EQ(velocity_gradient(0, 1, 1), 0);
  EXPECT_EQ(velocity_gradient(0, 0, 1), 0);
}

TEST(FluidColumn, VelocityGradientViscousAndTurbulentLimits) {
  // l = 0: the viscous law a / nu; the rationalised root gives 2a / (nu + sqrt(nu^2)), exact up
  // to the rounding of sqrt(nu^2) (1 ulp), hence 4e-16.
  for (real nu : {1e-3, 1.01538, 22.34})
    for (real tau : {1e-6, 1.0, 1e3}) {
      EXPECT_NEAR(velocity_gradient(tau, 0, nu) / (tau / nu), 1, 4e-16);
      // 4 l^2 tau / nu^2 = 4e-20: the first correction -l^2 tau / nu^2 = -1e-20 is below double
      // precision, so the result is a / nu to rounding (1e-15).
      const real l = 1e-10 * nu / std::sqrt(tau);
      EXPECT_NEAR(velocity_gradient(tau, l, nu) / (tau / nu), 1, 1e-15);
      // Small but resolved: first-order correction, a/nu (1 - l^2 a/nu^2) with the second order
      // 2 (l^2 a/nu^2)^2 = 2e-12 the size of the tolerance's margin: 1e-11.
      const real l2 = 1e-3 * nu / std::sqrt(tau);  // l^2 a / nu^2 = 1e-6
      EXPECT_NEAR(velocity_gradient(tau, l2, nu) / (tau / nu), 1 - 1e-6, 1e-11);
    }
  // nu << l sqrt(a): the turbulent law sqrt(a) / l, with relative correction -nu / (2 l sqrt a);
  // here nu / (l sqrt a) = 1e-9, so 1e-9 bounds the difference.
  for (real l : {1.0, 100.0})
    for (real tau : {1.0, 100.0}) {
      const real nu = 1e-9 * l * std::sqrt(tau);
      EXPECT_NEAR(velocity_gradient(tau, l, nu) / (std::sqrt(tau) / l), 1, 1e-9);
    }
}

TEST(FluidColumn, SqrtMixingLengthGradientIsTheSameLaw) {
  // d sqrt(l)/dz = (dl/dz) / (2 sqrt l): the two forms must agree to rounding (1e-13: expm1 and
  // the division each add a few ulp, and arguments span 12 decades).
  const real kappa = 0.4, Rc = 7;
  for (real nu : {0.05, 1.01538, 22.34})
    for (real u : {1e-6, 1e-2, 1.0, 30.0})
      for (real w : {1e-6, 1e-3, 0.1, 1.0, 30.0}) {
        const real dl = mixing_length_gradient(u, w * w, kappa, Rc, nu);
        const real dw = sqrt_mixing_length_gradient(u, w, kappa, Rc, nu);
        EXPECT_NEAR(2 * w * dw / dl, 1, 1e-13) << u << " " << w << " " << nu;
      }
  // At w = 0 the w-law is finite (kappa/2) sqrt(u/(Rc nu)); l = 0 is no longer a fixed point.
  EXPECT_NEAR(sqrt_mixing_length_gradient(7, 0, kappa, Rc, 1), 0.2, 1e-15);
  // u <= 0: no growth (the damping uses the local fluid velocity, docs/model.md).
  EXPECT_EQ(sqrt_mixing_length_gradient(0, 0.5, kappa, Rc, 1), 0);
  EXPECT_EQ(sqrt_mixing_length_gradient(-1, 0.5, kappa, Rc, 1), 0);
  EXPECT_EQ(mixing_length_gradient(-1, 0.5, kappa, Rc, 1), 0);
  // Far from the wall, dl/dz -> kappa (exp(-sqrt(1e6)) underflows to 0 against 1).
  EXPECT_EQ(mixing_length_gradient(1e4, 700, kappa, Rc, 1), kappa);
}

// ---- The grid -------------------------------------------------------------------------------

TEST(FluidColumn, GridUniformThenStretchedEndingAtHeight) {
  // The defaults: dz0 0.1 d, uniform to 60 d, stretch 1.02, up to a box of 1000 d.
  const real dz0 = 0.1, zu = 60, st = 1.02, H = 1000;
  const std::size_t n = fluid_grid_size(dz0, zu, st, H);
  std::vector<real> z(n + 1, -1);
  fill_fluid_grid(dz0, zu, st, H, z.data(), n);
  EXPECT_EQ(z[n], -1);  // writes no more than n nodes
  ASSERT_GT(n, 602u);
  EXPECT_EQ(fluid_grid_uniform_nodes(dz0, zu, st, H), 601u);
  for (std::size_t k = 0; k <= 600; ++k) EXPECT_EQ(z[k], static_cast<real>(k) * dz0);  // exact
  EXPECT_EQ(z[n - 1], H);                                                              // exact
  // Stretched part: each cell 1.02 times the one below, to rounding of the running sum
  // (1e-10 relative on the ratio of two cells; the sum of ~600 terms loses ~1e-13 absolute).
  EXPECT_NEAR((z[601] - z[600]) / dz0, st, 1e-10);
  for (std::size_t k = 601; k + 2 < n; ++k)
    EXPECT_NEAR((z[k + 1] - z[k]) / (z[k] - z[k - 1]), st, 1e-10) << k;
  // The last cell, adjusted: between h/(2 stretch) and 1.5 h of its nominal length h.
  const real h_prev = z[n - 2] - z[n - 3];
  const real last = z[n - 1] - z[n - 2];
  EXPECT_GE(last, 0.5 * h_prev);
  EXPECT_LT(last, 1.5 * h_prev * st);
  for (std::size_t k = 0; k + 1 < n; ++k) EXPECT_LT(z[k], z[k + 1]);
  std::printf("default grid (0.1, 60, 1.02, 1000 d): %zu nodes, top cell %.2f d\n", n, last);

  // A box lower than z_uniform: uniform to the top, the last node at the height.
  {
    const std::size_t m = fluid_grid_size(0.1, 60, 1.02, 30.05);
    std::vector<real> y(m);
    fill_fluid_grid(0.1, 60, 1.02, 30.05, y.data(), m);
    EXPECT_EQ(m, 301u);  // 0, 0.1, ..., 29.9, then 30.05 (the cell 29.9-30.05 is 1.5 dz0 long)
    EXPECT_EQ(y[m - 1], 30.05);
    EXPECT_EQ(y[m - 2], 299 * 0.1);
  }
  // stretch 1: uniform everywhere.
  {
    const std::size_t m = fluid_grid_size(0.5, 2, 1, 10);
    std::vector<real> y(m);
    fill_fluid_grid(0.5, 2, 1, 10, y.data(), m);
    ASSERT_EQ(m, 21u);
    for (std::size_t k = 0; k < m; ++k) EXPECT_NEAR(y[k], 0.5 * static_cast<real>(k), 1e-12);
  }
  // A column shorter than 1.5 cells: two nodes.
  EXPECT_EQ(fluid_grid_size(0.1, 60, 1.02, 0.12), 2u);
  // Degenerate input: the single node z = 0.
  EXPECT_EQ(fluid_grid_size(0, 60, 1.02, 10), 1u);
  EXPECT_EQ(fluid_grid_size(0.1, 60, 1.02, 0), 1u);
}

TEST(FluidColumn, InterpolationIsLinearAndClamped) {
  const real dz0 = 0.1, zu = 6, st = 1.05, H = 200;
  const std::size_t n = fluid_grid_size(dz0, zu, st, H);
  std::vector<real> z(n), f(n), g(n);
  fill_fluid_grid(dz0, zu, st, H, z.data(), n);
  for (std::size_t k = 0; k < n; ++k) {
    f[k] = 3 * z[k] - 1;           // linear: reproduced exactly (to rounding, 1e-12 at f ~ 600)
    g[k] = std::sin(0.37 * z[k]);  // any data: compared with the cell found by brute force
  }
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<real> pick(-5, H + 5);
  for (int i = 0; i < 20000; ++i) {
    const real zq = i < 100 ? z[static_cast<std::size_t>(i) % n] : pick(rng);  // nodes, then random
    const real fq = interpolate_on_grid(z.data(), f.data(), n, zq);
    const real zc = std::clamp(zq, z[0], z[n - 1]);
    EXPECT_NEAR(fq, 3 * zc - 1, 1e-12) << zq;
    std::size_t k = 0;
    while (k + 2 < n && z[k + 1] <= zc) ++k;
    const real t = (zc - z[k]) / (z[k + 1] - z[k]);
    EXPECT_NEAR(interpolate_on_grid(z.data(), g.data(), n, zq), g[k] + t * (g[k + 1] - g[k]), 1e-14)
        << zq;
  }
  EXPECT_EQ(interpolate_on_grid(z.data(), g.data(), n, -1), g[0]);
  EXPECT_EQ(interpolate_on_grid(z.data(), g.data(), n, 1e9), g[n - 1]);
  EXPECT_EQ(interpolate_on_grid(z.data(), g.data(), n, std::nan("")), g[0]);
  // Any increasing grid (not starting at 0, not uniform at all).
  std::vector<real> y = {1, 1.5, 4, 4.1, 9}, v = {0, 1, 2, 3, 4};
  EXPECT_NEAR(interpolate_on_grid(y.data(), v.data(), 5, 2.75), 1.5, 1e-15);
  EXPECT_NEAR(interpolate_on_grid(y.data(), v.data(), 5, 6.55), 3.5, 1e-15);
  EXPECT_EQ(interpolate_on_grid(y.data(), v.data(), 5, 4.1), 3);
  EXPECT_EQ(interpolate_on_grid(y.data(), v.data(), 1, 7), 0);
}

// ---- The grain-free boundary layer ----------------------------------------------------------

// Without grains tau_f = rho_f u_*^2 everywhere. In wall units (z+ = z u_*/nu, u+ = u/u_*) the
// problem has no parameter left but l_seed+ = l_seed u_*/nu, so every case should give the same
// u+(z+). The column is made tall (1e7 d, ~1330 nodes with the default stretching) so that the
// log region z+ = 1e3-1e4 fits below H/10 for every case: the model imposes the stress up to the
// top and has no outer layer, so H only has to contain the range tested.
TEST(FluidColumn, NoGrainsViscousSublayer) {
  for (const Case& c : all_cases()) {
    const FluidParams p = params_for(c);
    const Column col = solve(p, c.u_star, 0.1, 60, 1.02, 1e7);
    int checked = 0;
    real worst = 0;
    for (std::size_t k = 1; k < col.z.size(); ++k) {
      const real zplus = col.z[k] * c.u_star / p.nu;
      if (zplus >= 3) break;
      const real viscous = c.u_star * c.u_star * col.z[k] / p.nu;
      worst = std::max(worst, std::fabs(col.u[k] / viscous - 1));
      ++checked;
    }
    // u = u_*^2 z / nu to 1 %: the model's own departure at z+ = 3 is the integrated turbulent
    // viscosity, l+ ~ (kappa^2/(9 R_c)) z+^3 = 0.07 giving ~6e-4; 1 % is the brief's tolerance.
    EXPECT_LT(worst, 0.01) << "R " << c.R << " u* " << c.u_star;
    EXPECT_GE(checked, 2) << "R " << c.R << " u* " << c.u_star;  // the sublayer is resolved
    std::printf("R %4.0f u* %4.1f: sublayer (z+ < 3, %3d nodes): max |u/(u*^2 z/nu) - 1| = %.1e\n",
                c.R, c.u_star, checked, worst);
  }
}

TEST(FluidColumn, NoGrainsLogLawAndRoughnessLength) {
  const real kappa = 0.4;
  std::vector<real> z0plus;
  for (const Case& c : all_cases()) {
    const FluidParams p = params_for(c);
    const real H = 1e7;
    const Column col = solve(p, c.u_star, 0.1, 60, 1.02, H);
    const std::size_t n = col.z.size();
    real worst_far = 0, worst_near_scaled = 0, slope_at_100 = 0, slope_at_1000 = 0;
    real sum_lnz0 = 0;
    int fitted = 0;
    for (std::size_t k = 1; k < n; ++k) {
      const real zplus = col.z[k] * c.u_star / p.nu;
      if (zplus < 100 || col.z[k] > H / 10) continue;
      // du/d ln z in units of u_*/kappa, from the closure at the node.
      const real S = col.z[k] * slope_at(p, col, k) * kappa / c.u_star;
      if (zplus < 1000) {
        // DAC12's damping lets l approach kappa z only slowly: l -> kappa (z - z_l) with
        // z_l+ ~ 8.4, and with the viscous correction -1/(2 kappa z+) the slope is
        // 1 + (z_l+ - 1.25)/z+ ~ 1 + 7.2/z+ (7.7 % at z+ = 100). Bound: 0 < S - 1 < 10/z+.
        EXPECT_GT(S, 1) << zplus;
        worst_near_scaled = std::max(worst_near_scaled, (S - 1) * zplus);
        if (slope_at_100 == 0) slope_at_100 = S;
      } else {
        // Log law to 1 % (the brief's tolerance) where 7.2/z+ < 0.72 %.
        worst_far = std::max(worst_far, std::fabs(S - 1));
        if (slope_at_1000 == 0) slope_at_1000 = S;
        if (zplus <= 1e4) {
          sum_lnz0 += std::log(col.z[k]) - kappa * col.u[k] / c.u_star;
          ++fitted;
        }
      }
    }
    EXPECT_LT(worst_far, 0.01) << "R " << c.R << " u* " << c.u_star;
    EXPECT_LT(worst_near_scaled, 10) << "R " << c.R << " u* " << c.u_star;
    ASSERT_GT(fitted, 50);
    // z0 fitted on z+ = 1e3-1e4; u must follow (u*/kappa) ln(z/z0) there to 1 % (the residual of
    // the 7.2/z+ slope excess over that range is ~0.1 % of u).
    const real z0 = std::exp(sum_lnz0 / fitted);
    real worst_fit = 0;
    for (std::size_t k = 1; k < n; ++k) {
      const real zplus = col.z[k] * c.u_star / p.nu;
      if (zplus < 1000 || zplus > 1e4) continue;
      const real log_law = c.u_star / kappa * std::log(col.z[k] / z0);
      worst_fit = std::max(worst_fit, std::fabs(col.u[k] / log_law - 1));
    }
    EXPECT_LT(worst_fit, 0.01);
    const real zp = z0 * c.u_star / p.nu;
    z0plus.push_back(zp);
    std::printf(
        "R %4.0f u* %4.1f: du/dlnz / (u*/kappa) = %.4f at z+ = 100, %.4f at z+ = 1000, max |-1| "
        "above 1000 %.1e; z0 u*/nu = %.4f (B = %.2f), fit residual %.1e\n",
        c.R, c.u_star, slope_at_100, slope_at_1000, worst_far, zp, -std::log(zp) / kappa,
        worst_fit);
    // Smooth-wall value: u+ = (1/kappa) ln z+ + B with B = 5.0-5.5 for kappa = 0.4 (Schlichting;
    // Pope, Turbulent Flows, 2000: B = 5.2 with kappa = 0.41), i.e. z0+ = exp(-kappa B) between
    // 0.111 and 0.135. DAC12's damping gives 0.127 (B = 5.15).
    EXPECT_GT(zp, 0.111);
    EXPECT_LT(zp, 0.135);
  }
  // Universality in wall units: the cases differ only by l_seed+ = 1e-6 u*/nu (from 9e-8 to
  // 1e-5) and by the grid in wall units; the seed shifts u+ near the wall by at most
  // 0.37 sqrt(l_seed+) = 0.1 % (see the seed test), i.e. ln z0 by < 1 %. Spread bound: 2 %.
  const auto [lo, hi] = std::minmax_element(z0plus.begin(), z0plus.end());
  EXPECT_LT(*hi / *lo - 1, 0.02);
}

// ---- Seed, grid ------------------------------------------------------------------------------

TEST(FluidColumn, ProfileDoesNotDependOnTheSeed) {
  // Reference: the l_seed -> 0 limit, taken at 1e-14 (its own distance to the limit,
  // 0.37 sqrt(1e-14 u*/nu) < 1.2e-7, is negligible). Compared above the sublayer (z+ >= 3), up to
  // 1e4 d.
  for (const Case& c : all_cases()) {
    const Column ref = solve(params_for(c, 1e-14), c.u_star, 0.1, 60, 1.02, 1e4);
    const real nu = params_for(c).nu;
    std::printf("R %4.0f u* %4.1f: max |u/u_ref - 1| above z+ = 3:", c.R, c.u_star);
    for (real seed : {1e-4, 1e-6, 1e-8, 1e-10}) {
      const Column col = solve(params_for(c, seed), c.u_star, 0.1, 60, 1.02, 1e4);
      real worst = 0;
      for (std::size_t k = 1; k < col.z.size(); ++k) {
        if (col.z[k] * c.u_star / nu < 3) continue;
        worst = std::max(worst, std::fabs(col.u[k] / ref.u[k] - 1));
      }
      std::printf("  %.0e: %.2e", seed, worst);
      // A seed is a genuine perturbation of the model, not a numerical one: with the sweep in
      // sqrt(l) the deviation is linear in sqrt(l_seed+), l_seed+ = l_seed u*/nu, and measured at
      // 0.37 sqrt(l_seed+) (largest at z+ ~ 17) for every case and seed. Bound: 0.5 sqrt(l_seed+).
      const real wplus = std::sqrt(seed * c.u_star / nu);
      EXPECT_LT(worst, 0.5 * wplus) << "seed " << seed;
      EXPECT_GT(worst, 0.25 * wplus) << "seed " << seed;  // and it is that law, not noise
      // The brief's 0.5 % holds for l_seed <= 1e-6 in every case (worst: 0.12 %, R 22, u* 10).
      // l_seed = 1e-4 exceeds it wherever l_seed+ > 1.9e-4 (R = 22 and 11 with u* >= 2-5): that
      // seed is too large, not the integration wrong (docs/fluid.md).
      if (seed <= 1e-6) {
        EXPECT_LT(worst, 0.005) << "seed " << seed;
      }
    }
    std::printf("\n");
  }
}

TEST(FluidColumn, GridConvergence) {
  // Halving dz0 (0.1 -> 0.05 d; z_uniform 60 d, stretch 1.02) must change u at z = 50 d by less
  // than 0.5 % (the brief). Measured: ~2e-6. The tighter 1e-4 guards the graded sub-steps of the
  // first cell: plain RK4 there, limited to order 1.5 by w ~ z^{3/2}, changes u(50 d) by 3.3e-4
  // at u* = 10, R = 22 (and Heun by 2e-3).
  for (const Case& c : all_cases()) {
    const FluidParams p = params_for(c);
    const Column coarse = solve(p, c.u_star, 0.1, 60, 1.02, 1000);
    const Column fine = solve(p, c.u_star, 0.05, 60, 1.02, 1000);
    const real uc = interpolate_on_grid(coarse.z.data(), coarse.u.data(), coarse.z.size(), 50);
    const real uf = interpolate_on_grid(fine.z.data(), fine.u.data(), fine.z.size(), 50);
    const real change = std::fabs(uc / uf - 1);
    // Also the stretched part: u at 900 d (cells ~16 d there, refined only near 60 d by halving
    // dz0); RK4 with h/z <= 0.02 on a log profile: same bounds.
    const real uc9 = interpolate_on_grid(coarse.z.data(), coarse.u.data(), coarse.z.size(), 900);
    const real uf9 = interpolate_on_grid(fine.z.data(), fine.u.data(), fine.z.size(), 900);
    std::printf("R %4.0f u* %4.1f: u(50 d) = %.6f u*, change on halving dz0 %.1e; at 900 d %.1e\n",
                c.R, c.u_star, uf / c.u_star, change, std::fabs(uc9 / uf9 - 1));
    EXPECT_LT(change, 0.005);
    EXPECT_LT(change, 1e-4);
    EXPECT_LT(std::fabs(uc9 / uf9 - 1), 1e-4);
  }
}

// ---- Grain-borne stress ---------------------------------------------------------------------

TEST(FluidColumn, StepOfGrainBorneStress) {
  // tau_p = rho_f u*^2 below 10 d, falling linearly to 0 at 20 d: the fluid carries no stress
  // below 10 d, so du/dz = 0 there and u stays at its wall value 0 (the brief's bound 1e-3 u*; it
  // is exactly 0), and l does not grow either (its damping uses u). Above the ramp the wall is
  // effectively displaced: l -> kappa (z - d), and u follows the log law in z - d with slope
  // u*/kappa.
  const real kappa = 0.4;
  for (real us : {2.0, 5.0, 10.0}) {
    const Case c{500, 22, us};
    const FluidParams p = params_for(c);
    const real tau0 = p.rho_f * us * us;
    const Column col = solve(p, us, 0.1, 60, 1.02, 1e5, [&](real z) {
      return z <= 10 ? tau0 : z < 20 ? tau0 * (20 - z) / 10 : real(0);
    });
    const std::size_t n = col.z.size();
    for (std::size_t k = 0; k < n && col.z[k] <= 10; ++k) {
      EXPECT_LT(std::fabs(col.u[k]), 1e-3 * us) << col.z[k];
      EXPECT_EQ(col.u[k], 0);
      EXPECT_EQ(col.l[k], p.l_seed);
    }
    // The displacement, from l at the top (dl/dz = kappa (1 - e^-s) with s = sqrt(u l/(R_c nu))
    // > 100 up there: e^-s underflows, d is constant).
    const real d = col.z[n - 1] - col.l[n - 1] / kappa;
    real worst_slope = 0, sum_lnz0 = 0;
    int fitted = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (col.z[k] < 20) continue;
      // d is reached once the damping has died out: z - l/kappa constant to 1e-3 d above 100 d
      // (at 50 d, e^-s ~ 1e-3 still moves it by 0.01 d at u* = 2).
      if (col.z[k] >= 100) {
        EXPECT_NEAR(col.z[k] - col.l[k] / kappa, d, 1e-3) << col.z[k];
      }
      // Slope u*/kappa in ln(z - d) to 1 %, where the viscous correction 1/(2 l u*/nu) is below
      // 0.83 % (l u*/nu >= 60).
      if (col.l[k] * us / p.nu < 60) continue;
      const real S = (col.z[k] - d) * slope_at(p, col, k) * kappa / us;
      worst_slope = std::max(worst_slope, std::fabs(S - 1));
      if (col.z[k] <= 1e4) {
        sum_lnz0 += std::log(col.z[k] - d) - kappa * col.u[k] / us;
        ++fitted;
      }
    }
    EXPECT_LT(worst_slope, 0.01);
    ASSERT_GT(fitted, 50);
    const real z0 = std::exp(sum_lnz0 / fitted);
    // u = (u*/kappa) ln((z - d)/z0), z0 fitted up to 1e4 d, to 1 % of u wherever l u*/nu >= 60.
    real worst_fit = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (col.z[k] < 20 || col.l[k] * us / p.nu < 60 || col.z[k] > 1e4) continue;
      worst_fit = std::max(worst_fit,
                           std::fabs(col.u[k] / (us / kappa * std::log((col.z[k] - d) / z0)) - 1));
    }
    EXPECT_LT(worst_fit, 0.01);
    const real u20 = interpolate_on_grid(col.z.data(), col.u.data(), n, 20);
    std::printf(
        "step stress, u* %4.1f: u = 0 below 10 d; u(20 d) = %.3f u*; above: l = kappa (z - %.2f "
        "d), slope in ln(z-d) within %.1e of u*/kappa, z0 = %.4f d, fit residual %.1e\n",
        us, u20 / us, d, worst_slope, z0, worst_fit);
  }
}

// ---- Cost -----------------------------------------------------------------------------------

// This thread's CPU time [ns] (CLOCK_THREAD_CPUTIME_ID).
static double thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
}

TEST(FluidColumn, CostIsLinearInTheNodes) {
  // 1000 sweeps on 1000 and on 8000 nodes (both uniform over the same 100 d, no grains, u* = 5):
  // the cost per node must agree within a factor 2. Each cell costs one RK4 step (four square
  // roots of the closure, four sqrt + expm1 of the mixing length), so per-node time is flat unless
  // something is super-linear; the factor 2 absorbs timer noise and what other processes do to
  // the caches (best of three batches each). The time is this thread's CPU time, not the wall
  // clock: a loaded machine (ctest -j, a run beside it) delays the thread without adding to it.
  // Same height on purpose: expm1(-s) is cheaper where s = sqrt(u l/(R_c nu)) is large, so a 0.1 d
  // grid up to 800 d costs ~1.5x less per node than one up to 100 d; that is the physics of the
  // profile, not the scaling being tested. The 8000-node column (5 arrays, 320 kB) still fits in L2.
  const Case c{500, 22, 5};
  const FluidParams p = params_for(c);
  volatile real sink = 0;
  auto per_node = [&](std::size_t n) {
    std::vector<real> z(n), tp(n, 0), u(n), l(n), tf(n);
    for (std::size_t k = 0; k < n; ++k)
      z[k] = 100 * static_cast<real>(k) / static_cast<real>(n - 1);
    real best = 1e300;
    for (int batch = 0; batch < 3; ++batch) {
      const double t0 = thread_cpu_ns();
      for (int r = 0; r < 1000; ++r) {
        tp[0] = 1e-12 * r;  // a different input each sweep, so no sweep can be skipped
        solve_fluid_column(p, c.u_star, z.data(), tp.data(), u.data(), l.data(), tf.data(), n);
        sink = sink + u[n - 1];
      }
      best = std::min(best, (thread_cpu_ns() - t0) / (1000.0 * static_cast<real>(n)));
    }
    return best;
  };
  const real small = per_node(1000);
  const real large = per_node(8000);
  std::printf("solve_fluid_column: %.1f ns per node (1000 nodes), %.1f ns per node (8000 nodes)\n",
              small, large);
  EXPECT_LT(large / small, 2.0);
  EXPECT_LT(small / large, 2.0);
  EXPECT_TRUE(std::isfinite(sink));
}
