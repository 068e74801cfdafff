// The checkpoint files' plugin (hdf5_checkpoint_file.cpp, built as libpipelay_checkpoints.so): its
// two entry points, which checkpoint_file.cpp looks up (plugins/plugin_library.h). Loading it
// loads HDF5 and its 30-odd libraries, some 20 ms: a run pays that on the checkpoints' thread.
#pragma once

#include <string>

#include "restart/checkpoint_file.h"

namespace pipelay {

using WriteCheckpointEntry = void (*)(const std::string& path, const Checkpoint& checkpoint);
using ReadCheckpointEntry = void (*)(const std::string& path, Checkpoint& checkpoint);
constexpr const char* kCheckpointPlugin = "libpipelay_checkpoints.so";
constexpr const char* kWriteCheckpointEntry = "pipelay_write_checkpoint";
constexpr const char* kReadCheckpointEntry = "pipelay_read_checkpoint";

}  // namespace pipelay

// The entry points, defined by the plugin.
extern "C" void pipelay_write_checkpoint(const std::string& path, const pipelay::Checkpoint& checkpoint);
extern "C" void pipelay_read_checkpoint(const std::string& path, pipelay::Checkpoint& checkpoint);
