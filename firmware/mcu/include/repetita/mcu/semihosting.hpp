// ARM semihosting (Arm IHI 0073 / "Semihosting for AArch32 and AArch64"): the image asks
// the debugger -- here QEMU with `-semihosting-config enable=on,target=native` -- to do
// console and file I/O and to exit with a status. `bkpt 0xAB` with the operation in r0
// and a pointer to its argument block in r1; the result comes back in r0.
//
// Only for the emulated board and for a board with a debugger attached: on a board
// running free, `bkpt` faults. The real board's main talks through the HAL instead.
#pragma once

#include <cstddef>
#include <cstdint>

namespace repetita::mcu::sh {

enum class Op : std::uint32_t {
  kOpen = 0x01,
  kClose = 0x02,
  kWrite0 = 0x04,
  kWrite = 0x05,
  kRead = 0x06,
  kFlen = 0x0C,
  kGetCmdline = 0x15,
  kExit = 0x18,
  kExitExtended = 0x20,
};

// SYS_OPEN modes, as fopen() strings: "r"=0, "rb"=1, "w"=4, "wb"=5, "a"=8.
enum class Mode : std::uint32_t { kRead = 0, kReadBinary = 1, kWrite = 4, kWriteBinary = 5 };

// Raw call; arg points to the operation's parameter block (or a string for SYS_WRITE0).
std::int32_t call(Op op, const void* arg);

// Null-terminated string to the debug console (QEMU: its stderr).
void write0(const char* s);

// Host file I/O. Paths are the host's (relative to QEMU's working directory).
// open() returns a handle >= 0 or -1.
int open(const char* path, Mode mode);
void close(int handle);
// Returns true when all n bytes were written.
bool write(int handle, const void* data, std::size_t n);
// Returns the number of bytes read (less than n at end of file), or -1 on error.
long read(int handle, void* data, std::size_t n);
// Length of an open file in bytes, or -1.
long file_length(int handle);

// The command line QEMU passes: "<image> <-append text>". Returns false if it does not
// fit into buf (n bytes, including the terminator).
bool get_cmdline(char* buf, std::size_t n);

// Ends the emulation with this status: SYS_EXIT_EXTENDED carries all of it (SYS_EXIT
// would only tell 0 from 1).
[[noreturn]] void exit(int status);

}  // namespace repetita::mcu::sh
