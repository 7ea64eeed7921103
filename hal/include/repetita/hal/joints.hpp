// The joint count: the one definition every layer takes it from (the HAL is the lowest
// layer; the firmware core re-exports it in repetita/firmware/joints.hpp).
//
// The HAL data, the CAN codec and the core are templates on the joint count N (fixed
// sizes, no heap: the MCU image instantiates only its own arm's count). The firmware
// library instantiates every count from kMinJoints to kMaxJoints (one object file each,
// firmware/CMakeLists.txt), so a host tool can pick N at run time from a robot file or
// a table header with with_joint_count(), and an image links only the count it uses.
#pragma once

#include <type_traits>

namespace repetita::hal {

inline constexpr int kMinJoints = 1;
inline constexpr int kMaxJoints = 7;  // a 7-DOF arm; CAN node ids 1..7 are the drives'

constexpr bool valid_joint_count(int n) { return n >= kMinJoints && n <= kMaxJoints; }
constexpr int states_of(int n) { return 2 * n; }  // x = [q_d - q; qd_d - qd], eq. (6)

template <int N>
using JointCount = std::integral_constant<int, N>;

// Calls f(JointCount<N>{}) for the run-time count n (1..7) and returns its result;
// `invalid()` is returned for any other n. Host tools use it to enter the template
// world once, at the point where the count is read from a file.
template <class F, class Invalid>
auto with_joint_count(int n, F&& f, Invalid&& invalid) {
  switch (n) {
    case 1: return f(JointCount<1>{});
    case 2: return f(JointCount<2>{});
    case 3: return f(JointCount<3>{});
    case 4: return f(JointCount<4>{});
    case 5: return f(JointCount<5>{});
    case 6: return f(JointCount<6>{});
    case 7: return f(JointCount<7>{});
    default: return invalid();
  }
}

}  // namespace repetita::hal
