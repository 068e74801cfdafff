// MPI/Kokkos session and small collective helpers (see parallel.h).
#include "solver/parallel.h"

#include <mpi.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

#include <Tpetra_Core.hpp>

namespace pipelay {
namespace {

// The header keeps ParallelSession free of Trilinos types, so the guard lives here. Only one session
// may exist at a time.
std::unique_ptr<Tpetra::ScopeGuard>& scopeGuard() {
  static std::unique_ptr<Tpetra::ScopeGuard> guard;
  return guard;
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
  if (scopeGuard()) throw std::logic_error("pipelay::ParallelSession: only one session may exist");
  // Not started by mpirun: Open MPI's singleton start-up is ~10x faster with these settings
  // (trilinos-debian.md). Do not override anything the user has set explicitly.
  if (std::getenv("OMPI_COMM_WORLD_SIZE") == nullptr) {
    setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
    setenv("OMPI_MCA_pml", "ob1", 0);
    // Isolated singletons of one user share a session directory (<tmp>/ompi.<host>.<uid>/jf.0):
    // one process finishing removes it while another creates its own in it, whose MPI_Init then
    // fails ("A call to mkdir was unable to create the desired directory", open-mpi/ompi#8510;
    // seen under ctest -j2). A base directory per process keeps them apart.
    if (std::getenv("OMPI_MCA_orte_tmpdir_base") == nullptr) {
      std::error_code error;
      const std::filesystem::path base =
          std::filesystem::temp_directory_path(error) / ("pipelay-mpi." + std::to_string(getpid()));
      std::filesystem::create_directories(base, error);
      if (!error) {
        sessionDirectory_ = base.string();
        setenv("OMPI_MCA_orte_tmpdir_base", sessionDirectory_.c_str(), 1);
      }
    }
  }
  scopeGuard() = std::make_unique<Tpetra::ScopeGuard>(argc, argv);
  singleRankSession() = mpiSize() == 1;
}

ParallelSession::~ParallelSession() {
  singleRankSession() = false;
  scopeGuard().reset();  // MPI_Finalize
  std::error_code ignored;
  if (!sessionDirectory_.empty()) std::filesystem::remove_all(sessionDirectory_, ignored);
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
