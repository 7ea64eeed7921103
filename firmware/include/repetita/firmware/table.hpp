// The gain table the controller core reads: one period of the desired trajectory,
// generated offline in double by tools/gaingen and stored as float32 `const` data
// (flash on the MCU). Everything model-dependent lives here, so tick() needs no
// dynamics at run time (docs/design.md §1).
//
// The joint count N is a template parameter of every type here and of the core
// (firmware/include/repetita/firmware/joints.hpp): fixed sizes, no heap, one
// instantiation per arm. The header records N so that a table and a controller of
// different counts refuse each other at init().
//
// Layout contract between the generator and the firmware: plain structs of float32
// and uint32, no padding, no pointers inside the CRC'd data.
#pragma once

#include <cstdint>

#include "repetita/firmware/joints.hpp"

namespace repetita::fw {

inline constexpr std::uint32_t kTableMagic = 0x51544452u;  // "RDTQ" little-endian
// 2: the law-variant block; 3: the joint count in the header; 4: the increments of
// GainTable::increments (arms of up to kIncrementsMaxJoints joints).
inline constexpr std::uint32_t kTableFormatVersion = 4u;

// One stored step k of the period (all float32, row-major matrices).
template <int N>
struct TableStep {
  static_assert(valid_joint_count(N), "joint count out of range");
  static constexpr int kJoints = N;
  static constexpr int kStates = states_of(N);
  float q_d_rad[N];              // desired position q_d(k sigma)
  float qd_d_radps[N];           // desired velocity
  float K[N * kStates];          // DLQ gain K_k, N x 2N, eq. (34)
  float V_d_v[N];                // feed-forward voltage V_d,k, eq. (10), nominal terms
  float pinvB_lower[N * N];      // Mh(q_d,k)/sigma: lower block of pinv(B_k), eq. (25)
  float A_lower[N * N];          // I - sigma*Mh^-1 Nh: lower-right block of A_k, eq. (16)
  float B_lower[N * N];          // sigma*Mh^-1: lower block of B_k, eq. (16)
};
// Floats in one step: the unpadded size the generator and the CRC rely on.
constexpr int table_step_floats(int n) { return 3 * n + n * states_of(n) + 3 * n * n; }

enum class Interpolation : std::uint32_t { kHold = 0, kLinear = 1 };

// How the disturbance / model-error term u2 is estimated (docs/derivation.md §11).
enum class DisturbanceEstimator : std::uint32_t {
  kPaper = 0,     // eq. (25) as printed: one-step time-delay estimate from measured qd
  kFiltered = 1,  // (25) through a first-order low-pass with coefficient tde_beta
  kObserver = 2,  // per-joint observer of [e, ed, w] from the position error only
};

// How the command accounts for the armature current lag L_a/R_a (docs/derivation.md §11).
enum class CurrentLag : std::uint32_t {
  kNone = 0,      // the paper: the current is taken to follow the voltage at once
  kModel = 1,     // current estimated by the nominal circuit model, lag inverted
  kMeasured = 2,  // current measured by the drive (EncoderSample::i_a), lag inverted
};

// Which variant of the law the generator chose (controller TOML [estimator]) and its
// constants; all zeros is the paper's law unchanged. Per-joint values are nominal.
template <int N>
struct LawVariant {
  std::uint32_t disturbance;            // DisturbanceEstimator
  std::uint32_t current_lag;            // CurrentLag
  std::uint32_t actuation_delay_steps;  // 0, or 1: the drive applies a command one period late
  float tde_beta;                       // kFiltered: coefficient in (0, 1]
  float observer_gain[N][3];            // kObserver: gains on the position innovation for e, ed, w
  float lag_decay[N];                   // a = exp(-sigma R_a / L_a)
  float lag_inversion_gain[N];          // c / (1 - c), c = (L_a / (R_a sigma)) (1 - a)
  float R_a_ohm[N];                     // armature resistance
  float K_b_over_r[N];                  // back-EMF constant on the joint side [V s/rad], signed as r
};

template <int N>
struct TableHeader {
  static constexpr int kJoints = N;
  std::uint32_t magic;           // kTableMagic
  std::uint32_t format_version;  // kTableFormatVersion
  std::uint32_t joint_count;     // N: must equal the controller's
  std::uint32_t n_steps;         // N = T / sigma, steps in one period
  std::uint32_t stride;          // every stride-th step stored; N % stride == 0
  std::uint32_t n_stored;        // N / stride entries in `steps`
  std::uint32_t interpolation;   // Interpolation
  float sigma_s;                 // sampling period
  float v_max_v;                 // voltage limit, eq. (18)
  std::uint32_t config_hash;     // CRC32 of the generating configuration's bytes
  std::uint32_t data_crc32;      // CRC32 (IEEE 802.3) of steps[0 .. n_stored)
  LawVariant<N> law;             // which variant of the law, and its constants
};

// Arms of up to this many joints also store the increment of every stored step to the
// next, d_i = fl(s_{i+1} - s_i) in float32 (wrapping from the last to the first), in
// GainTable::increments: the law then forms each interpolated value as a + f d, one
// subtraction fewer per value than a + f (b - a), and the same bits (the subtraction is
// the one the firmware made itself before format 4). This doubles the table, so larger
// arms do not store them: a 1000-step table would not fit the 1 MiB flash (the PUMA's is
// 774 KiB without them). The layout is fixed per joint count; init() refuses a table
// without the increments (or with any that is not that float32 difference, bit for bit).
inline constexpr int kIncrementsMaxJoints = 3;
constexpr bool stores_increments(int n) { return n <= kIncrementsMaxJoints; }

// What the firmware is given: a header and its data, both in flash.
template <int N>
struct GainTable {
  static constexpr int kJoints = N;
  const TableHeader<N>* header;
  const TableStep<N>* steps;
  const char* name;  // e.g. "paper-95"; for logs and --table lookup
  // stores_increments(N): n_stored increments, entry i for the segment from stored step i
  // to the next (see above); nullptr otherwise.
  const TableStep<N>* increments = nullptr;
};

// Increment i of a table's stored steps, d = fl(steps[i+1] - steps[i]) field by field in
// float32 (the step after the last is the first): what the generator stores and what
// init() checks. Also for tools that build a table in memory (tests, fuzzers).
template <int N>
void table_increment(const TableStep<N>* steps, std::uint32_t n_stored, std::uint32_t i, TableStep<N>& d) {
  const auto* a = reinterpret_cast<const float*>(&steps[i]);  // unpadded float32
  const auto* b = reinterpret_cast<const float*>(&steps[(i + 1u == n_stored) ? 0u : i + 1u]);
  auto* out = reinterpret_cast<float*>(&d);
  for (int j = 0; j < table_step_floats(N); ++j) out[j] = b[j] - a[j];
}

}  // namespace repetita::fw
