#include <nanobind/nanobind.h>

#include "legmotion/footstep_plan.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;
using legmotion_python::readable_repr;
using legmotion_python::validated_keyword_fields;

void expose_footstep_plan(nb::module_& m) {
  nb::class_<Footstep>(m, "Footstep")
      .def(validated_keyword_fields())
      .def_rw("side", &Footstep::side)
      .def_rw("pose", &Footstep::pose)
      .def_rw("single_support", &Footstep::single_support)
      .def_rw("double_support", &Footstep::double_support)
      .def_rw("step_height", &Footstep::step_height)
      .def("validate", &Footstep::validate);

  nb::enum_<PhaseInfo::Kind>(m, "PhaseKind")
      .value("InitialDouble", PhaseInfo::Kind::InitialDouble)
      .value("Single", PhaseInfo::Kind::Single)
      .value("Double", PhaseInfo::Kind::Double)
      .value("FinalDouble", PhaseInfo::Kind::FinalDouble);

  nb::class_<PhaseInfo>(m, "PhaseInfo")
      .def(readable_repr())
      .def_ro("kind", &PhaseInfo::kind)
      .def_ro("step", &PhaseInfo::step)
      .def_ro("t_start", &PhaseInfo::t_start)
      .def_ro("t_end", &PhaseInfo::t_end);

  nb::class_<RoundedDuration>(m, "RoundedDuration", "A duration as requested and as used (whole control periods).")
      .def(readable_repr())
      .def_ro("requested", &RoundedDuration::requested)
      .def_ro("used", &RoundedDuration::used)
      .def_ro("periods", &RoundedDuration::periods)
      .def_prop_ro("rounded", &RoundedDuration::rounded);

  nb::class_<StepTiming>(m, "StepTiming")
      .def(readable_repr())
      .def_ro("single_support", &StepTiming::single_support)
      .def_ro("double_support", &StepTiming::double_support);

  nb::class_<FootstepPlan>(m, "FootstepPlan")
      .def(nb::init<const Pose2&, const Pose2&, double, double, double>(), nb::arg("start_left"),
           nb::arg("start_right"), nb::arg("initial_double_support") = 1.0,
           nb::arg("final_double_support") = 1.0, nb::arg("control_period") = 0.0)
      .def("control_period", &FootstepPlan::control_period)
      .def("timing", [](const FootstepPlan& p, std::size_t i) {
        if (i >= p.size()) throw nb::index_error();
        return p.timing(i);
      })
      .def("initial_timing", &FootstepPlan::initial_timing)
      .def("final_timing", &FootstepPlan::final_timing)
      .def("initial_double_support", &FootstepPlan::initial_double_support)
      .def("final_double_support", &FootstepPlan::final_double_support)
      .def("push_back", &FootstepPlan::push_back)
      .def("set_landing", &FootstepPlan::set_landing)
      .def("__len__", &FootstepPlan::size)
      .def("__getitem__", [](const FootstepPlan& p, std::size_t i) {
        if (i >= p.size()) throw nb::index_error();
        return p[i];
      })
      .def("start", &FootstepPlan::start)
      .def("step_start", &FootstepPlan::step_start)
      .def("landing_time", &FootstepPlan::landing_time)
      .def("end_time", &FootstepPlan::end_time)
      .def("phase_at", &FootstepPlan::phase_at)
      .def("foot_before_step", &FootstepPlan::foot_before_step);
}
