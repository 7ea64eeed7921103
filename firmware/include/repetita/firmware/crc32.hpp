// CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320, init/xorout 0xFFFFFFFF): the same
// value zlib's crc32() gives. One byte per step from a 256-entry table (1 KiB of
// constant data: flash on the MCU, no RAM), eight times fewer steps than bit by bit;
// it runs once at init over the whole gain table (216 KB for the paper's).
#pragma once

#include <cstddef>
#include <cstdint>

namespace repetita::fw {

namespace detail {
struct Crc32Table {
  std::uint32_t entry[256];
};

constexpr Crc32Table make_crc32_table() {
  Crc32Table t{};
  for (std::uint32_t i = 0; i < 256u; ++i) {
    std::uint32_t c = i;
    for (int b = 0; b < 8; ++b) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    t.entry[i] = c;
  }
  return t;
}

inline constexpr Crc32Table kCrc32Table = make_crc32_table();
}  // namespace detail

constexpr std::uint32_t crc32_update(std::uint32_t crc, const unsigned char* data, std::size_t n) {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = detail::kCrc32Table.entry[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

inline std::uint32_t crc32(const void* data, std::size_t n) {
  return crc32_update(0u, static_cast<const unsigned char*>(data), n);
}

}  // namespace repetita::fw
