// Link guard: links the firmware core with malloc/free/calloc/realloc, operator
// new/delete and the exception allocator wrapped (-Wl,--wrap=...) and no __wrap_*
// defined anywhere, so the link FAILS if the core references any of them. Then it
// runs init + ticks on a tiny static table (flash-style const data, no heap here
// either) and exits 0 only if the controller ran.
#include "repetita/firmware/controller.hpp"
#include "repetita/firmware/crc32.hpp"

using namespace repetita::fw;

namespace {
TableStep g_steps[4];
TableHeader g_header;
}  // namespace

int main() {
  for (TableStep& s : g_steps) {
    for (int j = 0; j < kJoints; ++j) {
      s.q_d_rad[j] = 1.f;
      s.qd_d_radps[j] = 0.f;
      s.V_d_v[j] = 1.f;
      s.K[j * kStates + j] = 100.f;
      s.pinvB_lower[j * kJoints + j] = 1000.f;
      s.A_lower[j * kJoints + j] = 1.f;
      s.B_lower[j * kJoints + j] = 1e-3f;
    }
  }
  g_header = TableHeader{kTableMagic, kTableFormatVersion, 4u, 1u, 4u,
                         static_cast<std::uint32_t>(Interpolation::kLinear), 1e-3f, 40.f, 0u,
                         crc32(g_steps, sizeof g_steps), EstimatorParams{}};
  Controller c;
  if (c.init(GainTable{&g_header, g_steps, "guard"}) != TableError::kOk) return 1;
  Measurement m{};
  float v = 0.f;
  for (std::uint64_t k = 0; k < 8; ++k) {
    for (int j = 0; j < kJoints; ++j) m.q_rad[j] = 0.99f;
    m.timestamp_ns = k + 1u;
    const Command cmd = c.tick(m, 1e-3f);
    if (cmd.faults != 0u) return 2;
    v += cmd.V_v[0];
  }
  return v > 0.f ? 0 : 3;  // e = 0.01 > 0, K > 0: V = V_d + K e > 0
}
