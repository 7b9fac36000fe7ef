// legmotion._core: one expose_<stem>.cpp per concept, named like the header it binds.
#include <nanobind/nanobind.h>

namespace nb = nanobind;

void expose_common(nb::module_& m);
void expose_footstep_plan(nb::module_& m);
void expose_input_bounds(nb::module_& m);
void expose_robot_model(nb::module_& m);
void expose_robot_models(nb::module_& m);
void expose_convex_polygon(nb::module_& m);
void expose_swing_trajectory(nb::module_& m);
void expose_landing_modifier(nb::module_& m);
void expose_cog_generator(nb::module_& m);
void expose_leg_qp(nb::module_& m);
void expose_pattern_generator(nb::module_& m);
void expose_walk_checks(nb::module_& m);
void expose_sensors(nb::module_& m);
void expose_sensor_model(nb::module_& m);
void expose_base_estimator(nb::module_& m);
void expose_contact_estimator(nb::module_& m);
void expose_corrected_command(nb::module_& m);
void expose_controller(nb::module_& m);
void expose_control_loop(nb::module_& m);
void expose_stabilizer(nb::module_& m);
void expose_stepper(nb::module_& m);
void expose_stepping_controller(nb::module_& m);

NB_MODULE(_core, m) {
  m.doc() = "legmotion C++ core";
  expose_common(m);
  expose_footstep_plan(m);
  expose_input_bounds(m);
  expose_robot_model(m);
  expose_robot_models(m);
  expose_convex_polygon(m);
  expose_swing_trajectory(m);
  expose_landing_modifier(m);
  expose_cog_generator(m);
  expose_leg_qp(m);
  expose_corrected_command(m);
  expose_pattern_generator(m);
  expose_walk_checks(m);
  expose_sensors(m);
  expose_sensor_model(m);
  expose_base_estimator(m);
  expose_contact_estimator(m);
  expose_controller(m);
  expose_control_loop(m);
  expose_stabilizer(m);
  expose_stepper(m);
  expose_stepping_controller(m);
}
