// Encoder input. A type `E` models EncoderInput when it has
//     repetita::hal::Status E::read(repetita::hal::EncoderSample<N>& out);
// It fills q, qd and the sample timestamp of every joint, or returns kTimeout when no
// fresh reading arrived in time (CAN feedback missing) or kError. It must not block
// past the tick's deadline. Static interface: see status.hpp for why.
#pragma once

#include <type_traits>
#include <utility>

#include "repetita/hal/status.hpp"

namespace repetita::hal {

template <class E, int N, class = void>
struct is_encoder_input : std::false_type {};
template <class E, int N>
struct is_encoder_input<E, N, std::enable_if_t<std::is_same_v<
    decltype(std::declval<E&>().read(std::declval<EncoderSample<N>&>())), Status>>>
    : std::true_type {};

}  // namespace repetita::hal
