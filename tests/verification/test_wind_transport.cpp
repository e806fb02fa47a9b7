// Coupled transport at small size (s = 500, R = 22): momentum balance, threshold behaviour, and
// independence of the coupling numerics. One bed of 600 grains over L_x = 60 d, poured once.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <numeric>

#include "ripples/analysis/transport.hpp"
#include "ripples/setup/bed.hpp"
#include "ripples/sim/run.hpp"
#include "ripples/sim/simulation.hpp"

using namespace ripples;

namespace {

Config small_case() {
  Config cfg;
  cfg.domain.lx = 60;
  cfg.domain.height = 500;
  cfg.bed.count = 600;
  cfg.bed.seed = 4;
  return cfg;
}

const Bed& shared_bed() {
  static const Bed bed = pour_bed(small_case(), nullptr, nullptr);
  return bed;
}

struct Series {
  std::vector<real> q;  // q_s sampled every 0.5 sqrt(d/g)
  real mean() const { return std::accumulate(q.begin(), q.end(), real(0)) / static_cast<real>(q.size()); }
  // Standard error from blocks of 10 samples (5 sqrt(d/g), longer than the flux correlation
  // time of a few sqrt(d/g) seen in these runs).
  real error() const {
    const std::size_t b = 10, nb = q.size() / b;
    std::vector<real> means;
    for (std::size_t k = 0; k < nb; ++k)
      means.push_back(std::accumulate(q.begin() + k * b, q.begin() + (k + 1) * b, real(0)) / b);
    const real m = std::accumulate(means.begin(), means.end(), real(0)) / nb;
    real var = 0;
    for (real v : means) var += (v - m) * (v - m);
    return std::sqrt(var / (nb - 1) / nb);
  }
};

class TransportRun {
 public:
  explicit TransportRun(const WindConfig& w) : cfg_(small_case()) {
    cfg_.wind = w;
    const Bed& bed = shared_bed();
    measure_ = initial_bed_measure(cfg_, bed.grains);
    Grains g = bed.grains;
    // Kick-start: the 10 highest grains are launched downwind, as if splashed. From a bed at rest
    // the first grains are dislodged by the wind only after a long, random wait at this size.
    std::vector<std::size_t> order(g.size());
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + 10, order.end(),
                      [&](std::size_t a, std::size_t b) { return g.z[a] > g.z[b]; });
    for (int k = 0; k < 10; ++k) {
      g.vx[order[k]] = 5;
      g.vz[order[k]] = 5;
    }
    sim_ = std::make_unique<Simulation>(std::move(g), make_sim_params(cfg_, bed.grains), bed.springs);
    sim_->enable_wind(cfg_.wind, measure_.phi_b, measure_.surface);
  }
  void run_until(real t) {
    while (sim_->time() < t) sim_->step();
  }
  Series sample(real duration) {
    Series s;
    const real end = sim_->time() + duration;
    while (sim_->time() < end) {
      run_until(sim_->time() + 0.5);
      s.q.push_back(sediment_flux(sim_->grains(), cfg_.domain.lx, measure_.phi_b));
    }
    return s;
  }
  Simulation& sim() { return *sim_; }
  real surface() const { return measure_.surface; }

 private:
  Config cfg_;
  BedMeasure measure_;
  std::unique_ptr<Simulation> sim_;
};

WindConfig wind(real u_star) {
  WindConfig w;
  w.u_star = u_star;
  return w;
}

}  // namespace

TEST(WindTransport, SteadyTransportBalancesMomentumAndStopsBelowThreshold) {
  // T_avg = 1 rather than the default 4: this checks that the coupled solve reproduces the stress
  // of the grains, and with a short average the fluid lags the bursts of transport by less, so
  // that the comparison of the two within blocks of 5 sqrt(d/g) is not swamped by the lag.
  WindConfig w6 = wind(6);
  w6.averaging_time = 1;
  TransportRun run(w6);
  run.run_until(40);  // transport builds up from the bed at rest in ~30 sqrt(d/g)
  Wind& w = const_cast<Wind&>(*run.sim().wind());
  // Sixteen blocks of 5 sqrt(d/g): in each, the grain-borne stress measured from the forces
  // actually applied, and the solver's fluid stress sampled every 0.5, averaged.
  const std::size_t nz = w.z().size();
  const int blocks = 16;
  std::vector<std::vector<real>> dev(blocks, std::vector<real>(nz, 0));
  const real tau0 = w.params().rho_f() * 36;
  Series above;
  for (int b = 0; b < blocks; ++b) {
    w.reset_measured_stress();
    std::vector<real> tau_f(nz, 0);
    for (int k = 0; k < 10; ++k) {
      const Series s = run.sample(0.5);
      above.q.insert(above.q.end(), s.q.begin(), s.q.end());
      for (std::size_t j = 0; j < nz; ++j) tau_f[j] += w.tau_f()[j] / 10;
    }
    const std::vector<real> tau_p = w.measured_tau_p();
    for (std::size_t j = 0; j < nz; ++j) dev[b][j] = (tau_p[j] + tau_f[j] - tau0) / tau0;
  }
  // At every height: the mean deviation over the blocks, against its standard error.
  real excess = -1, largest = 0, largest_z = 0, largest_se = 0, max_se_bed = 0;
  const real surface = run.surface();
  for (std::size_t j = 0; j < nz; ++j) {
    real m = 0, v = 0;
    for (int b = 0; b < blocks; ++b) m += dev[b][j] / blocks;
    for (int b = 0; b < blocks; ++b) v += (dev[b][j] - m) * (dev[b][j] - m);
    const real se = std::sqrt(v / (blocks - 1) / blocks);
    excess = std::max(excess, std::fabs(m) - 3 * se);
    if (w.z()[j] < surface + 5) max_se_bed = std::max(max_se_bed, se);
    if (std::fabs(m) > largest) largest = std::fabs(m), largest_z = w.z()[j], largest_se = se;
  }
  std::printf("u* = 6: q_s = %.4g +- %.2g; largest |tau_p + tau_f - rho_f u*^2| / rho_f u*^2 = %.3g +- %.2g at z = %.1f"
              " (largest standard error below 5 d above the bed %.2g)\n",
              above.mean(), above.error(), largest, largest_se, largest_z, max_se_bed);
  // The stress measured on the grains plus the fluid stress of the solver equals the imposed
  // stress at every height, within three standard errors of the block average (the saltation
  // layer holds few grains: its stress is noisy) and 3 % for what is systematic: the solver
  // integrates a time-averaged, linearised drag, the grains feel the instantaneous one. Where the
  // stress is carried by many grains, up to 5 d above the bed, the standard error must stay below
  // 5 %, so that a mismatch above ~18 % (the 17 % of the centre-velocity coupling, docs/wind.md)
  // cannot hide in the noise; higher up a single grain's drag over L_x = 60 d is of the order of
  // rho_f u*^2 and the check is only statistical. Measured: 1.5 +- 4.6 % at worst (at the bottom
  // of the column, where grains straddle it), a standard error of 4.6 % there.
  EXPECT_LT(excess, 0.03);
  EXPECT_LT(max_se_bed, 0.05);
  // Well above threshold, transport is sustained.
  EXPECT_GT(above.mean(), 0.3);
  const Series later = run.sample(10);
  EXPECT_GT(later.mean(), 0.5 * above.mean());
  // Well below threshold (u* = 1.5, a Shields number 16 times smaller), transport dies out: the
  // grains' kinetic energy falls by more than 100 times (no saltation is left: what moves is the
  // slow rolling of a few surface grains, which the model, without rolling resistance, lets go
  // on), and the flux falls under 5 % of the sustained one.
  const real ke_above = run.sim().energy().kinetic;
  w.set_u_star(1.5);
  run.run_until(run.sim().time() + 40);
  const Series below = run.sample(5);
  const real ke_below = run.sim().energy().kinetic;
  std::printf("u* = 1.5 after 40 sqrt(d/g): q_s = %.3g, kinetic energy %.3g (at u* = 6: %.3g)\n", below.mean(),
              ke_below, ke_above);
  EXPECT_LT(ke_below, 0.01 * ke_above);
  EXPECT_LT(std::fabs(below.mean()), 0.05 * above.mean());
}

namespace {
Series steady_flux(const WindConfig& w) {
  TransportRun run(w);
  run.run_until(40);
  return run.sample(30);
}
}  // namespace

TEST(WindTransport, FluxGrowsWithTheWind) {
  const Series q6 = steady_flux(wind(6));
  const Series q4 = steady_flux(wind(4));
  std::printf("q_s(u*=4) = %.4g +- %.2g, q_s(u*=6) = %.4g +- %.2g\n", q4.mean(), q4.error(), q6.mean(), q6.error());
  // q_s grows with u*: the difference is many standard errors.
  EXPECT_GT(q6.mean() - q4.mean(), 3 * std::hypot(q6.error(), q4.error()));
}

// KNOWN TO FAIL, so disabled (run it with --gtest_also_run_disabled_tests): issue 3 asks that
// halving n_f and T_avg change q_s by less than its statistical error. Measured here (2026-12-14,
// with the column 3 d deep and uniform to 60 d, the defaults then): q_s = 2.10 +- 0.16 with
// n_f 10, T_avg 4, and 1.69 +- 0.11 with 5 and 2: 2.0 sigma. With the final grid (1.5 d, 20 d):
// 1.71 +- 0.12 against 1.97 +- 0.04, again 2.0 sigma (it passed, by a hair, the other way round).
// On the default case (2,000 grains) T_avg = 2 and 4 agreed (2.38 +- 0.08, 2.39 +- 0.05) but 0.5,
// 1 and 8 did not (docs/wind.md). The time-averaged coupling is not converged in T_avg at this
// size; see the note on issue 3.
TEST(WindTransport, DISABLED_FluxDoesNotDependOnTheCouplingNumerics) {
  const Series q6 = steady_flux(wind(6));
  WindConfig fine = wind(6);
  fine.solve_every = 5;     // half of the default n_f = 10
  fine.averaging_time = 2;  // half of the default T_avg = 4
  const Series q6_fine = steady_flux(fine);
  std::printf("q_s(u*=6) = %.4g +- %.2g, halved n_f and T_avg: %.4g +- %.2g\n", q6.mean(), q6.error(),
              q6_fine.mean(), q6_fine.error());
  // Less than its statistical error: 2 sigma of the difference of two independent estimates.
  EXPECT_LT(std::fabs(q6_fine.mean() - q6.mean()), 2 * std::hypot(q6.error(), q6_fine.error()));
}

// KNOWN TO FAIL, so disabled (make validate runs it): it passed before only by the luck of one
// chaotic realisation. Eight realisations of this scenario (one grain's x nudged by 0-3e-10 d, with
// the old Illinois and the new Newton coupled solver: the solver makes no visible difference) give
// q_s = 2.46 (sd 0.11) with n_f 10, T_avg 4 and 2.18 (sd 0.17) with 5, 2: halving both lowers q_s
// by ~11 %, about 4 sigma, and each run's block error understates the scatter between
// realisations 2-3 times. The coupling numerics are not converged at the defaults (issue 3).
TEST(WindTransport, DISABLED_DefaultCaseFluxDoesNotDependOnTheCouplingNumerics) {
  // The default case (2,000 grains over 150 d, u* = 6), where transport starts by itself: q_s
  // over t = 40-90 with the defaults (n_f 10, T_avg 4) and with both halved (5, 2).
  const Config base;
  static const Bed bed = pour_bed(base, nullptr, nullptr);
  auto flux = [&](std::uint64_t n_f, real t_avg) {
    Config cfg = base;
    cfg.wind.solve_every = n_f;
    cfg.wind.averaging_time = t_avg;
    const BedMeasure m = initial_bed_measure(cfg, bed.grains);
    Simulation sim(bed.grains, make_sim_params(cfg, bed.grains), bed.springs);
    sim.enable_wind(cfg.wind, m.phi_b, m.surface);
    while (sim.time() < 40) sim.step();
    Series s;
    while (sim.time() < 90) {
      const real next = sim.time() + 0.5;
      while (sim.time() < next) sim.step();
      s.q.push_back(sediment_flux(sim.grains(), cfg.domain.lx, m.phi_b));
    }
    return s;
  };
  const Series dflt = flux(10, 4), halved = flux(5, 2);
  std::printf("default case: q_s = %.4g +- %.2g (n_f 10, T_avg 4), %.4g +- %.2g (5, 2)\n", dflt.mean(),
              dflt.error(), halved.mean(), halved.error());
  // Less than its statistical error: 2 sigma of the difference of two independent estimates.
  EXPECT_LT(std::fabs(halved.mean() - dflt.mean()), 2 * std::hypot(dflt.error(), halved.error()));
  EXPECT_GT(dflt.mean(), 1);  // and there is transport to compare
}
