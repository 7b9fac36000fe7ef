// The compiled models a PatternGenerator builds from its RobotConfig, built once and shared by
// many generators (a sweep worker runs thousands of walks of one robot, docs/sweeps.md): the
// leg kinematics of Eq. (1) (RobotModel) and the free-flyer whole body of the in-process verdict
// (WholeBodyModel, verdict/walk_checks.hpp), each one parse of the URDF.
//
// A generator built from shared models runs exactly as one built from the config: the
// constructor from a config builds its own RobotModels and shares them with nobody, and every
// query of the models recomputes its result from its arguments alone (nothing carries over from
// one walk to the next; tests/cpp/model/test_robot_models.cpp).
#pragma once

#include <memory>

#include "legmotion/model/robot_config.hpp"

namespace legmotion {

class RobotModel;
class WholeBodyModel;

/// Immutable once built. Generators that share one must run in one thread at a time: each model
/// reuses one preallocated Pinocchio data (robot_model.hpp, whole_body.hpp).
class RobotModels {
 public:
  /// Parses the URDF into the leg kinematics and, when `whole_body` (needed by a generator with
  /// GeneratorSettings::checks), into the whole-body model; throws InvalidArgument naming the
  /// field of the config.
  explicit RobotModels(const RobotConfig& config, bool whole_body = true);
  ~RobotModels();
  RobotModels(const RobotModels&) = delete;
  RobotModels& operator=(const RobotModels&) = delete;

  const RobotConfig& config() const { return config_; }
  const std::shared_ptr<const RobotModel>& kinematics() const { return kinematics_; }
  /// Null when built without it.
  const std::shared_ptr<const WholeBodyModel>& whole_body() const { return whole_body_; }

 private:
  RobotConfig config_;
  std::shared_ptr<const RobotModel> kinematics_;
  std::shared_ptr<const WholeBodyModel> whole_body_;
};

}  // namespace legmotion
