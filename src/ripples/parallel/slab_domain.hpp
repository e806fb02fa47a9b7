// A domain decomposition along x: one slab per MPI rank (engine/domain.hpp says what a domain does).
//
// Rank r owns the grains with bounds()[r] <= x < bounds()[r + 1]; the slabs are chosen from the
// initial grains so that each holds as many grains as the others (and at least twice the halo
// wide), and rebalanced at a neighbour rebuild when a rank owns more than (1 + tolerance) times
// the mean: the faces move towards equal counts (from a histogram of every rank's grains along
// x), each by at most a quarter of the narrower slab beside it, so that a grain only ever moves to
// a neighbour. Its ghosts are the grains of its two neighbours (r - 1 and r + 1, periodic) within
// the halo of its faces, made anew at every neighbour rebuild (when a grain anywhere moved more
// than its skin/2) and updated every step in between; grains that left a slab move to the
// neighbour at the same rebuild, with their floor springs and the springs of their pairs (the new
// rank may have seen a pair only since both its grains came near the face, later than the
// contact began). Positions
// stay wrapped into [0, lx), so a pair across the periodic seam is one like any other.
//
// Messages go to the two neighbours only: four per exchange, of 14 numbers per grain at a rebuild
// and 5 per ghost at the other steps. traffic() counts them.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <mpi.h>

#include "ripples/engine/domain.hpp"

namespace ripples {

class SlabDomain final : public Domain {
 public:
  explicit SlabDomain(MPI_Comm comm);  // a duplicate of comm is used
  ~SlabDomain() override;
  SlabDomain(const SlabDomain&) = delete;
  SlabDomain& operator=(const SlabDomain&) = delete;

  void configure(real lx, real halo) override;
  void rebalance(const Grains& g) override;
  // The imbalance that triggers a rebalance (default 0.05); negative: never.
  void set_rebalance_tolerance(real t) { tolerance_ = t; }
  void migrate(Grains& g, std::vector<real>& wall, std::vector<std::uint32_t>& new_index, const ContactSprings& leaving,
               ContactSprings& arrived) override;
  bool leaves(real x) const override { return distributed_ && owner_of(x) != rank_; }
  void add_ghosts(Grains& g, std::vector<real>& wall, std::vector<std::uint32_t>& new_index) override;
  void update_ghosts(Grains& g) override;
  bool any(bool local) override;
  real max(real local) override;
  void sum(std::span<real> v) override;
  Grains gather(const Grains& g) const override { return gathered(g, true); }
  Grains gather_grains_to_root(const Grains& g) const override { return gathered(g, false); }
  std::vector<real> gather_to_root(std::span<const real> v) const override;
  std::vector<std::uint64_t> gather_to_root(std::span<const std::uint64_t> v) const override;
  void export_state(std::vector<std::uint64_t>& counts, std::vector<real>& values) const override;
  Used import_state(std::span<const std::uint64_t> counts, std::span<const real> values) override;
  int rank() const override { return rank_; }
  int ranks() const override { return size_; }
  double communication_seconds() const override { return traffic_.exchange_seconds + traffic_.collective_seconds; }

  // The slab faces: ranks() + 1 values from 0 to lx (empty before the first migrate).
  const std::vector<real>& bounds() const { return bounds_; }
  // The point-to-point traffic so far: messages sent, bytes sent, the grains that moved in, and the
  // wall time spent in the
  // exchanges (migrate, add_ghosts, update_ghosts) and the collectives.
  struct Traffic {
    std::uint64_t messages = 0, bytes = 0;
    std::uint64_t from_left = 0, from_right = 0;  // grains that moved in from each neighbour's slab
    double exchange_seconds = 0, collective_seconds = 0;
    std::uint64_t rebalances = 0;  // times the faces moved
  };
  const Traffic& traffic() const { return traffic_; }

 private:
  int owner_of(real x) const;
  Grains gathered(const Grains& g, bool everywhere) const;
  void choose_bounds(const Grains& g);
  // Sends to_left and to_right to the neighbours and receives what they sent this way; with
  // known_sizes the receive buffers already have the right sizes (the ghost updates).
  void exchange(bool known_sizes);
  // Which way a departing owned grain at x goes (true: to the right neighbour), checked.
  bool rightwards(real x, std::uint64_t id) const;

  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1, left_ = 0, right_ = 0;
  real lx_ = 0, halo_ = 0, tolerance_ = 0.05;
  std::vector<real> bounds_;
  bool distributed_ = false;
  std::vector<double> to_left_, to_right_, from_left_, from_right_, springs_left_, springs_right_;
  std::vector<std::uint32_t> send_left_, send_right_;  // the owned grains that are ghosts of the neighbours
  std::size_t ghosts_from_left_ = 0, ghosts_from_right_ = 0;
  std::unordered_map<std::uint64_t, std::uint32_t> gone_;  // id -> index before, of the grains that left
  std::vector<std::uint32_t> keep_;
  std::vector<real> sum_buffer_;  // sum: every rank's part, on rank 0
  Grains::Scratch scratch_;
  Traffic traffic_;
};

}  // namespace ripples
