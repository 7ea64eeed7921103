#include "repetita/mcu/writer.hpp"

#include <cstring>

#include "repetita/mcu/semihosting.hpp"

namespace repetita::mcu {

std::uint32_t bits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

float from_bits(std::uint32_t b) {
  float v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

Writer& Writer::chr(char c) {
  if (used_ == kCapacity) flush();
  buf_[used_++] = c;
  return *this;
}

Writer& Writer::raw(const char* data, std::size_t n) {
  while (n > 0) {
    if (used_ == kCapacity) flush();
    const std::size_t room = kCapacity - used_;
    const std::size_t chunk = n < room ? n : room;
    std::memcpy(buf_ + used_, data, chunk);
    used_ += chunk;
    data += chunk;
    n -= chunk;
  }
  return *this;
}

Writer& Writer::str(const char* s) {
  while (*s != '\0') chr(*s++);
  return *this;
}

Writer& Writer::u32(std::uint32_t v) {
  char digits[10];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  while (n > 0) chr(digits[--n]);
  return *this;
}

Writer& Writer::i32(std::int32_t v) {
  if (v < 0) {
    chr('-');
    // Two's complement magnitude, correct for INT32_MIN too.
    return u32(0u - static_cast<std::uint32_t>(v));
  }
  return u32(static_cast<std::uint32_t>(v));
}

Writer& Writer::hex32(std::uint32_t v) {
  static constexpr char kHex[] = "0123456789abcdef";
  for (int shift = 28; shift >= 0; shift -= 4) chr(kHex[(v >> shift) & 0xFu]);
  return *this;
}

Writer& Writer::flt(float v, int decimals) {
  const std::uint32_t b = bits(v);
  if ((b & 0x7F800000u) == 0x7F800000u) return str((b & 0x007FFFFFu) != 0u ? "nan" : (b >> 31) != 0u ? "-inf" : "inf");
  if ((b >> 31) != 0u) {
    chr('-');
    v = -v;
  }
  if (decimals < 0) decimals = 0;
  if (decimals > 9) decimals = 9;
  // Scale into [1, 1e9) for an exponent form when the fixed form would lose it all.
  int exp10 = 0;
  if (v != 0.0f && (v >= 1e9f || v < 1e-3f)) {
    while (v >= 10.0f) { v /= 10.0f; ++exp10; }
    while (v < 1.0f) { v *= 10.0f; --exp10; }
  }
  std::uint32_t scale = 1u;
  for (int i = 0; i < decimals; ++i) scale *= 10u;
  // Round in double: float would lose digits of the fraction.
  const double scaled = static_cast<double>(v) * scale + 0.5;
  const auto whole = static_cast<std::uint64_t>(scaled);
  u32(static_cast<std::uint32_t>(whole / scale));
  if (decimals > 0) {
    chr('.');
    std::uint32_t frac = static_cast<std::uint32_t>(whole % scale);
    for (std::uint32_t div = scale / 10u; div > 0u; div /= 10u) {
      chr(static_cast<char>('0' + frac / div));
      frac %= div;
    }
  }
  if (exp10 != 0) chr('e').i32(exp10);
  return *this;
}

bool Writer::flush() {
  if (used_ == 0) return ok_;
  if (handle_ < 0) {
    buf_[used_] = '\0';
    sh::write0(buf_);
  } else if (!sh::write(handle_, buf_, used_)) {
    ok_ = false;
  }
  used_ = 0;
  return ok_;
}

}  // namespace repetita::mcu
