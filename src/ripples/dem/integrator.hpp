// Updaters of the velocity-Verlet (kick-drift-kick) scheme, symplectic for conservative forces:
//   v += (dt/2) F/m, omega += (dt/2) T/I      (kick)
//   x += dt v, wrapped into [0, Lx); reflected at the top wall z = H     (drift)
//   forces at the new positions, then a second kick.
// Fixed grains have zero inverse mass and inertia and never move.
#pragma once

#include <span>
#include <vector>

#include "ripples/core/box.hpp"
#include "ripples/core/grains.hpp"
#include "ripples/dem/contacts.hpp"
#include "ripples/physics/contact_law.hpp"

namespace ripples {

// One grain's kick: its velocity (or spin) v after half_dt under the load f (or torque), with the
// inverse mass (or inertia) inv_m.
RIPPLES_HD inline real kicked(real v, real f, real inv_m, real half_dt) { return v + half_dt * f * inv_m; }

// One grain's drift over dt: x wrapped into [0, lx), and the frictionless reflecting top wall at
// z = height (its position and normal velocity mirrored), for a grain of radius r.
struct Drifted {
  real x, z, vz;
};
RIPPLES_HD inline Drifted drifted(real x, real z, real vx, real vz, real r, real dt, real lx, real height) {
  const real zi = z + dt * vz;
  const real top = height - r;
  const bool above = zi > top;
  return {wrap(x + dt * vx, lx), above ? 2 * top - zi : zi, above ? -std::fabs(vz) : vz};
}

// kick, drift and first_half_step move the grains a rank owns (Grains::owned: all on one rank).
void kick(Grains& g, real half_dt);
void drift(Grains& g, real dt, real lx, real height);
// Zeroes the loads and applies gravity g (along -z) to every free grain.
void reset_forces(Grains& g, real gravity);

// What the first half of the step needs besides the grains.
struct FirstHalfParams {
  real half_dt, dt, lx, height, gravity;
  ContactParams contact;  // the floor contact's law; its springs advance over dt
};
struct FirstHalfResult {
  bool moved = false;  // some grain moved farther from its reference position than its limit allows
  ContactStats floor;  // the floor contacts at the new positions
};

// The first half of a step in one pass over the grains, each grain in turn (the five separate
// streaming loops it replaces were a quarter of the settled bed's step: docs/performance.md):
//   kick(dt/2); drift(dt); has it moved from (x0, z0) by more than sqrt(limit2) (the neighbour
//   list's positions at its last build and (skin_i/2)^2; empty: never built, moved = true); its loads reset to
//   gravity plus its floor contact (compute_floor_contacts) at the new position and half-step
//   velocity. The same arithmetic as kick, drift, the displacement check, reset_forces and
//   compute_floor_contacts called one after the other (tests/unit/test_integrator.cpp).
FirstHalfResult first_half_step(Grains& g, const FirstHalfParams& p, std::vector<real>& wall_history,
                                std::span<const real> x0, std::span<const real> z0, std::span<const real> limit2);

}  // namespace ripples
