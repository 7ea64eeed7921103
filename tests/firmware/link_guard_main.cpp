// Link guard: links the firmware core with malloc/free/calloc/realloc, operator
// new/delete and the exception allocator wrapped (-Wl,--wrap=...) and no __wrap_*
// defined anywhere, so the link FAILS if the core references any of them. Then it
// runs init + ticks on a tiny static table (flash-style const data, no heap here
// either) and exits 0 only if the controller ran.
//
// It does so for every joint count 1..7: each Controller<N> is its own object file of
// the library (firmware/CMakeLists.txt), and only a referenced object file is linked,
// so referencing init/tick of every N puts every instantiation under the guard.
// Exit code: 0, or 10 * N + why for the first count that failed.
#include "repetita/firmware/controller.hpp"
#include "repetita/firmware/crc32.hpp"

using namespace repetita::fw;

namespace {

template <int N>
TableStep<N> g_steps[4];
template <int N>
TableStep<N> g_increments[4];
template <int N>
TableHeader<N> g_header;

template <int N>
int run() {
  constexpr int kStates = Controller<N>::kStates;
  for (TableStep<N>& s : g_steps<N>) {
    for (int j = 0; j < N; ++j) {
      s.q_d_rad[j] = 1.f;
      s.qd_d_radps[j] = 0.f;
      s.V_d_v[j] = 1.f;
      s.K[j * kStates + j] = 100.f;
      s.pinvB_lower[j * N + j] = 1000.f;
      s.A_lower[j * N + j] = 1.f;
      s.B_lower[j * N + j] = 1e-3f;
    }
  }
  g_header<N> = TableHeader<N>{kTableMagic, kTableFormatVersion, static_cast<std::uint32_t>(N), 4u, 1u, 4u,
                               static_cast<std::uint32_t>(Interpolation::kLinear), 1e-3f, 40.f, 0u,
                               crc32(g_steps<N>, sizeof g_steps<N>), LawVariant<N>{}};
  for (std::uint32_t i = 0; i < 4u; ++i) table_increment(g_steps<N>, 4u, i, g_increments<N>[i]);
  Controller<N> c;
  if (c.init(GainTable<N>{&g_header<N>, g_steps<N>, "guard", stores_increments(N) ? g_increments<N> : nullptr}) !=
      TableError::kOk)
    return 1;
  Measurement<N> m{};
  float v = 0.f;
  for (std::uint64_t k = 0; k < 8; ++k) {
    for (int j = 0; j < N; ++j) m.q_rad[j] = 0.99f;
    m.timestamp_ns = k + 1u;
    const Command<N> cmd = c.tick(m, 1e-3f);
    if (cmd.faults != 0u) return 2;
    v += cmd.V_v[N - 1];
  }
  return v > 0.f ? 0 : 3;  // e = 0.01 > 0, K > 0: V = V_d + K e > 0
}

template <int... Ns>
int run_all() {
  int rc = 0;
  const auto note = [&rc](int n, int r) {
    if (rc == 0 && r != 0) rc = 10 * n + r;  // the first count that failed
  };
  (note(Ns, run<Ns>()), ...);
  return rc;
}

}  // namespace

int main() { return run_all<1, 2, 3, 4, 5, 6, 7>(); }
