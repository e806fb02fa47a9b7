// Verification of the fluid forces on single grains: terminal velocity in still fluid, and a
// grain accelerated by the wind, against the drag law of docs/model.md written out independently here.
#include <gtest/gtest.h>

#include <cmath>

#include "ripples/setup/params.hpp"
#include "ripples/engine/simulation.hpp"

using namespace ripples;

namespace {

constexpr real kPi = 3.14159265358979323846;

// docs/model.md, "Fluid forces on a grain": the settling speed of a grain of diameter d in still fluid.
real model_terminal_velocity(real s, real reynolds) {
  const real nu = std::sqrt(s - 1) / reynolds, c_inf = 0.5;
  const real root = (-std::sqrt(24 * nu) + std::sqrt(24 * nu + 4 * std::sqrt(c_inf) * std::sqrt(4 * (s - 1) / 3.0))) /
                    (2 * std::sqrt(c_inf));
  return root * root;
}

WindConfig still_air(real s, real reynolds) {
  WindConfig w;
  w.density_ratio = s;
  w.reynolds = reynolds;
  w.u_star = 0;  // no wind: a column at rest
  w.bed_following = false;
  return w;
}

SimParams tall_box(real height) {
  SimParams p;
  p.box.lx = 10;
  p.box.height = height;
  p.dt = 1e-3;
  return p;
}

}  // namespace

struct TerminalCase {
  real s, reynolds;
};

class TerminalVelocity : public ::testing::TestWithParam<TerminalCase> {};

TEST_P(TerminalVelocity, FallingGrainReachesTheClosedForm) {
  const auto [s, reynolds] = GetParam();
  const real w = model_terminal_velocity(s, reynolds);
  // Relaxation time of the fall ~ w / g (the drag balances the weight at w): after 12 of them
  // the speed is within e^-12 = 6e-6 of w (the run gives < 1e-6): asked within 1e-5.
  const real duration = 12 * w + 5;
  const real height = 0.5 * w * w + w * duration + 100;
  Grains g;
  g.add(1.0, 5, height - 50);
  Simulation sim(std::move(g), tall_box(height));
  sim.enable_wind(wind_settings(still_air(s, reynolds)), 1, 0);
  while (sim.time() < duration) sim.step();
  EXPECT_NEAR(-sim.grains().vz[0], w, 1e-5 * w) << "s " << s << " R " << reynolds;
  EXPECT_NEAR(sim.grains().vx[0], 0, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(SeveralReynolds, TerminalVelocity,
                         ::testing::Values(TerminalCase{500, 22}, TerminalCase{500, 11}, TerminalCase{500, 1},
                                           TerminalCase{2200, 22}, TerminalCase{2.65, 5}));

TEST(WindDrag, GrainAtRestReachesTheWindSpeedOnTheDragTimeScale) {
  // No gravity: a grain at rest at z = 40 d in the log layer is dragged along x only. Its speed
  // follows dv/dt = (pi/8) rho_f d^2 C_d |u - v| (u - v) / m with u = u(40 d) from the column.
  const real s = 500, reynolds = 22;
  WindConfig w;
  w.density_ratio = s;
  w.reynolds = reynolds;
  w.u_star = 5;
  w.bed_following = false;
  SimParams p = tall_box(1000);
  p.box.lx = 1e6;  // the grain's own drag on the column, tau_p = f / L_x, is then 1e-4 of rho_f u_*^2
  p.gravity = 0;
  Grains g;
  g.add(1.0, 5, 40);
  Simulation sim(std::move(g), p);
  sim.enable_wind(wind_settings(w), 1, 0);
  const Wind& wind = *sim.wind();
  real u40 = 0;
  for (std::size_t k = 0; k + 1 < wind.z().size(); ++k)
    if (wind.z()[k] <= 40 && wind.z()[k + 1] > 40)
      u40 = wind.u()[k] + (40 - wind.z()[k]) / (wind.z()[k + 1] - wind.z()[k]) * (wind.u()[k + 1] - wind.u()[k]);
  ASSERT_GT(u40, 10);
  // Independent integration of the drag ODE (RK4, step 1e-3).
  const real rho_f = 6 / kPi / s, nu = std::sqrt(s - 1) / reynolds, mass = 1;
  auto accel = [&](real v) {
    const real slip = u40 - v, re = std::fabs(slip) / nu;
    const real cd = std::pow(std::sqrt(0.5) + std::sqrt(24 / re), 2);
    return kPi / 8 * rho_f * cd * std::fabs(slip) * slip / mass;
  };
  // The drag time scale at the start: m / (d f/d slip) with the slip u40.
  const real t_drag = u40 / accel(0);
  real v = 0;
  const real h = 1e-3;
  real worst = 0;
  while (sim.time() < 3 * t_drag) {
    sim.step();
    const real k1 = accel(v), k2 = accel(v + h / 2 * k1), k3 = accel(v + h / 2 * k2), k4 = accel(v + h * k3);
    v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    worst = std::max(worst, std::fabs(sim.grains().vx[0] - v));
    ASSERT_NEAR(sim.grains().z[0], 40, 1e-9);  // no vertical force
  }
  // The grain moves with the independent solution to within 0.5 % of the wind speed (the column
  // is solved every n_f steps and feels the grain's own drag, both small here).
  EXPECT_LT(worst, 5e-3 * u40);
  // After three drag times it has caught up most of the way with the wind.
  EXPECT_GT(sim.grains().vx[0], 0.6 * u40);
  EXPECT_LT(sim.grains().vx[0], u40);
}

TEST(WindDrag, RampedWindStartsFromStillAirWithAMovingGrain) {
  // At t = 0 a ramped wind has u_* = 0 while a grain already moves: the column must still be
  // solved to its root (the grain drags the air forward and the stress reaching the top is 0),
  // not stop at a runaway bracket (review finding: the stress scale was rho_f u_*^2 = 0).
  WindConfig w;
  w.u_star = 6;
  w.ramp_time = 5;
  w.bed_following = false;
  SimParams p = tall_box(200);
  p.box.lx = 20;
  p.gravity = 0;
  Grains g;
  g.add(1.0, 5, 20, 5, 0);
  Simulation sim(std::move(g), p);
  ASSERT_NO_THROW(sim.enable_wind(wind_settings(w), 1, 0));
  const Wind& wind = *sim.wind();
  EXPECT_EQ(wind.current_u_star(), 0);
  // tau_f at the top equals the imposed rho_f u_*^2 = 0, to the solver's tolerance (1e-7 of the
  // stress scale, here the grain's drag over the area).
  const real drag_scale = 0.0382 * 5 * 5 / 20;  // ~ (pi/8) rho_f C_d |v| v / L_x, an upper bound
  EXPECT_LT(std::fabs(wind.tau_f().back()), 1e-6 * drag_scale);
  // The air below the grain is dragged forward: u > 0 there.
  EXPECT_GT(wind.u()[150], 0);
  ASSERT_NO_THROW(sim.run_steps(2000));
  EXPECT_GT(wind.current_u_star(), 0);
}

// The forcing's schedule (docs/wind.md): with wind.ramp_time, u_* at each solve grows linearly
// from 0 to its value over the ramp and stays there; with a spin-up, u_* is spin_up_u_star until
// spin_up_time after the wind is switched on, then the case's value. Each solve uses u_* at its own
// time (written out here, not read from the code).
TEST(WindForcing, RampAndSpinUpFollowTheirSchedule) {
  auto schedule = [](const WindConfig& w, auto expected) {
    Grains g;
    g.add(1.0, 5, 50);
    Simulation sim(std::move(g), tall_box(100));
    sim.enable_wind(wind_settings(w), 1, 0);
    std::uint64_t solves = sim.wind()->solves(), checked = 0;
    while (sim.time() < 3) {
      sim.step();
      if (sim.wind()->solves() == solves) continue;
      solves = sim.wind()->solves();
      EXPECT_NEAR(sim.wind()->current_u_star(), expected(sim.time()), 1e-12) << "t = " << sim.time();
      ++checked;
    }
    return checked;
  };
  WindConfig ramp = still_air(500, 22);
  ramp.u_star = 4;
  ramp.ramp_time = 2;
  EXPECT_GT(schedule(ramp, [](real t) { return t < 2 ? 4 * t / 2 : 4.0; }), 100u);
  WindConfig spin = still_air(500, 22);
  spin.u_star = 4;
  spin.spin_up_u_star = 6;
  spin.spin_up_time = 1.5;
  EXPECT_GT(schedule(spin, [](real t) { return t < 1.5 ? 6.0 : 4.0; }), 100u);
}
