// HDF5 checkpoint files: layout, crash-safe writing and verified reading (see restart/README.md).
// The plugin libpipelay_checkpoints.so (plugins/plugin_library.h): the only code that links HDF5.
#include "restart/checkpoint_file.h"
#include "restart/fnv1a.h"
#include "restart/hdf5/checkpoint_plugin.h"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

namespace pipelay {
namespace {

namespace fs = std::filesystem;

// ---- The checksum --------------------------------------------------------------------------------

// Over the whole content in a fixed order (maps iterate sorted by name). Counts are included so
// that moving an entry from one map to another, or dropping one, changes the checksum.
std::string checksumOf(const Checkpoint& checkpoint) {
  Fnv1a hash;
  hash.i64(checkpoint.formatVersion);
  hash.text(checkpoint.sceneHash);
  hash.text(checkpoint.stageName);
  hash.i64(checkpoint.stageIndex);
  hash.i64(checkpoint.stageFinished ? 1 : 0);
  hash.real(checkpoint.time);
  hash.u64(checkpoint.arrays.size());
  for (const auto& [name, values] : checkpoint.arrays) {
    hash.text(name);
    hash.u64(values.size());
    for (double value : values) hash.real(value);
  }
  hash.u64(checkpoint.integers.size());
  for (const auto& [name, value] : checkpoint.integers) {
    hash.text(name);
    hash.i64(value);
  }
  hash.u64(checkpoint.strings.size());
  for (const auto& [name, value] : checkpoint.strings) {
    hash.text(name);
    hash.text(value);
  }
  return hash.hex();
}

// ---- Names ---------------------------------------------------------------------------------------

// HDF5 link names cannot hold '/' (path separator) or NUL, and "." means the group itself, so names
// are percent-escaped: '%', '/' and bytes below 0x20 become %XX (upper-case hex), and so does a name
// that is just ".". Escaping rather than nested groups lets "node" and "node/x" coexist.
std::string encodeName(const std::string& name) {
  static const char digits[] = "0123456789ABCDEF";
  std::string out;
  for (char c : name) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte == '%' || byte == '/' || byte < 0x20 || name == ".") {
      out += '%';
      out += digits[byte >> 4];
      out += digits[byte & 0xf];
    } else {
      out += c;
    }
  }
  return out;
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// The inverse of encodeName; false for a stored name encodeName could not have produced (so two
// stored names can never decode to the same name).
bool decodeName(const std::string& stored, std::string& name) {
  name.clear();
  for (std::size_t i = 0; i < stored.size(); ++i) {
    if (stored[i] != '%') {
      name += stored[i];
      continue;
    }
    if (i + 2 >= stored.size()) return false;  // needs two hex digits after the '%'
    const int high = hexValue(stored[i + 1]);
    const int low = hexValue(stored[i + 2]);
    if (high < 0 || low < 0) return false;
    name += static_cast<char>(high * 16 + low);
    i += 2;
  }
  return !name.empty() && encodeName(name) == stored;
}

// ---- HDF5 plumbing -------------------------------------------------------------------------------

// Builds the CheckpointError messages: "<prefix>: <what> (<innermost HDF5 error>)". HDF5 clears
// its error stack at the start of every API call, so the detail is that of the call just failed.
class Errors {
 public:
  explicit Errors(std::string prefix) : prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const std::string& what) const {
    std::string detail;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &detail);
    H5Eclear2(H5E_DEFAULT);
    throw CheckpointError(prefix_ + ": " + what + (detail.empty() ? "" : " (" + detail + ")"));
  }
  // Passes an HDF5 result through, failing on a negative one (their common error value).
  template <typename Result>
  Result check(Result result, const std::string& what) const {
    if (result < 0) fail(what);
    return result;
  }

 private:
  static herr_t innermost(unsigned n, const H5E_error2_t* error, void* detail) {
    if (n == 0 && error->desc != nullptr) *static_cast<std::string*>(detail) = error->desc;
    return 0;
  }
  std::string prefix_;
};

// Turns HDF5's automatic error printing off for the lifetime of the object (and restores it): a bad
// file should produce our one message, not a page of HDF5 stack on stderr.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

// Owns one HDF5 identifier and closes it with the matching H5?close, on every path out.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)), closer_(other.closer_) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  ~Handle() { close(); }

  hid_t get() const { return id_; }
  // Closes now; the result matters for the file, whose close flushes everything.
  herr_t close() { return id_ < 0 ? 0 : closer_(std::exchange(id_, -1)); }

 private:
  hid_t id_;
  Closer closer_;
};

// Takes ownership of the identifier a create/open call returned, failing with `what` if it is < 0.
Handle own(hid_t id, Handle::Closer closer, const Errors& errors, const std::string& what) {
  errors.check(id, what);
  return Handle(id, closer);
}

// ---- Writing -------------------------------------------------------------------------------------

// Strings (root attributes and /strings datasets) are fixed-length, NULL-padded HDF5 strings of
// exactly the value's size, so any bytes (NUL included) come back unchanged. HDF5 has no
// zero-length string type, so an empty string is a 1-byte string type on a null dataspace.
Handle stringType(std::size_t size, const Errors& errors) {
  Handle type = own(H5Tcopy(H5T_C_S1), H5Tclose, errors, "copying the string type");
  errors.check(H5Tset_size(type.get(), size == 0 ? 1 : size), "sizing a string type");
  errors.check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "setting string padding");
  return type;
}

Handle stringSpace(const std::string& value, const Errors& errors) {
  return own(H5Screate(value.empty() ? H5S_NULL : H5S_SCALAR), H5Sclose, errors, "creating a dataspace");
}

Handle scalarSpace(const Errors& errors) {
  return own(H5Screate(H5S_SCALAR), H5Sclose, errors, "creating a dataspace");
}

void writeIntAttribute(hid_t object, const char* name, int value, const Errors& errors) {
  const std::string what = std::string("writing attribute ") + name;
  Handle space = scalarSpace(errors);
  Handle attribute = own(H5Acreate2(object, name, H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                         H5Aclose, errors, what);
  errors.check(H5Awrite(attribute.get(), H5T_NATIVE_INT, &value), what);
}

void writeDoubleAttribute(hid_t object, const char* name, double value, const Errors& errors) {
  const std::string what = std::string("writing attribute ") + name;
  Handle space = scalarSpace(errors);
  Handle attribute = own(H5Acreate2(object, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                         H5Aclose, errors, what);
  errors.check(H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, &value), what);
}

void writeStringAttribute(hid_t object, const char* name, const std::string& value, const Errors& errors) {
  const std::string what = std::string("writing attribute ") + name;
  Handle type = stringType(value.size(), errors);
  Handle space = stringSpace(value, errors);
  Handle attribute =
      own(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose, errors, what);
  if (!value.empty()) errors.check(H5Awrite(attribute.get(), type.get(), value.data()), what);
}

// The name as stored, refusing the one kind of name that cannot be stored.
std::string storedName(const std::string& name, const char* group, const Errors& errors) {
  if (name.empty()) errors.fail(std::string("an entry of ") + group + " has an empty name");
  return encodeName(name);
}

void writeArray(hid_t group, const std::string& name, const std::vector<double>& values, const Errors& errors) {
  const std::string stored = storedName(name, "arrays", errors);
  const std::string what = "writing dataset /arrays/" + stored;
  const hsize_t size = values.size();
  Handle space = own(H5Screate_simple(1, &size, nullptr), H5Sclose, errors, what);
  // IEEE little-endian in the file and native doubles in memory: the same format on the hosts we run
  // on, so HDF5 copies the bits without converting them.
  Handle dataset = own(H5Dcreate2(group, stored.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                  H5P_DEFAULT, H5P_DEFAULT),
                       H5Dclose, errors, what);
  // Nothing to write for an empty array (HDF5 refuses a null buffer); its extent says it all.
  if (!values.empty()) {
    errors.check(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
                 what);
  }
}

void writeInteger(hid_t group, const std::string& name, long long value, const Errors& errors) {
  const std::string stored = storedName(name, "integers", errors);
  const std::string what = "writing dataset /integers/" + stored;
  Handle space = scalarSpace(errors);
  Handle dataset = own(H5Dcreate2(group, stored.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT,
                                  H5P_DEFAULT, H5P_DEFAULT),
                       H5Dclose, errors, what);
  errors.check(H5Dwrite(dataset.get(), H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value), what);
}

void writeString(hid_t group, const std::string& name, const std::string& value, const Errors& errors) {
  const std::string stored = storedName(name, "strings", errors);
  const std::string what = "writing dataset /strings/" + stored;
  Handle type = stringType(value.size(), errors);
  Handle space = stringSpace(value, errors);
  Handle dataset = own(H5Dcreate2(group, stored.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                  H5P_DEFAULT, H5P_DEFAULT),
                       H5Dclose, errors, what);
  if (!value.empty()) {
    errors.check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, value.data()), what);
  }
}

Handle createGroup(hid_t file, const char* name, const Errors& errors) {
  return own(H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, errors,
             std::string("creating group ") + name);
}

// Everything inside the file; every handle opened here is closed on return, before the file is.
void writeContents(hid_t file, const Checkpoint& checkpoint, const Errors& errors) {
  writeIntAttribute(file, "format_version", checkpoint.formatVersion, errors);
  writeStringAttribute(file, "scene_hash", checkpoint.sceneHash, errors);
  writeStringAttribute(file, "stage_name", checkpoint.stageName, errors);
  writeIntAttribute(file, "stage_index", checkpoint.stageIndex, errors);
  writeIntAttribute(file, "stage_finished", checkpoint.stageFinished ? 1 : 0, errors);
  writeDoubleAttribute(file, "time", checkpoint.time, errors);
  writeStringAttribute(file, "checksum", checksumOf(checkpoint), errors);

  Handle arrays = createGroup(file, "arrays", errors);
  for (const auto& [name, values] : checkpoint.arrays) writeArray(arrays.get(), name, values, errors);
  Handle integers = createGroup(file, "integers", errors);
  for (const auto& [name, value] : checkpoint.integers) writeInteger(integers.get(), name, value, errors);
  Handle strings = createGroup(file, "strings", errors);
  for (const auto& [name, value] : checkpoint.strings) writeString(strings.get(), name, value, errors);
}

// fsync through a POSIX descriptor: HDF5 has closed the file, but its bytes may still sit in the
// page cache, and a crash after the rename must not leave a renamed but empty or partial file.
void syncPath(const std::string& path, int flags, const Errors& errors, const std::string& what) {
  const int descriptor = ::open(path.c_str(), flags | O_CLOEXEC);
  if (descriptor < 0) errors.fail(what + ": open " + path + ": " + std::strerror(errno));
  const int status = ::fsync(descriptor);
  const int error = errno;
  ::close(descriptor);
  // Some file systems cannot fsync a directory (EINVAL); there is nothing more we can do there.
  if (status != 0 && !(error == EINVAL && (flags & O_DIRECTORY))) {
    errors.fail(what + ": fsync " + path + ": " + std::strerror(error));
  }
}

// Removes the temporary file when writing stops half-way, so failures leave no .tmp behind.
class TemporaryFile {
 public:
  explicit TemporaryFile(std::string path) : path_(std::move(path)) {}
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    if (!path_.empty()) std::remove(path_.c_str());
  }
  const std::string& path() const { return path_; }
  void release() { path_.clear(); }

 private:
  std::string path_;
};

// ---- Reading -------------------------------------------------------------------------------------

// Reads a string stored by stringType/stringSpace, from an attribute or a dataset: `read` reads the
// whole object into a buffer in the given memory type.
template <typename Read>
std::string readString(hid_t type, hid_t space, Read read, const Errors& errors, const std::string& what) {
  if (H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) != 0) {
    errors.fail(what + " is not a fixed-length string");
  }
  const H5S_class_t shape = H5Sget_simple_extent_type(space);
  if (shape == H5S_NULL) return "";
  if (shape != H5S_SCALAR) errors.fail(what + " is not a scalar");
  std::string value(H5Tget_size(type), '\0');
  // The file's own type as the memory type: same size and padding, so the bytes arrive unchanged.
  errors.check(read(type, value.data()), "reading " + what);
  return value;
}

bool hasAttribute(hid_t object, const char* name, const Errors& errors) {
  return errors.check(H5Aexists(object, name), std::string("looking for attribute ") + name) > 0;
}

Handle openAttribute(hid_t object, const char* name, const Errors& errors) {
  if (!hasAttribute(object, name, errors)) errors.fail(std::string("missing attribute ") + name);
  return own(H5Aopen(object, name, H5P_DEFAULT), H5Aclose, errors, std::string("opening attribute ") + name);
}

// A scalar numeric attribute of the given HDF5 class, read (converted if need be) into `value`.
template <typename Value>
Value readNumberAttribute(hid_t object, const char* name, H5T_class_t typeClass, hid_t memoryType,
                          const Errors& errors) {
  Handle attribute = openAttribute(object, name, errors);
  Handle type = own(H5Aget_type(attribute.get()), H5Tclose, errors, std::string("type of attribute ") + name);
  Handle space = own(H5Aget_space(attribute.get()), H5Sclose, errors, std::string("space of attribute ") + name);
  if (H5Tget_class(type.get()) != typeClass || H5Sget_simple_extent_type(space.get()) != H5S_SCALAR) {
    errors.fail(std::string("attribute ") + name + " has the wrong type or shape");
  }
  Value value{};
  errors.check(H5Aread(attribute.get(), memoryType, &value), std::string("reading attribute ") + name);
  return value;
}

int readIntAttribute(hid_t object, const char* name, const Errors& errors) {
  return readNumberAttribute<int>(object, name, H5T_INTEGER, H5T_NATIVE_INT, errors);
}

std::string readStringAttribute(hid_t object, const char* name, const Errors& errors) {
  Handle attribute = openAttribute(object, name, errors);
  const std::string what = std::string("attribute ") + name;
  Handle type = own(H5Aget_type(attribute.get()), H5Tclose, errors, "type of " + what);
  Handle space = own(H5Aget_space(attribute.get()), H5Sclose, errors, "space of " + what);
  auto read = [&](hid_t memoryType, void* buffer) { return H5Aread(attribute.get(), memoryType, buffer); };
  return readString(type.get(), space.get(), read, errors, what);
}

Handle openGroup(hid_t file, const char* name, const Errors& errors) {
  const std::string what = std::string("group /") + name;
  if (errors.check(H5Lexists(file, name, H5P_DEFAULT), "looking for " + what) <= 0) {
    errors.fail("missing " + what);
  }
  return own(H5Gopen2(file, name, H5P_DEFAULT), H5Gclose, errors, "opening " + what);
}

// The group's links in name order, each with its decoded name.
std::vector<std::pair<std::string, std::string>> entries(hid_t group, const char* groupName,
                                                         const Errors& errors) {
  H5G_info_t info;
  errors.check(H5Gget_info(group, &info), std::string("listing group /") + groupName);
  std::vector<std::pair<std::string, std::string>> result;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const std::string what = std::string("listing group /") + groupName;
    const ssize_t length =
        errors.check(H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT), what);
    std::string stored(static_cast<std::size_t>(length) + 1, '\0');
    errors.check(H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, stored.data(), stored.size(),
                                    H5P_DEFAULT),
                 what);
    stored.resize(static_cast<std::size_t>(length));
    std::string name;
    if (!decodeName(stored, name)) {
      errors.fail(std::string("/") + groupName + "/" + stored + " is not a validly escaped name");
    }
    result.emplace_back(stored, name);
  }
  return result;
}

// The dataset /<group>/<stored> with its type and dataspace, all owned.
struct OpenDataset {
  Handle dataset, type, space;
};

OpenDataset openDataset(hid_t group, const std::string& stored, const std::string& what, const Errors& errors) {
  Handle dataset = own(H5Dopen2(group, stored.c_str(), H5P_DEFAULT), H5Dclose, errors, "opening " + what);
  Handle type = own(H5Dget_type(dataset.get()), H5Tclose, errors, "type of " + what);
  Handle space = own(H5Dget_space(dataset.get()), H5Sclose, errors, "space of " + what);
  return {std::move(dataset), std::move(type), std::move(space)};
}

std::vector<double> readArray(hid_t group, const std::string& stored, const Errors& errors) {
  const std::string what = "dataset /arrays/" + stored;
  OpenDataset open = openDataset(group, stored, what, errors);
  // Only 64-bit floats: anything else would be converted, and the bits would not be the written ones.
  if (H5Tget_class(open.type.get()) != H5T_FLOAT || H5Tget_size(open.type.get()) != sizeof(double) ||
      H5Sget_simple_extent_ndims(open.space.get()) != 1) {
    errors.fail(what + " is not a 1-D array of 64-bit floats");
  }
  hsize_t size = 0;
  errors.check(H5Sget_simple_extent_dims(open.space.get(), &size, nullptr), "space of " + what);
  std::vector<double> values(size);
  if (size > 0) {
    errors.check(H5Dread(open.dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
                 "reading " + what);
  }
  return values;
}

long long readInteger(hid_t group, const std::string& stored, const Errors& errors) {
  const std::string what = "dataset /integers/" + stored;
  OpenDataset open = openDataset(group, stored, what, errors);
  if (H5Tget_class(open.type.get()) != H5T_INTEGER ||
      H5Sget_simple_extent_type(open.space.get()) != H5S_SCALAR) {
    errors.fail(what + " is not a scalar integer");
  }
  long long value = 0;
  errors.check(H5Dread(open.dataset.get(), H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value),
               "reading " + what);
  return value;
}

std::string readStringDataset(hid_t group, const std::string& stored, const Errors& errors) {
  const std::string what = "dataset /strings/" + stored;
  OpenDataset open = openDataset(group, stored, what, errors);
  auto read = [&](hid_t memoryType, void* buffer) {
    return H5Dread(open.dataset.get(), memoryType, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  };
  return readString(open.type.get(), open.space.get(), read, errors, what);
}

// Everything inside the file, verified; every handle opened here is closed on return.
Checkpoint readContents(hid_t file, const Errors& errors) {
  Checkpoint checkpoint;
  // The version first: a file of another version may be laid out differently, and "wrong version"
  // is the useful message then, not whatever else happens not to match.
  checkpoint.formatVersion = readIntAttribute(file, "format_version", errors);
  if (checkpoint.formatVersion != Checkpoint::kFormatVersion) {
    errors.fail("checkpoint format version " + std::to_string(checkpoint.formatVersion) +
                ", but this program reads format version " + std::to_string(Checkpoint::kFormatVersion));
  }
  checkpoint.sceneHash = readStringAttribute(file, "scene_hash", errors);
  checkpoint.stageName = readStringAttribute(file, "stage_name", errors);
  checkpoint.stageIndex = readIntAttribute(file, "stage_index", errors);
  const int finished = readIntAttribute(file, "stage_finished", errors);
  if (finished != 0 && finished != 1) errors.fail("attribute stage_finished is neither 0 nor 1");
  checkpoint.stageFinished = finished == 1;
  checkpoint.time = readNumberAttribute<double>(file, "time", H5T_FLOAT, H5T_NATIVE_DOUBLE, errors);
  const std::string storedChecksum = readStringAttribute(file, "checksum", errors);

  Handle arrays = openGroup(file, "arrays", errors);
  for (const auto& [stored, name] : entries(arrays.get(), "arrays", errors)) {
    checkpoint.arrays[name] = readArray(arrays.get(), stored, errors);
  }
  Handle integers = openGroup(file, "integers", errors);
  for (const auto& [stored, name] : entries(integers.get(), "integers", errors)) {
    checkpoint.integers[name] = readInteger(integers.get(), stored, errors);
  }
  Handle strings = openGroup(file, "strings", errors);
  for (const auto& [stored, name] : entries(strings.get(), "strings", errors)) {
    checkpoint.strings[name] = readStringDataset(strings.get(), stored, errors);
  }

  if (checksumOf(checkpoint) != storedChecksum) errors.fail("checksum mismatch: the file is corrupted");
  return checkpoint;
}

}  // namespace

}  // namespace pipelay

extern "C" void pipelay_open_checkpoint_files() {
  if (H5open() < 0) throw pipelay::CheckpointError("checkpoints: HDF5 cannot be initialised");
}

extern "C" void pipelay_write_checkpoint(const std::string& path,
                                         const pipelay::Checkpoint& checkpoint) {
  using namespace pipelay;
  const Errors errors("cannot write checkpoint '" + path + "'");
  const fs::path target(path);
  const std::string folder = target.parent_path().empty() ? "." : target.parent_path().string();
  // In the same folder, so the rename stays on one file system and is atomic; hidden and with the
  // process id, so it neither looks like a checkpoint nor collides with another process's.
  TemporaryFile temporary(
      (fs::path(folder) / ("." + target.filename().string() + "." + std::to_string(::getpid()) + ".tmp")).string());
  const QuietHdf5 quiet;  // errors are reported through CheckpointError, with HDF5's detail
  {
    Handle file = own(H5Fcreate(temporary.path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                      errors, "creating the temporary file " + temporary.path());
    writeContents(file.get(), checkpoint, errors);
    errors.check(file.close(), "closing the temporary file " + temporary.path());
  }
  syncPath(temporary.path(), O_RDONLY, errors, "syncing the temporary file");
  if (std::rename(temporary.path().c_str(), path.c_str()) != 0) {
    errors.fail("renaming " + temporary.path() + " to " + path + ": " + std::strerror(errno));
  }
  temporary.release();
  // Makes the rename itself durable: until the folder's entry is on disk a crash could bring back the
  // previous file (which is harmless, but the caller is told the new one is written).
  syncPath(folder, O_RDONLY | O_DIRECTORY, errors, "syncing the folder");
}

extern "C" void pipelay_read_checkpoint(const std::string& path, pipelay::Checkpoint& checkpoint) {
  using namespace pipelay;
  const Errors errors("cannot read checkpoint '" + path + "'");
  std::error_code ignored;
  if (!fs::is_regular_file(path, ignored)) errors.fail("no such file");
  const QuietHdf5 quiet;  // a damaged file must give our message only, not HDF5's stack on stderr
  Handle file = own(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, errors,
                    "not an HDF5 file or truncated");
  checkpoint = readContents(file.get(), errors);
}
