// Renders the protocol's signal table (repetita/can/protocol.hpp) as a DBC file.
// Deterministic: no date, path or version stamp, so the committed docs/repetita.dbc
// can be compared byte for byte with a fresh rendering.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "repetita/can/protocol.hpp"

namespace repetita::can::dbc {

// One concrete message of the bus: a layout instantiated for a node.
struct BusMessage {
  const MessageLayout* layout;
  std::uint8_t node;  // 0 for NMT and SYNC
  std::uint32_t id;
  std::string name;   // e.g. "Feedback_Drive1"
  std::string sender;
  std::vector<std::string> receivers;
};

std::string node_name(std::uint8_t node);
// The bus of an arm with `joints` drives (nodes 1..joints) and the controller.
std::vector<BusMessage> bus_messages(int joints);
std::string render_dbc(int joints);

}  // namespace repetita::can::dbc
