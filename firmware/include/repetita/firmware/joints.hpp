// The joint count of the core: the HAL's definition (repetita/hal/joints.hpp).
#pragma once

#include "repetita/hal/joints.hpp"

namespace repetita::fw {

using hal::JointCount;
using hal::kMaxJoints;
using hal::kMinJoints;
using hal::states_of;
using hal::valid_joint_count;
using hal::with_joint_count;

}  // namespace repetita::fw
