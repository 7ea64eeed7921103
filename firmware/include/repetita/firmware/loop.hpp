// The firmware loop glue: one control period against a board type, the same source in
// the Linux controller process, the SIL runner and the MCU main.
//
// `Hal` is any type with the three static HAL interfaces (hal/include/repetita/hal/):
//     hal::Status wait(hal::TickInfo&);             // tick source, measured period
//     hal::Status read(hal::EncoderSample<N>&);        // encoders
//     hal::Status write(const hal::MotorVoltages<N>&); // motors
// for the controller's joint count N.
// A template, not virtual calls: on the MCU it inlines into the timer ISR.
#pragma once

#include "repetita/firmware/controller.hpp"
#include "repetita/hal/encoder.hpp"
#include "repetita/hal/motor.hpp"
#include "repetita/hal/tick_source.hpp"

#include <cstdint>
#include <type_traits>
#include <utility>

namespace repetita::fw {

// A board may also report faults of its own bus or devices that no HAL status carries
// (e.g. a second master on the CAN bus): `std::uint32_t board_faults()` returning Fault
// bits; run_one_tick latches them before the tick, so the tick commands 0 V.
template <class T, class = void>
struct has_board_faults : std::false_type {};
template <class T>
struct has_board_faults<T, std::enable_if_t<std::is_same_v<decltype(std::declval<T&>().board_faults()), std::uint32_t>>>
    : std::true_type {};

template <int N>
struct LoopResult {
  repetita::hal::Status status;  // worst HAL status seen this period
  Command<N> command;            // what was commanded (0 V when faulted)
};

// wait for the tick -> read encoders -> tick (checks period, staleness, finiteness) ->
// write voltages. A HAL timeout on read latches kFaultFeedbackMissing; a HAL error
// latches kFaultHalError. Voltages are written every period, zeros when faulted, so
// the drive always hears the safe command.
template <int N, class Hal>
LoopResult<N> run_one_tick(Controller<N>& ctl, Hal& hal) {
  static_assert(repetita::hal::is_tick_source<Hal>::value, "Hal needs Status wait(TickInfo&)");
  static_assert(repetita::hal::is_encoder_input<Hal, N>::value,
                "Hal needs Status read(EncoderSample<N>&)");
  static_assert(repetita::hal::is_motor_output<Hal, N>::value,
                "Hal needs Status write(const MotorVoltages<N>&)");
  using repetita::hal::Status;
  LoopResult<N> r{Status::kOk, Command<N>{}};

  repetita::hal::TickInfo tick{};
  const Status ts = hal.wait(tick);
  repetita::hal::EncoderSample<N> sample{};
  const Status rs = (ts == Status::kOk) ? hal.read(sample) : Status::kOk;
  if constexpr (has_board_faults<Hal>::value) {
    if (const std::uint32_t bf = hal.board_faults(); bf != kFaultNone) ctl.latch_fault(bf);
  }
  if (ts != Status::kOk) {
    ctl.latch_fault(kFaultHalError);
    r.status = ts;
    r.command = ctl.tick_without_measurement();
  } else if (rs == Status::kTimeout) {
    r.status = rs;
    r.command = ctl.tick_without_measurement();
  } else if (rs != Status::kOk) {
    ctl.latch_fault(kFaultHalError);
    r.status = rs;
    r.command = ctl.tick(sample, tick.measured_period_s);  // faulted: the safe command
  } else {
    r.command = ctl.tick(sample, tick.measured_period_s);
  }

  repetita::hal::MotorVoltages<N> out{};
  for (int j = 0; j < N; ++j) out.V_v[j] = r.command.V_v[j];
  const Status ws = hal.write(out);
  if (ws != Status::kOk) {
    ctl.latch_fault(kFaultHalError);
    r.status = ws;
    r.command.faults = ctl.faults();
  }
  return r;
}

}  // namespace repetita::fw
