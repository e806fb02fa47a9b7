// The coupling's convergence in n_f (wind.solve_every, the DEM steps between two fluid solves) over
// a short horizon, deterministically: the reduced check of docs/coupling_convergence.md that fits
// in the test suite. The statistical check (q_s unchanged within the scatter of an ensemble when
// n_f and T_avg are halved) needs ~20 min of one core and runs in `make validate`
// (WindTransport.DISABLED_DefaultCouplingIsConverged).
//
// From one state in transport (the small bed of 600 grains over L_x = 60 d blown at u* = 6 for
// 30 sqrt(d/g)), five copies run 320 steps (0.24 sqrt(d/g), a fraction of the flux correlation time
// and short enough that the copies' differences stay in the linear regime, where they grow but
// keep their ratios) with n_f = 80, 40, 20, 10 and 5, T_avg at its default. 320 is a multiple of
// every n_f: at the last step every copy has just solved. The coupling is explicit in time, so its
// error is of first order in n_f dt: the difference between n_f and n_f / 2 halves with n_f.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <vector>

#include "ripples/analysis/transport.hpp"
#include "ripples/engine/simulation.hpp"
#include "ripples/run/run.hpp"
#include "ripples/setup/bed.hpp"
#include "ripples/setup/params.hpp"

using namespace ripples;

namespace {

struct State {
  std::vector<real> u, x, z;  // the wind's u at the column's nodes; grain positions by id
};

// What two copies differ by: the largest |du| over the column [sqrt(g d)] and the rms distance of
// the grains [d].
struct Difference {
  real u = 0, position = 0;
};

Difference difference(const State& a, const State& b) {
  Difference d;
  for (std::size_t k = 0; k < a.u.size(); ++k) d.u = std::max(d.u, std::fabs(a.u[k] - b.u[k]));
  real sum = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i)
    sum += (a.x[i] - b.x[i]) * (a.x[i] - b.x[i]) + (a.z[i] - b.z[i]) * (a.z[i] - b.z[i]);
  d.position = std::sqrt(sum / static_cast<real>(a.x.size()));
  return d;
}

}  // namespace

TEST(CouplingOrder, TheCouplingConvergesAtFirstOrderInSolveEvery) {
  Config cfg;
  cfg.domain.lx = 60;
  cfg.domain.height = 500;
  cfg.bed.count = 600;
  cfg.bed.seed = 4;
  const Bed bed = pour_bed(cfg, nullptr, nullptr);
  const BedMeasure m = initial_bed_measure(cfg, bed.grains);
  const SimParams params = make_sim_params(cfg, bed.grains);
  // Kick-start (the 10 highest grains launched downwind, as in WindTransport) and blow to t = 30.
  Grains g0 = bed.grains;
  std::vector<std::size_t> order(g0.size());
  std::iota(order.begin(), order.end(), 0);
  std::partial_sort(order.begin(), order.begin() + 10, order.end(),
                    [&](std::size_t a, std::size_t b) { return g0.z[a] > g0.z[b]; });
  for (int k = 0; k < 10; ++k) g0.vx[order[k]] = g0.vz[order[k]] = 5;
  Simulation spin(std::move(g0), params, bed.springs);
  spin.enable_wind(wind_settings(cfg.wind), m.phi_b, m.surface);
  while (spin.time() < 30) spin.step();
  const real q = sediment_flux(spin.grains(), cfg.domain.lx, m.phi_b);
  ASSERT_GT(q, 0.5);  // in transport
  const Grains start = spin.grains();
  const ContactSprings springs = spin.springs();

  constexpr std::uint64_t kSteps = 320;
  auto run = [&](std::uint64_t n_f) {
    WindConfig w = cfg.wind;
    w.solve_every = n_f;
    Simulation sim(Grains(start), params, springs);
    sim.enable_wind(wind_settings(w), m.phi_b, m.surface);
    while (sim.step_count() < kSteps) sim.step();
    State s{sim.wind()->u(), std::vector<real>(start.size()), std::vector<real>(start.size())};
    const Grains& g = sim.grains();
    for (std::size_t i = 0; i < g.size(); ++i) {
      s.x[g.id[i]] = g.x[i];
      s.z[g.id[i]] = g.z[i];
    }
    return s;
  };
  const std::vector<std::uint64_t> n_f = {80, 40, 20, 10, 5};
  std::vector<State> states;
  for (const std::uint64_t n : n_f) states.push_back(run(n));
  std::vector<Difference> d;
  for (std::size_t i = 0; i + 1 < states.size(); ++i) {
    d.push_back(difference(states[i], states[i + 1]));
    std::printf("q_s = %.3g: n_f %llu against %llu after %llu steps: max |du| = %.3e sqrt(g d), rms distance %.3e d\n", q,
                static_cast<unsigned long long>(n_f[i]), static_cast<unsigned long long>(n_f[i + 1]),
                static_cast<unsigned long long>(kSteps), d.back().u, d.back().position);
  }
  // First order: each halving of n_f halves the difference. Measured 2026-12-22: ratios 1.79, 2.73,
  // 1.89 (wind) and 2.25, 1.80, 2.18 (grains); each ratio must lie in [1.4, 3] (a second-order
  // scheme would give 4, a coupling that ignores n_f or converges to something n_f-dependent would
  // give 1 or less), and over the three halvings together, 2^3 = 8 in [5, 13].
  for (std::size_t i = 0; i + 1 < d.size(); ++i) {
    ASSERT_GT(d[i + 1].u, 0);
    ASSERT_GT(d[i + 1].position, 0);
    EXPECT_GT(d[i].u / d[i + 1].u, 1.4) << i;
    EXPECT_LT(d[i].u / d[i + 1].u, 3.0) << i;
    EXPECT_GT(d[i].position / d[i + 1].position, 1.4) << i;
    EXPECT_LT(d[i].position / d[i + 1].position, 3.0) << i;
  }
  EXPECT_GT(d.front().u / d.back().u, 5);
  EXPECT_LT(d.front().u / d.back().u, 13);
  EXPECT_GT(d.front().position / d.back().position, 5);
  EXPECT_LT(d.front().position / d.back().position, 13);
  // The default n_f = 10 is then within 2 |d(10, 5)| of the limit n_f -> 0 (first order): over
  // these 320 steps, ~3e-5 sqrt(g d) in the wind and ~1e-7 d in the grains' positions.
  EXPECT_LT(2 * d.back().u, 1e-4);
}
