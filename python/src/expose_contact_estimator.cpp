#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/pair.h>

#include "legmotion/control/contact_estimator.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::readable_repr;
using legmotion_python::keyword_fields;

void expose_contact_estimator(nb::module_& m) {
  nb::class_<ContactSettings>(m, "ContactSettings", "F/T sensor placement and contact thresholds.")
      .def(keyword_fields())
      .def_rw("sensor_in_sole", &ContactSettings::sensor_in_sole, "[m] F/T origin in the sole frame")
      .def_rw("touchdown_force", &ContactSettings::touchdown_force, "[N]")
      .def_rw("liftoff_force", &ContactSettings::liftoff_force, "[N]")
      .def("validate", &ContactSettings::validate);

  nb::class_<ContactEstimate>(m, "ContactEstimate", "Per foot [0] left, [1] right.")
      .def(readable_repr())
      .def_prop_ro("contact", [](const ContactEstimate& e) { return std::make_pair(e.contact[0], e.contact[1]); })
      .def_prop_ro("touchdown", [](const ContactEstimate& e) { return std::make_pair(e.touchdown[0], e.touchdown[1]); })
      .def_prop_ro("liftoff", [](const ContactEstimate& e) { return std::make_pair(e.liftoff[0], e.liftoff[1]); })
      .def_prop_ro("normal_force", [](const ContactEstimate& e) { return Eigen::Vector2d(e.normal_force[0], e.normal_force[1]); })
      .def_prop_ro("cop_in_sole", [](const ContactEstimate& e) {
        Eigen::Matrix2d c;
        c.row(0) = e.cop_in_sole[0].transpose();
        c.row(1) = e.cop_in_sole[1].transpose();
        return c;
      }, "rows: left, right [m]")
      .def_prop_ro("zmp", [](const ContactEstimate& e) { return Eigen::Vector2d(e.zmp); })
      .def_ro("total_normal_force", &ContactEstimate::total_normal_force);

  nb::class_<ContactEstimator>(m, "ContactEstimator")
      .def(nb::init<const ContactSettings&>(), nb::arg("settings") = ContactSettings{})
      .def("update", [](ContactEstimator& c, double t, const Eigen::Matrix<double, 6, 1>& ft_left,
                        const Eigen::Matrix<double, 6, 1>& ft_right, const Eigen::Matrix4d& left_sole,
                        const Eigen::Matrix4d& right_sole) {
        Wrench w[2];
        w[0].force = ft_left.head<3>(); w[0].torque = ft_left.tail<3>();
        w[1].force = ft_right.head<3>(); w[1].torque = ft_right.tail<3>();
        Eigen::Isometry3d T[2];
        T[0].matrix() = left_sole;
        T[1].matrix() = right_sole;
        return c.update(t, w, T);
      }, nb::arg("t"), nb::arg("ft_left"), nb::arg("ft_right"), nb::arg("left_sole"), nb::arg("right_sole"),
         nb::rv_policy::reference_internal)
      .def("estimate", &ContactEstimator::estimate, nb::rv_policy::reference_internal);
}
