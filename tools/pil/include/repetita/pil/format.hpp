// PIL (processor-in-the-loop) replay files, shared by the host tool (tools/pil) and the
// target image (tests/pil): the SAME code formats a command line on both sides, so the
// two output files can be compared byte for byte.
//
// Input (binary, little-endian, written by `repetita-pil pack`): InputHeader, then
// n_records Records<N> for an arm of N joints. Values are the float32 the controller
// consumes, so host and target start from identical bits. Output (text): '#' header
// lines, then one line per tick:
//     <phase> <faults> <status> <V_0..V_N-1> <u1_0..u1_N-1> <u2_0..u2_N-1>
// as 8-digit hex (floats as their IEEE-754 bit patterns). The target appends
// " ; <systick counts>" (the cost of that tick() call), which comparisons ignore.
#pragma once

#include <cstdint>
#include <cstring>

#include "repetita/firmware/controller.hpp"

namespace repetita::pil {

inline constexpr std::uint32_t kInputMagic = 0x4E495052u;  // "RPIN" little-endian
inline constexpr std::uint32_t kInputVersion = 2u;  // 2: the joint count in the header

enum InputFlags : std::uint32_t {
  kFlagTdcEnabled = 1u << 0,
  kFlagCheckDeadline = 1u << 1,
};

struct InputHeader {
  std::uint32_t magic;          // kInputMagic
  std::uint32_t version;        // kInputVersion
  std::uint32_t n_records;
  std::uint32_t record_bytes;   // sizeof(Record)
  std::uint32_t flags;          // InputFlags
  float deadline_tolerance_s;   // fw::Settings::deadline_tolerance_s
  std::uint32_t table_crc32;    // data_crc32 of the table the replay expects
  std::uint32_t joint_count;    // N of the records and of the table
};
static_assert(sizeof(InputHeader) == 32, "InputHeader must be unpadded");

template <int N>
struct Record {
  std::uint64_t timestamp_ns;   // measurement time (must advance)
  float q_rad[N];
  float qd_radps[N];
  float measured_period_s;      // what the tick source would report
  std::uint32_t reserved;
};
static_assert(sizeof(Record<3>) == 40, "Record must be unpadded");

inline fw::Settings settings_from(const InputHeader& h) {
  fw::Settings s{};
  s.tdc_enabled = (h.flags & kFlagTdcEnabled) != 0u;
  s.check_deadline = (h.flags & kFlagCheckDeadline) != 0u;
  s.deadline_tolerance_s = h.deadline_tolerance_s;
  return s;
}

template <int N>
fw::Measurement<N> measurement_from(const Record<N>& r) {
  fw::Measurement<N> m{};
  for (int j = 0; j < N; ++j) {
    m.q_rad[j] = r.q_rad[j];
    m.qd_radps[j] = r.qd_radps[j];
  }
  m.timestamp_ns = r.timestamp_ns;
  return m;
}

constexpr std::size_t fields_per_line(int joints) { return 3u + 3u * static_cast<std::size_t>(joints); }
constexpr std::size_t line_chars(int joints) { return fields_per_line(joints) * 9 - 1; }  // fields + spaces

// Writes the line_chars(N) characters of one output line into `out` (no newline, no
// terminator: the caller ends the line).
template <int N>
void format_line(const fw::Command<N>& c, char* out) {
  static constexpr char kHex[] = "0123456789abcdef";
  constexpr std::size_t kFieldsPerLine = fields_per_line(N);
  std::uint32_t words[kFieldsPerLine];
  words[0] = c.phase;
  words[1] = c.faults;
  words[2] = c.status;
  for (int j = 0; j < N; ++j) {
    std::memcpy(&words[3 + j], &c.V_v[j], 4);
    std::memcpy(&words[3 + N + j], &c.u1_v[j], 4);
    std::memcpy(&words[3 + 2 * N + j], &c.u2_v[j], 4);
  }
  for (std::size_t i = 0; i < kFieldsPerLine; ++i) {
    for (int nibble = 0; nibble < 8; ++nibble)
      out[i * 9 + static_cast<std::size_t>(nibble)] = kHex[(words[i] >> (28 - 4 * nibble)) & 0xFu];
    if (i + 1 < kFieldsPerLine) out[i * 9 + 8] = ' ';
  }
}

}  // namespace repetita::pil
