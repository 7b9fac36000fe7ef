// RobotModel (Eq. 1): Jacobians against finite differences, consistency of the two support
// chains, configuration errors naming their field, and an allocation-free compute().
#define EIGEN_RUNTIME_NO_MALLOC  // before any Eigen include (a no-op when NDEBUG is defined)

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/model/robot_model.hpp"

namespace legmotion {
namespace {

const RobotModel& hrp2like() {
  static const RobotModel model(testing::hrp2like_config());
  return model;
}

Vector12 random_configuration(const RobotModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vector12 q;
  for (int k = 0; k < kLegDofs; ++k) q[k] = m.lower_limits()[k] + (m.upper_limits()[k] - m.lower_limits()[k]) * u(rng);
  return q;
}

// log3: the rotation vector of R.
Eigen::Vector3d log3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// Central differences of a pose relative to S: linear rows d p/d q_k, angular rows the angular
// velocity relative to S in S coordinates (w^ = dR/dt R^T), i.e. log3(R+ R-^T) / 2h.
void fd_pose_column(const Eigen::Isometry3d& Tp, const Eigen::Isometry3d& Tm, double h, Matrix6x12& J, int k) {
  J.block<3, 1>(0, k) = (Tp.translation() - Tm.translation()) / (2 * h);
  J.block<3, 1>(3, k) = log3(Tp.linear() * Tm.linear().transpose()) / (2 * h);
}

// Step 1e-6: truncation h^2/6 |f'''| ~ 2e-13 and rounding eps |f| / h ~ 2e-10 on entries of
// order 1 (lengths below 1.5 m, unit rotations), so 1e-6 is far above the method's error and far
// below the 1e-2..1 that a wrong column, sign or frame produces.
constexpr double kStep = 1e-6;
constexpr double kTol = 1e-6;

class RobotModelFd : public ::testing::TestWithParam<Side> {};

TEST_P(RobotModelFd, JacobiansMatchCentralDifferences) {
  const RobotModel& m = hrp2like();
  const Side support = GetParam();
  const int n = m.n_spheres();
  LegKinematics k, kp, km;
  k.resize(n);
  kp.resize(n);
  km.resize(n);
  std::mt19937 rng(support == Side::Left ? 1 : 2);
  double err_waist = 0.0, err_swing = 0.0, err_spheres = 0.0;
  Matrix6x12 Jw, Jf;
  Eigen::Matrix<double, Eigen::Dynamic, kLegDofs> Jc(3 * n, kLegDofs);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector12 q = random_configuration(m, rng);
    m.compute(q, support, k);
    ASSERT_EQ(k.support, support);
    for (int j = 0; j < kLegDofs; ++j) {
      Vector12 dq = Vector12::Zero();
      dq[j] = kStep;
      m.compute(q + dq, support, kp);
      m.compute(q - dq, support, km);
      fd_pose_column(kp.waist_in_support, km.waist_in_support, kStep, Jw, j);
      fd_pose_column(kp.swing_sole_in_support, km.swing_sole_in_support, kStep, Jf, j);
      for (int i = 0; i < n; ++i)
        Jc.block<3, 1>(3 * i, j) = (kp.sphere_centers.col(i) - km.sphere_centers.col(i)) / (2 * kStep);
    }
    err_waist = std::max(err_waist, (k.waist_jacobian - Jw).cwiseAbs().maxCoeff());
    err_swing = std::max(err_swing, (k.swing_sole_jacobian - Jf).cwiseAbs().maxCoeff());
    err_spheres = std::max(err_spheres, (k.sphere_jacobians - Jc).cwiseAbs().maxCoeff());
  }
  std::printf("support %s: max |J - J_fd| waist %.3e, swing sole %.3e, spheres %.3e\n", to_string(support), err_waist,
              err_swing, err_spheres);
  EXPECT_LT(err_waist, kTol);
  EXPECT_LT(err_swing, kTol);
  EXPECT_LT(err_spheres, kTol);
}

INSTANTIATE_TEST_SUITE_P(BothSupports, RobotModelFd, ::testing::Values(Side::Left, Side::Right));

TEST(RobotModel, SupportChainsAgree) {
  const RobotModel& m = hrp2like();
  LegKinematics kl, kr;
  kl.resize(m.n_spheres());
  kr.resize(m.n_spheres());
  std::mt19937 rng(3);
  double err_swing = 0.0, err_waist = 0.0, err_sole = 0.0, err_com = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector12 q = random_configuration(m, rng);
    m.compute(q, Side::Left, kl);
    m.compute(q, Side::Right, kr);
    // The right sole seen from the left one is the inverse of the left sole seen from the right one.
    err_swing = std::max(err_swing,
                         (kl.swing_sole_in_support.matrix() - kr.swing_sole_in_support.inverse().matrix()).cwiseAbs().maxCoeff());
    // waist_in_left = right_in_left * waist_in_right.
    err_waist = std::max(err_waist, (kl.waist_in_support.matrix() -
                                     (kl.swing_sole_in_support * kr.waist_in_support).matrix()).cwiseAbs().maxCoeff());
    // support_sole_in_waist is the inverse of waist_in_support, and the sole pose of sole_in_waist.
    err_sole = std::max(err_sole, (kl.support_sole_in_waist.matrix() - m.sole_in_waist(q, Side::Left).matrix())
                                      .cwiseAbs().maxCoeff());
    err_sole = std::max(err_sole, ((kl.support_sole_in_waist * kl.waist_in_support).matrix() - Eigen::Matrix4d::Identity())
                                      .cwiseAbs().maxCoeff());
    err_com = std::max(err_com, (kl.com - kl.swing_sole_in_support * kr.com).cwiseAbs().maxCoeff());
    err_com = std::max(err_com, (kl.com - kl.waist_in_support * m.com_in_waist(q)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(err_swing, 1e-12);
  EXPECT_LT(err_waist, 1e-12);
  EXPECT_LT(err_sole, 1e-12);
  EXPECT_LT(err_com, 1e-12);
}

TEST(RobotModel, LimitsAndMassFromTheUrdf) {
  const RobotModel& m = hrp2like();
  const double deg = M_PI / 180.0;
  // README of models/hrp2like: right knee -2..150 deg, left hip yaw -30..45 deg; 58 kg.
  EXPECT_NEAR(m.lower_limits()[3], -2 * deg, 1e-12);
  EXPECT_NEAR(m.upper_limits()[3], 150 * deg, 1e-12);
  EXPECT_NEAR(m.lower_limits()[6], -30 * deg, 1e-12);
  EXPECT_NEAR(m.upper_limits()[6], 45 * deg, 1e-12);
  EXPECT_NEAR(m.total_mass(), 58.0, 1e-9);
  EXPECT_EQ(m.joint_names()[0], "RLEG_HIP_Y");
  EXPECT_EQ(m.joint_names()[6], "LLEG_HIP_Y");
  EXPECT_EQ(static_cast<int>(m.collision_pairs().size()), 25);
  for (int k = 0; k < kLegDofs; ++k) EXPECT_GT(m.velocity_limits()[k], 0.0);
}

// ---- invalid configurations

template <class Edit>
void expect_field(Edit edit, const std::string& field) {
  RobotConfig c = testing::hrp2like_config();
  edit(c);
  try {
    RobotModel m(c);
    ADD_FAILURE() << "no error, expected one naming " << field;
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(RobotModel, InvalidConfigsNameTheField) {
  expect_field([](RobotConfig& c) { c.urdf_path = "/nonexistent/robot.urdf"; }, "urdf");
  expect_field([](RobotConfig& c) { c.root_link = "LLEG_LINK2"; }, "root_link");
  expect_field([](RobotConfig& c) { c.root_link = "NO_SUCH_LINK"; }, "root_link");
  expect_field([](RobotConfig& c) { c.leg_joints[index(Side::Left)].pop_back(); }, "legs.left.joints");
  expect_field([](RobotConfig& c) { c.leg_joints[index(Side::Right)][3] = "RLEG_KNEE_X"; }, "legs.right.joints");
  expect_field([](RobotConfig& c) { c.leg_joints[index(Side::Right)][0] = "LLEG_HIP_Y"; }, "legs.right.joints");
  expect_field([](RobotConfig& c) { c.sole_frames[index(Side::Left)] = "l_sole_typo"; }, "legs.left.sole_frame");
  expect_field([](RobotConfig& c) { c.sole_frames[index(Side::Right)].clear(); }, "legs.right.sole_frame");
  expect_field([](RobotConfig& c) { c.collision_spheres[3].link = "RLEG_LINK9"; }, "collision_spheres[3].link");
  expect_field([](RobotConfig& c) { c.collision_spheres[7].radius = -0.05; }, "collision_spheres[7].radius");
  expect_field([](RobotConfig& c) { c.collision_spheres[1].name = c.collision_spheres[0].name; },
               "collision_spheres[1].name");
  expect_field([](RobotConfig& c) { c.collision_pairs[2].second = "r_knee"; }, "collision_pairs[2]");
  expect_field([](RobotConfig& c) { std::reverse(c.sole_polygon.begin(), c.sole_polygon.end()); }, "sole_polygon");
  expect_field([](RobotConfig& c) { c.half_sitting.resize(11); }, "half_sitting_deg");
  expect_field([](RobotConfig& c) { c.half_sitting[3] = 3.0; }, "half_sitting_deg.RLEG_KNEE");
  expect_field([](RobotConfig& c) { c.locked_joints["ARM_J0"] = 0.1; }, "locked_joints.ARM_J0");
}

// Issue 11 item 5 and issue 12: configs that cannot work are refused with their field.
TEST(RobotModel, ConfigsThatCannotWorkAreRefused) {
  expect_field([](RobotConfig& c) { c.collision_pairs.clear(); }, "collision_pairs");
  expect_field([](RobotConfig& c) { c.collision_spheres.clear(); c.collision_pairs.clear(); }, "collision_spheres");
  expect_field([](RobotConfig& c) { c.collision_pairs[4] = {"l_shank_0", "l_foot_toe"}; }, "collision_pairs[4]");
  expect_field([](RobotConfig& c) {
    std::swap(c.leg_joints[0], c.leg_joints[1]);
    std::swap(c.sole_frames[0], c.sole_frames[1]);
  }, "legs");
  expect_field([](RobotConfig& c) { std::swap(c.sole_frames[0], c.sole_frames[1]); }, "legs.left.joints");
  expect_field([](RobotConfig& c) { c.locked_joints["LLEG_KNEE"] = 0.3; }, "locked_joints.LLEG_KNEE");
  expect_field([](RobotConfig& c) { c.sole_polygon.insert(c.sole_polygon.begin() + 1, Eigen::Vector2d(0.0, 0.0)); },
               "sole_polygon[1]");
  expect_field([](RobotConfig& c) { c.sole_polygons[1] = {{0.1, 0.0}, {-0.08, 0.06}, {0.03, -0.09}, {0.03, 0.09}, {-0.08, -0.06}}; },
               "sole_polygon.right");
  expect_field([](RobotConfig& c) { c.joint_limits["ARM_J0"].velocity = 1.0; }, "joint_limits.ARM_J0");
  expect_field([](RobotConfig& c) { c.joint_limits["LLEG_KNEE"].velocity = -1.0; }, "joint_limits.LLEG_KNEE.velocity");
  expect_field([](RobotConfig& c) { c.joint_limits["LLEG_KNEE"].lower = 1.0; }, "half_sitting_deg.LLEG_KNEE");
  expect_field([](RobotConfig& c) { c.zmp_point = ZmpPoint::Custom; c.zmp_points[0] = {0.3, 0.0}; }, "zmp_point.left");
  expect_field([](RobotConfig& c) { c.sole_offsets[0].parent_link = "LLEG_LINK5"; }, "legs.left.sole_frame");
  expect_field([](RobotConfig& c) {
    c.sole_frames[0] = "l_sole_new";
    c.sole_offsets[0].parent_link = "LLEG_LINK9";
  }, "legs.left.sole_offset.parent");
}

// A sole frame added by offset is the URDF's sole frame when the offset is that fixed joint's.
TEST(RobotModel, SoleFrameByOffsetEqualsTheUrdfFrame) {
  RobotConfig c = testing::hrp2like_config();
  const char* parents[2] = {"LLEG_LINK5", "RLEG_LINK5"};
  for (int s = 0; s < 2; ++s) {
    c.sole_frames[s] += "_by_offset";
    c.sole_offsets[s].parent_link = parents[s];
    c.sole_offsets[s].xyz = Eigen::Vector3d(0.0, 0.0, -0.105);  // hrp2like.urdf's r_sole_joint
  }
  c.joint_limits["RLEG_KNEE"].velocity = 1.5;
  const RobotModel m(c);
  EXPECT_EQ(m.velocity_limits()[3], 1.5);
  EXPECT_EQ(m.velocity_limits()[9], hrp2like().velocity_limits()[9]);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Vector12 q;
    for (int k = 0; k < kLegDofs; ++k)
      q[k] = m.lower_limits()[k] + u(rng) * (m.upper_limits()[k] - m.lower_limits()[k]);
    for (Side s : {Side::Left, Side::Right}) {
      EXPECT_LT((m.sole_in_waist(q, s).matrix() - hrp2like().sole_in_waist(q, s).matrix()).norm(), 1e-12);
    }
  }
}

// ---- the per-cycle path does not touch the heap

TEST(RobotModel, ComputeDoesNotAllocate) {
  const RobotModel& m = hrp2like();
  LegKinematics k;
  k.resize(m.n_spheres());
  std::mt19937 rng(4);
  Vector12 qs[8];
  for (auto& q : qs) q = random_configuration(m, rng);
  m.compute(qs[0], Side::Left, k);  // warm-up, outside the counted region
  // Sanity check of the counters: a std::vector is seen by operator new, an Eigen::VectorXd by malloc.
  testing::ScopedAllocationCount vector_counting;
  { std::vector<double> v(10); (void)v; }
  const testing::AllocationCount vector_probe = vector_counting.stop();
  testing::ScopedAllocationCount eigen_counting;
  { Eigen::VectorXd x(10); x.setZero(); (void)x; }
  const testing::AllocationCount eigen_probe = eigen_counting.stop();
  ASSERT_GE(vector_probe.total(), 1);
  ASSERT_GE(eigen_probe.total(), 1);

  testing::ScopedAllocationCount counting;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i < 8; ++i) m.compute(qs[i], i % 2 ? Side::Right : Side::Left, k);
  Eigen::internal::set_is_malloc_allowed(true);
  const testing::AllocationCount c = counting.stop();
  EXPECT_EQ(c.new_calls, 0) << "operator new calls in 8 compute() calls";
  EXPECT_EQ(c.malloc_calls, 0) << "malloc calls in 8 compute() calls";
}

}  // namespace
}  // namespace legmotion
