// Checkpoints of the slab decomposition (run under `mpirun -np N`, N = 1..4): a run on N ranks
// saved half way and resumed
//   - on the same N ranks goes on bit for bit;
//   - serially, and on M = 2 and 3 ranks (sub-communicators of the N, where M < N), goes on to
//     round-off: within kRoundOffFactor times the yardstick of tests/mpi/mpi_trajectories.cpp
//     (the serial run against the serial run with its grains reversed, over the same steps);
// and a serial run's checkpoint resumed on N ranks goes on to round-off as well.
#include <cstdio>
#include <string>

#include <fmt/format.h>
#include <mpi.h>

#include "mpi_case.hpp"
#include "ripples/io/checkpoint.hpp"
#include "ripples/parallel/mpi_session.hpp"
#include "ripples/parallel/slab_domain.hpp"

using namespace ripples;
using namespace ripples::mpi_test;

namespace {

constexpr double kRoundOffFactor = 10;
// (1503: between two fluid solves, n_f = 10, so that the wind's sums since the last one are saved)
constexpr std::uint64_t kBefore = 1503, kAfter = 1497;

// Saves sim (a collective with a domain): rank 0 writes path.
void save(const Simulation& sim, const std::string& path, int rank) {
  if (rank == 0) {
    CheckpointWriter w(path);
    StateOut root = w.root();
    StateOut s = root.group("simulation");
    sim.save_state(s);
    w.commit();
  } else {
    StateOut s = StateOut::discard();
    sim.save_state(s);
  }
}

Simulation resume(const Case& c, const std::string& path, std::shared_ptr<Domain> domain) {
  CheckpointReader r(path);
  return Simulation(r.root().group("simulation"), c.params, &c.wind, std::move(domain));
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv);
  const int rank = world_rank(), size = world_size();
  const std::string dir = argc > 1 ? argv[1] : ".";
  const std::string path = fmt::format("{}/mpi_restart_np{}.h5", dir, size);
  const std::string serial_path = fmt::format("{}/mpi_restart_serial_np{}.h5", dir, size);
  bool ok = true;
  auto fail = [&](const std::string& what, double value) {
    std::fprintf(stderr, "rank %d of %d: %s (%.3g)\n", rank, size, what.c_str(), value);
    ok = false;
  };
  Case c = make_case(false);
  c.params.sort_every = 500;
  const real lx = c.params.box.lx;

  // The yardstick over the resumed steps (see mpi_trajectories.cpp).
  double yardstick = 0;
  {
    Simulation a = start(c, nullptr), b = start(make_case(true), nullptr);
    a.run_steps(kBefore + kAfter);
    b.run_steps(kBefore + kAfter);
    yardstick = largest_difference(by_id(a.grains()), by_id(b.grains()), lx);
  }
  const double allowed = kRoundOffFactor * yardstick;

  // The run on N ranks, saved half way, and on to the end.
  Simulation run = start(c, make_domain());
  run.run_steps(kBefore);
  save(run, path, rank);
  run.run_steps(kAfter);
  const Grains end = all_grains(run);

  {  // on the same ranks: bit for bit
    Simulation again = resume(c, path, make_domain());
    again.run_steps(kAfter);
    const Grains e = all_grains(again);
    if (size > 1 && !identical(e, end)) fail("resumed on as many ranks, not bit for bit", largest_difference(e, end, lx));
    if (size == 1 && !identical(e, end)) fail("resumed serially, not bit for bit", largest_difference(e, end, lx));
  }
  {  // serially, on every rank
    Simulation serial = resume(c, path, nullptr);
    serial.run_steps(kAfter);
    const double d = largest_difference(by_id(serial.grains()), end, lx);
    if (!(d <= allowed || (size == 1 && d == 0))) fail("resumed serially, beyond round-off", d);
    if (rank == 0) std::printf("  serial resume: %.3g\n", d);
  }
  for (int m = 2; m < size; ++m) {  // on fewer ranks
    MPI_Comm sub;
    MPI_Comm_split(MPI_COMM_WORLD, rank < m ? 0 : MPI_UNDEFINED, rank, &sub);
    if (rank < m) {
      Simulation fewer = resume(c, path, std::make_shared<SlabDomain>(sub));
      fewer.run_steps(kAfter);
      const Grains e = all_grains(fewer);
      const double d = largest_difference(e, end, lx);
      if (e.size() != end.size() || !(d <= allowed)) fail(fmt::format("resumed on {} ranks, beyond round-off", m), d);
      if (rank == 0) std::printf("  resume on %d ranks: %.3g\n", m, d);
      MPI_Comm_free(&sub);
    }
    MPI_Barrier(MPI_COMM_WORLD);
  }
  {  // a serial run's checkpoint on N ranks
    Simulation serial = start(c, nullptr);
    serial.run_steps(kBefore);
    if (rank == 0) save(serial, serial_path, 0);
    if (size > 1) MPI_Barrier(MPI_COMM_WORLD);
    serial.run_steps(kAfter);
    Simulation many = resume(c, serial_path, make_domain());
    many.run_steps(kAfter);
    const double d = largest_difference(all_grains(many), by_id(serial.grains()), lx);
    if (!(d <= allowed || (size == 1 && d == 0))) fail("a serial checkpoint resumed on N ranks, beyond round-off", d);
    if (rank == 0) std::printf("  serial checkpoint on %d ranks: %.3g\n", size, d);
  }
  int all_ok = ok ? 1 : 0;
  if (size > 1) MPI_Allreduce(MPI_IN_PLACE, &all_ok, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
  if (rank == 0)
    std::printf("%d ranks: checkpoint at step %llu, %llu steps on; yardstick %.3g, allowed %.3g: %s\n", size,
                static_cast<unsigned long long>(kBefore), static_cast<unsigned long long>(kAfter), yardstick, allowed,
                all_ok ? "passed" : "FAILED");
  return all_ok ? 0 : 1;
}
