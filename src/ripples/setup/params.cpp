#include "ripples/setup/params.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "ripples/physics/contact_law.hpp"

namespace ripples {

namespace {
// The mass of the lightest grain: the smallest radius in g, or grain_size.diameter_min / 2
// without grains.
real lightest_mass(const Config& cfg, const Grains& g) {
  real rmin = 0.5 * cfg.grain_size.diameter_min;
  if (g.size() > 0) rmin = *std::min_element(g.radius.begin(), g.radius.end());
  return std::pow(2 * rmin, 3);
}
}  // namespace

real shortest_contact_time(const Config& cfg, const Grains& g) {
  const real m_eff = lightest_mass(cfg, g) / 2;
  return binary_contact_time(cfg.contact.kn, pair_gamma_n(cfg.contact, m_eff), m_eff);
}

real choose_time_step(const Config& cfg, const Grains& g) {
  const real tc = shortest_contact_time(cfg, g);
  if (cfg.time.dt > 0) {
    check_time_step(cfg, tc, "the two lightest grains");
    return cfg.time.dt;
  }
  if (!(tc > 0))
    throw ConfigError(fmt::format(
        "contact.gamma_n = {} overdamps the contact of the lightest grains (critical damping "
        "2 sqrt(kn m_eff) = {:.4g}): there is no contact time to set dt from; lower gamma_n or give time.dt",
        cfg.contact.gamma_n, 2 * std::sqrt(cfg.contact.kn * lightest_mass(cfg, g) / 2)));
  return tc / cfg.time.steps_per_contact;
}

SimParams make_sim_params(const Config& cfg, const Grains& g) {
  SimParams p;
  p.box = {cfg.domain.lx, kBoxThickness, cfg.domain.height};
  p.dt = choose_time_step(cfg, g);
  p.skin = cfg.neighbor.skin;
  // The cells are sized for the largest skin: in a box too short for 3 columns of (D + skin_max),
  // the per-grain skins are narrowed to what it holds (never below the one skin, which the
  // configuration's check guarantees fits).
  real dmax = cfg.grain_size.diameter_max;
  for (real r : g.radius) dmax = std::max(dmax, 2 * r);
  // The configuration's check covers its own grain sizes; a bed file or checkpoint may hold a
  // larger grain (the grid's cells are at least one diameter of 1 d: Simulation).
  if (!(std::floor(cfg.domain.lx / (std::max<real>(dmax, 1) + cfg.neighbor.skin)) >= 3))
    throw ConfigError(fmt::format("a grain of diameter {:.6g} d: the neighbour grid needs 3 columns of (diameter + "
                                  "neighbor.skin = {}) in domain.lx = {}; the grains of the bed or checkpoint do not "
                                  "fit this box", dmax, cfg.neighbor.skin, cfg.domain.lx));
  p.skin_max = std::min(cfg.neighbor.skin_max, cfg.domain.lx / 3 - dmax);
  if (p.skin_max <= p.skin) p.skin_max = 0;  // no room above the one skin: one skin for all
  p.skin_time = cfg.neighbor.skin_time;
  p.sort_every = cfg.neighbor.sort_every;
  p.contact = {cfg.contact.kn, cfg.contact.gamma_n, cfg.contact.kt, cfg.contact.gamma_t,
               cfg.contact.mu};
  p.contact.damping_ratio = contact_damping_ratio(cfg.contact);
  // gamma_t / gamma_n of each pair with damping = "restitution": the configuration's.
  p.contact.tangential_damping = cfg.contact.gamma_n > 0 ? cfg.contact.gamma_t / cfg.contact.gamma_n : real(0.5);
  const QuiescentConfig& q = cfg.quiescent;
  p.quiescent.enabled = q.enabled;
  p.quiescent.hold_depth = q.hold_depth;
  p.quiescent.wake_depth = q.wake_depth;
  p.quiescent.rest_distance = q.rest_distance;
  p.quiescent.wake_distance = q.wake_distance;
  p.quiescent.wake_load = q.wake_load;
  p.quiescent.column = q.column;
  p.quiescent.check_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(q.check_interval / p.dt)));
  p.quiescent.wake_delay = static_cast<std::uint64_t>(std::llround(q.wake_delay / p.dt));
  const real interval = static_cast<real>(p.quiescent.check_every) * p.dt;
  p.quiescent.rest_checks = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q.rest_time / interval)));
  return p;
}

WindParams make_wind_params(const WindConfig& w) {
  WindParams p;
  p.density_ratio = w.density_ratio;
  p.reynolds = w.reynolds;
  if (w.u_star > 0)
    p.u_star = w.u_star;
  else if (w.shields > 0)
    p.u_star = std::sqrt(w.shields * (w.density_ratio - 1));  // theta = u*^2 / ((s - 1) g d)
  else
    p.u_star = w.u_star_over_threshold * w.u_threshold;
  return p;
}

WindSettings wind_settings(const WindConfig& w) {
  WindSettings s;
  static_cast<WindNumerics&>(s) = w;
  s.control = make_wind_params(w);
  s.forcing = {w.ramp_time, w.spin_up_u_star, w.spin_up_time};
  return s;
}

}  // namespace ripples
