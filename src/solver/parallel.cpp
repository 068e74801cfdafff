// MPI/Kokkos session and small collective helpers (see parallel.h).
#include "solver/parallel.h"

#include <mpi.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>

#include <Kokkos_Core.hpp>
#include <Tpetra_Core.hpp>

namespace pipelay {
namespace {

// The header keeps ParallelSession free of Trilinos types, so the guard lives here. Only one session
// may exist at a time.
std::unique_ptr<Tpetra::ScopeGuard>& scopeGuard() {
  static std::unique_ptr<Tpetra::ScopeGuard> guard;
  return guard;
}

// Kokkos alone, for a process that runs without MPI.
std::unique_ptr<Kokkos::ScopeGuard>& kokkosGuard() {
  static std::unique_ptr<Kokkos::ScopeGuard> guard;
  return guard;
}

// Started by mpirun (Open MPI's, or a PMI/PMIx launcher's): these are in every rank's environment.
bool startedByLauncher() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}

bool mpiActive() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  return initialized && !finalized;
}

// True while a ParallelSession runs on a one-rank world: the sums and maxima then need no
// MPI_Allreduce, which costs ~400 instructions even alone, several times per Newton iteration.
bool& singleRankSession() {
  static bool single = false;
  return single;
}

}  // namespace

ParallelSession::ParallelSession(int* argc, char*** argv) {
  if (scopeGuard() || kokkosGuard())
    throw std::logic_error("pipelay::ParallelSession: only one session may exist");
  if (startedByLauncher()) {
    scopeGuard() = std::make_unique<Tpetra::ScopeGuard>(argc, argv);  // MPI_Init and Kokkos
  } else {
    // A process on its own runs without MPI: Tpetra's default communicator is then a serial one
    // (Tpetra::getDefaultComm), and the helpers below do not call MPI. A singleton MPI_Init took
    // 40 ms of the 120 ms start-up even with Open MPI's fast singleton settings.
    kokkosGuard() = std::make_unique<Kokkos::ScopeGuard>(*argc, *argv);
  }
  singleRankSession() = mpiSize() == 1;
}

bool mpiRunning() { return mpiActive(); }

ParallelSession::~ParallelSession() {
  singleRankSession() = false;
  scopeGuard().reset();  // MPI_Finalize
  kokkosGuard().reset();
}

void abortAllRanks(int exitCode) {
  if (mpiActive()) MPI_Abort(MPI_COMM_WORLD, exitCode);
}

int mpiRank() {
  if (!mpiActive()) return 0;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

int mpiSize() {
  if (!mpiActive()) return 1;
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

double globalSum(double local) {
  if (singleRankSession() || !mpiActive()) return local;
  double global = 0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return global;
}

double globalMax(double local) {
  if (singleRankSession() || !mpiActive()) return local;
  double global = 0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return global;
}

std::vector<double> allGather(const std::vector<double>& local) {
  if (!mpiActive()) return local;
  const int size = mpiSize();
  const int count = static_cast<int>(local.size());
  std::vector<int> counts(size), displacements(size);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  int total = 0;
  for (int r = 0; r < size; ++r) {
    displacements[r] = total;
    total += counts[r];
  }
  std::vector<double> global(total);
  MPI_Allgatherv(local.data(), count, MPI_DOUBLE, global.data(), counts.data(), displacements.data(),
                 MPI_DOUBLE, MPI_COMM_WORLD);
  return global;
}

}  // namespace pipelay
