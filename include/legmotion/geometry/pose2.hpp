// The ground-plane pose of a 3-D pose: its x, y and the heading of its x axis (yaw).
#pragma once

#include <cmath>

#include <Eigen/Geometry>

#include "legmotion/common.hpp"

namespace legmotion {

inline Pose2 to_pose2(const Eigen::Isometry3d& T) {
  return Pose2{T.translation().x(), T.translation().y(), std::atan2(T.linear()(1, 0), T.linear()(0, 0))};
}

}  // namespace legmotion
