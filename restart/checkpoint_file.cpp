// The checkpoint functions of checkpoint_file.h: the files themselves are the HDF5 plugin's
// (hdf5/hdf5_checkpoint_file.cpp), loaded with the first checkpoint written or read.
#include "restart/checkpoint_file.h"

#include "plugins/plugin_library.h"
#include "restart/fnv1a.h"
#include "restart/hdf5/checkpoint_plugin.h"

namespace pipelay {

std::string fnv1aHex(const void* data, std::size_t size) {
  Fnv1a hash;
  hash.bytes(data, size);
  return hash.hex();
}

std::string fnv1aHex(const std::string& text) { return fnv1aHex(text.data(), text.size()); }

void loadCheckpointFiles() { pluginSymbol(kCheckpointPlugin, kWriteCheckpointEntry); }

void writeCheckpoint(const std::string& path, const Checkpoint& checkpoint) {
  reinterpret_cast<WriteCheckpointEntry>(pluginSymbol(kCheckpointPlugin, kWriteCheckpointEntry))(
      path, checkpoint);
}

Checkpoint readCheckpoint(const std::string& path) {
  Checkpoint checkpoint;
  reinterpret_cast<ReadCheckpointEntry>(pluginSymbol(kCheckpointPlugin, kReadCheckpointEntry))(
      path, checkpoint);
  return checkpoint;
}

}  // namespace pipelay
