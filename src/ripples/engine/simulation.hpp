// The state of a running simulation and its time step.
//
// One step (velocity Verlet):
//   first_half_step: kick(dt/2), drift(dt), the rebuild check, the loads reset to gravity and the
//   floor contacts, in one pass -> [rebuild neighbour list if a grain moved > its skin/2; before it,
//   every params.sort_every steps, re-sort the grains by cell, carrying the contact history]
//   -> pair contacts -> [fluid forces] -> kick(dt/2)
//   -> [wind: every n_f steps, average tau_p and Z(x), solve the fluid column]
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "ripples/core/box.hpp"
#include "ripples/core/contact_springs.hpp"
#include "ripples/core/grains.hpp"
#include "ripples/dem/contacts.hpp"
#include "ripples/engine/domain.hpp"
#include "ripples/engine/quiescent_bed.hpp"
#include "ripples/fluid/wind.hpp"
#include "ripples/neighbor/neighbor_list.hpp"
#include "ripples/physics/contact_law.hpp"

namespace ripples {

class StateOut;
class StateIn;

struct SimParams {
  Box box;
  real gravity = 1;
  real dt = 1e-3;
  real skin = 0.2;
  real skin_max = 0, skin_time = 0.05;  // per-grain skins (neighbor.skin_max, skin_time); skin_max <= skin: off
  // Re-sort the grains by cell (NeighborList::spatial_order) at the first neighbour build and then
  // at the first build at least this many steps after the last sort; 0: never (the order given).
  std::uint64_t sort_every = 0;
  ContactParams contact;
  QuiescentParams quiescent;  // holding the deep bed at rest (off by default)
};

// Wall time of each phase of the step, summed over the steps since timing was switched on
// (Simulation::time_phases) [s]. integrate: the first half step in one pass (kick, drift, the
// rebuild check, gravity and the floor contacts: first_half_step) and the second kick; neighbor:
// the rebuilds and the re-sorts; contacts: the grain-grain contacts;
// fluid_forces: drag and Archimedes on every grain; fluid: Wind::end_step (the averages of tau_p
// and Z(x), and the solve every n_f steps); quiescent: the quiescent bed's checks, and the
// rebuilds when grains were held or woken.
struct PhaseTimes {
  double integrate = 0, neighbor = 0, contacts = 0, fluid_forces = 0, fluid = 0, quiescent = 0;
  double total() const { return integrate + neighbor + contacts + fluid_forces + fluid + quiescent; }
};

struct Energy {
  real kinetic = 0;    // translational + rotational
  real potential = 0;  // gravitational, m g z
  real elastic = 0;    // springs of the contacts
  real total() const { return kinetic + potential + elastic; }
};

class Simulation {
 public:
  // springs: the contact history to start from (a saved bed); pairs not in contact are ignored.
  // The forces of the initial state are evaluated without advancing the springs.
  // domain: several ranks (engine/domain.hpp); every rank is handed the same grains and keeps its
  // own. Then energy(), kinetic_energy_per_free_grain(), save_state(), sort_grains() and the
  // wind's measured_tau_p() are collectives (every rank calls them, in the same order);
  // grains() holds the rank's own grains and its ghosts, springs(), last_contacts() and
  // collisions() are the rank's (its pairs with ghosts included, so pairs across a face are on
  // two ranks); the quiescent bed and re-sort listeners are not available
  // (std::invalid_argument, std::logic_error). The domain is the simulation's own: one domain,
  // one simulation.
  Simulation(Grains grains, const SimParams& params, const ContactSprings& springs = {},
             std::shared_ptr<Domain> domain = {});
  // Restores a simulation saved by save_state, bit for bit: stepping it on gives the same numbers
  // as stepping the saved one on would have (at the same thread count). params must be those of
  // the saved run (its dt is checked); wind: the run's wind settings, null for none (must match
  // whether the state has a wind). The collision log is restored by restore_collisions.
  // domain: resumed on several ranks (every rank calls it with the same file). A checkpoint written
  // on as many ranks resumes bit for bit; one written on another number of ranks, or by a serial
  // run, resumes to round-off (the grains re-partitioned from the positions of the last rebuild).
  Simulation(const StateIn& state, const SimParams& params, const WindSettings* wind,
             std::shared_ptr<Domain> domain = {});
  // Grains (every array, the loads of the last step too: the next half-kick uses them), the
  // neighbour list's reference positions (the list is rebuilt from them: the same list, and the
  // same rebuild schedule), the contact history aligned with it, the wall springs, time, step,
  // the last step's contact stats, the collision log and the wind.
  // With a domain, a collective: every rank calls it, rank 0 with the file's StateOut and the
  // others with StateOut::discard(); the file is the serial one (every grain, by id; a serial run
  // resumes it) plus each rank's own part (group "domain").
  void save_state(StateOut& state) const;
  // The collision log of a saved state (a recorder that clears the log when it is constructed is
  // constructed first).
  void restore_collisions(const StateIn& state);

  // Switches the wind on (from the current time); phi_b is the bed volume fraction for Z(x),
  // bed_surface the height of the bed surface (see Wind).
  void enable_wind(const WindSettings& cfg, real phi_b, real bed_surface);
  const Wind* wind() const { return wind_.get(); }
  Wind* wind() { return wind_.get(); }  // e.g. to change u_* during a run

  void step();
  void run_steps(std::uint64_t n) {
    for (std::uint64_t k = 0; k < n; ++k) step();
  }

  Grains& grains() { return g_; }
  const Grains& grains() const { return g_; }
  const SimParams& params() const { return p_; }
  real time() const { return time_; }
  std::uint64_t step_count() const { return steps_; }
  const NeighborList& neighbors() const { return nl_; }
  const ContactStats& last_contacts() const { return stats_; }
  // The domain decomposition (null on one rank).
  const Domain* domain() const { return domain_.get(); }
  // The quiescent bed (null when params.quiescent is off).
  const QuiescentBed* quiescent() const { return quiet_.get(); }

  // Collision log (transport diagnostics): from now on, grain-grain contacts that begin with a
  // normal approach speed above min_speed are logged by the height of their contact point
  // (ContactWorkspace). collisions() holds one list per thread; clear_collisions() empties them.
  void log_collisions(real min_speed) { workspace_.collision_speed = min_speed; }
  const std::vector<std::vector<real>>& collisions() const { return workspace_.collisions; }
  void clear_collisions() { workspace_.clear_collisions(); }

  // Spatial sorting: the grains' indices change (their ids do not). Whoever keeps per-grain data
  // by index registers here; f(order) is called after each re-sort, grain k now being grain
  // order[k] of before. sort_count() counts the re-sorts since the start of the run.
  void on_reorder(std::function<void(std::span<const std::uint32_t>)> f);
  std::uint64_t sort_count() const { return sorts_; }
  // Re-sorts now and rebuilds the neighbour list (the step does it by itself when a sort is due).
  void sort_grains() { rebuild_neighbors(true); }

  // The current contact history, by grain id (non-zero springs only), the quiescent bed's kept
  // springs included.
  ContactSprings springs() const;

  Energy energy() const;
  real kinetic_energy_per_free_grain() const;

  // The run's state whole, for what records it (the run driver's outputs). One rank: grains(),
  // springs(), the collision log and last_contacts() as they are. With a domain, collectives, and
  // the result is on rank 0 only (empty, or zero, on the others): every rank's owned grains in id
  // order; the springs, each pair once; the collision logs of every rank (each collision once) in
  // rank order; the contacts summed and the largest overlap.
  Grains gathered_grains() const;
  ContactSprings gathered_springs() const;
  std::vector<real> gathered_collisions() const;
  ContactStats gathered_contacts() const;

  // Phase timing (benchmarks): off by default; on, each step reads the clock six or seven times
  // (~0.1 us in all against >= 50 us for a step of 2,000 grains).
  void time_phases(bool on) {
    timing_ = on;
    phases_ = {};
  }
  const PhaseTimes& phase_times() const { return phases_; }
  // Heap memory held by the grains, the neighbour list, the contact history, the sorting and
  // thread buffers (capacities; not the wind's column, O(N_z), nor the recorders).
  std::size_t memory_bytes() const;

 private:
  void compute_forces(real spring_dt);  // contact_forces, then the fluid forces
  void contact_forces(real spring_dt);  // gravity, floor and grain-grain contacts
  void pair_forces(const ContactStats& floor, real spring_dt);  // grain-grain contacts; stats_ with floor's
  template <class Lap>
  void advance(Lap&& lap);  // the step, with lap(&PhaseTimes::phase) after each phase
  // The list (its reference positions are what save_state saves); re-sorts first if sort or if due.
  void rebuild_neighbors(bool sort = false);
  void rebuild_distributed(bool sort);  // the same with a domain: migrate, re-sort, ghosts, build
  bool sort_due() const { return p_.sort_every > 0 && (sorts_ == 0 || steps_ - last_sort_step_ >= p_.sort_every); }
  void reorder_grains();  // the sort itself: grains, history, wall springs, listeners
  real kinetic_energy_of(std::size_t i) const;  // free grain i, translation and rotation
  void import_springs(const ContactSprings& springs);
  static void place_springs(const NeighborList& nl, std::span<const std::uint64_t> ids, const ContactSprings& springs,
                            std::vector<real>& history, std::vector<real>& wall);
  void save_distributed(StateOut& s) const;  // engine/simulation_distributed.cpp
  ContactSprings gathered_pair_springs() const;  // (on rank 0; grain-grain only)
  void restore_distributed(const StateIn& s, const WindSettings* wind);
  void quiescent_step();  // marks grains to hold and to wake (QuiescentBed::after_forces)
  void rebuild_in_step(ContactStats& floor);  // the rebuild of a step; holds and wakes the marked grains

  Grains g_;
  SimParams p_;
  NeighborList nl_;
  std::vector<real> history_;       // tangential springs of the pairs in nl_
  std::vector<real> wall_history_;  // tangential springs with the floor wall, one per grain
  std::unique_ptr<Wind> wind_;     // null: no fluid
  std::unique_ptr<QuiescentBed> quiet_;  // null: every grain integrated
  std::shared_ptr<Domain> domain_;      // null: one rank
  ContactWorkspace workspace_;     // per-thread force buffers, reused every step
  ContactStats stats_;
  real time_ = 0;
  std::uint64_t steps_ = 0;
  // Spatial sorting: count, step of the last one, and reused buffers.
  std::uint64_t sorts_ = 0, last_sort_step_ = 0;
  std::vector<std::uint32_t> order_, new_index_;
  Grains::Scratch scratch_;
  std::vector<std::function<void(std::span<const std::uint32_t>)>> reorder_listeners_;
  bool timing_ = false;
  PhaseTimes phases_;
};

}  // namespace ripples
