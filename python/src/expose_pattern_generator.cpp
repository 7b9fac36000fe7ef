#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "legmotion/model/robot_model.hpp"
#include "legmotion/model/robot_models.hpp"
#include "legmotion/pattern_generator.hpp"
#include "legmotion/verdict/walk_checks.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;
using legmotion_python::readable_repr;
using legmotion_python::validated_keyword_fields;

void expose_pattern_generator(nb::module_& m) {
  nb::class_<GeneratorSettings>(m, "GeneratorSettings")
      .def(validated_keyword_fields())
      .def_rw("control_period", &GeneratorSettings::control_period)
      .def_rw("collision_avoidance", &GeneratorSettings::collision_avoidance)
      .def_rw("joint_limits", &GeneratorSettings::joint_limits)
      .def_rw("minkowski_planner", &GeneratorSettings::minkowski_planner)
      .def_rw("landing_modification", &GeneratorSettings::landing_modification)
      .def_rw("soft_waist_height", &GeneratorSettings::soft_waist_height)
      .def_rw("safety_distance", &GeneratorSettings::safety_distance)
      .def_rw("interaction_distance", &GeneratorSettings::interaction_distance)
      .def_rw("damping", &GeneratorSettings::damping)
      .def_rw("foot_margin", &GeneratorSettings::foot_margin)
      .def_rw("landing_tolerance", &GeneratorSettings::landing_tolerance)
      .def_rw("reach_deadband", &GeneratorSettings::reach_deadband)
      .def_rw("reach_speed_limit", &GeneratorSettings::reach_speed_limit)
      .def_rw("swing_offset_ratio", &GeneratorSettings::swing_offset_ratio)
      .def_rw("com_feedback", &GeneratorSettings::com_feedback)
      .def_rw("waist_yaw_relaxation", &GeneratorSettings::waist_yaw_relaxation)
      .def_rw("waist_yaw_weight", &GeneratorSettings::waist_yaw_weight)

      .def_rw("landing_prediction", &GeneratorSettings::landing_prediction)
      .def_rw("lookahead_cycles_per_step", &GeneratorSettings::lookahead_cycles_per_step)
      .def_rw("lookahead_max_runs", &GeneratorSettings::lookahead_max_runs)
      .def_rw("lookahead_steps", &GeneratorSettings::lookahead_steps)
      .def_rw("lookahead_lateral_only", &GeneratorSettings::lookahead_lateral_only)
      .def_rw("lookahead_tolerance", &GeneratorSettings::lookahead_tolerance)
      .def_rw("freeze_window_ratio", &GeneratorSettings::freeze_window_ratio)
      .def_rw("min_remaining_swing", &GeneratorSettings::min_remaining_swing)
      .def_rw("checks", &GeneratorSettings::checks)
      .def_rw("check_limits", &GeneratorSettings::check_limits)
      .def("validate", &GeneratorSettings::validate);

  nb::enum_<ChangeStatus>(m, "ChangeStatus")
      .value("Applied", ChangeStatus::Applied)
      .value("Frozen", ChangeStatus::Frozen)
      .value("AlreadyLanded", ChangeStatus::AlreadyLanded)
      .value("TooShort", ChangeStatus::TooShort);

  nb::class_<RealizedFootstep>(m, "RealizedFootstep")
      .def(readable_repr())
      .def_ro("step", &RealizedFootstep::step)
      .def_ro("side", &RealizedFootstep::side)
      .def_ro("given", &RealizedFootstep::given)
      .def_ro("realized", &RealizedFootstep::realized)
      .def_ro("by_overlap", &RealizedFootstep::by_overlap)
      .def_ro("by_reach", &RealizedFootstep::by_reach)
      .def_ro("by_prediction", &RealizedFootstep::by_prediction)
      .def_ro("landed", &RealizedFootstep::landed)
      .def_ro("landing_time", &RealizedFootstep::landing_time);

  nb::class_<StageTimes>(m, "StageTimes")
      .def(readable_repr())
      .def_ro("cog", &StageTimes::cog)
      .def_ro("swing", &StageTimes::swing)
      .def_ro("kinematics", &StageTimes::kinematics)
      .def_ro("qp", &StageTimes::qp)
      .def_ro("landing", &StageTimes::landing)
      .def_ro("checks", &StageTimes::checks)
      .def_ro("lookahead", &StageTimes::lookahead)
      .def_ro("total", &StageTimes::total);

  nb::class_<LookaheadInfo>(m, "LookaheadInfo")
      .def(readable_repr())
      .def_ro("running", &LookaheadInfo::running)
      .def_ro("shadow_cycles", &LookaheadInfo::shadow_cycles)
      .def_ro("runs_completed", &LookaheadInfo::runs_completed)
      .def_ro("run", &LookaheadInfo::run)
      .def_ro("adopted", &LookaheadInfo::adopted)
      .def_ro("adopted_steps", &LookaheadInfo::adopted_steps)
      .def_ro("correction", &LookaheadInfo::correction)
      .def_ro("residual", &LookaheadInfo::residual)
      .def_ro("finished", &LookaheadInfo::finished)
      .def_ro("converged", &LookaheadInfo::converged)
      .def_ro("non_contracting", &LookaheadInfo::non_contracting)
      .def_ro("latency", &LookaheadInfo::latency);

  nb::enum_<LandingCause>(m, "LandingCause")
      .value("Request", LandingCause::Request)
      .value("Overlap", LandingCause::Overlap)
      .value("Reach", LandingCause::Reach)
      .value("Prediction", LandingCause::Prediction)
      .value("Landed", LandingCause::Landed);

  nb::class_<LandingChange>(m, "LandingChange")
      .def(readable_repr())
      .def_ro("step", &LandingChange::step)
      .def_prop_ro("cause", [](const LandingChange& c) { return std::string(to_string(c.cause)); })
      .def_ro("t_first", &LandingChange::t_first)
      .def_ro("t_last", &LandingChange::t_last)
      .def_ro("cycles", &LandingChange::cycles)
      .def_ro("from_pose", &LandingChange::from)
      .def_ro("to_pose", &LandingChange::to)
      .def_ro("touch_down", &LandingChange::touch_down);

  nb::class_<CycleOutput>(m, "CycleOutput")
      .def(readable_repr())
      .def_ro("t", &CycleOutput::t)
      .def_ro("phase", &CycleOutput::phase)
      .def_ro("support", &CycleOutput::support)
      .def_ro("double_support", &CycleOutput::double_support)
      .def_ro("q", &CycleOutput::q)
      .def_ro("qdot", &CycleOutput::qdot)
      .def_prop_ro("waist", [](const CycleOutput& o) { return Eigen::Matrix4d(o.waist.matrix()); })
      .def_prop_ro("left_sole", [](const CycleOutput& o) { return Eigen::Matrix4d(o.sole[0].matrix()); })
      .def_prop_ro("right_sole", [](const CycleOutput& o) { return Eigen::Matrix4d(o.sole[1].matrix()); })
      .def_ro("cog", &CycleOutput::cog)
      .def_ro("zmp_ref", &CycleOutput::zmp_ref)
      .def_ro("zmp_plan", &CycleOutput::zmp_plan)
      .def_ro("waist_reference", &CycleOutput::waist_reference)
      .def_ro("swing_reference", &CycleOutput::swing_reference)
      .def_ro("relaxation", &CycleOutput::relaxation)
      .def_ro("waist_yaw_reference", &CycleOutput::waist_yaw_reference)
      .def_ro("waist_yaw_relaxation", &CycleOutput::waist_yaw_relaxation)
      .def_ro("qp_fallback_stage", &CycleOutput::qp_fallback_stage)
      .def_ro("swing_yaw_relaxation", &CycleOutput::swing_yaw_relaxation)
      .def_ro("min_distance", &CycleOutput::min_distance)
      .def_prop_ro("qp_status", [](const CycleOutput& o) { return std::string(to_string(o.qp_status)); })
      .def_ro("footprints_changed", &CycleOutput::footprints_changed)
      .def_ro("lookahead", &CycleOutput::lookahead)
      .def_ro("time_us", &CycleOutput::time_us);

  nb::class_<PatternGenerator>(m, "PatternGenerator",
                               "The walking pattern generator of Fig. 2, one control cycle per step().")
      .def(nb::init<const RobotConfig&, const GeneratorSettings&, const Pose2&, const Pose2&, double, double,
                    std::size_t>(),
           nb::arg("robot"), nb::arg("settings"), nb::arg("start_left"), nb::arg("start_right"),
           nb::arg("initial_double_support") = 1.0, nb::arg("final_double_support") = 1.0,
           nb::arg("max_footsteps") = 4096)
      .def(
          "__init__",
          [](PatternGenerator* self, std::shared_ptr<RobotModels> models, const GeneratorSettings& settings,
             const Pose2& start_left, const Pose2& start_right, double initial_double_support,
             double final_double_support, std::size_t max_footsteps) {
            new (self) PatternGenerator(std::move(models), settings, start_left, start_right, initial_double_support,
                                        final_double_support, max_footsteps);
          },
          nb::arg("models"), nb::arg("settings"), nb::arg("start_left"), nb::arg("start_right"),
          nb::arg("initial_double_support") = 1.0, nb::arg("final_double_support") = 1.0,
          nb::arg("max_footsteps") = 4096,
          "The same walk on prebuilt RobotModels (shared with other generators: no URDF parse here).")
      .def("add_footstep", &PatternGenerator::add_footstep, nb::arg("step"))
      .def("change_footstep", &PatternGenerator::change_footstep, nb::arg("index"), nb::arg("landing"))
      .def("change_timing", &PatternGenerator::change_timing, nb::arg("index"), nb::arg("single_support"),
           nb::arg("double_support"))
      .def("change_remaining_swing", &PatternGenerator::change_remaining_swing, nb::arg("remaining"))
      .def("shift_reference_toward", &PatternGenerator::shift_reference_toward, nb::arg("com"),
           nb::arg("com_velocity"), nb::arg("time_constant"))
      .def("step", &PatternGenerator::step, nb::rv_policy::reference_internal)
      .def("output", &PatternGenerator::output, nb::rv_policy::reference_internal)
      .def("finished", &PatternGenerator::finished)
      .def("time", &PatternGenerator::time)
      .def("failure", &PatternGenerator::failure)
      .def("steps_completed", &PatternGenerator::steps_completed)
      .def("footprints", &PatternGenerator::footprints)
      .def("landing_changes",
           [](const PatternGenerator& g) { return g.landing_changes().entries(); },
           "Every change of a commanded landing, when and why (LandingChange list).")
      .def("plan", &PatternGenerator::plan, nb::rv_policy::reference_internal)
      .def("qp_variables", &PatternGenerator::qp_variables)
      .def("qp_equalities", &PatternGenerator::qp_equalities)
      .def("qp_inequalities", &PatternGenerator::qp_inequalities)
      .def("checks", &PatternGenerator::checks, nb::rv_policy::reference_internal,
           "The in-process verdict of this walk (WalkChecks), fed every row.")
      .def("has_checks", &PatternGenerator::has_checks)
      .def_prop_ro("settings", &PatternGenerator::settings)
      .def("enable_corrections", &PatternGenerator::enable_corrections, nb::arg("settings") = CommandSettings{})
      .def("set_corrections", &PatternGenerator::set_corrections, nb::arg("corrections"))
      .def("command", &PatternGenerator::command, nb::rv_policy::reference_internal);
}
