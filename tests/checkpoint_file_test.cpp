// Checkpoint files: everything round-trips bit for bit, a rewrite replaces the file atomically, and
// damaged, foreign or other-version files are refused with a message naming the file.
#include "restart/checkpoint_file.h"

#include <gtest/gtest.h>

#include "test_files.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <regex>
#include <string>
#include <vector>

namespace pipelay {
namespace {

namespace fs = std::filesystem;

std::vector<char> readBytes(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  EXPECT_TRUE(stream) << "cannot open " << path;
  return {std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream stream(path, std::ios::binary | std::ios::trunc);
  stream.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(stream) << "cannot write " << path;
}

// The message of the CheckpointError that reading `path` throws ("" and a failure if none).
std::string readError(const std::string& path) {
  try {
    readCheckpoint(path);
  } catch (const CheckpointError& error) {
    return error.what();
  }
  ADD_FAILURE() << "reading " << path << " did not throw CheckpointError";
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Same length and the same bits (so -0.0 != 0.0 and NaN == NaN here).
void expectBitwiseEqual(const std::vector<double>& expected, const std::vector<double>& actual,
                        const std::string& name) {
  ASSERT_EQ(expected.size(), actual.size()) << name;
  if (expected.empty()) return;
  EXPECT_EQ(0, std::memcmp(expected.data(), actual.data(), expected.size() * sizeof(double))) << name;
}

// Doubles over the whole range: random bit patterns that are finite (so every exponent, both signs,
// denormals included) plus the edge values.
std::vector<double> awkwardDoubles(std::size_t count, unsigned seed) {
  std::mt19937_64 random(seed);
  std::vector<double> values = {-0.0,
                                0.0,
                                std::numeric_limits<double>::denorm_min(),
                                -3 * std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::min() / 7,
                                1e308,
                                -1e308,
                                std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::lowest(),
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::quiet_NaN(),
                                0.1,
                                1.0 / 3.0};
  while (values.size() < count) {
    const unsigned long long bits = random();
    double value;
    std::memcpy(&value, &bits, sizeof value);
    if (std::isfinite(value)) values.push_back(value);
  }
  return values;
}

Checkpoint sample() {
  Checkpoint checkpoint;
  checkpoint.sceneHash = fnv1aHex(std::string("sections: []\nstages: []\n"));
  checkpoint.stageName = "02_slacken";
  checkpoint.stageIndex = 2;
  checkpoint.stageFinished = true;
  checkpoint.time = 12.625000000000002;
  checkpoint.arrays["node/position"] = awkwardDoubles(300, 1);
  checkpoint.arrays["node/rotation"] = awkwardDoubles(400, 2);
  checkpoint.arrays["node"] = {1.5, -2.5};  // a name that is also the prefix of others
  checkpoint.arrays["seabed/anchor/axial"] = awkwardDoubles(17, 3);
  checkpoint.arrays["empty"] = {};
  checkpoint.arrays["100% weird/.//x"] = {0x1.fp-1070};
  checkpoint.arrays["."] = {4};
  checkpoint.arrays[std::string("nul\0byte", 8)] = {5};
  checkpoint.integers["step"] = 1234;
  checkpoint.integers["runner/cut_backs"] = -3;
  checkpoint.integers["max"] = std::numeric_limits<long long>::max();
  checkpoint.integers["min"] = std::numeric_limits<long long>::min();
  checkpoint.strings["note"] = "resumed after node failure\nline two";
  checkpoint.strings["empty"] = "";
  checkpoint.strings["binary/bytes"] = std::string("a\0b\0", 4);
  checkpoint.strings["utf8"] = "Δt = 0.05 s, θ ≤ 5°";
  checkpoint.strings["long"] = std::string(100000, 'x');
  return checkpoint;
}

void expectSame(const Checkpoint& expected, const Checkpoint& actual) {
  EXPECT_EQ(expected.formatVersion, actual.formatVersion);
  EXPECT_EQ(expected.sceneHash, actual.sceneHash);
  EXPECT_EQ(expected.stageName, actual.stageName);
  EXPECT_EQ(expected.stageIndex, actual.stageIndex);
  EXPECT_EQ(expected.stageFinished, actual.stageFinished);
  EXPECT_EQ(0, std::memcmp(&expected.time, &actual.time, sizeof(double)));
  EXPECT_EQ(expected.integers, actual.integers);
  EXPECT_EQ(expected.strings, actual.strings);
  ASSERT_EQ(expected.arrays.size(), actual.arrays.size());
  for (const auto& [name, values] : expected.arrays) {
    const auto found = actual.arrays.find(name);
    ASSERT_NE(found, actual.arrays.end()) << "missing array " << name;
    expectBitwiseEqual(values, found->second, name);
  }
}

std::vector<std::string> temporaryFiles(const fs::path& folder) {
  std::vector<std::string> found;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.size() >= 4 && name.compare(name.size() - 4, 4, ".tmp") == 0) found.push_back(name);
  }
  return found;
}

TEST(CheckpointFile, RoundTripIsBitExact) {
  TempDir dir("pipelay_checkpoint");
  const std::string path = dir.file("state.h5");
  const Checkpoint written = sample();
  writeCheckpoint(path, written);
  expectSame(written, readCheckpoint(path));
}

TEST(CheckpointFile, DefaultCheckpointRoundTrips) {
  TempDir dir("pipelay_checkpoint");
  const std::string path = dir.file("empty.h5");
  writeCheckpoint(path, Checkpoint());
  expectSame(Checkpoint(), readCheckpoint(path));
}

TEST(CheckpointFile, RewriteReplacesTheFileAndLeavesNoTemporary) {
  TempDir dir("pipelay_checkpoint");
  const std::string path = dir.file("state.h5");
  Checkpoint a = sample();
  a.stageName = "A";
  Checkpoint b;
  b.stageName = "B";
  b.stageIndex = 5;
  b.arrays["only/in/b"] = {1, 2, 3};
  writeCheckpoint(path, a);
  writeCheckpoint(path, b);
  expectSame(b, readCheckpoint(path));
  EXPECT_TRUE(temporaryFiles(dir.path()).empty());
}

TEST(CheckpointFile, FailedWriteKeepsThePreviousFile) {
  TempDir dir("pipelay_checkpoint");
  const std::string path = dir.file("state.h5");
  const Checkpoint a = sample();
  writeCheckpoint(path, a);
  Checkpoint bad = sample();
  bad.arrays[""] = {1};  // cannot be stored: refused half-way through writing the temporary file
  EXPECT_THROW(writeCheckpoint(path, bad), CheckpointError);
  expectSame(a, readCheckpoint(path));
  EXPECT_TRUE(temporaryFiles(dir.path()).empty());
}

TEST(CheckpointFile, WriteIntoMissingFolderNamesThePath) {
  TempDir dir("pipelay_checkpoint");
  const std::string path = dir.file("no/such/folder/state.h5");
  try {
    writeCheckpoint(path, sample());
    ADD_FAILURE() << "no CheckpointError";
  } catch (const CheckpointError& error) {
    EXPECT_TRUE(contains(error.what(), path)) << error.what();
  }
}

TEST(CheckpointFile, TruncatedFileIsRefused) {
  TempDir dir("pipelay_checkpoint");
  const std::string path = dir.file("state.h5");
  writeCheckpoint(path, sample());
  const std::string copy = dir.file("copy.h5");
  fs::copy_file(path, copy);
  fs::resize_file(copy, fs::file_size(copy) / 2);
  const std::string message = readError(copy);
  EXPECT_TRUE(contains(message, copy)) << message;
  expectSame(sample(), readCheckpoint(path));
}

TEST(CheckpointFile, ForeignAndMissingFilesAreRefused) {
  TempDir dir("pipelay_checkpoint");
  const std::string text = dir.file("scene.yaml");
  writeBytes(text, std::vector<char>(5000, 'y'));
  EXPECT_TRUE(contains(readError(text), text));
  const std::string missing = dir.file("missing.h5");
  EXPECT_TRUE(contains(readError(missing), missing));
}

TEST(CheckpointFile, FlippedDataByteFailsTheChecksum) {
  TempDir dir("pipelay_checkpoint");
  const std::string path = dir.file("state.h5");
  const double marker = 0x1.23456789abcdep+3;
  Checkpoint checkpoint = sample();
  checkpoint.arrays["node/position"][100] = marker;
  writeCheckpoint(path, checkpoint);

  std::vector<char> bytes = readBytes(path);
  char pattern[sizeof marker];
  std::memcpy(pattern, &marker, sizeof marker);  // the file stores little-endian doubles, as this host
  const auto at = std::search(bytes.begin(), bytes.end(), std::begin(pattern), std::end(pattern));
  ASSERT_NE(at, bytes.end()) << "the marker's bytes are not in the file";
  ASSERT_EQ(std::search(at + 1, bytes.end(), std::begin(pattern), std::end(pattern)), bytes.end());
  at[0] ^= 0x01;  // lowest mantissa bit: still a finite, plausible double
  writeBytes(path, bytes);

  const std::string message = readError(path);
  EXPECT_TRUE(contains(message, "checksum")) << message;
  EXPECT_TRUE(contains(message, path)) << message;
}

TEST(CheckpointFile, OtherFormatVersionIsRefusedNamingBoth) {
  TempDir dir("pipelay_checkpoint");
  const std::string path = dir.file("future.h5");
  Checkpoint checkpoint = sample();
  checkpoint.formatVersion = 99;
  writeCheckpoint(path, checkpoint);
  std::string message = readError(path);
  EXPECT_TRUE(contains(message, path)) << message;
  EXPECT_TRUE(contains(message, "99")) << message;
  // The supported version 1 as a number of its own, not a digit of the path or of 99.
  message.erase(message.find(path), path.size());
  EXPECT_TRUE(std::regex_search(message, std::regex("(^|[^0-9])1([^0-9]|$)"))) << message;
}

TEST(CheckpointFnv1a, PublishedTestVectors) {
  EXPECT_EQ(fnv1aHex(std::string()), "cbf29ce484222325");
  EXPECT_EQ(fnv1aHex(std::string("a")), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1aHex(std::string("foobar")), "85944171f73967e8");
  const char bytes[] = {'a'};
  EXPECT_EQ(fnv1aHex(bytes, sizeof bytes), "af63dc4c8601ec8c");
}

}  // namespace
}  // namespace pipelay
