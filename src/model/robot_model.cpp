// The one translation unit that includes Pinocchio (it compiles slowly): everything else sees
// plain Eigen through robot_model.hpp.
#include "legmotion/model/robot_model.hpp"

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/math/rpy.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace legmotion {

namespace pin = pinocchio;

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}
}  // namespace

struct RobotModel::Impl {
  pin::Model model;
  mutable pin::Data data;
  pin::FrameIndex sole_frame[2];
  std::vector<pin::FrameIndex> sphere_frames;
  int idx_q[kLegDofs];   // our joint k -> index in Pinocchio's q
  int idx_v[kLegDofs];   // our joint k -> column in Pinocchio's Jacobians
  mutable Eigen::VectorXd q_pin;
  mutable pin::Data::Matrix6x J_support, J_frame;
  mutable Eigen::Matrix<double, 6, kLegDofs> J_support_q, J_frame_q;

  void set_q(const Vector12& q) const {
    for (int k = 0; k < kLegDofs; ++k) q_pin[idx_q[k]] = q[k];
  }
  // Pinocchio's Jacobian (columns in its v order) reordered into our q order.
  void reorder(const pin::Data::Matrix6x& J, Eigen::Matrix<double, 6, kLegDofs>& out) const {
    for (int k = 0; k < kLegDofs; ++k) out.col(k) = J.col(idx_v[k]);
  }
  void frame_jacobian(pin::FrameIndex f, Eigen::Matrix<double, 6, kLegDofs>& out) const {
    J_frame.setZero();
    pin::getFrameJacobian(model, data, f, pin::LOCAL_WORLD_ALIGNED, J_frame);
    reorder(J_frame, out);
  }
};

RobotModel::RobotModel(const RobotConfig& config) : impl_(new Impl), config_(config) {
  config_.validate();
  {
    std::ifstream f(config_.urdf_path);
    if (!f.good()) throw InvalidArgument("urdf", "cannot read '" + config_.urdf_path + "'");
  }
  pin::Model full;
  try {
    pin::urdf::buildModel(config_.urdf_path, full);
  } catch (const std::exception& e) {
    throw InvalidArgument("urdf", std::string("cannot parse '") + config_.urdf_path + "': " + e.what());
  }
  if (!full.existBodyName(config_.root_link) && !full.existFrame(config_.root_link))
    throw InvalidArgument("root_link", "'" + config_.root_link + "' is not a link of the URDF");
  if (full.frames.size() > 1 && full.frames[1].name != config_.root_link)
    throw InvalidArgument("root_link", "'" + config_.root_link + "' is not the root of the URDF tree (the root is '" +
                                           full.frames[1].name + "')");

  joint_names_ = config_.joint_names();
  const char* side_names[2] = {"left", "right"};
  for (int s = 0; s < 2; ++s) {
    for (const auto& j : config_.leg_joints[s]) {
      if (!full.existJointName(j))
        throw InvalidArgument(std::string("legs.") + side_names[s] + ".joints", "joint '" + j + "' is not in the URDF");
      const auto jid = full.getJointId(j);
      if (full.joints[jid].nq() != 1 || full.joints[jid].nv() != 1)
        throw InvalidArgument(std::string("legs.") + side_names[s] + ".joints",
                              "joint '" + j + "' is not a one-degree-of-freedom joint");
    }
  }
  for (const auto& kv : config_.locked_joints) {
    if (!full.existJointName(kv.first))
      throw InvalidArgument("locked_joints." + kv.first, "is not a joint of the URDF");
  }
  // Lock every joint that is not a leg joint (at its locked value, or zero).
  std::vector<pin::JointIndex> lock;
  Eigen::VectorXd q_ref = pin::neutral(full);
  for (pin::JointIndex j = 1; j < static_cast<pin::JointIndex>(full.njoints); ++j) {
    const std::string& n = full.names[j];
    if (std::find(joint_names_.begin(), joint_names_.end(), n) != joint_names_.end()) continue;
    lock.push_back(j);
    auto it = config_.locked_joints.find(n);
    if (it != config_.locked_joints.end()) {
      if (full.joints[j].nq() != 1)
        throw InvalidArgument("locked_joints." + n, "only one-coordinate joints can be locked at a value");
      q_ref[full.joints[j].idx_q()] = it->second;
    }
  }
  impl_->model = lock.empty() ? full : pin::buildReducedModel(full, lock, q_ref);
  pin::Model& m = impl_->model;
  if (m.nq != kLegDofs || m.nv != kLegDofs)
    throw InvalidArgument("legs", "the leg joints must leave a 12-joint model, got nq=" + std::to_string(m.nq));

  for (int k = 0; k < kLegDofs; ++k) {
    const auto jid = m.getJointId(joint_names_[k]);
    impl_->idx_q[k] = m.joints[jid].idx_q();
    impl_->idx_v[k] = m.joints[jid].idx_v();
    q_min_[k] = m.lowerPositionLimit[impl_->idx_q[k]];
    q_max_[k] = m.upperPositionLimit[impl_->idx_q[k]];
    v_max_[k] = m.velocityLimit[impl_->idx_v[k]];
    std::string f = "urdf";
    const auto ov = config_.joint_limits.find(joint_names_[k]);
    if (ov != config_.joint_limits.end()) {
      f = "joint_limits." + joint_names_[k];
      if (!std::isnan(ov->second.lower)) q_min_[k] = ov->second.lower;
      if (!std::isnan(ov->second.upper)) q_max_[k] = ov->second.upper;
      if (!std::isnan(ov->second.velocity)) v_max_[k] = ov->second.velocity;
    }
    if (!std::isfinite(q_min_[k]) || !std::isfinite(q_max_[k]) || q_min_[k] >= q_max_[k] || std::abs(q_min_[k]) > 1e3 ||
        std::abs(q_max_[k]) > 1e3)
      throw InvalidArgument(f, "joint '" + joint_names_[k] + "' has no finite position limits");
    if (!std::isfinite(v_max_[k]) || v_max_[k] <= 0.0 || v_max_[k] > 1e3)
      throw InvalidArgument(f, "joint '" + joint_names_[k] + "' has no finite positive velocity limit");
    if (config_.half_sitting[k] < q_min_[k] || config_.half_sitting[k] > q_max_[k])
      throw InvalidArgument("half_sitting_deg." + joint_names_[k], "is outside the joint limits");
  }

  for (int s = 0; s < 2; ++s) {
    const std::string f = std::string("legs.") + side_names[s];
    const SoleOffset& o = config_.sole_offsets[s];
    if (!o.parent_link.empty()) {
      // The sole frame the URDF lacks: link `parent` * (xyz, rpy), as a fixed joint would add it.
      if (m.existFrame(config_.sole_frames[s]))
        throw InvalidArgument(f + ".sole_frame", "'" + config_.sole_frames[s] +
                                                     "' is already a frame of the URDF: drop sole_offset or choose a new name");
      if (!m.existFrame(o.parent_link))
        throw InvalidArgument(f + ".sole_offset.parent", "'" + o.parent_link + "' is not a link of the URDF");
      const auto parent = m.getFrameId(o.parent_link);
      const pin::Frame& pf = m.frames[parent];
      const pin::SE3 offset(pin::rpy::rpyToMatrix(o.rpy), o.xyz);
      m.addFrame(pin::Frame(config_.sole_frames[s], pf.parentJoint, parent, pf.placement * offset, pin::OP_FRAME));
    }
    if (!m.existFrame(config_.sole_frames[s]))
      throw InvalidArgument(f + ".sole_frame", "'" + config_.sole_frames[s] +
                                                   "' is not a frame of the URDF (give legs." + side_names[s] +
                                                   ".sole_offset to add it)");
    impl_->sole_frame[s] = m.getFrameId(config_.sole_frames[s]);
  }
  // Each sole moves with the six joints of its own leg, and with no joint of the other leg.
  for (int s = 0; s < 2; ++s) {
    const auto& support = m.supports[m.frames[impl_->sole_frame[s]].parentJoint];
    for (int other_leg = 0; other_leg < 2; ++other_leg) {
      for (std::size_t k = 0; k < config_.leg_joints[other_leg].size(); ++k) {
        const auto jid = m.getJointId(config_.leg_joints[other_leg][k]);
        const bool moves = std::find(support.begin(), support.end(), jid) != support.end();
        const std::string f = std::string("legs.") + side_names[other_leg] + ".joints";
        if (other_leg == s && !moves)
          throw InvalidArgument(f, "joint '" + config_.leg_joints[s][k] + "' does not move the " + side_names[s] +
                                       " sole frame '" + config_.sole_frames[s] + "'");
        if (other_leg != s && moves)
          throw InvalidArgument(f, "joint '" + config_.leg_joints[other_leg][k] + "' moves the " + side_names[s] +
                                       " sole frame '" + config_.sole_frames[s] + "' (legs or sole frames mixed up?)");
      }
    }
  }
  for (std::size_t i = 0; i < config_.collision_spheres.size(); ++i) {
    const auto& c = config_.collision_spheres[i];
    const std::string f = "collision_spheres[" + std::to_string(i) + "].link";
    if (!m.existFrame(c.link)) throw InvalidArgument(f, "'" + c.link + "' is not a link of the URDF");
    const auto parent = m.getFrameId(c.link);
    // A copy, not a reference: addFrame below appends to m.frames, which may reallocate it (the
    // reference then dangled: heap-use-after-free under ASan, scripts/test-sanitizers).
    const pin::Frame pf = m.frames[parent];
    const pin::SE3 placement = pf.placement * pin::SE3(Eigen::Matrix3d::Identity(), c.center);
    impl_->sphere_frames.push_back(
        m.addFrame(pin::Frame("legmotion_sphere_" + c.name, pf.parentJoint, parent, placement, pin::OP_FRAME)));
    // The leg the sphere moves with: the one with a joint that moves its link (-1: neither).
    const auto& support = m.supports[pf.parentJoint];
    int leg = -1;
    for (int s = 0; s < 2; ++s) {
      for (const auto& j : config_.leg_joints[s]) {
        if (std::find(support.begin(), support.end(), m.getJointId(j)) != support.end()) leg = s;
      }
    }
    sphere_legs_.push_back(leg);
  }
  for (std::size_t i = 0; i < config_.collision_pairs.size(); ++i) {
    const auto& p = config_.collision_pairs[i];
    int a = -1, b = -1;
    for (std::size_t k = 0; k < config_.collision_spheres.size(); ++k) {
      if (config_.collision_spheres[k].name == p.first) a = static_cast<int>(k);
      if (config_.collision_spheres[k].name == p.second) b = static_cast<int>(k);
    }
    const std::string f = "collision_pairs[" + std::to_string(i) + "]";
    if (sphere_legs_[a] == sphere_legs_[b])
      throw InvalidArgument(f, "'" + p.first + "' and '" + p.second + "' " +
                                   (sphere_legs_[a] < 0 ? std::string("move with neither leg")
                                                        : std::string("are both on the ") + side_names[sphere_legs_[a]] +
                                                              " leg") +
                                   ": a pair must hold one sphere of each leg (or one leg and the body)");
    pairs_.emplace_back(a, b);
  }
  impl_->data = pin::Data(m);
  impl_->q_pin = pin::neutral(m);
  // Swapped legs: in half-sitting the left sole must be on the waist's left (+y).
  {
    const Vector12 hs = config_.half_sitting;
    const double yl = sole_in_waist(hs, Side::Left).translation().y();
    const double yr = sole_in_waist(hs, Side::Right).translation().y();
    if (!(yl > yr))
      throw InvalidArgument("legs", "the left sole frame is not to the left of the right one in half-sitting (y " +
                                        std::to_string(yl) + " <= " + std::to_string(yr) +
                                        " in the root frame): legs.left and legs.right swapped?");
  }
  impl_->J_support.setZero(6, m.nv);
  impl_->J_frame.setZero(6, m.nv);
  mass_ = 0.0;
  for (const auto& in : m.inertias) mass_ += in.mass();
  if (!(mass_ > 0.0)) throw InvalidArgument("urdf", "the model has no mass");
}

RobotModel::~RobotModel() = default;
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;

// Eq. (1): poses and Jacobians relative to the support sole S. With Pinocchio's
// LOCAL_WORLD_ALIGNED Jacobians in the waist frame (the waist is the fixed root), a point F
// moves relative to S as
//   v_F/S = R_S^T (v_F - v_S + [p_F - p_S]x w_S),   w_F/S = R_S^T (w_F - w_S).
void RobotModel::compute(const Vector12& q, Side support, LegKinematics& out) const {
  Impl& I = *impl_;
  I.set_q(q);
  pin::computeJointJacobians(I.model, I.data, I.q_pin);
  pin::updateFramePlacements(I.model, I.data);

  const pin::FrameIndex fs = I.sole_frame[index(support)];
  const pin::FrameIndex ff = I.sole_frame[index(other(support))];
  const pin::SE3& oMs = I.data.oMf[fs];
  const Eigen::Matrix3d Rt = oMs.rotation().transpose();
  const Eigen::Vector3d ps = oMs.translation();

  I.J_support.setZero();
  pin::getFrameJacobian(I.model, I.data, fs, pin::LOCAL_WORLD_ALIGNED, I.J_support);
  I.reorder(I.J_support, I.J_support_q);
  const auto Jsv = I.J_support_q.topRows<3>();
  const auto Jsw = I.J_support_q.bottomRows<3>();

  out.support = support;
  out.support_sole_in_waist.linear() = oMs.rotation();
  out.support_sole_in_waist.translation() = ps;
  out.waist_in_support.linear() = Rt;
  out.waist_in_support.translation() = -Rt * ps;
  // The waist is the root: v = w = 0 in its own frame.
  out.waist_jacobian.topRows<3>().noalias() = Rt * (-Jsv + skew(-ps) * Jsw);
  out.waist_jacobian.bottomRows<3>().noalias() = -Rt * Jsw;

  const pin::SE3& oMf = I.data.oMf[ff];
  out.swing_sole_in_support.linear() = Rt * oMf.rotation();
  out.swing_sole_in_support.translation() = Rt * (oMf.translation() - ps);
  I.frame_jacobian(ff, I.J_frame_q);
  out.swing_sole_jacobian.topRows<3>().noalias() =
      Rt * (I.J_frame_q.topRows<3>() - Jsv + skew(oMf.translation() - ps) * Jsw);
  out.swing_sole_jacobian.bottomRows<3>().noalias() = Rt * (I.J_frame_q.bottomRows<3>() - Jsw);

  for (std::size_t i = 0; i < I.sphere_frames.size(); ++i) {
    const pin::SE3& oMc = I.data.oMf[I.sphere_frames[i]];
    out.sphere_centers.col(i).noalias() = Rt * (oMc.translation() - ps);
    I.frame_jacobian(I.sphere_frames[i], I.J_frame_q);
    out.sphere_jacobians.middleRows<3>(3 * i).noalias() =
        Rt * (I.J_frame_q.topRows<3>() - Jsv + skew(oMc.translation() - ps) * Jsw);
  }

  // Centre of mass over every body, the root's inertia (attached to the universe in a
  // fixed-base model) included.
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < I.model.inertias.size(); ++j) {
    mc += I.model.inertias[j].mass() * I.data.oMi[j].act(I.model.inertias[j].lever());
  }
  out.com.noalias() = Rt * (mc / mass_ - ps);
}

Eigen::Isometry3d RobotModel::sole_in_waist(const Vector12& q, Side s) const {
  Impl& I = *impl_;
  I.set_q(q);
  pin::framesForwardKinematics(I.model, I.data, I.q_pin);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = I.data.oMf[I.sole_frame[index(s)]].rotation();
  T.translation() = I.data.oMf[I.sole_frame[index(s)]].translation();
  return T;
}

Eigen::Vector3d RobotModel::com_in_waist(const Vector12& q) const {
  Impl& I = *impl_;
  I.set_q(q);
  pin::forwardKinematics(I.model, I.data, I.q_pin);
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < I.model.inertias.size(); ++j) {
    mc += I.model.inertias[j].mass() * I.data.oMi[j].act(I.model.inertias[j].lever());
  }
  return mc / mass_;
}

}  // namespace legmotion
