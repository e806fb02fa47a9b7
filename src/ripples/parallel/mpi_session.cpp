#include "ripples/parallel/mpi_session.hpp"

#include <cstdlib>

#if RIPPLES_WITH_MPI
#include <mpi.h>

#include "ripples/parallel/slab_domain.hpp"
#endif

namespace ripples {

#if RIPPLES_WITH_MPI
namespace {
bool mpi_running() {
  int started = 0, finalized = 0;
  MPI_Initialized(&started);
  MPI_Finalized(&finalized);
  return started && !finalized;
}

// Started by mpirun or srun: their launchers set one of these (OpenMPI, PMI, PMIx). Without one
// MPI is not started at all: a serial ripples has no MPI start-up, and the processes that
// sweeps start are plain processes.
constexpr const char* kLauncherVariables[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"};
bool launched_by_mpirun() {
  for (const char* v : kLauncherVariables)
    if (std::getenv(v)) return true;
  return false;
}
}  // namespace

bool built_with_mpi() { return true; }

MpiSession::MpiSession(int& argc, char**& argv) {
  if (mpi_running() || !launched_by_mpirun()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  // The processes a sweep starts are plain processes: without these they do not start MPI with
  // this one's identity.
  for (const char* v : kLauncherVariables) ::unsetenv(v);
}

MpiSession::~MpiSession() {
  if (mpi_running()) MPI_Finalize();
}

int world_size() {
  if (!mpi_running()) return 1;
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

int world_rank() {
  if (!mpi_running()) return 0;
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

void abort_all(int code) {
  if (mpi_running()) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

std::shared_ptr<Domain> make_domain() {
  if (world_size() == 1) return nullptr;
  return std::make_shared<SlabDomain>(MPI_COMM_WORLD);
}

#else  // one rank

bool built_with_mpi() { return false; }
MpiSession::MpiSession(int&, char**&) {}
MpiSession::~MpiSession() = default;
int world_size() { return 1; }
int world_rank() { return 0; }
void abort_all(int code) { std::exit(code); }
std::shared_ptr<Domain> make_domain() { return nullptr; }

#endif

}  // namespace ripples
