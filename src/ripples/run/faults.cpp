#include "ripples/run/faults.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstring>
#include <type_traits>

#include <fmt/format.h>

#include "ripples/core/box.hpp"
#include "ripples/physics/contact_law.hpp"
#include "ripples/setup/params.hpp"
#include "ripples/engine/simulation.hpp"

namespace ripples {

namespace {

std::string grain(const Grains& g, std::size_t i) {
  return fmt::format("grain id {} (x = {:.6g}, z = {:.6g} d, diameter {:.4g} d{})", g.id[i], g.x[i], g.z[i],
                     g.diameter(i), g.fixed[i] ? ", fixed" : "");
}

}  // namespace

std::optional<Fault> find_non_finite(const Grains& g) {
  const std::pair<const char*, const std::vector<real>*> arrays[] = {
      {"x", &g.x},   {"z", &g.z},   {"vx", &g.vx},         {"vz", &g.vz},
      {"omega", &g.omega}, {"fx", &g.fx}, {"fz", &g.fz}, {"torque", &g.torque}};
  // One pass over each array with no branch in the loop (it vectorises); the grain is looked for
  // only when an array holds a non-finite value: NaN and Inf are the doubles whose exponent bits
  // are all set.
  using Bits = std::conditional_t<sizeof(real) == 8, std::uint64_t, std::uint32_t>;
  constexpr Bits kExponent = sizeof(real) == 8 ? Bits(0x7ff0000000000000ull) : Bits(0x7f800000u);
  static_assert(sizeof(real) == sizeof(Bits));
  for (const auto& [name, v] : arrays) {
    const real* p = v->data();
    const std::size_t n = v->size();
    Bits bad = 0;
    for (std::size_t i = 0; i < n; ++i) {
      Bits bits;
      std::memcpy(&bits, p + i, sizeof bits);
      bad |= static_cast<Bits>((bits & kExponent) == kExponent);
    }
    if (!bad) continue;
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(p[i]))
        return Fault{Fault::non_finite, g.id[i], fmt::format("{}: {} = {}", grain(g, i), name, p[i])};
  }
  return std::nullopt;
}

std::optional<Fault> find_outside(const Grains& g, real lx, real height) {
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.fixed[i]) continue;
    const real x = g.x[i], z = g.z[i];
    if (x >= 0 && x < lx && z >= 0 && z <= height) continue;
    const std::string where = !(x >= 0 && x < lx) ? fmt::format("x = {} is outside [0, domain.lx = {})", x, lx)
                              : z < 0              ? fmt::format("z = {} is below the floor (z = 0)", z)
                                                   : fmt::format("z = {} is above domain.height = {}", z, height);
    return Fault{Fault::outside, g.id[i], fmt::format("{} left the box: {}", grain(g, i), where)};
  }
  return std::nullopt;
}

// The step wraps x back into the box once (core/box.hpp, wrap): a free grain whose next drift,
// after the half kick, is as long as the box would leave it (and the wind's bed lookup and the
// cell grid index by x). No run comes near this; a bed file or checkpoint with such a velocity or
// load is refused before its first step.
std::optional<Fault> find_box_crossing(const Grains& g, real dt, real lx) {
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.fixed[i]) continue;
    const real vx = g.vx[i] + g.fx[i] * g.inv_mass[i] * (real(0.5) * dt);
    if (std::fabs(vx * dt) < lx) continue;
    return Fault{Fault::outside, g.id[i],
                 fmt::format("{}: vx = {:.6g} and fx = {:.6g} would carry it {:.6g} d along x in one step (dt = {:.4g}), "
                             "more than domain.lx = {}", grain(g, i), g.vx[i], g.fx[i], vx * dt, dt, lx)};
  }
  return std::nullopt;
}

std::optional<Fault> find_overlap(const Grains& g, const NeighborList& nl, real lx, real bound) {
  real worst = bound;
  std::size_t wi = 0, wj = 0;
  bool found = false, wall = false;
  const auto& start = nl.start();
  const auto& partner = nl.partner();
  for (std::size_t i = 0; i + 1 < start.size() && i < g.size(); ++i) {
    for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
      const std::uint32_t j = partner[k];
      const real dx = min_image(g.x[i] - g.x[j], lx), dz = g.z[i] - g.z[j];
      const real overlap = g.radius[i] + g.radius[j] - std::sqrt(dx * dx + dz * dz);
      if (overlap > worst) {
        worst = overlap;
        wi = i;
        wj = j;
        found = true;
        wall = false;
      }
    }
  }
  for (std::size_t i = 0; i < g.size(); ++i) {
    const real overlap = g.radius[i] - g.z[i];
    if (!g.fixed[i] && overlap > worst) {
      worst = overlap;
      wi = i;
      found = wall = true;
    }
  }
  if (!found) return std::nullopt;
  if (wall)
    return Fault{Fault::overlap, g.id[wi],
                 fmt::format("{} overlaps the floor wall by {:.4g} d (checks.max_overlap = {} d)", grain(g, wi), worst,
                             bound)};
  return Fault{Fault::overlap, g.id[wi],
               fmt::format("{} and {} overlap by {:.4g} d (checks.max_overlap = {} d)", grain(g, wi), grain(g, wj),
                           worst, bound)};
}

// Neumaier's compensated sum: within ~2 eps of the exact sum of the rounded terms whatever their
// order and number, so that re-sorting the grains (neighbor.sort_every) cannot look like a change.
real total_volume(const Grains& g) {
  real sum = 0, carry = 0;
  for (real r : g.radius) {
    const real term = r * r * r, t = sum + term;
    carry += std::fabs(sum) >= std::fabs(term) ? (sum - t) + term : (term - t) + sum;
    sum = t;
  }
  return real(4 * M_PI / 3) * (sum + carry);
}

std::optional<Fault> find_count_change(const Grains& g, std::size_t count0, real volume0) {
  const std::size_t n = g.size();
  for (const std::size_t m : {g.z.size(), g.vx.size(), g.vz.size(), g.omega.size(), g.fx.size(), g.fz.size(),
                              g.torque.size(), g.radius.size(), g.inv_mass.size(), g.inv_inertia.size(),
                              g.fixed.size(), g.id.size()})
    if (m != n)
      return Fault{Fault::count, 0, fmt::format("the grain arrays disagree on the number of grains ({} and {})", n, m)};
  if (n != count0)
    return Fault{Fault::count, 0, fmt::format("the number of grains changed from {} to {}", count0, n)};
  const real v = total_volume(g);
  // The grains may have been re-sorted since volume0 (neighbor.sort_every): the compensated sums of
  // the same terms in two orders differ by a few eps of the total (bound 2 eps + n eps^2 each,
  // times 4 pi/3). A lost or added grain changes it by at least ~0.3/n of it (the smallest grain,
  // diameters within 1.5x), above 8 eps for any n below 10^14.
  const real eps = std::numeric_limits<real>::epsilon();
  const real rounding = (8 * eps + 2 * static_cast<real>(n) * eps * eps) * volume0;
  if (!(std::fabs(v - volume0) <= rounding))
    return Fault{Fault::volume, 0,
                 fmt::format("the total grain volume changed from {:.17g} to {:.17g} d^3", volume0, v)};
  return std::nullopt;
}

std::string likely_cause(const Fault& f, real dt, real tc) {
  if (f.kind == Fault::count || f.kind == Fault::volume)
    return "a bug: grains are never added, removed or resized during a run; please report it with the "
           "configuration";
  if (!(tc > 0))
    return fmt::format("the contacts are overdamped (no contact time) and dt = {} was given: lower time.dt", dt);
  const real per_contact = tc / dt;
  if (per_contact < 10)
    return fmt::format(
        "the time step is too large for the stiffness: dt = {:.4g}, t_c = {:.4g} (t_c/dt = {:.3g} steps per contact, "
        "where 30 is the default and below 10 a contact is resolved too coarsely); lower time.dt or raise "
        "time.steps_per_contact",
        dt, tc, per_contact);
  return fmt::format(
      "not the time step (dt = {:.4g} = t_c/{:.3g}, t_c = {:.4g}, fine for the stiffness): look for a force out of "
      "range (a wind far too strong for the grains, grains placed overlapping in the configuration) or a "
      "non-finite value given in the configuration or the bed file",
      dt, per_contact, tc);
}

FaultChecker::FaultChecker(const Config& cfg, const Simulation& sim)
    : cfg_(cfg.checks),
      lx_(cfg.domain.lx),
      height_(cfg.domain.height),
      t_contact_(shortest_contact_time(cfg, sim.grains())),
      count0_(sim.grains().size()),
      volume0_(total_volume(sim.grains())) {}

void FaultChecker::fail(const Simulation& sim, const Fault& f, const std::string& context) const {
  throw NumericalFault(fmt::format("numerical fault at t = {:.6g} sqrt(d/g), step {}: {}.{} Likely cause: {}.",
                                   sim.time(), sim.step_count(), f.what, context, likely_cause(f, sim.params().dt, t_contact_)));
}

void FaultChecker::after_step(const Simulation& sim) {
  const real overlap = sim.last_contacts().max_overlap;
  if (overlap > max_seen_) {
    max_seen_ = overlap;
    max_seen_time_ = sim.time();
  }
  if (overlap > cfg_.max_overlap) {
    if (auto f = find_overlap(sim.grains(), sim.neighbors(), lx_, cfg_.max_overlap)) fail(sim, *f);
    // The contact loop saw it but the scan does not (a NaN position makes both comparisons false):
    // the scans below name the grain.
    scan(sim);
    fail(sim, Fault{Fault::overlap, 0,
                    fmt::format("an overlap of {:.4g} d (checks.max_overlap = {} d) between grains the scan cannot "
                                "name", overlap, cfg_.max_overlap)});
  }
  if (sim.step_count() % cfg_.interval == 0) scan(sim);
}

std::optional<Fault> FaultChecker::find_in_arrays(const Simulation& sim) const {
  const Grains& g = sim.grains();
  // (several ranks: a rank's grains come and go; the driver counts the gathered grains)
  if (!sim.domain())
    if (auto f = find_count_change(g, count0_, volume0_)) return f;
  if (auto f = find_non_finite(g)) return f;
  if (auto f = find_outside(g, lx_, height_)) return f;
  return find_box_crossing(g, sim.params().dt, lx_);
}

std::optional<Fault> FaultChecker::find(const Simulation& sim) const {
  if (auto f = find_in_arrays(sim)) return f;
  return find_overlap(sim.grains(), sim.neighbors(), lx_, cfg_.max_overlap);
}

void FaultChecker::scan(const Simulation& sim) {
  if (auto f = find_in_arrays(sim)) fail(sim, *f);
}

}  // namespace ripples
