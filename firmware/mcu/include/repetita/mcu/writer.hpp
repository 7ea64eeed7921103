// Buffered text output over semihosting, to the console or to a host file. No stdio:
// newlib's printf family would pull in malloc (and its _write/_sbrk syscalls), which the
// no-heap link guard forbids.
#pragma once

#include <cstddef>
#include <cstdint>

namespace repetita::mcu {

class Writer {
 public:
  // handle < 0: the debug console (SYS_WRITE0); otherwise a semihosting file handle.
  explicit Writer(int handle = -1) : handle_(handle) {}
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer() { flush(); }

  Writer& str(const char* s);
  Writer& chr(char c);
  Writer& raw(const char* data, std::size_t n);  // n bytes as they are
  Writer& u32(std::uint32_t v);
  Writer& i32(std::int32_t v);
  Writer& hex32(std::uint32_t v);  // 8 lower-case hex digits, no prefix
  // Human-readable float: sign, integer part and `decimals` fraction digits (at most 9),
  // or an exponent form for very large/small values. For logs, not for comparisons
  // (compare bit patterns: hex32(bits(x))).
  Writer& flt(float v, int decimals = 6);
  Writer& nl() { return chr('\n'); }
  // Returns false if a file write failed (sticky).
  bool flush();
  bool ok() const { return ok_; }

 private:
  static constexpr std::size_t kCapacity = 512;
  int handle_;
  bool ok_ = true;
  std::size_t used_ = 0;
  char buf_[kCapacity + 1];
};

// A float's IEEE-754 bit pattern.
std::uint32_t bits(float v);
float from_bits(std::uint32_t b);

}  // namespace repetita::mcu
