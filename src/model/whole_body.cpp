// The second and last translation unit that includes Pinocchio (beside robot_model.cpp): the
// free-flyer whole-body model of whole_body.hpp, built as shared/tools/check_run.py builds it.
#include "legmotion/model/whole_body.hpp"

#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/math/rpy.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace legmotion {

namespace pin = pinocchio;

struct WholeBodyModel::Impl {
  pin::Model model;
  // Constructed in place from the final model (emplace): a pin::Data copy-assigned from a temporary
  // reads its Cholesky members' uninitialised status flags (UBSan: invalid bool load).
  mutable std::optional<pin::Data> data;
  pin::FrameIndex sole_frame[2];
  std::vector<pin::FrameIndex> sphere_frame;  // the frame of each sphere's link
  std::vector<Eigen::Vector3d> sphere_center;  // in that frame
  int idx_q[kLegDofs];  // our joint k -> index in Pinocchio's q
  int idx_v[kLegDofs];  // our joint k -> index in Pinocchio's v
  mutable Eigen::VectorXd qa, qb, dv, v;

  // q = [x, y, z, qx, qy, qz, qw, joints...]; locked joints stay out of q (reduced model), so
  // every entry of q is set here.
  void set_q(const Eigen::Isometry3d& waist, const Vector12& q, Eigen::VectorXd& out) const {
    out.head<3>() = waist.translation();
    out.segment<4>(3) = Eigen::Quaterniond(waist.linear()).coeffs();
    for (int k = 0; k < kLegDofs; ++k) out[idx_q[k]] = q[k];
  }
  void update_frame(pin::FrameIndex f) const {
    const pin::Frame& fr = model.frames[f];
    data->oMf[f] = data->oMi[fr.parentJoint] * fr.placement;
  }
};

WholeBodyModel::WholeBodyModel(const RobotConfig& config) : impl_(new Impl) {
  config.validate();
  {
    std::ifstream f(config.urdf_path);
    if (!f.good()) throw InvalidArgument("urdf", "cannot read '" + config.urdf_path + "'");
  }
  pin::Model full;
  try {
    pin::urdf::buildModel(config.urdf_path, pin::JointModelFreeFlyer(), full);
  } catch (const std::exception& e) {
    throw InvalidArgument("urdf", std::string("cannot parse '") + config.urdf_path + "': " + e.what());
  }
  const std::vector<std::string> names = config.joint_names();
  for (const auto& j : names)
    if (!full.existJointName(j)) throw InvalidArgument("legs", "joint '" + j + "' is not in the URDF");
  // As check_run.py: locked joints at their value, the others at Pinocchio's neutral; names[0] is
  // the universe and names[1] the free flyer.
  Eigen::VectorXd q_ref = pin::neutral(full);
  for (const auto& kv : config.locked_joints) {
    if (!full.existJointName(kv.first))
      throw InvalidArgument("locked_joints." + kv.first, "is not a joint of the URDF");
    q_ref[full.joints[full.getJointId(kv.first)].idx_q()] = kv.second;
  }
  std::vector<pin::JointIndex> lock;
  for (pin::JointIndex j = 2; j < static_cast<pin::JointIndex>(full.njoints); ++j)
    if (std::find(names.begin(), names.end(), full.names[j]) == names.end()) lock.push_back(j);
  Impl& I = *impl_;
  I.model = lock.empty() ? full : pin::buildReducedModel(full, lock, q_ref);
  const pin::Model& m = I.model;
  if (m.nv != 6 + kLegDofs)
    throw InvalidArgument("legs", "the leg joints must leave a 12-joint model, got nv=" + std::to_string(m.nv - 6));
  for (int k = 0; k < kLegDofs; ++k) {
    const auto jid = m.getJointId(names[k]);
    I.idx_q[k] = m.joints[jid].idx_q();
    I.idx_v[k] = m.joints[jid].idx_v();
    q_min_[k] = m.lowerPositionLimit[I.idx_q[k]];
    q_max_[k] = m.upperPositionLimit[I.idx_q[k]];
    v_max_[k] = m.velocityLimit[I.idx_v[k]];
    // The config's overrides, as write_robot_urdf writes them into the URDF the checker reads.
    const auto ov = config.joint_limits.find(names[k]);
    if (ov != config.joint_limits.end()) {
      if (!std::isnan(ov->second.lower)) q_min_[k] = ov->second.lower;
      if (!std::isnan(ov->second.upper)) q_max_[k] = ov->second.upper;
      if (!std::isnan(ov->second.velocity)) v_max_[k] = ov->second.velocity;
    }
  }
  const char* side_names[2] = {"left", "right"};
  for (int s = 0; s < 2; ++s) {
    const SoleOffset& o = config.sole_offsets[s];
    if (!o.parent_link.empty()) {
      // A sole frame the URDF lacks: on link `parent` at (xyz, rpy), as robot_model.cpp adds it
      // and write_robot_urdf writes it (a link on a fixed joint).
      if (!m.existFrame(o.parent_link))
        throw InvalidArgument(std::string("legs.") + side_names[s] + ".sole_offset.parent",
                              "'" + o.parent_link + "' is not a link of the URDF");
      const auto parent = m.getFrameId(o.parent_link);
      const pin::Frame& pf = m.frames[parent];
      const pin::SE3 offset(pin::rpy::rpyToMatrix(o.rpy), o.xyz);
      I.model.addFrame(pin::Frame(config.sole_frames[s], pf.parentJoint, parent, pf.placement * offset, pin::OP_FRAME));
    }
    if (!m.existFrame(config.sole_frames[s]))
      throw InvalidArgument(std::string("legs.") + side_names[s] + ".sole_frame",
                            "'" + config.sole_frames[s] + "' is not a frame of the URDF");
    I.sole_frame[s] = m.getFrameId(config.sole_frames[s]);
  }
  for (std::size_t i = 0; i < config.collision_spheres.size(); ++i) {
    const auto& c = config.collision_spheres[i];
    if (!m.existFrame(c.link))
      throw InvalidArgument("collision_spheres[" + std::to_string(i) + "].link",
                            "'" + c.link + "' is not a link of the URDF");
    I.sphere_frame.push_back(m.getFrameId(c.link));
    I.sphere_center.push_back(c.center);
  }
  n_spheres_ = static_cast<int>(config.collision_spheres.size());
  I.data.emplace(m);
  I.qa = pin::neutral(m);
  I.qb = I.qa;
  I.dv.setZero(m.nv);
  I.v.setZero(m.nv);
  mass_ = 0.0;
  for (const auto& in : m.inertias) mass_ += in.mass();
  if (!(mass_ > 0.0)) throw InvalidArgument("urdf", "the model has no mass");
}

WholeBodyModel::~WholeBodyModel() = default;
WholeBodyModel::WholeBodyModel(WholeBodyModel&&) noexcept = default;
WholeBodyModel& WholeBodyModel::operator=(WholeBodyModel&&) noexcept = default;

void WholeBodyModel::frames(const Eigen::Isometry3d& waist, const Vector12& q, WholeBodyFrames& out) const {
  const Impl& I = *impl_;
  I.set_q(waist, q, I.qa);
  pin::forwardKinematics(I.model, *I.data, I.qa);
  for (int s = 0; s < 2; ++s) {
    I.update_frame(I.sole_frame[s]);
    const pin::SE3& M = I.data->oMf[I.sole_frame[s]];
    out.sole[s].linear() = M.rotation();
    out.sole[s].translation() = M.translation();
  }
  for (std::size_t i = 0; i < I.sphere_frame.size(); ++i) {
    I.update_frame(I.sphere_frame[i]);
    out.sphere_centers.col(static_cast<Eigen::Index>(i)).noalias() = I.data->oMf[I.sphere_frame[i]].act(I.sphere_center[i]);
  }
}

Vector18 WholeBodyModel::velocity_between(const Eigen::Isometry3d& waist_a, const Vector12& q_a,
                                          const Eigen::Isometry3d& waist_b, const Vector12& q_b, double dt) const {
  const Impl& I = *impl_;
  I.set_q(waist_a, q_a, I.qa);
  I.set_q(waist_b, q_b, I.qb);
  pin::difference(I.model, I.qa, I.qb, I.dv);
  Vector18 out;
  out.head<6>() = I.dv.head<6>() / dt;
  for (int k = 0; k < kLegDofs; ++k) out[6 + k] = I.dv[I.idx_v[k]] / dt;
  return out;
}

CentroidalMomentum WholeBodyModel::centroidal_momentum(const Eigen::Isometry3d& waist, const Vector12& q,
                                                       const Vector18& v) const {
  const Impl& I = *impl_;
  I.set_q(waist, q, I.qa);
  I.v.head<6>() = v.head<6>();
  for (int k = 0; k < kLegDofs; ++k) I.v[I.idx_v[k]] = v[6 + k];
  pin::computeCentroidalMomentum(I.model, *I.data, I.qa, I.v);
  CentroidalMomentum out;
  out.com = I.data->com[0];
  out.linear = I.data->hg.linear();
  out.angular = I.data->hg.angular();
  return out;
}

Eigen::Vector3d WholeBodyModel::com(const Eigen::Isometry3d& waist, const Vector12& q) const {
  const Impl& I = *impl_;
  I.set_q(waist, q, I.qa);
  return pin::centerOfMass(I.model, *I.data, I.qa, false);
}

}  // namespace legmotion
