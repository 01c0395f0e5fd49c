#pragma once
// SO(3) and SE(3) as GTSAM 4.x uses them (SPEC section 2).
//
// Conventions:
//  - Pose tangent order is [dtheta | dp] (GTSAM's Pose3 order).
//  - Pose retraction T * Exp([dtheta; dp]) and Local(T1, T2) = Logmap(T1^-1 * T2)
//    (GTSAM's Pose3 chart when built with GTSAM_POSE3_EXPMAP, the default).
//  - The right Jacobian Jr satisfies Exp(w + d) ~= Exp(w) * Exp(Jr(w) * d)
//    (GTSAM's so3 "dexp").

#include <Eigen/Dense>

namespace fga {

using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Vector9 = Eigen::Matrix<double, 9, 1>;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix9 = Eigen::Matrix<double, 9, 9>;

Matrix3 skew(const Vector3& w);

// SO(3)
Matrix3 so3Exp(const Vector3& w);
Vector3 so3Log(const Matrix3& R);
Matrix3 so3RightJacobian(const Vector3& w);
Matrix3 so3RightJacobianInverse(const Vector3& w);
Matrix3 so3LeftJacobian(const Vector3& w);
Matrix3 so3LeftJacobianInverse(const Vector3& w);
// d/dw [ Jr(w)^-1 * v ] (exact; GTSAM's DexpFunctor::applyInvDexp H1).
Matrix3 so3RightJacobianInverseApplyDerivative(const Vector3& w, const Vector3& v);
// Re-orthonormalize a rotation matrix (nearest rotation, SVD).
Matrix3 orthonormalize(const Matrix3& R);

// SE(3): rotation R and translation p.
struct Pose3 {
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();

  Pose3() = default;
  Pose3(const Matrix3& rotation, const Vector3& translation) : R(rotation), p(translation) {}

  Pose3 operator*(const Pose3& other) const { return Pose3(R * other.R, R * other.p + p); }
  Pose3 inverse() const { return Pose3(R.transpose(), -(R.transpose() * p)); }
  Pose3 between(const Pose3& other) const { return inverse() * other; }
  // GTSAM's AdjointMap in [rot | trans] order: [R 0; [p]x R  R].
  Matrix6 adjoint() const;
  Pose3 retract(const Vector6& xi) const;
  Vector6 localCoordinates(const Pose3& other) const;
};

Pose3 se3Exp(const Vector6& xi);
Vector6 se3Log(const Pose3& T);
// SE(3) right Jacobian: Exp(xi + d) ~= Exp(xi) * Exp(Jr(xi) * d), [rot | trans] order
// (GTSAM's Pose3::ExpmapDerivative), and its inverse at xi = Log(T)
// (GTSAM's Pose3::LogmapDerivative(T)).
Matrix6 se3RightJacobian(const Vector6& xi);
Matrix6 se3LogmapDerivative(const Pose3& T);

// Rotation from roll, pitch, yaw (Rz(yaw) * Ry(pitch) * Rx(roll), GTSAM's Ypr order).
Matrix3 rotationFromRpy(double roll, double pitch, double yaw);

}  // namespace fga
