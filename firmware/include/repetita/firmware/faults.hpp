// Fault and status words of the controller core. The numeric values are STABLE: they
// go into traces, EMCY frames and logs, so never renumber, only append.
//
// Two separate words, as in moteus (fw/error.h): `faults` are hard faults that latch,
// force 0 V on every motor and clear only on an explicit Controller::reset();
// `status` bits report limits that are active this tick (e.g. a motor at its voltage
// clamp) and are recomputed every tick.
#pragma once

#include <cstdint>

#include "repetita/firmware/joints.hpp"

namespace repetita::fw {

// Bit flags in the fault word (Controller::faults(), Command::faults).
enum Fault : std::uint32_t {
  kFaultNone = 0u,
  kFaultInvalidTable = 1u << 0,           // init() rejected the table (see TableError)
  kFaultNotInitialized = 1u << 1,         // tick() before a successful init()
  kFaultNonFiniteMeasurement = 1u << 2,   // NaN or Inf in q or qd
  kFaultStaleMeasurement = 1u << 3,       // timestamp did not advance since last tick
  kFaultDeadlineMissed = 1u << 4,         // measured period > sigma + tolerance
  kFaultFeedbackMissing = 1u << 5,        // no measurement this tick (e.g. CAN timeout)
  kFaultHalError = 1u << 6,               // a HAL read/write/tick call reported kError
  kFaultNonFinitePeriod = 1u << 7,        // the measured period is NaN, Inf or negative
  kFaultNonFiniteCommand = 1u << 8,       // the law gave NaN/Inf (float32 overflow on a
                                          // finite but absurd measurement or table value)
  kFaultCurrentMissing = 1u << 9,         // the table's law needs the measured current and
                                          // the sample has none, or a non-finite one
  kFaultBusConflict = 1u << 10,           // the board saw what only this controller or its
                                          // drives may send from another node (a second
                                          // master's SYNC or commands, a feedback jump)
  kFaultFollowingError = 1u << 11,        // |q_d - q| beyond the window for too long
  kFaultPositionLimit = 1u << 12,         // a measured joint position outside its limits
};

// Bit flags in the status word (Command::status): limits active this tick, not faults.
enum StatusBit : std::uint32_t {
  kStatusNone = 0u,
  kStatusVoltageLimitJoint0 = 1u << 0,  // bit j (0 <= j < kMaxJoints): motor j clamped
                                        // at +-v_max (eq. 18); see status_voltage_limit()
  kStatusTdcOff = 1u << 8,              // time-delay term disabled (u2 = 0, Simulation 3)
  kStatusPredicted = 1u << 9,           // some joint's reading was missing: predicted
};
static_assert(kMaxJoints <= 8, "the voltage-limit bits must stay below kStatusTdcOff");

// The voltage-limit status bit of motor `joint`, and all of them.
constexpr std::uint32_t status_voltage_limit(int joint) {
  return static_cast<std::uint32_t>(kStatusVoltageLimitJoint0) << joint;
}
inline constexpr std::uint32_t kStatusVoltageLimitAny = (1u << kMaxJoints) - 1u;

// Why init() rejected a table. Stable values; kOk is 0.
enum class TableError : std::uint8_t {
  kOk = 0,
  kNullPointer = 1,         // header or steps pointer is null
  kBadMagic = 2,            // header.magic != kTableMagic
  kBadVersion = 3,          // header.format_version != kTableFormatVersion
  kZeroSteps = 4,           // n_steps == 0
  kBadStride = 5,           // stride == 0 or n_steps % stride != 0
  kStoredCountMismatch = 6, // n_stored != n_steps / stride
  kBadInterpolation = 7,    // not a known Interpolation value
  kBadSigma = 8,            // sigma_s not finite or <= 0
  kBadVoltageLimit = 9,     // v_max_v not finite or <= 0
  kCrcMismatch = 10,        // CRC32 of steps[0..n_stored) != data_crc32
  kNonFiniteData = 11,      // a NaN or Inf inside the table data
  kBadEstimator = 12,       // header.law: unknown variant or constants out of range
  kJointCountMismatch = 13, // header.joint_count != the controller's joint count
  kBadIncrements = 14,      // stores_increments(N): increments null, or one not fl(next - this)
};

// Short stable names for logs ("bad_magic"); never null.
const char* table_error_name(TableError e);
// Name of ONE fault bit ("stale_measurement"); "unknown" for other values.
const char* fault_name(std::uint32_t fault_bit);

}  // namespace repetita::fw
