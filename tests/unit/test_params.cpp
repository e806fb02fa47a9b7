// setup/params: a case's parameters as the engine gets them. The wind's strength from each of
// the three ways to give it (u_*, the Shields number, u_*/u_th), the automatic time step from the
// lightest pair's contact time, and the quiescent bed's intervals in steps; each against the
// closed form written out here.
#include <gtest/gtest.h>

#include <cmath>

#include "ripples/config/config.hpp"
#include "ripples/setup/params.hpp"

using namespace ripples;

namespace {

Config parsed(const std::string& toml) { return parse_config(toml, "case.toml"); }

TEST(Params, WindStrengthFromShields) {
  // theta = u_*^2 / ((s - 1) g d): u_* = sqrt(theta (s - 1)).
  const Config c = parsed("[wind]\nshields = 0.05\ndensity_ratio = 500\n");
  EXPECT_DOUBLE_EQ(make_wind_params(c.wind).u_star, std::sqrt(0.05 * 499));
  const Config mars = parsed("[wind]\nshields = 0.01\ndensity_ratio = 2000\n");
  EXPECT_DOUBLE_EQ(make_wind_params(mars.wind).u_star, std::sqrt(0.01 * 1999));
}

TEST(Params, WindStrengthFromTheThreshold) {
  const Config c = parsed("[wind]\nu_star_over_threshold = 3\nu_threshold = 1.31\n");
  EXPECT_DOUBLE_EQ(make_wind_params(c.wind).u_star, 3 * 1.31);
  const Config direct = parsed("[wind]\nu_star = 4.5\n");
  EXPECT_DOUBLE_EQ(make_wind_params(direct.wind).u_star, 4.5);
  EXPECT_EQ(make_wind_params(direct.wind).density_ratio, direct.wind.density_ratio);
  EXPECT_EQ(make_wind_params(direct.wind).reynolds, direct.wind.reynolds);
}

TEST(Params, AutomaticTimeStepIsTheLightestPairsContactTimeOverStepsPerContact) {
  // Grains of 0.8 and 1.2 d: the pair of two 0.8 d grains has m_eff = 0.8^3 / 2 and
  // t_c = pi / sqrt(k_n / m_eff - (gamma_n / (2 m_eff))^2).
  Config c = parsed("[contact]\nkn = 5000\ngamma_n = 4.7\n[time]\nsteps_per_contact = 40\n");
  Grains g;
  g.add(1.2, 1, 1);
  g.add(0.8, 3, 1);
  g.add(1.0, 5, 1);
  const real m_eff = 0.8 * 0.8 * 0.8 / 2;
  const real tc = M_PI / std::sqrt(5000 / m_eff - std::pow(4.7 / (2 * m_eff), 2));
  EXPECT_NEAR(shortest_contact_time(c, g), tc, 1e-14);
  EXPECT_NEAR(make_sim_params(c, g).dt, tc / 40, 1e-15);
  c.time.dt = 1e-4;  // given: used as it is
  EXPECT_EQ(make_sim_params(c, g).dt, 1e-4);
}

TEST(Params, QuiescentIntervalsInSteps) {
  Config c = parsed("[time]\ndt = 0.001\n[quiescent]\nenabled = true\ncheck_interval = 0.25\nrest_time = 1.1\n"
                    "wake_delay = 0.05\n");
  Grains g;
  g.add(1, 1, 1);
  const QuiescentParams q = make_sim_params(c, g).quiescent;
  EXPECT_TRUE(q.enabled);
  EXPECT_EQ(q.check_every, 250u);
  EXPECT_EQ(q.rest_checks, 5u);  // ceil(1.1 / 0.25): at rest at every check over at least rest_time
  EXPECT_EQ(q.wake_delay, 50u);
  c.quiescent.rest_time = 0;
  EXPECT_EQ(make_sim_params(c, g).quiescent.rest_checks, 1u);  // at least one check at rest
}

}  // namespace

TEST(Params, RestitutionDampingGivesTheDampingRatioOfTheRestitution) {
  // contact.damping = "restitution": zeta such that the clamped law's e(zeta) is the one asked
  // (e(zeta) = exp(-(zeta/w)(pi - atan2(2 zeta w, w^2 - zeta^2))), w = sqrt(1 - zeta^2), written out
  // here); gamma_t / gamma_n of each pair the configuration's.
  auto e_of = [](double z) {
    const double w = std::sqrt(1 - z * z);
    return std::exp(-(z / w) * (M_PI - std::atan2(2 * z * w, w * w - z * z)));
  };
  Grains g;
  g.add(1, 5, 5);
  const Config c = parsed("[contact]\ndamping = \"restitution\"\nrestitution = 0.7\n");
  const SimParams p = make_sim_params(c, g);
  EXPECT_NEAR(e_of(p.contact.damping_ratio), 0.7, 1e-12);
  EXPECT_DOUBLE_EQ(p.contact.tangential_damping, 0.5);
  // restitution = 0: that of two grains of diameter d under gamma_n (zeta = 4.7 / (2 sqrt(5000 / 2))).
  const Config d = parsed("[contact]\ndamping = \"restitution\"\n");
  EXPECT_NEAR(make_sim_params(d, g).contact.damping_ratio, 4.7 / (2 * std::sqrt(2500.0)), 1e-12);
  // The fixed damping (the default) has none.
  EXPECT_EQ(make_sim_params(parsed(""), g).contact.damping_ratio, 0);
  // The automatic time step: the lightest pair's contact time under its own damping.
  const Config light = parsed("[contact]\ndamping = \"restitution\"\nrestitution = 0.5\n[grain_size]\ndiameter_min = 0.8\n");
  const double z = make_sim_params(light, g).contact.damping_ratio, m_eff = 0.5 * 0.512;
  const double tc = M_PI / std::sqrt(5000 / m_eff * (1 - z * z));
  EXPECT_NEAR(make_sim_params(light, Grains{}).dt, tc / 30, 1e-15);
}

TEST(Params, BadRestitutionsAreRefused) {
  EXPECT_THROW(parsed("[contact]\ndamping = \"restitution\"\nrestitution = 1.2\n"), ConfigError);
  EXPECT_THROW(parsed("[contact]\ndamping = \"restitution\"\nrestitution = 0.1\n"), ConfigError);  // below critical
  EXPECT_THROW(parsed("[contact]\nrestitution = 0.8\n"), ConfigError);  // with the fixed damping
  EXPECT_THROW(parsed("[contact]\ndamping = \"elastic\"\n"), ConfigError);
}
