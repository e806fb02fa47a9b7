// Updaters of the velocity-Verlet (kick-drift-kick) scheme, symplectic for conservative forces:
//   v += (dt/2) F/m, omega += (dt/2) T/I      (kick)
//   x += dt v, wrapped into [0, Lx); reflected at the top wall z = H     (drift)
//   forces at the new positions, then a second kick.
// Fixed grains have zero inverse mass and inertia and never move.
#pragma once

#include "ripples/core/grains.hpp"

namespace ripples {

void kick(Grains& g, real half_dt);
void drift(Grains& g, real dt, real lx, real height);
// Zeroes the loads and applies gravity g (along -z) to every free grain.
void reset_forces(Grains& g, real gravity);

}  // namespace ripples
