// MPI for the process: started when ripples is built with MPI, one rank otherwise.
//
// `ripples` built with MPI runs serially when started without mpirun (MPI gives one rank), and on
// N ranks under `mpirun -np N`. Every MPI call is made by the thread that started MPI, outside
// the OpenMP regions (MPI_THREAD_FUNNELED).
#pragma once

#include <memory>

#include "ripples/core/real.hpp"
#include "ripples/engine/domain.hpp"

namespace ripples {

// Whether this build has MPI (RIPPLES_MPI).
bool built_with_mpi();

// Starts MPI (once per process; MPI_Finalize at destruction) when the process was started by
// mpirun or srun; otherwise, and without MPI built in, nothing: one rank.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

// The ranks of MPI_COMM_WORLD (1 and 0 without MPI, or before MPI is started).
int world_size();
int world_rank();
// Stops every rank with exit code code (MPI_Abort; std::exit without MPI): for a fault on one
// rank that the others cannot see, so that they do not wait for it for ever.
[[noreturn]] void abort_all(int code);

// A slab decomposition along x over every rank (parallel/slab_domain.hpp); null on one rank.
std::shared_ptr<Domain> make_domain();

}  // namespace ripples
