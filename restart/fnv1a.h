// FNV-1a 64, the hash of scene texts and of checkpoint contents (their checksum).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace pipelay {

class Fnv1a {
 public:
  void bytes(const void* data, std::size_t size) {
    const auto* byte = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= byte[i];
      hash_ *= 0x100000001b3ULL;
    }
  }
  // Fixed-width little-endian whatever the host, so the checksum means the same everywhere.
  void u64(std::uint64_t value) {
    unsigned char byte[8];
    for (int i = 0; i < 8; ++i) byte[i] = static_cast<unsigned char>(value >> (8 * i));
    bytes(byte, sizeof byte);
  }
  void i64(long long value) { u64(static_cast<std::uint64_t>(value)); }
  // The bit pattern, not the value: -0.0 differs from 0.0 and NaN from itself.
  void real(double value) {
    std::uint64_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    u64(bits);
  }
  // Length first, so ("ab", "c") and ("a", "bc") hash differently.
  void text(const std::string& value) {
    u64(value.size());
    bytes(value.data(), value.size());
  }
  std::string hex() const {
    static const char digits[] = "0123456789abcdef";
    std::string out(16, '0');
    for (int i = 0; i < 16; ++i) out[15 - i] = digits[(hash_ >> (4 * i)) & 0xf];
    return out;
  }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

}  // namespace pipelay
