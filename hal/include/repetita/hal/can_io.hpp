// CAN frame I/O. A type `C` models CanIo when it has
//     repetita::hal::Status C::send(const repetita::hal::CanFrame& f);
//     repetita::hal::Status C::receive(repetita::hal::CanFrame& out, std::uint64_t deadline_ns);
// send() queues one frame without blocking (kError when the bus is off or the queue is
// full); receive() waits for one frame until the monotonic deadline and returns
// kTimeout when none arrived. The SocketCAN transport (Linux) and the MCU's CAN
// peripheral implement the same calls; the protocol codec (hal/can/) stays I/O-free.
#pragma once

#include <cstdint>
#include <type_traits>
#include <utility>

#include "repetita/hal/can_frame.hpp"
#include "repetita/hal/status.hpp"

namespace repetita::hal {

template <class C, class = void>
struct is_can_io : std::false_type {};
template <class C>
struct is_can_io<C, std::enable_if_t<
    std::is_same_v<decltype(std::declval<C&>().send(std::declval<const CanFrame&>())), Status> &&
    std::is_same_v<decltype(std::declval<C&>().receive(std::declval<CanFrame&>(),
                                                       std::uint64_t{})), Status>>>
    : std::true_type {};

}  // namespace repetita::hal
