// The gain table the controller core reads: one period of the desired trajectory,
// generated offline in double by tools/gaingen and stored as float32 `const` data
// (flash on the MCU). Everything model-dependent lives here, so tick() needs no
// dynamics at run time (DESIGN.md, "The control law in one screen").
//
// Layout contract between the generator and the firmware: plain structs of float32
// and uint32, no padding, no pointers inside the CRC'd data.
#pragma once

#include <cstdint>

namespace repetita::fw {

inline constexpr int kJoints = 3;
inline constexpr int kStates = 2 * kJoints;

inline constexpr std::uint32_t kTableMagic = 0x51544452u;  // "RDTQ" little-endian
inline constexpr std::uint32_t kTableFormatVersion = 1u;

// One stored step k of the period (all float32, row-major matrices).
struct TableStep {
  float q_d_rad[kJoints];        // desired position q_d(k sigma)
  float qd_d_radps[kJoints];     // desired velocity
  float K[kJoints * kStates];    // DLQ gain K_k, 3x6, eq. (34)
  float V_d_v[kJoints];          // feed-forward voltage V_d,k, eq. (10), nominal terms
  float pinvB_lower[kJoints * kJoints];  // Mh(q_d,k)/sigma: lower block of pinv(B_k), eq. (25)
  float A_lower[kJoints * kJoints];      // I - sigma*Mh^-1 Nh: lower-right block of A_k, eq. (16)
  float B_lower[kJoints * kJoints];      // sigma*Mh^-1: lower block of B_k, eq. (16)
};
static_assert(sizeof(TableStep) == 54 * sizeof(float), "TableStep must be unpadded float32");

enum class Interpolation : std::uint32_t { kHold = 0, kLinear = 1 };

struct TableHeader {
  std::uint32_t magic;           // kTableMagic
  std::uint32_t format_version;  // kTableFormatVersion
  std::uint32_t n_steps;         // N = T / sigma, steps in one period
  std::uint32_t stride;          // every stride-th step stored; N % stride == 0
  std::uint32_t n_stored;        // N / stride entries in `steps`
  std::uint32_t interpolation;   // Interpolation
  float sigma_s;                 // sampling period
  float v_max_v;                 // voltage limit, eq. (18)
  std::uint32_t config_hash;     // CRC32 of the generating configuration's bytes
  std::uint32_t data_crc32;      // CRC32 (IEEE 802.3) of steps[0 .. n_stored)
};

// What the firmware is given: a header and its data, both in flash.
struct GainTable {
  const TableHeader* header;
  const TableStep* steps;
  const char* name;  // e.g. "paper-95"; for logs and --table lookup
};

}  // namespace repetita::fw
