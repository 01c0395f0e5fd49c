// SO(3) / SE(3): Exp/Log round trips, Jacobians against central differences,
// small-angle and near-pi handling, and reference values from GTSAM 4.3's Pose3.
#include <gtest/gtest.h>

#include <random>

#include "fga/lie.hpp"

namespace fga {
namespace {

Vector3 randomVector(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Vector3(u(rng), u(rng), u(rng));
}

TEST(Lie, So3ExpLogRoundTrip) {
  std::mt19937_64 rng(1);
  for (double scale : {1e-9, 1e-5, 1e-3, 0.1, 1.0, 1.7}) {
    for (int i = 0; i < 20; ++i) {
      const Vector3 w = randomVector(rng, scale);
      const Matrix3 R = so3Exp(w);
      EXPECT_NEAR((R.transpose() * R - Matrix3::Identity()).norm(), 0.0, 1e-14);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
      EXPECT_LT((so3Log(R) - w).norm(), 1e-12 * std::max(1.0, w.norm())) << "scale " << scale;
    }
  }
}

TEST(Lie, So3ExpMatchesAngleAxis) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 20; ++i) {
    const Vector3 w = randomVector(rng, 2.0);
    const Matrix3 ref = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    EXPECT_LT((so3Exp(w) - ref).norm(), 1e-14);
  }
}

TEST(Lie, So3LogNearPi) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 20; ++i) {
    const Vector3 axis = randomVector(rng, 1.0).normalized();
    for (double t : {3.14159265358979, 3.1415, 3.13, 3.0}) {
      const Vector3 w = t * axis;
      const Vector3 l = so3Log(so3Exp(w));
      // At exactly pi both signs are valid; compare rotations then.
      EXPECT_LT((so3Exp(l) - so3Exp(w)).norm(), 1e-10);
      EXPECT_NEAR(l.norm(), t, 1e-9);
    }
  }
}

TEST(Lie, RightJacobianNumerical) {
  std::mt19937_64 rng(4);
  const double h = 1e-6;
  for (double scale : {0.0, 1e-4, 0.05, 1.0, 2.5}) {
    const Vector3 w = randomVector(rng, scale);
    const Matrix3 Jr = so3RightJacobian(w);
    const Matrix3 JrInv = so3RightJacobianInverse(w);
    Matrix3 num, numInv;
    for (int k = 0; k < 3; ++k) {
      const Vector3 d = h * Vector3::Unit(k);
      // Exp(w + d) = Exp(w) Exp(Jr d)
      num.col(k) = (so3Log(so3Exp(w).transpose() * so3Exp(w + d)) -
                    so3Log(so3Exp(w).transpose() * so3Exp(w - d))) / (2 * h);
      // Log(Exp(w) Exp(d)) = w + Jr^-1 d
      numInv.col(k) = (so3Log(so3Exp(w) * so3Exp(d)) - so3Log(so3Exp(w) * so3Exp(-d))) / (2 * h);
    }
    EXPECT_LT((num - Jr).norm(), 1e-8) << scale;
    EXPECT_LT((numInv - JrInv).norm(), 1e-8) << scale;
    EXPECT_LT((Jr * JrInv - Matrix3::Identity()).norm(), 1e-13);
    EXPECT_LT((so3LeftJacobian(w) - so3Exp(w) * Jr).norm(), 1e-13);
  }
}

TEST(Lie, InverseJacobianApplyDerivativeNumerical) {
  std::mt19937_64 rng(5);
  const double h = 1e-6;
  for (double scale : {0.0, 1e-5, 5e-3, 0.02, 0.7, 2.0}) {
    const Vector3 w = randomVector(rng, scale);
    const Vector3 v = randomVector(rng, 1.0);
    Matrix3 num;
    for (int k = 0; k < 3; ++k) {
      const Vector3 d = h * Vector3::Unit(k);
      num.col(k) = (so3RightJacobianInverse(w + d) * v - so3RightJacobianInverse(w - d) * v) / (2 * h);
    }
    EXPECT_LT((num - so3RightJacobianInverseApplyDerivative(w, v)).norm(), 1e-8) << scale;
  }
}

TEST(Lie, Se3ExpLogRoundTripAndAdjoint) {
  std::mt19937_64 rng(6);
  for (double scale : {1e-8, 1e-3, 0.5, 2.0}) {
    for (int i = 0; i < 10; ++i) {
      Vector6 xi;
      xi << randomVector(rng, scale), randomVector(rng, 3.0);
      const Pose3 T = se3Exp(xi);
      EXPECT_LT((se3Log(T) - xi).norm(), 1e-11);
      // T Exp(y) T^-1 = Exp(Ad_T y)
      Vector6 y;
      y << randomVector(rng, 0.3), randomVector(rng, 1.0);
      const Pose3 lhs = T * se3Exp(y) * T.inverse();
      const Pose3 rhs = se3Exp(T.adjoint() * y);
      EXPECT_LT((lhs.R - rhs.R).norm(), 1e-12);
      EXPECT_LT((lhs.p - rhs.p).norm(), 1e-11);
      // Local inverts retract.
      const Pose3 U = T.retract(y);
      EXPECT_LT((T.localCoordinates(U) - y).norm(), 1e-11);
    }
  }
}

TEST(Lie, Se3RightJacobianNumerical) {
  std::mt19937_64 rng(7);
  const double h = 1e-6;
  for (double scale : {0.0, 1e-3, 0.03, 0.3, 1.5}) {
    Vector6 xi;
    xi << randomVector(rng, scale), randomVector(rng, 2.0);
    Matrix6 num;
    const Pose3 T = se3Exp(xi);
    for (int k = 0; k < 6; ++k) {
      const Vector6 d = h * Vector6::Unit(k);
      num.col(k) = (se3Log(T.inverse() * se3Exp(xi + d)) - se3Log(T.inverse() * se3Exp(xi - d))) / (2 * h);
    }
    EXPECT_LT((num - se3RightJacobian(xi)).cwiseAbs().maxCoeff(), 1e-8) << scale;
    // LogmapDerivative: Log(T Exp(d)) = Log(T) + Jinv d
    Matrix6 numInv;
    for (int k = 0; k < 6; ++k) {
      const Vector6 d = h * Vector6::Unit(k);
      numInv.col(k) = (se3Log(T * se3Exp(d)) - se3Log(T * se3Exp(-d))) / (2 * h);
    }
    EXPECT_LT((numInv - se3LogmapDerivative(T)).cwiseAbs().maxCoeff(), 1e-7) << scale;
  }
}

// Values printed by pip gtsam 4.3.0:
//   T = Pose3(Rot3.RzRyRx(0.5, -0.2, 0.7), [4, -1, 2]); Pose3.Logmap(T)
// (the same as Pose3().localCoordinates(T): the Expmap chart).
TEST(Lie, Se3LogMatchesGtsam) {
  const Matrix3 R = Eigen::AngleAxisd(0.7, Vector3::UnitZ()).toRotationMatrix() *
                    Eigen::AngleAxisd(-0.2, Vector3::UnitY()).toRotationMatrix() *
                    Eigen::AngleAxisd(0.5, Vector3::UnitX()).toRotationMatrix();
  const Vector6 xi = se3Log(Pose3(R, Vector3(4.0, -1.0, 2.0)));
  Vector6 ref;
  ref << 0.54773333, -0.01337145, 0.73286041, 3.53377718, -1.85136879, 2.33291707;
  EXPECT_LT((xi - ref).cwiseAbs().maxCoeff(), 1e-8);
}

}  // namespace
}  // namespace fga
