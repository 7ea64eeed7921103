// CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320, init/xorout 0xFFFFFFFF): the same
// value zlib's crc32() gives. Bitwise, so it needs no RAM table on the MCU; it runs
// once at init, not per tick.
#pragma once

#include <cstddef>
#include <cstdint>

namespace repetita::fw {

constexpr std::uint32_t crc32_update(std::uint32_t crc, const unsigned char* data, std::size_t n) {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

inline std::uint32_t crc32(const void* data, std::size_t n) {
  return crc32_update(0u, static_cast<const unsigned char*>(data), n);
}

}  // namespace repetita::fw
