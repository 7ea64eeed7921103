#include "repetita/mcu/semihosting.hpp"

#include <cstring>

namespace repetita::mcu::sh {

namespace {
// ADP_Stopped_ApplicationExit: the reason code of a normal program exit.
constexpr std::uint32_t kApplicationExit = 0x20026u;

using Word = std::uint32_t;

Word word(const void* p) { return static_cast<Word>(reinterpret_cast<std::uintptr_t>(p)); }
Word word(std::size_t n) { return static_cast<Word>(n); }
}  // namespace

std::int32_t call(Op op, const void* arg) {
  Word result;
  // "memory": the host reads and writes the blocks arg points to.
  __asm__ volatile(
      "mov r0, %1\n\t"
      "mov r1, %2\n\t"
      "bkpt 0xAB\n\t"
      "mov %0, r0"
      : "=r"(result)
      : "r"(static_cast<Word>(op)), "r"(arg)
      : "r0", "r1", "memory");
  return static_cast<std::int32_t>(result);
}

void write0(const char* s) { call(Op::kWrite0, s); }

int open(const char* path, Mode mode) {
  const Word block[3] = {word(path), static_cast<Word>(mode), word(std::strlen(path))};
  return call(Op::kOpen, block);
}

void close(int handle) {
  const Word block[1] = {static_cast<Word>(handle)};
  call(Op::kClose, block);
}

bool write(int handle, const void* data, std::size_t n) {
  const Word block[3] = {static_cast<Word>(handle), word(data), word(n)};
  return call(Op::kWrite, block) == 0;  // returns the number of bytes NOT written
}

long read(int handle, void* data, std::size_t n) {
  const Word block[3] = {static_cast<Word>(handle), word(data), word(n)};
  const std::int32_t not_read = call(Op::kRead, block);
  if (not_read < 0 || static_cast<std::size_t>(not_read) > n) return -1;
  return static_cast<long>(n - static_cast<std::size_t>(not_read));
}

long file_length(int handle) {
  const Word block[1] = {static_cast<Word>(handle)};
  return call(Op::kFlen, block);
}

bool get_cmdline(char* buf, std::size_t n) {
  Word block[2] = {word(buf), word(n)};
  return call(Op::kGetCmdline, block) == 0;
}

void exit(int status) {
  const Word block[2] = {kApplicationExit, static_cast<Word>(status)};
  call(Op::kExitExtended, block);
  // A debugger without SYS_EXIT_EXTENDED ignores it: fall back to SYS_EXIT (0 or 1).
  call(Op::kExit, reinterpret_cast<const void*>(static_cast<std::uintptr_t>(
                      status == 0 ? kApplicationExit : 0x20024u /* RunTimeErrorUnknown */)));
  for (;;) __asm__ volatile("bkpt 0");
}

}  // namespace repetita::mcu::sh
