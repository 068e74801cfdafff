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

namespace {

// The plugin's entry point `name` (Entry: the type of its declaration in checkpoint_plugin.h); a
// plugin that cannot be loaded is a CheckpointError saying what the checkpoint was for.
template <class Entry>
Entry* entryPoint(const char* name, const std::string& what) {
  try {
    return reinterpret_cast<Entry*>(pluginSymbol(kCheckpointPlugin, name));
  } catch (const std::runtime_error& e) {
    throw CheckpointError(what + ": " + e.what());
  }
}

}  // namespace

void findCheckpointFiles() {
  try {
    pluginPath(kCheckpointPlugin);
  } catch (const std::runtime_error& e) {
    throw CheckpointError(std::string("checkpoints: ") + e.what());
  }
}

void loadCheckpointFiles() {
  entryPoint<decltype(pipelay_open_checkpoint_files)>("pipelay_open_checkpoint_files",
                                                      "checkpoints")();
}

void writeCheckpoint(const std::string& path, const Checkpoint& checkpoint) {
  entryPoint<decltype(pipelay_write_checkpoint)>("pipelay_write_checkpoint",
                                                 "cannot write checkpoint '" + path + "'")(path, checkpoint);
}

Checkpoint readCheckpoint(const std::string& path) {
  Checkpoint checkpoint;
  entryPoint<decltype(pipelay_read_checkpoint)>("pipelay_read_checkpoint",
                                                "cannot read checkpoint '" + path + "'")(path, checkpoint);
  return checkpoint;
}

}  // namespace pipelay
