// Compute operations: contact forces between grains and with the flat floor wall at z = 0.
// They read positions and velocities and add to fx, fz, torque; the contact law itself lives in
// physics/contact_law.hpp.
#pragma once

#include <cstdint>
#include <vector>

#include "ripples/core/grains.hpp"
#include "ripples/neighbor/neighbor_list.hpp"
#include "ripples/physics/contact_law.hpp"
#include "ripples/physics/pair_interaction.hpp"

namespace ripples {

struct ContactStats {
  std::size_t contacts = 0;  // pairs (and wall contacts) with overlap > 0 this step
  real max_overlap = 0;      // largest overlap [d]
};

// A pair (k in the neighbour list, under grain i) whose partner lies in another thread's block.
struct ForeignPair {
  std::uint32_t i, k;
};

// Per-thread state of the threaded contact loop, reused every step (no allocation once warm):
// the pairs each thread sets aside for the serial pass (see compute_pair_contacts), and the
// collision log: with collision_speed >= 0, every grain-grain contact that begins (its tangential
// spring was zero: the pair was apart the step before) with a normal approach speed above
// collision_speed appends the height of its contact point to the log of the thread that found it.
// The log grows until its reader clears it (transport diagnostics, P_coll).
struct ContactWorkspace {
  std::vector<std::vector<ForeignPair>> foreign;
  real collision_speed = -1;         // < 0: no collision log
  std::vector<std::vector<real>> collisions;  // per thread: contact-point heights [d]
  void resize(std::size_t threads);
  void clear_collisions() {
    for (auto& c : collisions) c.clear();
  }
};

// Grain-grain contacts over the half neighbour list; history[k] is the tangential spring of pair k.
// dt is the time over which the springs advance (0 re-evaluates the forces of a state as it is).
// With ghosts (several ranks) every pair on the list is computed, but the returned count and the
// collision log take a pair only on the rank that owns its grain of lower id, so that they add up
// over the ranks to the serial run's.
ContactStats compute_pair_contacts(Grains& g, const NeighborList& nl, std::vector<real>& history,
                                   const ContactParams& p, real lx, real dt, ContactWorkspace& ws);

// Contacts with the flat wall z = 0 (the wall has infinite mass and does not move; floor_interaction
// of physics/pair_interaction.hpp). wall_history holds one tangential spring per grain; it is
// reset when the grain leaves the wall (written only when it was not 0 already, so the scan of a
// bed far above the floor writes nothing). Fixed grains never touch it. With ghosts (several
// ranks), the owned grains only.
ContactStats compute_floor_contacts(Grains& g, std::vector<real>& wall_history,
                                    const ContactParams& p, real dt);

}  // namespace ripples
