// Gain-table harness: fw::Controller::init on an arbitrary header and data, then a few
// ticks with arbitrary measurements. Properties (what the firmware promises):
//  - init never reads outside the n_stored steps the header declares;
//  - init accepts only a table whose every check holds (re-checked here independently);
//  - every command is finite and within +-v_max; while any fault is latched it is 0 V.
//
// Input: 1 flag byte (bit 0: replace data_crc32 with the data's true CRC so the fuzzer
// gets past the CRC to the data checks and the ticks; bit 1: TDC on; bit 2: check
// deadlines), the 140-byte TableHeader (format 2: with the estimator block), n_stored
// TableSteps (zero-padded when the input is short), then ticks of 1 op byte (bit 3: the
// sample carries a current) + 3 q + 3 qd + 1 period + 3 i_a float32.
#include "harness.hpp"

#include "repetita/firmware/controller.hpp"
#include "repetita/firmware/crc32.hpp"

#include <cmath>
#include <cstring>
#include <vector>

namespace repetita::fuzz {
namespace {

using namespace repetita::fw;

// A table's data must exist in memory (flash) for init to read it; bigger declared
// tables than this cannot be backed by a fuzz input and are skipped.
constexpr std::uint32_t kMaxStoredSteps = 512;
constexpr int kMaxTicks = 64;

struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  void take(void* out, std::size_t k) {
    std::memset(out, 0, k);
    const std::size_t m = n < k ? n : k;
    std::memcpy(out, p, m);
    p += m;
    n -= m;
  }
};

bool all_finite(const float* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

bool finite_all(const EstimatorParams& e) {
  return std::isfinite(e.tde_beta) && all_finite(&e.observer_gain[0][0], 9) && all_finite(e.lag_decay, 3) &&
         all_finite(e.lag_gain, 3) && all_finite(e.R_a_ohm, 3) && all_finite(e.K_b_over_r, 3);
}

// The estimator block's contract (table.hpp, EstimatorParams), written again.
bool estimator_ok(const EstimatorParams& e) {
  if (e.estimator > 2u || e.current_lag > 2u || e.actuation_delay_steps > 1u || !finite_all(e)) return false;
  if (e.estimator == 1u && !(e.tde_beta > 0.f && e.tde_beta <= 1.f)) return false;
  if (e.current_lag != 0u) {
    for (int j = 0; j < kJoints; ++j) {
      if (!(e.lag_decay[j] >= 0.f && e.lag_decay[j] < 1.f) || !(e.lag_gain[j] >= 0.f) || !(e.R_a_ohm[j] > 0.f) ||
          !(e.K_b_over_r[j] >= 0.f))
        return false;
    }
  }
  return true;
}

// The header/data checks, written again from table.hpp's contract.
bool should_accept(const TableHeader& h, const std::vector<TableStep>& steps) {
  if (h.magic != kTableMagic || h.format_version != kTableFormatVersion) return false;
  if (h.n_steps == 0u || h.stride == 0u || h.n_steps % h.stride != 0u) return false;
  if (h.n_stored != h.n_steps / h.stride) return false;
  if (h.interpolation > 1u) return false;
  if (!std::isfinite(h.sigma_s) || !(h.sigma_s > 0.f)) return false;
  if (!std::isfinite(h.v_max_v) || !(h.v_max_v > 0.f)) return false;
  if (!estimator_ok(h.estimator)) return false;
  if (crc32(steps.data(), sizeof(TableStep) * h.n_stored) != h.data_crc32) return false;
  for (std::uint32_t i = 0; i < h.n_stored; ++i) {
    if (!all_finite(reinterpret_cast<const float*>(&steps[i]), sizeof(TableStep) / sizeof(float))) return false;
  }
  return true;
}

void check_command(const Controller& c, const Command& cmd, float v_max_v, bool table_ok) {
  for (int j = 0; j < kJoints; ++j) {
    const float V = cmd.V_v[j];
    if (!std::isfinite(V)) finding("non-finite motor voltage commanded");
    if (cmd.faults != kFaultNone && V != 0.f) finding("non-zero voltage while a fault is latched");
    if (table_ok && !(std::abs(V) <= v_max_v)) finding("|V| > v_max commanded");
    if (!table_ok && V != 0.f) finding("voltage commanded without a valid table");
  }
  if (cmd.faults != c.faults()) finding("command's fault word differs from the controller's");
  if (table_ok && cmd.phase >= c.n_steps()) finding("phase outside [0, N)");
}

}  // namespace

int fuzz_gain_table(const std::uint8_t* data, std::size_t size) {
  if (size < 1 + sizeof(TableHeader)) return 0;
  Reader in{data + 1, size - 1};
  const std::uint8_t flags = data[0];
  TableHeader h{};
  in.take(&h, sizeof h);
  if (h.n_stored > kMaxStoredSteps) return 0;
  // At least one step so steps is never null (a null pointer is its own error, below).
  std::vector<TableStep> steps(h.n_stored == 0u ? 1u : h.n_stored);
  in.take(steps.data(), sizeof(TableStep) * h.n_stored);
  if ((flags & 1u) != 0u) h.data_crc32 = crc32(steps.data(), sizeof(TableStep) * h.n_stored);

  Settings settings;
  settings.tdc_enabled = (flags & 2u) != 0u;
  settings.check_deadline = (flags & 4u) != 0u;
  Controller c;
  if (c.init(GainTable{nullptr, steps.data(), "fuzz"}, settings) != TableError::kNullPointer ||
      c.init(GainTable{&h, nullptr, "fuzz"}, settings) != TableError::kNullPointer) {
    finding("null table pointer not refused");
  }
  const TableError err = c.init(GainTable{&h, steps.data(), "fuzz"}, settings);
  const bool ok = err == TableError::kOk;
  if (ok != should_accept(h, steps)) finding(ok ? "init accepted an invalid table" : "init refused a valid table");
  if (ok != (c.faults() == kFaultNone)) finding("init result and fault word disagree");

  std::uint64_t t_ns = 1'000'000u;
  for (int i = 0; i < kMaxTicks && in.n > 0; ++i) {
    std::uint8_t op = 0;
    in.take(&op, 1);
    Measurement m{};
    float period_s = 0.f;
    in.take(m.q_rad, sizeof m.q_rad);
    in.take(m.qd_radps, sizeof m.qd_radps);
    in.take(&period_s, sizeof period_s);
    in.take(m.i_a, sizeof m.i_a);
    m.has_current = (op & 0x08u) != 0u;
    t_ns += (op & 0x80u) != 0u ? 0u : 1'000'000u;  // a repeated timestamp now and then
    m.timestamp_ns = t_ns;
    Command cmd{};
    switch (op & 0x7u) {
      case 5: cmd = c.tick_without_measurement(); break;
      case 6: c.reset(static_cast<std::uint32_t>(op) * 977u); continue;
      case 7: c.latch_fault(kFaultHalError); cmd = c.tick(m, period_s); break;
      default: cmd = c.tick(m, period_s); break;
    }
    check_command(c, cmd, h.v_max_v, ok);
  }
  return 0;
}

}  // namespace repetita::fuzz
