// Fuzz harnesses (issue 7, item 1): one function per target, shared by the libFuzzer
// executables (REPETITA_FUZZ=ON, clang) and by the corpus/regression replay test of the
// regular build, so every checked-in input keeps being run by the same code.
//
// A harness returns normally for any input the code under test handles correctly
// (including rejecting it with the documented error). It calls finding() when a
// property is violated; any other exception escaping it (the TOML loaders may only
// throw repetita::config::ConfigError or std::bad_alloc) is a finding too.
#pragma once

#include <cstddef>
#include <cstdint>

namespace repetita::fuzz {

// A violated property: the fuzz build aborts (libFuzzer saves the input), the replay
// test throws so Catch2 reports it.
[[noreturn]] void finding(const char* what);

int fuzz_can(const std::uint8_t* data, std::size_t size);         // CAN codec
int fuzz_gain_table(const std::uint8_t* data, std::size_t size);  // fw::Controller::init + tick
int fuzz_robot(const std::uint8_t* data, std::size_t size);       // model::load_robot
int fuzz_controller(const std::uint8_t* data, std::size_t size);  // gaingen::load_controller_config
int fuzz_scenario(const std::uint8_t* data, std::size_t size);    // scenario::load_scenario

}  // namespace repetita::fuzz
