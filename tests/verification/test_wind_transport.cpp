// Coupled transport (s = 500, R = 22): momentum balance and threshold behaviour at small size (one
// bed of 600 grains over L_x = 60 d, poured once), and, on the default case (2,000 grains over
// 150 d), the convergence of the coupling numerics n_f and T_avg (a validation run, minutes).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>
#include <algorithm>
#include <numeric>

#include "ripples/setup/params.hpp"
#include "ripples/analysis/transport.hpp"
#include "ripples/setup/bed.hpp"
#include "ripples/run/run.hpp"
#include "ripples/engine/simulation.hpp"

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
    sim_->enable_wind(wind_settings(cfg_.wind), measure_.phi_b, measure_.surface);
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

// wind.spin_up_u_star / spin_up_time: from a bed at rest, u* = 4 (3 u_th) never moves a grain (the
// static threshold is well above u_th: docs/scaling.md), while after a spin-up at u* = 8 for
// 20 sqrt(d/g) the same wind sustains the saltation it inherits. Neither run is kick-started.
TEST(WindTransport, SpinUpStartsTransportThatAWeakerWindSustains) {
  auto run = [](const WindConfig& w, real& u_during, real& u_after) {
    Config cfg = small_case();
    cfg.wind = w;
    const Bed& bed = shared_bed();
    const BedMeasure m = initial_bed_measure(cfg, bed.grains);
    Simulation sim(Grains(bed.grains), make_sim_params(cfg, bed.grains), bed.springs);
    sim.enable_wind(wind_settings(cfg.wind), m.phi_b, m.surface);
    while (sim.time() < 10) sim.step();
    u_during = sim.wind()->current_u_star();
    while (sim.time() < 40) sim.step();
    u_after = sim.wind()->current_u_star();
    Series s;
    while (sim.time() < 60) {
      const real next = sim.time() + 0.5;
      while (sim.time() < next) sim.step();
      s.q.push_back(sediment_flux(sim.grains(), cfg.domain.lx, m.phi_b));
    }
    return s;
  };
  WindConfig spun = wind(4);
  spun.spin_up_u_star = 8;
  spun.spin_up_time = 20;
  real u_during = 0, u_after = 0, v_during = 0, v_after = 0;
  const Series with = run(spun, u_during, u_after);
  const Series without = run(wind(4), v_during, v_after);
  std::printf("u* = 4 over t = 40-60: q_s = %.3g +- %.2g after a spin-up at 8, %.3g +- %.2g from rest\n", with.mean(),
              with.error(), without.mean(), without.error());
  EXPECT_EQ(u_during, 8);
  EXPECT_EQ(u_after, 4);
  EXPECT_EQ(v_during, 4);
  // From rest nothing moves (q_s of a bed at rest is its creep, ~1e-4); after the spin-up the
  // flux is sustained, many standard errors above it (q_s(u* = 4) ~ 0.6 in docs/scaling.md).
  EXPECT_LT(std::fabs(without.mean()), 0.01);
  EXPECT_GT(with.mean(), 0.1);
  EXPECT_GT(with.mean() - without.mean(), 5 * std::hypot(with.error(), without.error()));
}

// The coupling numerics of the defaults are converged. The fluid is solved every n_f DEM
// steps from the grain-borne stress averaged over T_avg (docs/model.md "Time coupling"); halving both
// must not change q_s by more than its statistical error. On the default case (2,000 grains over
// L_x = 150 d, u* = 6) q_s is chaotic: one run's block error understates the scatter between
// realisations 2-3 times, so the error here is the scatter of an ensemble. And q_s has a start-up
// overshoot whose size grows with T_avg (the wind lags the transport as it builds up), followed
// by a relaxation over more than 100 sqrt(d/g): comparing runs from a bed at rest over a window
// of t = 40-90 compares transients, not steady states (docs/coupling_convergence.md). So one spin-
// up of 150 sqrt(d/g) at the defaults, then from its state kCouplingRealisations realisations
// (one grain nudged along x by k 1e-10 d, k = 0, 1, ...) at the defaults and at halved n_f and
// T_avg, 60 sqrt(d/g) each, q_s averaged over t = 20-60 (the wind forgets its start within a few
// T_avg; the steady starts that MSER detects in the scan are at most ~20). Both ensembles start
// from the same state, so they share its slow drift; within each, the realisations are
// independent given that state (their differences grow from 1e-10 d to O(1) within a few
// sqrt(d/g), the flux correlation time is ~1 sqrt(d/g)).
// About 2 x 24 x 60 + 150 sqrt(d/g): ~20 min of one core (36 min wall on the loaded 2-core
// machine), so DISABLED_ keeps it out of the normal suite; `make validate` runs it
// (--gtest_also_run_disabled_tests). Measured 2026-12-15 with 24 realisations: 1.975 (sd 0.13,
// error 0.027) at (10, 4) against 1.941 (sd 0.13, error 0.026) at (5, 2), -0.034 +- 0.037,
// 0.9 sigma (with 8 realisations, 2026-12-14: +0.114 +- 0.059, 1.94 sigma, a thin margin that
// the 16 more realisations did not confirm). The scan of docs/coupling_convergence.md (six poured
// beds, 180 sqrt(d/g) of steady transport each) gives +0.06 +- 0.07 for the same halving. No
// cheaper check is in the normal suite: a single run or a small case cannot resolve a few per
// cent against the scatter between realisations.
namespace {
constexpr int kCouplingRealisations = 24;
constexpr std::uint64_t kDefaultSolveEvery = 10;  // the defaults under test (config.hpp)
constexpr real kDefaultAveragingTime = 4;
}  // namespace

TEST(WindTransport, DISABLED_DefaultCouplingIsConverged) {
  Config base;  // the default case
  base.wind.solve_every = kDefaultSolveEvery;
  base.wind.averaging_time = kDefaultAveragingTime;
  const Bed bed = pour_bed(base, nullptr, nullptr);
  const BedMeasure m = initial_bed_measure(base, bed.grains);
  const SimParams params = make_sim_params(base, bed.grains);
  Simulation spin(bed.grains, params, bed.springs);
  spin.enable_wind(wind_settings(base.wind), m.phi_b, m.surface);
  while (spin.time() < 150) spin.step();
  const Grains start = spin.grains();
  const ContactSprings springs = spin.springs();
  std::size_t nudged = 0;  // the first free grain
  while (start.fixed[nudged]) ++nudged;

  struct Ensemble {
    std::vector<real> q;
    real mean() const { return std::accumulate(q.begin(), q.end(), real(0)) / static_cast<real>(q.size()); }
    real sd() const {
      const real mu = mean();
      real v = 0;
      for (real x : q) v += (x - mu) * (x - mu);
      return std::sqrt(v / static_cast<real>(q.size() - 1));
    }
    real error() const { return sd() / std::sqrt(static_cast<real>(q.size())); }
  };
  auto ensemble = [&](std::uint64_t n_f, real t_avg) {
    WindConfig w = base.wind;
    w.solve_every = n_f;
    w.averaging_time = t_avg;
    Ensemble e;
    for (int k = 0; k < kCouplingRealisations; ++k) {
      Grains g = start;
      g.x[nudged] += real(1e-10) * k;
      Simulation sim(std::move(g), params, springs);
      sim.enable_wind(wind_settings(w), m.phi_b, m.surface);
      while (sim.time() < 20) sim.step();
      real sum = 0;
      int samples = 0;
      while (sim.time() < 60) {
        const real next = sim.time() + 0.5;
        while (sim.time() < next) sim.step();
        sum += sediment_flux(sim.grains(), base.domain.lx, m.phi_b);
        ++samples;
      }
      e.q.push_back(sum / samples);
    }
    return e;
  };
  const Ensemble dflt = ensemble(kDefaultSolveEvery, kDefaultAveragingTime);
  const Ensemble halved = ensemble(kDefaultSolveEvery / 2, kDefaultAveragingTime / 2);
  real paired = 0;
  for (int k = 0; k < kCouplingRealisations; ++k) paired += (halved.q[k] - dflt.q[k]) / kCouplingRealisations;
  std::printf("default case, %d realisations each: q_s = %.4g (sd %.2g, error of the mean %.2g) at n_f %llu, "
              "T_avg %g; %.4g (sd %.2g, error %.2g) at %llu, %g; difference %.3g (paired by realisation %.3g)\n",
              kCouplingRealisations, dflt.mean(), dflt.sd(), dflt.error(),
              static_cast<unsigned long long>(kDefaultSolveEvery), kDefaultAveragingTime, halved.mean(),
              halved.sd(), halved.error(), static_cast<unsigned long long>(kDefaultSolveEvery / 2),
              kDefaultAveragingTime / 2, halved.mean() - dflt.mean(), paired);
  EXPECT_GT(dflt.mean(), 1);  // there is transport to compare
  // "Less than its statistical error": 2 sigma of the difference of the two ensemble means, each
  // with the error of the mean from its own scatter. 2 sigma is the criterion; with
  // 2 x 24 realisations (46 degrees of freedom) a true difference of zero still fails it ~5 % of
  // the time (Student's t), a difference of 3 sigma passes it ~15 % of the time. The test is
  // deterministic (fixed bed, fixed nudges), so it does not flicker from run to run; a change to
  // the code reshuffles the realisations.
  EXPECT_LT(std::fabs(halved.mean() - dflt.mean()), 2 * std::hypot(dflt.error(), halved.error()));
}

// The momentum balance at the default T_avg = 4, with the errors of an ensemble: from one state in
// transport (the small bed blown for 40 sqrt(d/g)), kMomentumRealisations realisations (one grain
// nudged by k 1e-10 d) each forget their start for 10 sqrt(d/g) (2.5 T_avg), then average the
// grain-borne stress measured from the forces applied (drag and Archimedes) and the solver's fluid
// stress (sampled every 0.5) over 40 sqrt(d/g). Per height, the deviation tau_p + tau_f -
// rho_f u*^2, over rho_f u*^2, is averaged over the realisations, its error their scatter / sqrt(n).
//
// Measured (2026-12-22, 8 realisations): within the bed and up to 5 d above it the balance holds,
// -0.8 to -1.5 % at 0.9-1.8 errors of 0.86 %; higher, where the stress is carried by saltating
// grains, the fluid carries less than it should: -2 % at 7 d, -4.2 +- 0.8 % at 12-30 d above the
// bed, back to 0 above the grains (54 d). The same ensemble at T_avg = 1 gives -2.6 +- 0.2 % at
// 12 d. That is a bias (many errors), likely of the time coupling: the solver integrates S u + B with the slope S
// averaged over the last T_avg and u the current wind, while the grains feel their drag at the
// current slope; S and u fluctuate in opposition (more grains aloft, a weaker wind), so the
// trailing average overestimates the drag when the wind is strong and the fluid loses more
// momentum than the grains gain (docs/wind.md, "Momentum balance"). Here it is bounded: below 5 d
// the balance within 3 errors of the ensemble; above, the known deficit within 3 errors of the
// ensemble plus 5 %, so that a regression beyond the bias shows.
namespace {
constexpr int kMomentumRealisations = 8;
}  // namespace

TEST(WindTransport, MomentumBalanceAtTheDefaultAveragingTimeOverAnEnsemble) {
  TransportRun spin(wind(6));  // the default n_f = 10, T_avg = 4
  spin.run_until(40);
  const Grains start = spin.sim().grains();
  const ContactSprings springs = spin.sim().springs();
  std::size_t nudged = 0;
  while (start.fixed[nudged]) ++nudged;
  Config cfg = small_case();
  cfg.wind = wind(6);
  const BedMeasure m = initial_bed_measure(cfg, shared_bed().grains);
  const SimParams params = make_sim_params(cfg, shared_bed().grains);
  std::vector<std::vector<real>> dev;
  std::vector<real> z;
  for (int r = 0; r < kMomentumRealisations; ++r) {
    Grains g = start;
    g.x[nudged] += real(1e-10) * r;
    Simulation sim(std::move(g), params, springs);
    sim.enable_wind(wind_settings(cfg.wind), m.phi_b, m.surface);
    while (sim.time() < 10) sim.step();
    Wind& w = const_cast<Wind&>(*sim.wind());
    w.reset_measured_stress();
    std::vector<real> tau_f(w.z().size(), 0);
    int samples = 0;
    while (sim.time() < 50) {
      const real next = sim.time() + 0.5;
      while (sim.time() < next) sim.step();
      for (std::size_t j = 0; j < tau_f.size(); ++j) tau_f[j] += w.tau_f()[j];
      ++samples;
    }
    const std::vector<real> tau_p = w.measured_tau_p();
    const real tau0 = w.params().rho_f() * 36;
    std::vector<real> d(tau_f.size());
    for (std::size_t j = 0; j < d.size(); ++j) d[j] = (tau_p[j] + tau_f[j] / samples - tau0) / tau0;
    dev.push_back(std::move(d));
    z = w.z();
  }
  const real surface = m.surface;
  real worst_low = 0, worst_high = 0, worst_high_z = 0, worst_high_se = 0;
  for (std::size_t j = 0; j < z.size(); ++j) {
    real mean = 0, var = 0;
    for (const auto& d : dev) mean += d[j] / kMomentumRealisations;
    for (const auto& d : dev) var += (d[j] - mean) * (d[j] - mean);
    const real se = std::sqrt(var / (kMomentumRealisations - 1) / kMomentumRealisations);
    if (z[j] < surface + 5) {
      EXPECT_LT(std::fabs(mean), 3 * se + 1e-12) << "z - Z = " << z[j] - surface;
      worst_low = std::max(worst_low, std::fabs(mean));
    } else {
      EXPECT_LT(std::fabs(mean), 3 * se + 0.05) << "z - Z = " << z[j] - surface;
      if (std::fabs(mean) > worst_high) worst_high = std::fabs(mean), worst_high_z = z[j] - surface, worst_high_se = se;
    }
  }
  std::printf("T_avg = 4, %d realisations: |tau_p + tau_f - rho_f u*^2| / rho_f u*^2 at most %.3g below 5 d above the "
              "bed, %.3g +- %.2g above it (at %.1f d)\n", kMomentumRealisations, worst_low, worst_high, worst_high_se,
              worst_high_z);
}
