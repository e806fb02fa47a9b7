// How a Simulation shares its grains with other ranks: the interface a domain decomposition
// (parallel/slab_domain) implements. One rank has none: the simulation holds every grain.
//
// With a domain, each rank owns the grains of its part of the box and holds, after them, ghost
// copies of the other ranks' grains within the interaction range of its part (Grains::ghosts).
// The step integrates and drives the owned grains only; a pair of an owned grain and a ghost is
// computed on both ranks, each keeping the load on its own grain, so no load is sent back. The
// contact history of such a pair is kept on both ranks and advanced alike, to round-off (the
// scalar tangential spring of a 2D pair does not depend on which grain is first); a grain that
// moves to another rank takes its springs along (migrate).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "ripples/core/contact_springs.hpp"
#include "ripples/core/grains.hpp"

namespace ripples {

class Domain {
 public:
  virtual ~Domain() = default;

  // The part of the box a grain must be within of a rank's part to be its ghost (the largest
  // contact range plus the largest skin) and the box length; called once, before migrate.
  virtual void configure(real lx, real halo) = 0;
  // The grains a rank owns, by id; wall: the floor springs, one per grain, moved with them.
  // The first call is handed every grain (the same on every rank) and keeps this rank's; later
  // calls, at each neighbour rebuild, send the owned grains that left this rank's part to their
  // new owners and append those that came in. The ghosts are dropped. new_index[i] is where
  // local grain i of before is now (NeighborList::kDropped: gone), for the contact history.
  // leaving: the springs of the pairs of the grains that leave (by id, from leaves()); each goes
  // with its grain, and arrived gets those that came with the grains that came in. The new
  // owner may hold a pair of an arriving grain already, but not always with its history: it
  // sees the pair only since both grains came within the halo of its part, while the contact
  // may be older (a sticking contact creeping towards the face); the sender's spring is the
  // pair's own and replaces it.
  virtual void migrate(Grains& g, std::vector<real>& wall, std::vector<std::uint32_t>& new_index,
                       const ContactSprings& leaving, ContactSprings& arrived) = 0;
  // At each neighbour rebuild, before leaves() and migrate (a collective): the parts may be moved
  // so that the ranks own about as many grains as the bed changes (g: this rank's grains).
  virtual void rebalance(const Grains& g) = 0;
  // Whether an owned grain at x leaves this rank's part at the next migrate.
  virtual bool leaves(real x) const = 0;
  // Appends the ghosts (the other ranks' grains within the halo of this rank's part, as they are
  // now) and points new_index at those of them that were here before.
  virtual void add_ghosts(Grains& g, std::vector<real>& wall, std::vector<std::uint32_t>& new_index) = 0;
  // Every step without a rebuild: the ghosts' positions, velocities and spins from their owners.
  virtual void update_ghosts(Grains& g) = 0;

  // Collectives: every rank calls them in the same order.
  virtual bool any(bool local) = 0;       // true on every rank if true on one
  virtual real max(real local) = 0;       // the largest over the ranks
  virtual void sum(std::span<real> v) = 0;  // in place, the same bits on every rank
  // Every rank's owned grains, sorted by id (on every rank).
  virtual Grains gather(const Grains& g) const = 0;
  // The same on rank 0 only (no grains on the others), in one message a rank.
  virtual Grains gather_grains_to_root(const Grains& g) const = 0;
  // Every rank's values, concatenated in rank order, on rank 0 (empty on the others).
  virtual std::vector<real> gather_to_root(std::span<const real> v) const = 0;
  virtual std::vector<std::uint64_t> gather_to_root(std::span<const std::uint64_t> v) const = 0;

  // A checkpoint (Simulation::save_state): the domain's own state on this rank (its part of the
  // box, which of its grains are whose ghosts) as numbers, appended to counts and values, so
  // that a run resumed on as many ranks goes on bit for bit; import_state reads them back from
  // the front of the spans and returns how many of each it used.
  virtual void export_state(std::vector<std::uint64_t>& counts, std::vector<real>& values) const = 0;
  struct Used {
    std::size_t counts = 0, values = 0;
  };
  virtual Used import_state(std::span<const std::uint64_t> counts, std::span<const real> values) = 0;
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  // Wall time this rank has spent in the exchanges and the collectives so far [s].
  virtual double communication_seconds() const = 0;
};

}  // namespace ripples
