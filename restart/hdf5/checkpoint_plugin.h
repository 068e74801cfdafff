// The checkpoint files' plugin (hdf5_checkpoint_file.cpp, built as libpipelay_checkpoints.so): its
// entry points, which checkpoint_file.cpp looks up (plugins/plugin_library.h). Loading it loads
// HDF5 and the libraries it brings, some 20 ms.
#pragma once

#include <string>

#include "restart/checkpoint_file.h"

// Defined by the plugin. Open initialises HDF5 (which registers with MPI when MPI runs).
extern "C" void pipelay_open_checkpoint_files();
extern "C" void pipelay_write_checkpoint(const std::string& path, const pipelay::Checkpoint& checkpoint);
extern "C" void pipelay_read_checkpoint(const std::string& path, pipelay::Checkpoint& checkpoint);

namespace pipelay {

constexpr const char* kCheckpointPlugin = "libpipelay_checkpoints.so";

}  // namespace pipelay
