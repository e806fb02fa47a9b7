// Failures on several ranks (run under `mpirun -np N`, N = 2..4; tests/CMakeLists.txt):
//   too_many_ranks: a box too short for N slabs is refused on every rank with the same message,
//     naming the most ranks it allows (std::invalid_argument: the caller can report it, nothing
//     hangs: no rank has entered a collective);
//   rank_dies: rank N - 1 stops (abort_all, as the command line does on a fault only it sees) while
//     the others wait in the next ghost exchange: mpirun ends them all with its exit code instead
//     of letting them wait for ever (ctest's timeout would catch a hang).
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include <mpi.h>

#include "mpi_case.hpp"
#include "ripples/parallel/mpi_session.hpp"

using namespace ripples;
using namespace ripples::mpi_test;

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv);
  const int rank = world_rank(), size = world_size();
  const std::string what = argc > 1 ? argv[1] : "";
  if (what == "too_many_ranks") {
    Case c = make_case(false);
    c.params.box.lx = 2.6 * size;  // slabs of 2.6 d: less than twice the range (2 x 1.4 d)
    for (auto& x : c.grains.x) x = std::fmod(x, c.params.box.lx);
    try {
      Simulation sim(c.grains, c.params, {}, make_domain());
      std::fprintf(stderr, "rank %d: a box of %.1f d was accepted on %d ranks\n", rank, c.params.box.lx, size);
      return 1;
    } catch (const std::invalid_argument& e) {
      const bool named = std::strstr(e.what(), "allows at most") != nullptr;
      if (rank == 0) std::printf("refused: %s\n", e.what());
      return named ? 0 : 1;
    }
  }
  if (what == "rank_dies") {
    Simulation sim = start(make_case(false), make_domain());
    sim.run_steps(10);
    if (rank == size - 1) {
      std::fprintf(stderr, "rank %d: stopping with exit code 3\n", rank);
      abort_all(3);
    }
    sim.run_steps(1000000);  // the others wait for it in the next exchange
    std::fprintf(stderr, "rank %d: went on without rank %d\n", rank, size - 1);
    return 1;
  }
  std::fprintf(stderr, "usage: mpi_failures too_many_ranks | rank_dies\n");
  return 2;
}
