// Prints one line per test frame for tests/can/dbc_canmatrix.py:
//   <id decimal> <data hex> <Signal>=<decoded physical value> ...
// The values are what the C++ codec decodes from its own bytes (%.17g), so an
// independent DBC reader must decode the same numbers and re-encode the same bytes.
#include <cstdio>

#include "repetita/can/protocol.hpp"

using namespace repetita::can;

namespace {
int failures = 0;

void print(const CanFrame& f) {
  std::printf("%u ", static_cast<unsigned>(f.id));
  for (unsigned i = 0; i < f.len; ++i) std::printf("%02X", f.data[i]);
  MessageKind k{};
  std::uint8_t node = 0;
  if (!classify(f.id, k, node)) {
    ++failures;
    return;
  }
  const MessageLayout& l = layout(k);
  for (std::uint8_t i = 0; i < l.signal_count; ++i) {
    double v = 0;
    if (!decode_signal(f, l.signals[i], v)) ++failures;
    std::printf(" %s=%.17g", l.signals[i].name, v);
  }
  std::printf("\n");
}

void emit(CodecResult r, const CanFrame& f) {
  if (!r) {
    std::fprintf(stderr, "can_vectors: encode failed: %s (%s)\n", to_string(r.status),
                 r.signal ? r.signal : "-");
    ++failures;
    return;
  }
  print(f);
}
}  // namespace

int main() {
  CanFrame f{};
  emit(encode(Sync{1}, f), f);
  emit(encode(Sync{240}, f), f);
  emit(encode(NmtCommand{NmtCommandSpecifier::kStart, 0}, f), f);
  const double positions[] = {0.0, 1.0, -2.5, 3.14159, -49.9, 50.2, 1e-7};
  const double velocities[] = {0.0, -0.5, 0.3, 3.9999, -4.0, 1.234567, -1e-5};
  for (int i = 0; i < 7; ++i) {
    const std::uint8_t node = drive_node(static_cast<std::uint8_t>(i % 3));
    emit(encode(node, DriveFeedback{positions[i], velocities[i], static_cast<std::uint8_t>(i & 0x3),
                                    static_cast<std::uint8_t>(1 + 37 * i)},
                f),
         f);
  }
  const double volts[] = {0.0, 12.346, -40.0, 40.0, 65.534, -65.536, 0.001};
  for (int i = 0; i < 7; ++i) {
    emit(encode(drive_node(static_cast<std::uint8_t>(i % 3)),
                VoltageCommand{volts[i], static_cast<std::uint8_t>(240 - 30 * i)}, f),
         f);
  }
  emit(encode(1, Heartbeat{NmtState::kOperational}, f), f);
  emit(encode(kControllerNode, Heartbeat{NmtState::kPreOperational}, f), f);
  emit(encode(2, Emcy{kEmcyRpdoTimeout, 0x11, 7, 9, 0x123456}, f), f);
  emit(encode(kControllerNode, Emcy{kEmcySoftware, 0x81, 255, 240, 0xFFFFFF}, f), f);
  return failures == 0 ? 0 : 1;
}
