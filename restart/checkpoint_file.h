// Checkpoint files: one HDF5 file holding the metadata and the named state arrays a restarted run
// needs (restart/README.md says what goes in and documents the layout). This layer only stores and
// verifies; what the arrays mean is up to the caller.
#pragma once

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace pipelay {

// Everything a checkpoint holds: metadata plus named arrays of doubles and named integers/strings.
// Names are any non-empty byte strings ('/' included: "node/position"); they round-trip exactly.
struct Checkpoint {
  static constexpr int kFormatVersion = 1;
  int formatVersion = kFormatVersion;
  std::string sceneHash;       // hash of the scene text, hex
  std::string stageName;       // stage in progress or just finished
  int stageIndex = 0;
  bool stageFinished = false;  // true: written at the end of stage `stageIndex`
  double time = 0;
  std::map<std::string, long long> integers;          // step counters, cut-backs, ...
  std::map<std::string, std::vector<double>> arrays;  // state arrays: "node/position" etc.
  std::map<std::string, std::string> strings;         // anything textual
};

// Every failure to write or read a checkpoint; the message names the file and what failed.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes crash-safely: to a temporary file ".<name>.<pid>.tmp" in the same folder, which is closed,
// fsync'ed, renamed over `path` and the folder fsync'ed. A previous file at `path` stays intact
// until the rename, and the temporary file is removed if anything fails. Stores the struct as it is
// (formatVersion included). Throws CheckpointError (e.g. for an empty name).
// Serial HDF5 (default file access): call it from one rank only.
void writeCheckpoint(const std::string& path, const Checkpoint& checkpoint);

// Reads and verifies: the file must open as HDF5, have format version kFormatVersion, hold every
// required attribute and group, and its stored checksum must equal the one recomputed over what was
// read. Throws CheckpointError otherwise.
Checkpoint readCheckpoint(const std::string& path);

// The two functions above come from a plugin (restart/hdf5/), which loads HDF5. One thread at a
// time may call them: HDF5 is not thread-safe.
// Loads the plugin and initialises HDF5 now (~20 ms; the first call above would). While MPI runs
// only the main thread may call it: HDF5's initialisation registers with MPI.
void loadCheckpointFiles();
// Throws CheckpointError when the plugin cannot be found (cheap: a run checks before its stages).
void findCheckpointFiles();

// FNV-1a 64-bit over bytes, as 16 lower-case hex digits: the checkpoint checksum, and what callers
// use to hash a scene's text.
std::string fnv1aHex(const void* data, std::size_t size);
std::string fnv1aHex(const std::string& text);

}  // namespace pipelay
