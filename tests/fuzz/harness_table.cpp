// Gain-table harness: fw::Controller<N>::init on an arbitrary header and data, then a
// few ticks with arbitrary measurements, for a joint count N the input chooses (1..7,
// every instantiation of the core). Properties (what the firmware promises):
//  - init never reads outside the n_stored steps the header declares;
//  - init accepts only a table whose every check holds (re-checked here independently),
//    the joint count in the header included;
//  - the same bytes read by the core of another joint count (a table flashed for the
//    wrong arm) are accepted only if every check holds for that count, so a table of
//    count N is always refused there (kJointCountMismatch);
//  - every command is finite and within +-v_max; while any fault is latched it is 0 V;
//    no voltage-limit status bit of a motor the arm does not have.
//
// Input (table format 3): 1 flag byte (bit 0: replace data_crc32 with the data's true
// CRC so the fuzzer gets past the CRC to the data checks and the ticks; bit 1: TDC on;
// bit 2: check deadlines), 1 joint-count byte (N = 1 + byte % 7), the TableHeader<N>
// (with joint_count and the law block), n_stored TableStep<N> (zero-padded when the
// input is short), then ticks of 1 op byte (bit 3: the sample carries a current) +
// N q + N qd + 1 period + N i_a float32.
//
// Older inputs (table format 2, before the joint count: flag byte, then the 140-byte
// 3-joint header with format_version 2, 3-joint steps and ticks), as in the checked-in
// corpus and regressions, are recognised by the magic right after the flag byte and
// version 2, and read as the same 3-joint table in format 3 (the header gains
// joint_count = 3 after format_version; nothing else moved), so they keep testing what
// they were written for.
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
    if (m > 0) std::memcpy(out, p, m);
    p += m;
    n -= m;
  }
};

bool all_finite(const float* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

template <int N>
bool finite_all(const LawVariant<N>& e) {
  return std::isfinite(e.tde_beta) && all_finite(&e.observer_gain[0][0], 3 * N) && all_finite(e.lag_decay, N) &&
         all_finite(e.lag_inversion_gain, N) && all_finite(e.R_a_ohm, N) && all_finite(e.K_b_over_r, N);
}

// The law block's contract (table.hpp, LawVariant), written again.
template <int N>
bool law_ok(const LawVariant<N>& e) {
  if (e.disturbance > 2u || e.current_lag > 2u || e.actuation_delay_steps > 1u || !finite_all(e)) return false;
  if (e.disturbance == 1u && !(e.tde_beta > 0.f && e.tde_beta <= 1.f)) return false;
  if (e.current_lag != 0u) {
    for (int j = 0; j < N; ++j) {
      if (!(e.lag_decay[j] >= 0.f && e.lag_decay[j] < 1.f) || !(e.lag_inversion_gain[j] >= 0.f) ||
          !(e.R_a_ohm[j] > 0.f))
        return false;
    }
  }
  return true;
}

// The header/data checks, written again from table.hpp's contract.
template <int N>
bool should_accept(const TableHeader<N>& h, const std::vector<TableStep<N>>& steps) {
  if (h.magic != kTableMagic || h.format_version != kTableFormatVersion) return false;
  if (h.joint_count != static_cast<std::uint32_t>(N)) return false;
  if (h.n_steps == 0u || h.stride == 0u || h.n_steps % h.stride != 0u) return false;
  if (h.n_stored != h.n_steps / h.stride) return false;
  if (h.interpolation > 1u) return false;
  if (!std::isfinite(h.sigma_s) || !(h.sigma_s > 0.f)) return false;
  if (!std::isfinite(h.v_max_v) || !(h.v_max_v > 0.f)) return false;
  if (!law_ok(h.law)) return false;
  if (crc32(steps.data(), sizeof(TableStep<N>) * h.n_stored) != h.data_crc32) return false;
  static_assert(sizeof(TableStep<N>) == sizeof(float) * table_step_floats(N), "TableStep<N> is unpadded float32");
  for (std::uint32_t i = 0; i < h.n_stored; ++i) {
    if (!all_finite(reinterpret_cast<const float*>(&steps[i]), sizeof(TableStep<N>) / sizeof(float))) return false;
  }
  return true;
}

template <int N>
void check_command(const Controller<N>& c, const Command<N>& cmd, float v_max_v, bool table_ok) {
  for (int j = 0; j < N; ++j) {
    const float V = cmd.V_v[j];
    if (!std::isfinite(V)) finding("non-finite motor voltage commanded");
    if (cmd.faults != kFaultNone && V != 0.f) finding("non-zero voltage while a fault is latched");
    if (table_ok && !(std::abs(V) <= v_max_v)) finding("|V| > v_max commanded");
    if (!table_ok && V != 0.f) finding("voltage commanded without a valid table");
  }
  const std::uint32_t limits = cmd.status & kStatusVoltageLimitAny;
  if ((limits >> N) != 0u) finding("voltage-limit status bit of a motor the arm does not have");
  if (cmd.saturated != (limits != 0u)) finding("saturated flag and voltage-limit bits disagree");
  if (cmd.faults != c.faults()) finding("command's fault word differs from the controller's");
  if (table_ok && cmd.phase >= c.n_steps()) finding("phase outside [0, N)");
}

// The table bytes (header, then steps) as the core of joint count M reads them.
template <int M>
struct TableView {
  TableHeader<M> header{};
  std::vector<TableStep<M>> steps;
  bool backed = false;  // n_stored small enough to be read from the input

  TableView(const std::uint8_t* p, std::size_t n, bool fix_crc) {
    Reader in{p, n};
    in.take(&header, sizeof header);
    if (header.n_stored > kMaxStoredSteps) return;
    // At least one step so steps is never null (a null pointer is its own error).
    steps.resize(header.n_stored == 0u ? 1u : header.n_stored);
    in.take(steps.data(), sizeof(TableStep<M>) * header.n_stored);
    if (fix_crc) header.data_crc32 = crc32(steps.data(), sizeof(TableStep<M>) * header.n_stored);
    // The increments are derived data (table.hpp): made here, right, from the steps read.
    increments.resize(steps.size());
    for (std::uint32_t i = 0; i < header.n_stored; ++i) table_increment(steps.data(), header.n_stored, i, increments[i]);
    backed = true;
  }
  std::vector<TableStep<M>> increments;
  GainTable<M> view() const {
    return GainTable<M>{&header, steps.data(), "fuzz", stores_increments(M) ? increments.data() : nullptr};
  }
  std::size_t bytes() const { return sizeof header + sizeof(TableStep<M>) * header.n_stored; }
};

// A Controller<M> given the bytes of a table meant for another count: accepted exactly
// when every check holds for M (which includes joint_count == M).
template <int M>
void check_other_count(const std::uint8_t* p, std::size_t n, bool fix_crc, const Settings& settings) {
  const TableView<M> t(p, n, fix_crc);
  if (!t.backed) return;
  Controller<M> c;
  const TableError err = c.init(t.view(), settings);
  const bool ok = err == TableError::kOk;
  if (ok != should_accept(t.header, t.steps))
    finding(ok ? "init accepted an invalid table (read at another joint count)"
               : "init refused a valid table (read at another joint count)");
  if (t.header.magic == kTableMagic && t.header.format_version == kTableFormatVersion &&
      t.header.joint_count != static_cast<std::uint32_t>(M) && err != TableError::kJointCountMismatch)
    finding("a table of another joint count not refused with joint_count_mismatch");
  if (!ok) {
    Measurement<M> m{};
    const Command<M> cmd = c.tick(m, 1e-3f);
    check_command(c, cmd, t.header.v_max_v, false);
  }
}

template <int N>
int fuzz_table_of(std::uint8_t flags, const std::uint8_t* p, std::size_t n) {
  if (n < sizeof(TableHeader<N>)) return 0;
  const bool fix_crc = (flags & 1u) != 0u;
  const TableView<N> t(p, n, fix_crc);
  if (!t.backed) return 0;
  const TableHeader<N>& h = t.header;

  Settings settings;
  settings.tdc_enabled = (flags & 2u) != 0u;
  settings.check_deadline = (flags & 4u) != 0u;
  Controller<N> c;
  if (c.init(GainTable<N>{nullptr, t.steps.data(), "fuzz"}, settings) != TableError::kNullPointer ||
      c.init(GainTable<N>{&h, nullptr, "fuzz"}, settings) != TableError::kNullPointer) {
    finding("null table pointer not refused");
  }
  const TableError err = c.init(t.view(), settings);
  const bool ok = err == TableError::kOk;
  if (ok != should_accept(h, t.steps)) finding(ok ? "init accepted an invalid table" : "init refused a valid table");
  if (ok != (c.faults() == kFaultNone)) finding("init result and fault word disagree");
  if (h.magic == kTableMagic && h.format_version == kTableFormatVersion &&
      h.joint_count != static_cast<std::uint32_t>(N) && err != TableError::kJointCountMismatch)
    finding("a table of another joint count not refused with joint_count_mismatch");

  // The same bytes flashed for the neighbouring counts' cores.
  if constexpr (N > kMinJoints) check_other_count<N - 1>(p, n, fix_crc, settings);
  if constexpr (N < kMaxJoints) check_other_count<N + 1>(p, n, fix_crc, settings);

  Reader in{p + t.bytes(), n > t.bytes() ? n - t.bytes() : 0u};
  std::uint64_t t_ns = 1'000'000u;
  for (int i = 0; i < kMaxTicks && in.n > 0; ++i) {
    std::uint8_t op = 0;
    in.take(&op, 1);
    Measurement<N> m{};
    float period_s = 0.f;
    in.take(m.q_rad, sizeof m.q_rad);
    in.take(m.qd_radps, sizeof m.qd_radps);
    in.take(&period_s, sizeof period_s);
    in.take(m.i_a, sizeof m.i_a);
    m.has_current = (op & 0x08u) != 0u;
    t_ns += (op & 0x80u) != 0u ? 0u : 1'000'000u;  // a repeated timestamp now and then
    m.timestamp_ns = t_ns;
    Command<N> cmd{};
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

// Format 2 (3 joints, no joint_count field): magic and version 2 right after the flag byte.
constexpr std::size_t kLegacyHeaderBytes = 140;
static_assert(sizeof(TableHeader<3>) == kLegacyHeaderBytes + sizeof(std::uint32_t),
              "format 3's 3-joint header is format 2's plus joint_count");
bool is_legacy(const std::uint8_t* data, std::size_t size) {
  if (size < 1 + kLegacyHeaderBytes) return false;
  std::uint32_t magic = 0, version = 0;
  std::memcpy(&magic, data + 1, sizeof magic);
  std::memcpy(&version, data + 5, sizeof version);
  return magic == kTableMagic && version == 2u;
}

}  // namespace

int fuzz_gain_table(const std::uint8_t* data, std::size_t size) {
  if (is_legacy(data, size)) {
    // Rewrite as format 3 at N = 3: flags, count byte, magic, version 3, joint_count 3,
    // the rest of the header and everything after it unchanged.
    std::vector<std::uint8_t> v;
    v.reserve(size + 5);
    v.push_back(data[0]);
    v.push_back(2u);  // N = 1 + 2 % 7 = 3
    v.insert(v.end(), data + 1, data + 5);  // magic
    const std::uint32_t version = kTableFormatVersion, joints = 3u;
    const auto* pv = reinterpret_cast<const std::uint8_t*>(&version);
    const auto* pj = reinterpret_cast<const std::uint8_t*>(&joints);
    v.insert(v.end(), pv, pv + sizeof version);
    v.insert(v.end(), pj, pj + sizeof joints);
    v.insert(v.end(), data + 9, data + size);
    return fuzz_table_of<3>(v[0], v.data() + 2, v.size() - 2);
  }
  if (size < 2) return 0;
  const std::uint8_t flags = data[0];
  const int n = 1 + data[1] % kMaxJoints;
  return with_joint_count(
      n, [&](auto count) { return fuzz_table_of<decltype(count)::value>(flags, data + 2, size - 2); },
      [] { return 0; });
}

}  // namespace repetita::fuzz
