#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/pair.h>

#include "expose_common.hpp"
#include "legmotion/control/stabilizer.hpp"
#include "legmotion/pattern_generator.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;
using legmotion_python::readable_repr;

void expose_stabilizer(nb::module_& m) {
  nb::class_<StabilizerSettings>(m, "StabilizerSettings", "Gains of the walking stabilizer (docs/stabilizer.md).")
      .def(keyword_fields())
      .def_rw("gravity", &StabilizerSettings::gravity, "[m/s^2]")
      .def_rw("com_height", &StabilizerSettings::com_height, "z_c [m]; 0: the generator's COG height")
      .def_rw("dcm_feedback", &StabilizerSettings::dcm_feedback)
      .def_rw("dcm_gain", &StabilizerSettings::dcm_gain, "k_p [1/s]")
      .def_rw("dcm_integral_gain", &StabilizerSettings::dcm_integral_gain, "k_i [1/s]")
      .def_rw("dcm_integral_time", &StabilizerSettings::dcm_integral_time, "T_i [s]")
      .def_rw("dcm_derivative_gain", &StabilizerSettings::dcm_derivative_gain, "k_d")
      .def_rw("com_velocity_cutoff", &StabilizerSettings::com_velocity_cutoff, "[Hz]")
      .def_rw("polygon_margin", &StabilizerSettings::polygon_margin, "[m]")
      .def_rw("distribution", &StabilizerSettings::distribution)
      .def_rw("foot_damping", &StabilizerSettings::foot_damping)
      .def_rw("contact_damping", &StabilizerSettings::contact_damping)
      .def_rw("cop_damping", &StabilizerSettings::cop_damping, "D [N m s/rad]")
      .def_rw("tilt_time_constant", &StabilizerSettings::tilt_time_constant, "T [s]")
      .def_rw("max_tilt", &StabilizerSettings::max_tilt, "[rad]")
      .def_rw("min_force", &StabilizerSettings::min_force, "[N]")
      .def_rw("force_difference", &StabilizerSettings::force_difference)
      .def_rw("force_damping", &StabilizerSettings::force_damping, "D_z [N s/m]")
      .def_rw("height_time_constant", &StabilizerSettings::height_time_constant, "T_z [s]")
      .def_rw("touch_ground_height", &StabilizerSettings::touch_ground_height)
      .def_rw("landing_admittance", &StabilizerSettings::landing_admittance)
      .def_rw("landing_damping", &StabilizerSettings::landing_damping, "D_l [N s/m]")
      .def_rw("landing_dead_band", &StabilizerSettings::landing_dead_band, "[N]")
      .def_rw("max_height", &StabilizerSettings::max_height, "[m]")
      .def_rw("max_height_rate", &StabilizerSettings::max_height_rate, "[m/s]")
      .def_rw("sag_compensation", &StabilizerSettings::sag_compensation)
      .def_rw("sag_time_constant", &StabilizerSettings::sag_time_constant, "[s]")
      .def_rw("landing_hold", &StabilizerSettings::landing_hold)
      .def_rw("max_landing_rate", &StabilizerSettings::max_landing_rate, "[m/s]")
      .def_rw("landing_hold_height", &StabilizerSettings::landing_hold_height, "[m]")
      .def_rw("compliance_scaling", &StabilizerSettings::compliance_scaling)
      .def_rw("reference_compliance", &StabilizerSettings::reference_compliance, "[m/N]")
      .def_rw("compliance_time_constant", &StabilizerSettings::compliance_time_constant, "[s]")
      .def_rw("min_gain_scale", &StabilizerSettings::min_gain_scale)
      .def_rw("max_gain_scale", &StabilizerSettings::max_gain_scale)
      .def_rw("air_time_constant", &StabilizerSettings::air_time_constant, "T_air [s]")
      .def("validate", &StabilizerSettings::validate);

  nb::class_<StabilizerState>(m, "StabilizerState", "What the stabilizer computed in the last cycle.")
      .def(readable_repr())
      .def_ro("com", &StabilizerState::com)
      .def_ro("com_velocity", &StabilizerState::com_velocity)
      .def_ro("com_reference", &StabilizerState::com_reference)
      .def_ro("dcm_error", &StabilizerState::dcm_error)
      .def_ro("dcm_average_error", &StabilizerState::dcm_average_error)
      .def_ro("desired_zmp", &StabilizerState::desired_zmp)
      .def_prop_ro("cop_target", [](const StabilizerState& s) { return std::make_pair(s.cop_target[0], s.cop_target[1]); })
      .def_prop_ro("force_target", [](const StabilizerState& s) { return Eigen::Vector2d(s.force_target[0], s.force_target[1]); })
      .def_prop_ro("tilt", [](const StabilizerState& s) { return std::make_pair(s.tilt[0], s.tilt[1]); })
      .def_prop_ro("height", [](const StabilizerState& s) { return Eigen::Vector2d(s.height[0], s.height[1]); })
      .def_prop_ro("ground_height", [](const StabilizerState& s) { return Eigen::Vector2d(s.ground_height[0], s.ground_height[1]); }, "[m] left, right")
      .def_ro("sag", &StabilizerState::sag)
      .def_ro("compliance", &StabilizerState::compliance, "[m/N]")
      .def_ro("gain_scale", &StabilizerState::gain_scale)
      .def_ro("support", &StabilizerState::support)
      .def_ro("double_support", &StabilizerState::double_support);

  nb::class_<Stabilizer, Controller>(m, "Stabilizer",
                                     "DCM feedback, distribution, foot damping, force difference (docs/stabilizer.md).")
      .def(nb::init<const PatternGenerator&, const StabilizerSettings&>(), nb::arg("generator"),
           nb::arg("settings") = StabilizerSettings{}, nb::keep_alive<1, 2>())
      .def_prop_ro("state", &Stabilizer::state, nb::rv_policy::reference_internal)
      .def_prop_ro("settings", &Stabilizer::settings);
}
