// Motor voltage output. A type `M` models MotorOutput when it has
//     repetita::hal::Status M::write(const repetita::hal::MotorVoltages<N>& v);
// It applies (or sends) one voltage per motor; the values are already clamped by the
// controller. Writing all zeros must always be possible: it is the safe state.
#pragma once

#include <type_traits>
#include <utility>

#include "repetita/hal/status.hpp"

namespace repetita::hal {

template <class M, int N, class = void>
struct is_motor_output : std::false_type {};
template <class M, int N>
struct is_motor_output<M, N, std::enable_if_t<std::is_same_v<
    decltype(std::declval<M&>().write(std::declval<const MotorVoltages<N>&>())), Status>>>
    : std::true_type {};

}  // namespace repetita::hal
