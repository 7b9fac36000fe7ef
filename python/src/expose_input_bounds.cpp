// legmotion._core.bounds: the documented input bounds of input_bounds.hpp, under the names the
// scenario and robot-config loaders use (python/legmotion/scenario.py, robot_config.py).
#include <nanobind/nanobind.h>

#include "legmotion/input_bounds.hpp"

namespace nb = nanobind;
using namespace legmotion;

void expose_input_bounds(nb::module_& m) {
  nb::module_ b = m.def_submodule("bounds", "The documented bounds of every input (input_bounds.hpp).");
  b.attr("MAX_COORDINATE") = bounds::kMaxCoordinate;
  b.attr("MAX_YAW_DEG") = bounds::kMaxYawDeg;
  b.attr("MAX_YAW") = bounds::kMaxYaw;
  b.attr("MAX_FOOTSTEPS") = bounds::kMaxFootsteps;
  b.attr("SINGLE_SUPPORT_RANGE") = nb::make_tuple(bounds::kMinSingleSupport, bounds::kMaxSingleSupport);
  b.attr("MAX_PHASE") = bounds::kMaxPhase;
  b.attr("STEP_HEIGHT_RANGE") = nb::make_tuple(0.0, bounds::kMaxStepHeight);
  b.attr("MAX_WALK") = bounds::kMaxWalk;
  b.attr("CONTROL_PERIOD_RANGE") = nb::make_tuple(bounds::kMinControlPeriod, bounds::kMaxControlPeriod);
  b.attr("MAX_SAFETY_DISTANCE") = bounds::kMaxSafetyDistance;
  b.attr("MAX_INTERACTION_DISTANCE") = bounds::kMaxInteractionDistance;
  b.attr("MAX_DAMPING") = bounds::kMaxDamping;
  b.attr("MAX_FOOT_MARGIN") = bounds::kMaxFootMargin;
  b.attr("MAX_COM_FEEDBACK") = bounds::kMaxComFeedback;
  b.attr("MAX_LINK_OFFSET") = bounds::kMaxLinkOffset;
  b.attr("MAX_RADIUS") = bounds::kMaxRadius;
  b.attr("MAX_SOLE_EXTENT") = bounds::kMaxSoleExtent;
  b.attr("MIN_SOLE_AREA") = bounds::kMinSoleArea;
  b.attr("MAX_JOINT_ANGLE") = bounds::kMaxJointAngle;
  b.attr("MAX_JOINT_SPEED") = bounds::kMaxJointSpeed;
}
