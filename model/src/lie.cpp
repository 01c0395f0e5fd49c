// SO(3) / SE(3) maths (see fga/lie.hpp for conventions).
#include "fga/lie.hpp"

#include <cmath>

namespace fga {
namespace {

// Below this angle the trigonometric coefficients use their Taylor series
// (truncation error < 1e-17; the closed forms lose digits to cancellation there).
constexpr double kSmallAngle = 1e-2;

// a = sin(t)/t, b = (1 - cos t)/t^2, c = (t - sin t)/t^3.
struct So3Coefficients {
  double a, b, c;
  explicit So3Coefficients(double t) {
    const double t2 = t * t;
    if (t < kSmallAngle) {
      a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0;
      b = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
      c = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
    } else {
      const double s = std::sin(0.5 * t);
      a = std::sin(t) / t;
      b = 2.0 * s * s / t2;
      c = (t - std::sin(t)) / (t2 * t);
    }
  }
};

// e = 1/t^2 - (1 + cos t) / (2 t sin t), the K^2 coefficient of Jr^-1, and de/dt.
void inverseCoefficient(double t, double* e, double* de) {
  const double t2 = t * t;
  if (t < kSmallAngle) {
    *e = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
    *de = t / 360.0 + t2 * t / 7560.0;
  } else {
    const double half = 0.5 * t;
    const double cot = std::cos(half) / std::sin(half);
    const double csc = 1.0 / std::sin(half);
    *e = 1.0 / t2 - cot / (2.0 * t);
    *de = -2.0 / (t2 * t) + cot / (2.0 * t2) + csc * csc / (4.0 * t);
  }
}

Vector3 vee(const Matrix3& M) { return Vector3(M(2, 1), M(0, 2), M(1, 0)); }

}  // namespace

Matrix3 skew(const Vector3& w) {
  Matrix3 K;
  K << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return K;
}

Matrix3 so3Exp(const Vector3& w) {
  const double t = w.norm();
  const So3Coefficients k(t);
  const Matrix3 K = skew(w);
  return Matrix3::Identity() + k.a * K + k.b * K * K;
}

Vector3 so3Log(const Matrix3& R) {
  const Vector3 s = 0.5 * vee(R - R.transpose());  // sin(t) * axis
  const double c = 0.5 * (R.trace() - 1.0);         // cos(t)
  const double sn = s.norm();
  const double t = std::atan2(sn, c);
  if (c > -0.99) {
    // t / sin(t), with its series near zero.
    double scale;
    if (t < kSmallAngle) {
      const double t2 = t * t;
      scale = 1.0 + t2 / 6.0 + 7.0 * t2 * t2 / 360.0;
    } else {
      scale = t / std::sin(t);
    }
    return scale * s;
  }
  // Near pi: the symmetric part gives the axis, (R + R^T)/2 - c I = (1 - c) a a^T.
  const Matrix3 S = 0.5 * (R + R.transpose()) - c * Matrix3::Identity();
  int k = 0;
  S.diagonal().maxCoeff(&k);
  Vector3 axis = S.col(k) / std::sqrt(S(k, k) * (1.0 - c));
  if (axis.dot(s) < 0.0) axis = -axis;
  axis.normalize();
  return t * axis;
}

Matrix3 so3RightJacobian(const Vector3& w) {
  const So3Coefficients k(w.norm());
  const Matrix3 K = skew(w);
  return Matrix3::Identity() - k.b * K + k.c * K * K;
}

Matrix3 so3LeftJacobian(const Vector3& w) { return so3RightJacobian(-w); }

Matrix3 so3RightJacobianInverse(const Vector3& w) {
  double e = 0.0, de = 0.0;
  inverseCoefficient(w.norm(), &e, &de);
  const Matrix3 K = skew(w);
  return Matrix3::Identity() + 0.5 * K + e * K * K;
}

Matrix3 so3LeftJacobianInverse(const Vector3& w) { return so3RightJacobianInverse(-w); }

Matrix3 so3RightJacobianInverseApplyDerivative(const Vector3& w, const Vector3& v) {
  // f(w) = v + 0.5 w x v + e(|w|) * w x (w x v),  w x (w x v) = w (w.v) - v |w|^2.
  const double t = w.norm();
  double e = 0.0, de = 0.0;
  inverseCoefficient(t, &e, &de);
  const Vector3 wwv = w * w.dot(v) - v * (t * t);
  Matrix3 H = -0.5 * skew(v);
  H += e * (w.dot(v) * Matrix3::Identity() + w * v.transpose() - 2.0 * v * w.transpose());
  if (t > 0.0) H += (de / t) * wwv * w.transpose();
  return H;
}

Matrix3 orthonormalize(const Matrix3& R) {
  Eigen::JacobiSVD<Matrix3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3 Q = svd.matrixU() * svd.matrixV().transpose();
  if (Q.determinant() < 0.0) {
    Matrix3 U = svd.matrixU();
    U.col(2) = -U.col(2);
    Q = U * svd.matrixV().transpose();
  }
  return Q;
}

Matrix6 Pose3::adjoint() const {
  Matrix6 Ad = Matrix6::Zero();
  Ad.topLeftCorner<3, 3>() = R;
  Ad.bottomLeftCorner<3, 3>() = skew(p) * R;
  Ad.bottomRightCorner<3, 3>() = R;
  return Ad;
}

Pose3 Pose3::retract(const Vector6& xi) const { return (*this) * se3Exp(xi); }

Vector6 Pose3::localCoordinates(const Pose3& other) const { return se3Log(between(other)); }

Pose3 se3Exp(const Vector6& xi) {
  const Vector3 w = xi.head<3>();
  const Vector3 v = xi.tail<3>();
  return Pose3(so3Exp(w), so3LeftJacobian(w) * v);
}

Vector6 se3Log(const Pose3& T) {
  Vector6 xi;
  const Vector3 w = so3Log(T.R);
  xi.head<3>() = w;
  xi.tail<3>() = so3LeftJacobianInverse(w) * T.p;
  return xi;
}

namespace {

// Barfoot's Q block of the SE(3) left Jacobian, for [phi | rho] ordering:
// Jl(xi) = [Jl(phi) 0; Q(phi, rho) Jl(phi)].
Matrix3 se3LeftQ(const Vector3& phi, const Vector3& rho) {
  const double t = phi.norm();
  const double t2 = t * t;
  double c1, c2, c3;
  if (t < 0.05) {
    c1 = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
    c2 = 1.0 / 24.0 - t2 / 720.0 + t2 * t2 / 40320.0;
    c3 = 1.0 / 120.0 - t2 / 2520.0 + t2 * t2 / 120960.0;
  } else {
    const double s = std::sin(t), c = std::cos(t);
    c1 = (t - s) / (t2 * t);
    c2 = (t2 + 2.0 * c - 2.0) / (2.0 * t2 * t2);
    c3 = (2.0 * t - 3.0 * s + t * c) / (2.0 * t2 * t2 * t);
  }
  const Matrix3 P = skew(phi), R = skew(rho);
  const Matrix3 PR = P * R, RP = R * P, PRP = P * R * P;
  return 0.5 * R + c1 * (PR + RP + PRP) + c2 * (P * PR + RP * P - 3.0 * PRP) +
         c3 * (PRP * P + P * PRP);
}

}  // namespace

Matrix6 se3RightJacobian(const Vector6& xi) {
  // Jr(xi) = Jl(-xi)
  const Vector3 phi = -xi.head<3>(), rho = -xi.tail<3>();
  const Matrix3 J = so3LeftJacobian(phi);
  Matrix6 out = Matrix6::Zero();
  out.topLeftCorner<3, 3>() = J;
  out.bottomRightCorner<3, 3>() = J;
  out.bottomLeftCorner<3, 3>() = se3LeftQ(phi, rho);
  return out;
}

Matrix6 se3LogmapDerivative(const Pose3& T) {
  const Vector6 xi = se3Log(T);
  const Matrix6 J = se3RightJacobian(xi);
  const Matrix3 Ji = J.topLeftCorner<3, 3>().inverse();
  Matrix6 out = Matrix6::Zero();
  out.topLeftCorner<3, 3>() = Ji;
  out.bottomRightCorner<3, 3>() = Ji;
  out.bottomLeftCorner<3, 3>() = -Ji * J.bottomLeftCorner<3, 3>() * Ji;
  return out;
}

Matrix3 rotationFromRpy(double roll, double pitch, double yaw) {
  const Matrix3 Rz = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix();
  const Matrix3 Ry = Eigen::AngleAxisd(pitch, Vector3::UnitY()).toRotationMatrix();
  const Matrix3 Rx = Eigen::AngleAxisd(roll, Vector3::UnitX()).toRotationMatrix();
  return Rz * Ry * Rx;
}

}  // namespace fga
