// Both models of a robot, built once (see robot_models.hpp). No Pinocchio here.
#include "legmotion/model/robot_models.hpp"

#include "legmotion/model/robot_model.hpp"
#include "legmotion/model/whole_body.hpp"

namespace legmotion {

RobotModels::RobotModels(const RobotConfig& config, bool whole_body)
    : config_(config), kinematics_(std::make_shared<const RobotModel>(config)) {
  if (whole_body) whole_body_ = std::make_shared<const WholeBodyModel>(config);
}

RobotModels::~RobotModels() = default;

}  // namespace legmotion
