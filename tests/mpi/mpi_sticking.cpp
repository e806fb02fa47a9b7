// Sticking contacts carried across slab faces (run under `mpirun -np N`, N = 1..4). Sixteen
// triangles of three grains (two on the flat floor, one on top) slide along x at 2 sqrt(g d) and
// slow down on the floor's friction: their contacts stick and their springs grow while the
// triangles creep towards and across the slab faces. A rank sees such a pair only once both of
// its grains are near its face, later than the contact began; when a grain of it moves in, the
// spring must come with it. Checked against the serial run after 8000 steps (4 sqrt(d/g), when they have come to rest): every
// spring of a pair with an owned grain, by id, and the grains' motion, each within
// kRoundOffFactor times the yardstick of tests/mpi/mpi_trajectories.cpp (the serial run against
// itself with the grains in the reverse order). A lost spring is off by its whole value
// (1e-5 to 1e-3 d here), the yardstick is of order 1e-13.
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include <mpi.h>

#include "mpi_case.hpp"
#include "ripples/parallel/mpi_session.hpp"
#include "ripples/parallel/slab_domain.hpp"

using namespace ripples;
using namespace ripples::mpi_test;

namespace {

constexpr double kRoundOffFactor = 10;
constexpr std::uint64_t kSteps = 8000;

Case triangles(bool reversed) {
  Case c;
  c.params.box.lx = 48;
  c.params.box.height = 40;
  c.params.dt = 5e-4;
  c.params.skin = 0.2;
  Grains g;
  const double h = std::sqrt(3.0) / 2 - 1e-4;  // the top grain resting on the two (a slight overlap)
  for (int m = 0; m < 16; ++m) {
    const double x0 = 0.25 + 3 * m;
    g.add(1, x0, 0.5, 2, 0);
    g.add(1, x0 + 1, 0.5, 2, 0);
    g.add(1, x0 + 0.5, 0.5 + h, 2, 0);
  }
  for (std::size_t i = 0; i < g.size(); ++i) g.id[i] = i;
  if (reversed) reverse_order(g);
  c.grains = std::move(g);
  return c;
}

std::uint64_t key(std::uint64_t a, std::uint64_t b) { return a < b ? (a << 32 | b) : (b << 32 | a); }

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv);
  const int rank = world_rank(), size = world_size();
  bool ok = true;
  const Case c = triangles(false);
  Simulation serial(c.grains, c.params), reversed(triangles(true).grains, c.params);
  Simulation decomposed(c.grains, c.params, {}, make_domain());
  serial.run_steps(kSteps);
  reversed.run_steps(kSteps);
  decomposed.run_steps(kSteps);
  const real lx = c.params.box.lx;
  const double yardstick = largest_difference(by_id(serial.grains()), by_id(reversed.grains()), lx);
  const double allowed = kRoundOffFactor * std::max(yardstick, 1e-15);
  const double motion = largest_difference(by_id(serial.grains()), all_grains(decomposed), lx);

  // The springs by pair.
  std::unordered_map<std::uint64_t, real> reference;
  const ContactSprings s = serial.springs();
  for (std::size_t k = 0; k < s.spring.size(); ++k) reference[key(s.id_a[k], s.id_b[k])] = s.spring[k];
  double worst = 0, largest = 0;
  const Grains& g = decomposed.grains();
  std::unordered_map<std::uint64_t, bool> owned;
  for (std::size_t i = 0; i < g.owned(); ++i) owned[g.id[i]] = true;
  const ContactSprings d = decomposed.springs();
  std::size_t checked = 0;
  for (std::size_t k = 0; k < d.spring.size(); ++k) {
    if (!owned.count(d.id_a[k]) && !owned.count(d.id_b[k])) continue;  // a ghost pair: not this rank's
    const auto it = reference.find(key(d.id_a[k], d.id_b[k]));
    const real ref = it == reference.end() ? 0 : it->second;
    worst = std::max(worst, std::fabs(static_cast<double>(d.spring[k] - ref)));
    largest = std::max(largest, std::fabs(static_cast<double>(ref)));
    ++checked;
  }
  std::uint64_t crossed = 0;
  if (auto* slabs = dynamic_cast<const SlabDomain*>(decomposed.domain())) crossed = slabs->traffic().from_left;
  if (!(worst <= allowed)) {
    std::fprintf(stderr, "rank %d of %d: a spring differs from the serial run's by %.3g (springs up to %.3g)\n", rank, size,
                 worst, largest);
    ok = false;
  }
  if (!(motion <= allowed)) {
    std::fprintf(stderr, "rank %d of %d: the grains differ from the serial run by %.3g\n", rank, size, motion);
    ok = false;
  }
  if (size > 1 && crossed == 0) {
    std::fprintf(stderr, "rank %d of %d: no triangle crossed into this rank's slab\n", rank, size);
    ok = false;
  }
  int all_ok = ok ? 1 : 0;
  if (size > 1) MPI_Allreduce(MPI_IN_PLACE, &all_ok, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
  if (rank == 0)
    std::printf("%d ranks: %zu springs of rank 0 checked (up to %.3g d), the largest difference %.3g, the grains' %.3g; "
                "yardstick %.3g, allowed %.3g; %llu grains came into rank 0: %s\n",
                size, checked, largest, worst, motion, yardstick, allowed, static_cast<unsigned long long>(crossed),
                all_ok ? "passed" : "FAILED");
  return all_ok ? 0 : 1;
}
