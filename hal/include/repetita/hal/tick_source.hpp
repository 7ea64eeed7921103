// Tick source. A type `T` models TickSource when it has
//     repetita::hal::Status T::wait(repetita::hal::TickInfo& out);
// It returns when the next control period starts (a timer interrupt on the MCU,
// clock_nanosleep on CLOCK_MONOTONIC on Linux, immediately in lockstep simulation)
// and reports the time and the MEASURED period since the previous tick, so the
// controller can detect a missed deadline instead of assuming sigma.
#pragma once

#include <type_traits>
#include <utility>

#include "repetita/hal/status.hpp"

namespace repetita::hal {

template <class T, class = void>
struct is_tick_source : std::false_type {};
template <class T>
struct is_tick_source<T, std::enable_if_t<std::is_same_v<
    decltype(std::declval<T&>().wait(std::declval<TickInfo&>())), Status>>>
    : std::true_type {};

}  // namespace repetita::hal
