#include "legmotion/solver/velocity_damper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace legmotion;

namespace {

Matrix3x12 random_jacobian(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  Matrix3x12 J;
  for (int i = 0; i < J.size(); ++i) J(i) = n(rng);
  return J;
}

Vector12 random_vector(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  Vector12 v;
  for (int i = 0; i < kLegDofs; ++i) v[i] = n(rng);
  return v;
}

}  // namespace

// The row is the gradient of d: for centres moving as c_k(t) = c_k + t J_k qdot, the central
// difference of d(t) at t = 0 has error O(h^2 |J qdot|^3 / |c1 - c2|^2) < 1e-8 for h = 1e-5.
TEST(SpherePairDamper, RowIsTheDistanceDerivative) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  SphereDamperParameters p;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d c1(u(rng), u(rng), u(rng)), c2(u(rng), u(rng), u(rng));
    const Matrix3x12 J1 = random_jacobian(rng, 0.3), J2 = random_jacobian(rng, 0.3);
    const Vector12 qdot = random_vector(rng, 1.0);
    const double r1 = 0.05, r2 = 0.06;
    const SpherePairDamper dmp = sphere_pair_damper(c1, r1, J1, c2, r2, J2, p, Eigen::Vector3d::UnitY());
    auto dist = [&](double t) { return ((c1 + t * J1 * qdot) - (c2 + t * J2 * qdot)).norm() - r1 - r2; };
    const double h = 1e-5;
    const double fd = (dist(h) - dist(-h)) / (2 * h);
    EXPECT_NEAR(dmp.row.dot(qdot), fd, 1e-6 * (1.0 + std::abs(fd)));
    EXPECT_NEAR(dmp.distance, dist(0.0), 1e-15);
    EXPECT_NEAR(dmp.normal.norm(), 1.0, 1e-14);
    EXPECT_FALSE(dmp.used_fallback_normal);
  }
}

// Eq. (2): bound 0 at d = d_s, -xi as d -> d_i, inactive (-kInactiveBound) from d_i on, positive
// (the pair must separate) below d_s; linear with slope xi / (d_i - d_s) in between.
TEST(SpherePairDamper, BoundFollowsEquation2) {
  SphereDamperParameters p;
  const Matrix3x12 J1 = Matrix3x12::Zero(), J2 = Matrix3x12::Zero();
  const double slope = p.damping / (p.interaction_distance - p.safety_distance);
  for (double dist = -0.05; dist < 0.3; dist += 0.001) {
    const Eigen::Vector3d c1(0.0, 0.1 + dist, 0.0), c2(0.0, 0.0, 0.0);  // radii 0.05 + 0.05
    const SpherePairDamper dmp = sphere_pair_damper(c1, 0.05, J1, c2, 0.05, J2, p, Eigen::Vector3d::UnitY());
    ASSERT_NEAR(dmp.distance, dist, 1e-12);
    if (dist < p.interaction_distance - 1e-12) {
      EXPECT_TRUE(dmp.active);
      EXPECT_NEAR(dmp.bound, -slope * (dist - p.safety_distance), 1e-12);
    } else if (dist > p.interaction_distance + 1e-12) {
      EXPECT_FALSE(dmp.active);
      EXPECT_EQ(dmp.bound, -kInactiveBound);
    }
  }
  const Eigen::Vector3d c2 = Eigen::Vector3d::Zero();
  EXPECT_NEAR(sphere_pair_damper(Eigen::Vector3d(0, 0.1 + p.safety_distance, 0), 0.05, J1, c2, 0.05, J2, p,
                                 Eigen::Vector3d::UnitY())
                  .bound,
              0.0, 1e-12);
}

TEST(SpherePairDamper, CoincidentCentresUseTheFallbackNormal) {
  std::mt19937 rng(2);
  SphereDamperParameters p;
  const Matrix3x12 J1 = random_jacobian(rng, 0.3), J2 = random_jacobian(rng, 0.3);
  const Eigen::Vector3d c(0.1, -0.2, 0.3), fallback = Eigen::Vector3d(1, 2, 2).normalized();
  for (const double offset : {0.0, 1e-12, 5e-10}) {
    const SpherePairDamper dmp =
        sphere_pair_damper(c + Eigen::Vector3d(offset, 0, 0), 0.05, J1, c, 0.05, J2, p, fallback);
    EXPECT_TRUE(dmp.used_fallback_normal);
    EXPECT_TRUE(dmp.row.allFinite());
    EXPECT_TRUE(std::isfinite(dmp.bound));
    EXPECT_GT(dmp.bound, 0.0);  // overlapping by 0.1 m: the pair must separate
    EXPECT_TRUE(dmp.normal.isApprox(fallback));
    EXPECT_TRUE(dmp.row.isApprox(fallback.transpose() * (J1 - J2)));
  }
}

// Moving at the bound each period: h' = h - dt xi h / (d_i - d_s) = (1 - k) h with h = d - d_s and
// k = dt xi / (d_i - d_s) <= 1: the distance converges to d_s from above and never crosses it.
TEST(SpherePairDamper, DiscreteApproachNeverCrossesSafetyDistance) {
  SphereDamperParameters p;
  const double dt = 0.005;
  const double k = dt * p.damping / (p.interaction_distance - p.safety_distance);
  ASSERT_LE(k, 1.0);
  double dist = p.interaction_distance - 1e-9;
  const Matrix3x12 J = Matrix3x12::Zero();
  for (int i = 0; i < 5000; ++i) {
    const SpherePairDamper dmp = sphere_pair_damper(Eigen::Vector3d(0, 0.1 + dist, 0), 0.05, J, Eigen::Vector3d::Zero(),
                                                    0.05, J, p, Eigen::Vector3d::UnitY());
    const double h = dist - p.safety_distance;
    dist += dt * dmp.bound;  // the fastest approach the row allows
    EXPECT_NEAR(dist - p.safety_distance, (1.0 - k) * h, 1e-12);
    ASSERT_GE(dist, p.safety_distance);
  }
}

// The bounds are continuous everywhere (Lipschitz with xi_v / (q_i - q_s)), including at the
// influence distance, for xi_v below, equal to and above the velocity limit; they equal the
// literal Eq. (5)-(6) wherever the damper is below the velocity limit; they never exceed it.
TEST(JointDamper, BoundsAreContinuousAndMatchEquation5) {
  const double lo = -0.5, hi = 1.2;
  for (const double v_max : {1.0, 2.0, 7.0}) {
    JointDamperParameters p;  // xi_v = 2
    const double rate = p.damping / (p.influence - p.safety);
    const double step = 1e-5;
    JointVelocityBounds prev = joint_velocity_bounds(lo - 0.1, lo, hi, v_max, p);
    for (double q = lo - 0.1 + step; q < hi + 0.1; q += step) {
      const JointVelocityBounds bnd = joint_velocity_bounds(q, lo, hi, v_max, p);
      ASSERT_LE(std::abs(bnd.upper - prev.upper), rate * step * (1 + 1e-9) + 1e-15) << q;
      ASSERT_LE(std::abs(bnd.lower - prev.lower), rate * step * (1 + 1e-9) + 1e-15) << q;
      ASSERT_LE(bnd.upper, v_max);
      ASSERT_GE(bnd.lower, -v_max);
      const double m_up = hi - q, m_lo = q - lo;
      const double damper_up = p.damping * (m_up - p.safety) / (p.influence - p.safety);
      const double damper_lo = -p.damping * (m_lo - p.safety) / (p.influence - p.safety);
      if (m_up <= p.influence && damper_up <= v_max) {
        ASSERT_NEAR(bnd.upper, damper_up, 1e-12);
      }
      if (m_up > p.influence && p.damping >= v_max) {
        ASSERT_EQ(bnd.upper, v_max);
      }
      if (m_lo <= p.influence && damper_lo >= -v_max) {
        ASSERT_NEAR(bnd.lower, damper_lo, 1e-12);
      }
      if (q >= lo + p.safety && q <= hi - p.safety) {
        ASSERT_LE(bnd.lower, 0.0 + 1e-15);
        ASSERT_GE(bnd.upper, 0.0 - 1e-15);
      }
      prev = bnd;
    }
  }
}

// q' = q + dt qdot with qdot at the bound: m' - q_s = (1 - k_v)(m - q_s), k_v = dt xi_v / (q_i - q_s).
TEST(JointDamper, DiscreteIntegrationStaysInsideTheSafetyMargin) {
  JointDamperParameters p;
  const double dt = 0.005, lo = -0.03, hi = 2.6, v_max = 7.0;
  ASSERT_LE(dt * p.damping, p.influence - p.safety);
  double q = 1.0;
  for (int i = 0; i < 4000; ++i) {
    q += dt * joint_velocity_bounds(q, lo, hi, v_max, p).upper;
    ASSERT_LE(q, hi - p.safety + 1e-12);
  }
  EXPECT_NEAR(q, hi - p.safety, 1e-9);
  for (int i = 0; i < 4000; ++i) {
    q += dt * joint_velocity_bounds(q, lo, hi, v_max, p).lower;
    ASSERT_GE(q, lo + p.safety - 1e-12);
  }
  EXPECT_NEAR(q, lo + p.safety, 1e-9);
}

// Far past a limit the return the damper demands exceeds the velocity limit: lower > upper,
// which the QP reports as infeasible (and falls back).
TEST(JointDamper, FarPastTheLimitTheBoundsContradict) {
  JointDamperParameters p;
  const double v_max = 1.0, lo = -1.0, hi = 1.0;
  const JointVelocityBounds bnd = joint_velocity_bounds(hi + 0.5, lo, hi, v_max, p);
  EXPECT_LT(bnd.upper, -v_max);
  EXPECT_GT(bnd.lower, bnd.upper);
  // Slightly past: still feasible, and the joint must come back.
  const JointVelocityBounds near = joint_velocity_bounds(hi + 0.01, lo, hi, v_max, p);
  EXPECT_LT(near.upper, 0.0);
  EXPECT_LE(near.lower, near.upper);
}

TEST(JointDamper, VectorFormMatchesScalarForm) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector12 q, lo = Vector12::Constant(-0.8), hi = Vector12::Constant(0.9), vmax;
  for (int j = 0; j < kLegDofs; ++j) {
    q[j] = u(rng);
    vmax[j] = 3.0 + j * 0.3;
  }
  JointDamperParameters p;
  Vector12 l, h;
  joint_velocity_bounds(q, lo, hi, vmax, p, l, h);
  for (int j = 0; j < kLegDofs; ++j) {
    const JointVelocityBounds b = joint_velocity_bounds(q[j], lo[j], hi[j], vmax[j], p);
    EXPECT_EQ(l[j], b.lower);
    EXPECT_EQ(h[j], b.upper);
  }
}

TEST(DamperParameters, ValidateNamesTheField) {
  SphereDamperParameters s;
  s.interaction_distance = 0.01;
  try {
    s.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "interaction_distance");
  }
  JointDamperParameters j;
  j.damping = -1.0;
  try {
    j.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "joint_damping");
  }
  j = JointDamperParameters();
  j.safety = std::nan("");
  EXPECT_THROW(j.validate(), InvalidArgument);
}
