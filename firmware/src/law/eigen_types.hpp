// Fixed-size Eigen views of the core's plain float arrays, for joint count N. Private
// to the core: it is compiled with its own Eigen configuration (firmware/CMakeLists.txt).
#pragma once

#include <Eigen/Core>

#include "repetita/firmware/joints.hpp"

// The tick's components are small and called once per tick: inline them into the law
// (GCC and Clang otherwise keep the larger ones out of line, ~10 % more instructions).
#define REPETITA_FW_INLINE __attribute__((always_inline)) inline
// A path the loop rarely takes (a lost reading): kept out of the law's hot code, so its
// registers and size do not cost the common tick.
#define REPETITA_FW_COLD __attribute__((noinline, cold))

namespace repetita::fw {

template <int N>
struct EigenTypes {
  static constexpr int S = states_of(N);
  using Vec = Eigen::Matrix<float, N, 1>;
  using State = Eigen::Matrix<float, S, 1>;
  using Mat = Eigen::Matrix<float, N, N, Eigen::RowMajor>;
  using Gain = Eigen::Matrix<float, N, S, Eigen::RowMajor>;
  using CMapMat = Eigen::Map<const Mat>;
  using CMapGain = Eigen::Map<const Gain>;
  using CMapVec = Eigen::Map<const Vec>;
  using MapVec = Eigen::Map<Vec>;
  using CMapState = Eigen::Map<const State>;
  using MapState = Eigen::Map<State>;
};

}  // namespace repetita::fw
