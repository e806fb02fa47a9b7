// Verification: binary impacts against the closed forms of the linear spring-dashpot
// (docs/model.md "Contact forces"; Schwager & Poeschel, Granular Matter 9:465 (2007) for the clamp).
#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>

#include "ripples/engine/simulation.hpp"

using namespace ripples;

namespace {

// Closed form of a head-on impact for the law F = max(0, k delta + gamma d(delta)/dt), effective
// mass m_eff, impact speed v0. delta(t) = (v0/w) e^{-b t} sin(w t) while the force is positive;
// the force vanishes at w t* = pi - atan2(2 b w, w^2 - b^2); after that the bodies separate freely.
struct ClampedImpact {
  real restitution;    // outgoing / incoming normal speed
  real force_time;     // t*, duration of the non-zero force
  real overlap_time;   // duration of the geometric overlap (t* + remaining overlap / speed)
};

ClampedImpact clamped_impact(real k, real gamma, real m_eff, real v0) {
  const real b = gamma / (2 * m_eff), w = std::sqrt(k / m_eff - b * b);
  const real ts = (M_PI - std::atan2(2 * b * w, w * w - b * b)) / w;
  const real delta = v0 / w * std::exp(-b * ts) * std::sin(w * ts);
  const real rate = v0 * std::exp(-b * ts) * (std::cos(w * ts) - b / w * std::sin(w * ts));
  return {std::fabs(rate) / v0, ts, ts + delta / std::fabs(rate)};
}

// docs/model.md's closed forms, which ignore the clamp: e = exp(-pi zeta / sqrt(1 - zeta^2)).
real model_restitution(real k, real gamma, real m_eff) {
  const real zeta = gamma / (2 * std::sqrt(k * m_eff));
  return std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta));
}

struct Measured {
  real restitution, overlap_time;
};

// Grain i (diameter di) moves at -v0 along z towards grain j (dj, or the floor if dj == 0).
// damping_ratio > 0: contact.damping = "restitution" (gamma unused, the pair's own from its masses).
Measured simulate_head_on(real gamma, real di, real dj, real v0, real steps_per_contact, real damping_ratio = 0) {
  Grains g;
  const real z_far = 10;
  if (dj > 0) {
    g.add(dj, 5, z_far, 0, 0, 0, false);
    g.add(di, 5, z_far + 0.5 * (di + dj) + 0.01, 0, -v0);
  } else {
    g.add(di, 5, 0.5 * di + 0.01, 0, -v0);
  }
  SimParams p;
  p.box.lx = 10;
  p.box.height = 30;
  p.gravity = 0;
  p.contact = {5000, gamma, 5000.0 * 2 / 7, gamma / 2, 0.5};
  p.contact.damping_ratio = damping_ratio;
  const real mi = di * di * di, mj = dj * dj * dj;
  const real m_eff = dj > 0 ? mi * mj / (mi + mj) : mi;
  const real g_pair = damping_ratio > 0 ? 2 * damping_ratio * std::sqrt(5000 * m_eff) : gamma;
  p.dt = binary_contact_time(5000, g_pair, m_eff) / steps_per_contact;
  Simulation sim(std::move(g), p);
  auto gap = [&] {
    const Grains& s = sim.grains();
    return dj > 0 ? (s.z[1] - s.z[0]) - 0.5 * (di + dj) : s.z[0] - 0.5 * di;
  };
  real t_in = -1, t_out = -1;
  real prev_gap = gap(), prev_t = 0;
  for (int n = 0; n < 1000000 && t_out < 0; ++n) {
    sim.step();
    const real gp = gap();
    // Interpolate the crossing times of gap = 0 linearly within the step.
    if (t_in < 0 && gp < 0) t_in = prev_t + (sim.time() - prev_t) * prev_gap / (prev_gap - gp);
    if (t_in >= 0 && gp >= 0 && prev_gap < 0)
      t_out = prev_t + (sim.time() - prev_t) * prev_gap / (prev_gap - gp);
    prev_gap = gp;
    prev_t = sim.time();
  }
  const Grains& s = sim.grains();
  const real v_rel = dj > 0 ? s.vz[1] - s.vz[0] : s.vz[0];
  return {v_rel / v0, t_out - t_in};
}

}  // namespace

struct ImpactCase {
  const char* name;
  real gamma;  // normal damping [m sqrt(g/d)]
  real dj;     // 0: the flat floor
};

class BinaryImpact : public ::testing::TestWithParam<ImpactCase> {};

TEST_P(BinaryImpact, RestitutionAndDurationMatchClosedForm) {
  const ImpactCase c = GetParam();
  const real di = 1.0, v0 = 1.0;
  const real mi = 1, mj = c.dj * c.dj * c.dj;
  const real m_eff = c.dj > 0 ? mi * mj / (mi + mj) : mi;
  const ClampedImpact exact = clamped_impact(5000, c.gamma, m_eff, v0);
  // Fine time step: velocity Verlet with a dashpot is first-order accurate in the damping term,
  // so at 300 steps per contact the error is a few 1e-4: tolerance 2e-3 on e, 1 % on the time.
  const Measured fine = simulate_head_on(c.gamma, di, c.dj, v0, 300);
  EXPECT_NEAR(fine.restitution, exact.restitution, 2e-3) << c.name;
  EXPECT_NEAR(fine.overlap_time, exact.overlap_time, 0.01 * exact.overlap_time) << c.name;
  // The default time step (30 per contact) stays within 1 % of the closed form on e and 3 % on
  // the duration, for the damping of sand (zeta <= 0.3, e >= 0.35): the accuracy a user gets
  // without asking. Heavier damping shortens the force phase (the clamp) below t_c / 30 * 30
  // steps and needs a smaller dt (time.steps_per_contact).
  // Above zeta = 0.3 the same accuracy takes more steps: at 30, zeta 0.6 against the floor misses
  // it (zeta 0.5 between grains still holds); both are asked at 100 steps per contact.
  const real zeta = c.gamma / (2 * std::sqrt(5000 * m_eff));
  const real steps = zeta > 0.3 ? 100 : 30;
  const Measured dflt = simulate_head_on(c.gamma, di, c.dj, v0, steps);
  EXPECT_NEAR(dflt.restitution, exact.restitution, 0.01) << c.name << ", " << steps << " steps per contact";
  EXPECT_NEAR(dflt.overlap_time, exact.overlap_time, 0.03 * exact.overlap_time) << c.name << ", " << steps;
}

INSTANTIATE_TEST_SUITE_P(
    DampingValues, BinaryImpact,
    ::testing::Values(ImpactCase{"grain-grain DAC12", 4.7, 1.0}, ImpactCase{"grain-grain zeta 0.2", 20, 1.0},
                      ImpactCase{"grain-grain zeta 0.5", 50, 1.0},
                      ImpactCase{"unequal grains", 10, 0.8}, ImpactCase{"grain-floor DAC12", 4.7, 0},
                      ImpactCase{"grain-floor zeta 0.3", 42.4, 0}, ImpactCase{"grain-floor zeta 0.6", 84.9, 0}),
    [](const auto& info) {
      std::string s = info.param.name;
      for (auto& ch : s)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return s;
    });

TEST(BinaryImpact, Dac12ValuesMatchModelDescription) {
  // docs/model.md: for two grains of mass m, e near 0.86 and t_c near 0.03 sqrt(d/g). Its formula
  // ignores the clamp; at DAC12's light damping (zeta = 0.047) the clamp changes e by < 0.01.
  const Measured m = simulate_head_on(4.7, 1, 1, 1, 300);
  EXPECT_NEAR(m.restitution, model_restitution(5000, 4.7, 0.5), 0.01);
  EXPECT_NEAR(m.restitution, 0.86, 0.01);
  EXPECT_NEAR(m.overlap_time, binary_contact_time(5000, 4.7, 0.5), 0.03 * 0.0314);
}

// The time step's share of the restitution (time.steps_per_contact; docs/results/time_step.md):
// e and the contact duration at 20, 30 and 50 steps per contact against the closed form, for the
// default contact (DAC12) between two grains and against the floor. The damping term is first
// order in dt, so the error of e scales like 1/N: within 1 % at 30 (the test above), 1.5 % at 20.
TEST(BinaryImpact, StepsPerContactMoveTheRestitutionByLessThanTheirBound) {
  for (const real dj : {1.0, 0.0}) {
    const real m_eff = dj > 0 ? 0.5 : 1.0;
    const ClampedImpact exact = clamped_impact(5000, 4.7, m_eff, 1);
    for (const real n : {20.0, 30.0, 50.0}) {
      const Measured m = simulate_head_on(4.7, 1, dj, 1, n);
      std::printf("%s, %2.0f steps per contact: e = %.5f (closed form %.5f, %+.2f %%), duration %.5f (%+.2f %%)\n",
                  dj > 0 ? "grain-grain" : "grain-floor", n, m.restitution, exact.restitution,
                  100 * (m.restitution / exact.restitution - 1), m.overlap_time,
                  100 * (m.overlap_time / exact.overlap_time - 1));
      EXPECT_NEAR(m.restitution, exact.restitution, 0.3 / n * exact.restitution) << n;
      EXPECT_NEAR(m.overlap_time, exact.overlap_time, 0.9 / n * exact.overlap_time) << n;
    }
  }
}

// contact.damping = "restitution": each pair's gamma_n = 2 zeta sqrt(k m_eff) from its masses, zeta
// the damping ratio of the restitution asked (damping_ratio_for_restitution, from the library's
// clamped_restitution). Every pair, whatever its sizes, and a grain on the floor, bounce with that
// restitution: checked against this file's own closed form (clamped_impact) and against the impact
// simulated at 300 steps per contact (its error a few 1e-4, as above). Under the fixed damping of
// DAC12 the same pairs' restitutions spread over 0.82-0.90.
TEST(BinaryImpact, RestitutionDampingGivesEveryPairTheSameRestitution) {
  for (const real e : {real(0.5), real(0.8), real(0.9)}) {
    const real zeta = damping_ratio_for_restitution(e);
    EXPECT_NEAR(clamped_restitution(zeta), e, 1e-12);
    struct Pair {
      real di, dj;  // dj = 0: the floor
    };
    for (const Pair pr : {Pair{0.8, 0.8}, Pair{0.8, 1.2}, Pair{1.2, 1.2}, Pair{1, 1}, Pair{0.8, 0}, Pair{1.2, 0}}) {
      const real mi = pr.di * pr.di * pr.di, mj = pr.dj * pr.dj * pr.dj;
      const real m_eff = pr.dj > 0 ? mi * mj / (mi + mj) : mi;
      const ClampedImpact exact = clamped_impact(5000, 2 * zeta * std::sqrt(5000 * m_eff), m_eff, 1);
      EXPECT_NEAR(exact.restitution, e, 1e-9) << pr.di << " on " << pr.dj;
      const Measured m = simulate_head_on(4.7, pr.di, pr.dj, 1, 300, zeta);
      EXPECT_NEAR(m.restitution, e, 2e-3) << "e = " << e << ": " << pr.di << " on " << pr.dj;
    }
  }
  // The fixed damping's spread, for contrast: the light pair bounces less than the heavy one.
  const real light = simulate_head_on(4.7, 0.8, 0.8, 1, 300).restitution;
  const real heavy = simulate_head_on(4.7, 1.2, 1.2, 1, 300).restitution;
  std::printf("fixed gamma_n = 4.7: e = %.4f (0.8 d on 0.8 d), %.4f (1.2 d on 1.2 d)\n", light, heavy);
  EXPECT_GT(heavy - light, 0.04);
}
