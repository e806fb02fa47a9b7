// Numerical faults of a running simulation (docs/restart.md): overlaps beyond a bound, NaN or Inf
// in the grain state, grains out of the box, a change in the number or volume of the grains.
//
// The largest overlap of every step is already known (the contact loop returns it), so the bound
// on it costs one comparison a step; when it is exceeded the neighbour list is scanned for the
// pair. The scans of the grain arrays (finite values, inside the box, count and volume) run every
// checks.interval steps and before every checkpoint, so that no checkpoint ever holds a fault.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "ripples/config/config.hpp"
#include "ripples/core/grains.hpp"
#include "ripples/neighbor/neighbor_list.hpp"
#include "ripples/setup/params.hpp"

namespace ripples {

class Simulation;

// The run stops on it with exit code 3; the message names the grain, the time, the step, the
// quantity and the likely cause.
struct NumericalFault : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What a scan found: the grain (its id) and what is wrong with it, in words.
struct Fault {
  enum Kind { non_finite, outside, overlap, count, volume } kind;
  std::uint64_t id = 0;  // the grain (for an overlap, the first of the two)
  std::string what;      // "grain id 12 (x = 3.1, z = 5.2): vx = nan"
};

// The first grain with a non-finite position, velocity, spin or load.
std::optional<Fault> find_non_finite(const Grains& g);
// The first free grain outside the box: x not in [0, lx), z below 0 (under the floor) or above
// height (through the top wall).
std::optional<Fault> find_outside(const Grains& g, real lx, real height);
// The first free grain whose next step (half kick, then drift) would move it along x by the
// length of the box or more: wrap() brings x back from one box length only.
std::optional<Fault> find_box_crossing(const Grains& g, real dt, real lx);
// The largest overlap among the pairs of the neighbour list and with the floor wall, if it is
// above bound.
std::optional<Fault> find_overlap(const Grains& g, const NeighborList& nl, real lx, real bound);
// The number of grains and their total volume against those at the start; the volume sum is
// recomputed in the same order, so any change at all is a fault.
std::optional<Fault> find_count_change(const Grains& g, std::size_t count0, real volume0);
real total_volume(const Grains& g);  // sum of (pi/6) D^3

// The likely cause of a fault, from the time step against the contact time: "the time step is
// too large for the stiffness: dt = ..., t_c = ...; lower time.dt or raise time.steps_per_contact"
// when dt > t_c / 10, else what else to look at.
std::string likely_cause(const Fault& f, real dt, real t_contact);

class FaultChecker {
 public:
  // The reference count and volume are those of sim now (the start of the run, or the state of a
  // checkpoint, which was checked when it was written). With a domain it checks the rank's own
  // grains and ghosts, and not their count.
  FaultChecker(const Config& cfg, const Simulation& sim);
  // After every step: the overlap bound (O(1)); every checks.interval steps, scan().
  void after_step(const Simulation& sim);
  // The scans of the grain arrays now (the overlap is checked after every step); throws
  // NumericalFault.
  void scan(const Simulation& sim);
  // The first fault of the scans or of an overlap scan of the neighbour list, if any (to explain
  // another failure).
  std::optional<Fault> find(const Simulation& sim) const;
  // The largest overlap seen after any step so far (for the end-of-run line).
  real max_overlap_seen() const { return max_seen_; }
  real max_overlap_time() const { return max_seen_time_; }
  // Throws NumericalFault for f, with `context` appended (a failure it explains).
  [[noreturn]] void fail(const Simulation& sim, const Fault& f, const std::string& context = "") const;

 private:
  std::optional<Fault> find_in_arrays(const Simulation& sim) const;
  ChecksConfig cfg_;
  real lx_, height_, t_contact_;
  std::size_t count0_;
  real volume0_;
  real max_seen_ = 0, max_seen_time_ = 0;
};

}  // namespace ripples
