// MPI and Kokkos for the whole process, behind a Trilinos-free header. Create one ParallelSession
// at the top of main() (it owns Tpetra::ScopeGuard, or Kokkos' alone); every solver object must
// die before it.
#pragma once

#include <string>
#include <vector>

namespace pipelay {

class ParallelSession {
 public:
  // MPI (through Tpetra) when started by mpirun; otherwise no MPI at all, Kokkos only: the process
  // is then the only rank.
  ParallelSession(int* argc, char*** argv);
  ~ParallelSession();
  ParallelSession(const ParallelSession&) = delete;
  ParallelSession& operator=(const ParallelSession&) = delete;
};

int mpiRank();
int mpiSize();
// True while this process runs MPI (it was started by mpirun): MPI was initialised for one
// thread, so only the main thread may call it (or call a library that does, such as HDF5).
bool mpiRunning();
double globalSum(double local);
double globalMax(double local);
// Ends every rank at once (MPI_Abort): for an error one rank met alone, where the others would
// otherwise wait for it in the next collective forever. Returns only when not running under MPI.
void abortAllRanks(int exitCode);
// Concatenates every rank's values in rank order (ranks own contiguous ascending chunks).
std::vector<double> allGather(const std::vector<double>& local);

}  // namespace pipelay
