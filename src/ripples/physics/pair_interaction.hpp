// The whole interaction of two grains, and of a grain with the floor wall: geometry, relative
// velocity, the contact law (physics/contact_law.hpp) and the loads on both bodies, in one pure
// function each (docs/model.md "Contact forces"). The serial pass of the contact loop
// (dem/contacts.cpp), the first half step (dem/integrator.cpp), the elastic energy and a future GPU
// kernel call these; the vectorised chunks of the contact loop write pair_interaction out in their
// loop body (GCC vectorises it better so: dem/contacts.cpp), and a test holds the two equal bit
// for bit.
//
// Written with selects instead of branches (straight-line code that compilers vectorise): a pair
// that does not touch gets zero loads, its spring reset, and the arithmetic of a touching pair
// run on a harmless distance.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "ripples/core/real.hpp"
#include "ripples/physics/contact_law.hpp"

namespace ripples {

// The grain volume pi D^3 / 6 of a sphere of diameter D [d^3].
RIPPLES_HD inline real grain_volume(real diameter) { return real(M_PI) / 6 * diameter * diameter * diameter; }

// The contact law's parameters for one pair when every pair has the same damping ratio
// (p.damping_ratio > 0, contact.damping = "restitution"): gamma_n = 2 zeta sqrt(k_n m_eff),
// gamma_t = p.tangential_damping gamma_n, with m_eff = 1 / (1/m_i + 1/m_j) from the grains' inverse
// masses (a glued grain, or one the quiescent bed holds, has 0: infinitely heavy; two such grains
// never meet); p itself otherwise. wall_contact: a grain against the flat floor (m_eff = m_i).
RIPPLES_HD inline ContactParams contact_with_mass(const ContactParams& p, real m_eff) {
  ContactParams q = p;
  q.gamma_n = 2 * p.damping_ratio * std::sqrt(p.kn * m_eff);
  q.gamma_t = p.tangential_damping * q.gamma_n;
  return q;
}
RIPPLES_HD inline real pair_mass(real inv_mass_i, real inv_mass_j) {
  const real inv = inv_mass_i + inv_mass_j;
  return inv > 0 ? 1 / inv : real(0);
}
RIPPLES_HD inline ContactParams pair_contact(const ContactParams& p, real inv_mass_i, real inv_mass_j) {
  return p.damping_ratio > 0 ? contact_with_mass(p, pair_mass(inv_mass_i, inv_mass_j)) : p;
}
RIPPLES_HD inline ContactParams wall_contact(const ContactParams& p, real inv_mass) {
  return p.damping_ratio > 0 ? contact_with_mass(p, pair_mass(inv_mass, 0)) : p;
}

struct PairInteraction {
  real fx, fz;               // the force on i (the force on j is minus it); 0 apart
  real torque_i, torque_j;   // r_i F_t and r_j F_t: both grains turn the same way; 0 apart
  real overlap;              // delta > 0 touching; 0 apart
  real spring;               // the pair's tangential spring after the step
  // Bit 0: the grains touch. Bit 1: a contact that begins (its spring was 0: the pair was apart the
  // step before) with a normal approach speed -v_n above the collision speed given (a collision).
  // (An integer made inside from the comparisons: a bool carried out of the function keeps GCC
  // from vectorising a loop that calls it.)
  std::uint32_t flags;
  bool touch() const { return (flags & 1u) != 0; }
  bool collision() const { return (flags & 2u) != 0; }
};

// Grains i and j with centres (dx, dz) = x_i - x_j apart (minimum image), radii ri, rj, relative
// velocity (dvx, dvz) = v_i - v_j, spins wi, wj and the pair's spring xi, over a step dt.
// active = false leaves the pair alone: no loads, its spring as it was (a pair another pass does).
// collision_speed: the approach speed above which a contact that begins is flagged a collision
// (infinite: none).
RIPPLES_HD inline PairInteraction pair_interaction(const ContactParams& p, real dx, real dz, real ri, real rj,
                                                   real dvx, real dvz, real wi, real wj, real xi, real dt,
                                                   bool active = true,
                                                   real collision_speed = std::numeric_limits<real>::infinity()) {
  const real rsum = ri + rj;
  const real d2 = dx * dx + dz * dz;
  const bool touch = active && d2 < rsum * rsum;
  const real dist = std::sqrt(touch ? d2 : real(1));
  const PairGeometry geo = pair_geometry(dx, dz, dist, ri, rj);
  const RelativeVelocity rv = relative_velocity(geo.nx, geo.nz, dvx, dvz, ri, wi, rj, wj);
  const ContactForce f = contact_force(p, geo.overlap, rv.vn, rv.vt, xi, dt);
  // F on i = F_n n + F_t t with t = (-n_z, n_x); -F on j.
  PairInteraction r;
  r.fx = touch ? f.fn * geo.nx - f.ft * geo.nz : real(0);
  r.fz = touch ? f.fn * geo.nz + f.ft * geo.nx : real(0);
  r.torque_i = touch ? ri * f.ft : real(0);
  r.torque_j = touch ? rj * f.ft : real(0);
  r.overlap = touch ? geo.overlap : real(0);
  r.spring = touch ? f.xi : (active ? real(0) : xi);
  r.flags = static_cast<std::uint32_t>(touch) |
            (static_cast<std::uint32_t>(touch && xi == 0 && -rv.vn > collision_speed) << 1);
  return r;
}

struct FloorInteraction {
  real fx, fz, torque;  // the loads on the grain; 0 apart
  real overlap;         // > 0 touching
  real spring;          // the grain's spring with the wall after the step (0 apart)
  bool touch;
};

// A grain of radius r at height z on the flat wall z = 0 (infinite mass, at rest): the wall plays
// the part of j with n = (0, 1), r_j = 0 and no velocity. A grain that is not free (glued) never
// touches it.
RIPPLES_HD inline FloorInteraction floor_interaction(const ContactParams& p, real z, real r, bool free, real vx,
                                                     real vz, real w, real spring, real dt) {
  const real overlap = r - z;
  const bool touch = overlap > 0 && free;
  const RelativeVelocity rv = relative_velocity(0, 1, vx, vz, r, w, 0, 0);
  const ContactForce f = contact_force(p, overlap, rv.vn, rv.vt, spring, dt);
  return {touch ? -f.ft : real(0), touch ? f.fn : real(0), touch ? r * f.ft : real(0), overlap,
          touch ? f.xi : real(0), touch};
}

}  // namespace ripples
