// HAL return status and the plain data the controller loop moves through the HAL.
//
// Shape of the HAL (why): the interfaces are *static* (compile-time) requirements on a
// type, not virtual base classes, in the style of modm's HAL: the control loop
// (firmware/include/repetita/firmware/loop.hpp) is a template over the board type, so
// on the MCU every HAL call inlines into the timer interrupt with no vtable and no
// indirect call, while the Linux controller process and the SIL runner plug in their
// own types with the same loop source. Like ros2_control's read(time, period) /
// write(time, period), every call returns a small Status and the measured period is
// passed in, never assumed. All data here is fixed-size plain structs: no heap, no
// exceptions, no OS header. The joint count N: repetita/hal/joints.hpp.
#pragma once

#include <cstdint>

#include "repetita/hal/joints.hpp"

namespace repetita::hal {

// Stable numeric values: they appear in logs and traces.
enum class Status : std::uint8_t {
  kOk = 0,
  kTimeout = 1,  // nothing arrived before the deadline (e.g. no encoder frame)
  kError = 2,    // the device or bus failed
};

// One encoder reading of every joint, taken at one instant.
template <int N>
struct EncoderSample {
  static_assert(valid_joint_count(N), "joint count out of range");
  static constexpr int kJoints = N;
  float q_rad[N];             // joint position (after the gear)
  float qd_radps[N];          // joint velocity
  std::uint64_t timestamp_ns; // when it was sampled (monotonic clock); must advance
  float i_a[N];               // armature current, when the drive measures it
  bool has_current;           // i_a is valid (false: the drive reports no current)
  // Bit j: joint j's reading did not arrive this period (a lost frame); its values are
  // the last ones and the controller core predicts it (fw::Settings::max_predicted_ticks).
  std::uint32_t missing_joints;
};

// Motor armature voltages to apply, one per joint.
template <int N>
struct MotorVoltages {
  static constexpr int kJoints = N;
  float V_v[N];
};

// What the tick source reports when it wakes the loop.
struct TickInfo {
  std::uint64_t now_ns;     // monotonic time of this tick
  float measured_period_s;  // time since the previous tick, as measured
};

}  // namespace repetita::hal
