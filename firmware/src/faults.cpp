// Names of the table errors and fault bits (faults.hpp): stable strings for logs.
#include "repetita/firmware/faults.hpp"

namespace repetita::fw {

const char* table_error_name(TableError e) {
  switch (e) {
    case TableError::kOk: return "ok";
    case TableError::kNullPointer: return "null_pointer";
    case TableError::kBadMagic: return "bad_magic";
    case TableError::kBadVersion: return "bad_version";
    case TableError::kZeroSteps: return "zero_steps";
    case TableError::kBadStride: return "bad_stride";
    case TableError::kStoredCountMismatch: return "stored_count_mismatch";
    case TableError::kBadInterpolation: return "bad_interpolation";
    case TableError::kBadSigma: return "bad_sigma";
    case TableError::kBadVoltageLimit: return "bad_voltage_limit";
    case TableError::kCrcMismatch: return "crc_mismatch";
    case TableError::kNonFiniteData: return "non_finite_data";
    case TableError::kBadEstimator: return "bad_estimator";
    case TableError::kJointCountMismatch: return "joint_count_mismatch";
    case TableError::kBadIncrements: return "bad_increments";
  }
  return "unknown";
}

const char* fault_name(std::uint32_t fault_bit) {
  switch (fault_bit) {
    case kFaultNone: return "none";
    case kFaultInvalidTable: return "invalid_table";
    case kFaultNotInitialized: return "not_initialized";
    case kFaultNonFiniteMeasurement: return "non_finite_measurement";
    case kFaultStaleMeasurement: return "stale_measurement";
    case kFaultDeadlineMissed: return "deadline_missed";
    case kFaultFeedbackMissing: return "feedback_missing";
    case kFaultHalError: return "hal_error";
    case kFaultNonFinitePeriod: return "non_finite_period";
    case kFaultNonFiniteCommand: return "non_finite_command";
    case kFaultCurrentMissing: return "current_missing";
    case kFaultBusConflict: return "bus_conflict";
    case kFaultFollowingError: return "following_error";
    case kFaultPositionLimit: return "position_limit";
    default: return "unknown";
  }
}

}  // namespace repetita::fw
