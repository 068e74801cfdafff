// Parts of pipelay built as shared libraries of their own and loaded when first needed: the HDF5
// checkpoint files (restart/) and the Amesos2 and Belos linear solvers (solver/optional/). Linked
// into the program, their libraries (HDF5 with MPI, curl and TLS; Amesos2, Belos, Ifpack2 with
// their third-party solvers: 47 of the program's 86 shared libraries) cost every run about 40 ms
// of relocations before main(), half of its start-up, though the default banded solver needs none
// of the solver ones and the checkpoints are written on a thread of their own (which then pays for
// loading HDF5 while the stages run).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace pipelay {

// The folders a program at `program` (its file) looks for plugins in: its own, then the build
// folder `build` the program was built in, but only when the program lies inside that folder (the
// tests and benchmarks in its subfolders). A program copied out of the build folder takes the
// plugins beside it, never the build's: those may have been rebuilt since, for another layout of
// the types they share with the program.
std::vector<std::filesystem::path> pluginFolders(const std::filesystem::path& program,
                                                 const std::filesystem::path& build);
// Where plugin `library` (a file name such as "libpipelay_checkpoints.so") is, in the running
// program's pluginFolders. Throws std::runtime_error naming the library and the folders when it is
// in none.
std::string pluginPath(const std::string& library);
// The address of `symbol` in plugin `library`, loaded on first use. Thread-safe: two threads may
// load two plugins at once. Throws std::runtime_error naming the library and what failed.
void* pluginSymbol(const std::string& library, const std::string& symbol);

}  // namespace pipelay
