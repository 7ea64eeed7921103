// A classic CAN 2.0 data frame, the one type every CAN transport (SocketCAN on Linux,
// the MCU's bxCAN) and the protocol codec (hal/can/) share. Plain data: no pointers,
// no heap, trivially copyable, so it can sit in fixed-size ring buffers and ISRs.
#pragma once

#include <cstdint>

namespace repetita::hal {

inline constexpr std::uint8_t kCanMaxDataBytes = 8u;

struct CanFrame {
  std::uint32_t id;  // 11-bit standard identifier (CiA 301 COB-ID); extended ids unused
  std::uint8_t len;  // data length code, 0..8
  std::uint8_t data[kCanMaxDataBytes];
};

}  // namespace repetita::hal
