#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/map.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "legmotion/model/robot_model.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;
using legmotion_python::readable_repr;

namespace {
Eigen::Matrix4d to_matrix(const Eigen::Isometry3d& T) { return T.matrix(); }
}  // namespace

void expose_robot_model(nb::module_& m) {
  nb::class_<CollisionSphere>(m, "CollisionSphere")
      .def(keyword_fields())
      .def_rw("name", &CollisionSphere::name)
      .def_rw("link", &CollisionSphere::link)
      .def_rw("center", &CollisionSphere::center)
      .def_rw("radius", &CollisionSphere::radius);

  nb::class_<SoleOffset>(m, "SoleOffset", "A sole frame added to a link at (xyz, rpy); empty parent_link: none.")
      .def(keyword_fields())
      .def_rw("parent_link", &SoleOffset::parent_link)
      .def_rw("xyz", &SoleOffset::xyz)
      .def_rw("rpy", &SoleOffset::rpy);

  nb::class_<JointLimitOverride>(m, "JointLimitOverride", "Overrides of a leg joint's URDF limits (NaN: keep).")
      .def(keyword_fields())
      .def_rw("lower", &JointLimitOverride::lower)
      .def_rw("upper", &JointLimitOverride::upper)
      .def_rw("velocity", &JointLimitOverride::velocity);

  nb::enum_<ZmpPoint>(m, "ZmpPoint")
      .value("SoleCentre", ZmpPoint::SoleCentre)
      .value("SoleFrame", ZmpPoint::SoleFrame)
      .value("Custom", ZmpPoint::Custom);

  nb::class_<RobotConfig>(m, "RobotConfig",
                          "Leg joints, sole frames, sole polygon and collision geometry of a biped.")
      .def(keyword_fields())
      .def_rw("name", &RobotConfig::name)
      .def_rw("urdf_path", &RobotConfig::urdf_path)
      .def_rw("root_link", &RobotConfig::root_link)
      .def_prop_rw(
          "left_leg_joints", [](const RobotConfig& c) { return c.leg_joints[0]; },
          [](RobotConfig& c, const std::vector<std::string>& v) { c.leg_joints[0] = v; })
      .def_prop_rw(
          "right_leg_joints", [](const RobotConfig& c) { return c.leg_joints[1]; },
          [](RobotConfig& c, const std::vector<std::string>& v) { c.leg_joints[1] = v; })
      .def_rw("locked_joints", &RobotConfig::locked_joints)
      .def_prop_rw(
          "left_sole_frame", [](const RobotConfig& c) { return c.sole_frames[0]; },
          [](RobotConfig& c, const std::string& v) { c.sole_frames[0] = v; })
      .def_prop_rw(
          "right_sole_frame", [](const RobotConfig& c) { return c.sole_frames[1]; },
          [](RobotConfig& c, const std::string& v) { c.sole_frames[1] = v; })
      .def_rw("sole_polygon", &RobotConfig::sole_polygon)
      .def_prop_rw(
          "left_sole_polygon", [](const RobotConfig& c) { return c.sole_polygons[0]; },
          [](RobotConfig& c, const std::vector<Eigen::Vector2d>& v) { c.sole_polygons[0] = v; },
          "The left foot's own outline (empty: sole_polygon).")
      .def_prop_rw(
          "right_sole_polygon", [](const RobotConfig& c) { return c.sole_polygons[1]; },
          [](RobotConfig& c, const std::vector<Eigen::Vector2d>& v) { c.sole_polygons[1] = v; },
          "The right foot's own outline (empty: sole_polygon).")
      .def_prop_rw(
          "left_sole_offset", [](const RobotConfig& c) { return c.sole_offsets[0]; },
          [](RobotConfig& c, const SoleOffset& v) { c.sole_offsets[0] = v; })
      .def_prop_rw(
          "right_sole_offset", [](const RobotConfig& c) { return c.sole_offsets[1]; },
          [](RobotConfig& c, const SoleOffset& v) { c.sole_offsets[1] = v; })
      .def_rw("joint_limits", &RobotConfig::joint_limits)
      .def_rw("zmp_point", &RobotConfig::zmp_point)
      .def_prop_rw(
          "left_zmp_point", [](const RobotConfig& c) -> Eigen::Vector2d { return c.zmp_points[0]; },
          [](RobotConfig& c, const Eigen::Vector2d& v) { c.zmp_points[0] = v; })
      .def_prop_rw(
          "right_zmp_point", [](const RobotConfig& c) -> Eigen::Vector2d { return c.zmp_points[1]; },
          [](RobotConfig& c, const Eigen::Vector2d& v) { c.zmp_points[1] = v; })
      .def("sole_polygon_of", &RobotConfig::sole_polygon_of, nb::arg("side"))
      .def("zmp_point_of", &RobotConfig::zmp_point_of, nb::arg("side"))
      .def_rw("collision_spheres", &RobotConfig::collision_spheres)
      .def_rw("collision_pairs", &RobotConfig::collision_pairs)
      .def_rw("half_sitting", &RobotConfig::half_sitting)
      .def("validate", &RobotConfig::validate)
      .def("joint_names", &RobotConfig::joint_names);

  nb::class_<LegKinematics>(m, "LegKinematics",
                            "Poses and Jacobians relative to the support sole (Eq. 1); rows [linear; angular].")
      .def(nb::init<>())
      .def_ro("support", &LegKinematics::support)
      .def_prop_ro("waist_in_support", [](const LegKinematics& k) { return to_matrix(k.waist_in_support); })
      .def_prop_ro("swing_sole_in_support", [](const LegKinematics& k) { return to_matrix(k.swing_sole_in_support); })
      .def_ro("waist_jacobian", &LegKinematics::waist_jacobian)
      .def_ro("swing_sole_jacobian", &LegKinematics::swing_sole_jacobian)
      .def_ro("sphere_centers", &LegKinematics::sphere_centers)
      .def_ro("sphere_jacobians", &LegKinematics::sphere_jacobians)
      .def_ro("com", &LegKinematics::com);

  nb::class_<RobotModel>(m, "RobotModel")
      .def(nb::init<const RobotConfig&>(), nb::arg("config"))
      .def_prop_ro("config", &RobotModel::config)
      .def("joint_names", &RobotModel::joint_names)
      .def("n_spheres", &RobotModel::n_spheres)
      .def("sphere_leg", &RobotModel::sphere_leg, nb::arg("i"),
           "The leg sphere i moves with: 0 left, 1 right, -1 neither.")
      .def("collision_pairs", &RobotModel::collision_pairs)
      .def("lower_limits", &RobotModel::lower_limits)
      .def("upper_limits", &RobotModel::upper_limits)
      .def("velocity_limits", &RobotModel::velocity_limits)
      .def("total_mass", &RobotModel::total_mass)
      .def(
          "compute",
          [](const RobotModel& r, const Vector12& q, Side support) {
            LegKinematics k;
            k.resize(r.n_spheres());
            r.compute(q, support, k);
            return k;
          },
          nb::arg("q"), nb::arg("support"))
      .def(
          "sole_in_waist", [](const RobotModel& r, const Vector12& q, Side s) { return to_matrix(r.sole_in_waist(q, s)); },
          nb::arg("q"), nb::arg("side"))
      .def("com_in_waist", &RobotModel::com_in_waist, nb::arg("q"));
}
