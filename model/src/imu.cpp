// IMU preintegration and the ImuFactor residual (see fga/imu.hpp).
#include "fga/imu.hpp"

namespace fga {

PreintegratedImu::PreintegratedImu(const ImuParams& params, const Vector3& bias_acc_hat,
                                   const Vector3& bias_gyro_hat)
    : params_(params), bias_acc_hat_(bias_acc_hat), bias_gyro_hat_(bias_gyro_hat) {}

Vector9 PreintegratedImu::updatePreintegrated(const Vector3& a_body, const Vector3& w_body,
                                              double dt, const Vector9& zeta, Matrix9* A,
                                              Eigen::Matrix<double, 9, 3>* B,
                                              Eigen::Matrix<double, 9, 3>* C) {
  const Vector3 theta = zeta.segment<3>(0);
  const Vector3 position = zeta.segment<3>(3);
  const Vector3 velocity = zeta.segment<3>(6);

  const Matrix3 inv_jr = so3RightJacobianInverse(theta);
  const Vector3 w_tangent = inv_jr * w_body;  // body rate mapped to the tangent of theta
  const Matrix3 R = so3Exp(theta);
  const Vector3 a_nav = R * a_body;
  const double dt22 = 0.5 * dt * dt;

  Vector9 next;
  next.segment<3>(0) = theta + w_tangent * dt;
  next.segment<3>(3) = position + velocity * dt + a_nav * dt22;
  next.segment<3>(6) = velocity + a_nav * dt;

  if (A) {
    // d(R a)/dtheta = R [-a]x Jr(theta)
    const Matrix3 a_nav_h_theta = R * skew(-a_body) * so3RightJacobian(theta);
    A->setIdentity();
    A->block<3, 3>(0, 0) += so3RightJacobianInverseApplyDerivative(theta, w_body) * dt;
    A->block<3, 3>(3, 0) = a_nav_h_theta * dt22;
    A->block<3, 3>(3, 6) = Matrix3::Identity() * dt;
    A->block<3, 3>(6, 0) = a_nav_h_theta * dt;
  }
  if (B) {
    B->setZero();
    B->block<3, 3>(3, 0) = R * dt22;
    B->block<3, 3>(6, 0) = R * dt;
  }
  if (C) {
    C->setZero();
    C->block<3, 3>(0, 0) = inv_jr * dt;
  }
  return next;
}

void PreintegratedImu::integrate(const ImuSample& sample) {
  integrate(sample.acc, sample.gyro, sample.dt);
}

void PreintegratedImu::integrate(const Vector3& acc, const Vector3& gyro, double dt) {
  const Vector3 a = acc - bias_acc_hat_;
  const Vector3 w = gyro - bias_gyro_hat_;
  Matrix9 A;
  Eigen::Matrix<double, 9, 3> B, C;
  delta_t_ += dt;
  zeta_ = updatePreintegrated(a, w, dt, zeta_, &A, &B, &C);

  // Bias Jacobians: d(acc - ba)/dba = -I, likewise for the gyro.
  h_bias_acc_ = A * h_bias_acc_ - B;
  h_bias_gyro_ = A * h_bias_gyro_ - C;

  // First-order covariance propagation; continuous densities become discrete by 1/dt.
  const double qa = params_.acc_sigma * params_.acc_sigma / dt;
  const double qg = params_.gyro_sigma * params_.gyro_sigma / dt;
  covariance_ = A * covariance_ * A.transpose();
  covariance_ += qa * B * B.transpose();
  covariance_ += qg * C * C.transpose();
  covariance_.block<3, 3>(3, 3) += params_.integration_sigma2 * dt * Matrix3::Identity();
}

Vector9 PreintegratedImu::biasCorrectedDelta(const Vector3& bias_acc, const Vector3& bias_gyro,
                                             Eigen::Matrix<double, 9, 6>* H) const {
  if (H) *H << h_bias_acc_, h_bias_gyro_;
  return zeta_ + h_bias_acc_ * (bias_acc - bias_acc_hat_) + h_bias_gyro_ * (bias_gyro - bias_gyro_hat_);
}

State State::retract(const Vector15& delta) const {
  State out;
  const Pose3 T = pose().retract(delta.head<6>());
  out.R = T.R;
  out.p = T.p;
  out.v = v + delta.segment<3>(6);
  out.bias_acc = bias_acc + delta.segment<3>(9);
  out.bias_gyro = bias_gyro + delta.segment<3>(12);
  return out;
}

Vector15 State::localCoordinates(const State& other) const {
  Vector15 d;
  d.head<6>() = pose().localCoordinates(other.pose());
  d.segment<3>(6) = other.v - v;
  d.segment<3>(9) = other.bias_acc - bias_acc;
  d.segment<3>(12) = other.bias_gyro - bias_gyro;
  return d;
}

Vector9 imuFactorError(const PreintegratedImu& pim, const State& xi, const State& xj,
                       Eigen::Matrix<double, 9, 30>* J, ImuResidualChart chart) {
  Eigen::Matrix<double, 9, 6> Hb;
  const Vector9 zeta = pim.biasCorrectedDelta(xi.bias_acc, xi.bias_gyro, J ? &Hb : nullptr);
  const Vector3 theta = zeta.segment<3>(0);
  const Vector3 pos = zeta.segment<3>(3);
  const Vector3 vel = zeta.segment<3>(6);
  const double dt = pim.deltaT();
  const Vector3& g = pim.params().gravity;

  const Matrix3 exp_theta = so3Exp(theta);
  const Matrix3 RjT = xj.R.transpose();
  const Vector3 p_pred = xi.p + xi.v * dt + 0.5 * dt * dt * g + xi.R * pos;
  const Vector3 v_pred = xi.v + dt * g + xi.R * vel;
  const Vector3 e_r = so3Log(RjT * xi.R * exp_theta);

  Vector9 e;
  e.segment<3>(0) = e_r;
  e.segment<3>(3) = RjT * (p_pred - xj.p);
  e.segment<3>(6) = RjT * (v_pred - xj.v);

  if (J) {
    J->setZero();
    const Matrix3 inv_jr_e = so3RightJacobianInverse(e_r);
    const Matrix3 RjTRi = RjT * xi.R;
    // rotation rows
    J->block<3, 3>(0, 0) = inv_jr_e * exp_theta.transpose();
    J->block<3, 6>(0, 9) = inv_jr_e * so3RightJacobian(theta) * Hb.topRows<3>();
    J->block<3, 3>(0, 15) = -inv_jr_e * so3Exp(e_r).transpose();
    // position rows
    J->block<3, 3>(3, 0) = -RjTRi * skew(pos);
    J->block<3, 3>(3, 3) = RjTRi;
    J->block<3, 3>(3, 6) = RjT * dt;
    J->block<3, 6>(3, 9) = RjTRi * Hb.middleRows<3>(3);
    J->block<3, 3>(3, 15) = skew(e.segment<3>(3));
    J->block<3, 3>(3, 18) = -Matrix3::Identity();
    // velocity rows
    J->block<3, 3>(6, 0) = -RjTRi * skew(vel);
    J->block<3, 3>(6, 6) = RjT;
    J->block<3, 6>(6, 9) = RjTRi * Hb.bottomRows<3>();
    J->block<3, 3>(6, 15) = skew(e.segment<3>(6));
    J->block<3, 3>(6, 21) = -RjT;
  }
  if (chart == ImuResidualChart::kNavStateLogmap) {
    // rho = Jl(phi)^-1 dp, nu = Jl(phi)^-1 dv; Jl(phi)^-1 u = Jr(-phi)^-1 u.
    const Vector3 dp = e.segment<3>(3), dv = e.segment<3>(6);
    const Matrix3 inv_jl = so3LeftJacobianInverse(e_r);
    e.segment<3>(3) = inv_jl * dp;
    e.segment<3>(6) = inv_jl * dv;
    if (J) {
      const Matrix3 Dp = -so3RightJacobianInverseApplyDerivative(-e_r, dp);
      const Matrix3 Dv = -so3RightJacobianInverseApplyDerivative(-e_r, dv);
      const Eigen::Matrix<double, 3, 30> Jphi = J->topRows<3>();
      const Eigen::Matrix<double, 3, 30> Jp = inv_jl * J->middleRows<3>(3) + Dp * Jphi;
      const Eigen::Matrix<double, 3, 30> Jv = inv_jl * J->bottomRows<3>() + Dv * Jphi;
      J->middleRows<3>(3) = Jp;
      J->bottomRows<3>() = Jv;
    }
  }
  return e;
}

State imuPredict(const PreintegratedImu& pim, const State& xi) {
  const Vector9 zeta = pim.biasCorrectedDelta(xi.bias_acc, xi.bias_gyro);
  const double dt = pim.deltaT();
  const Vector3& g = pim.params().gravity;
  State xj = xi;
  xj.R = xi.R * so3Exp(zeta.segment<3>(0));
  xj.p = xi.p + xi.v * dt + 0.5 * dt * dt * g + xi.R * zeta.segment<3>(3);
  xj.v = xi.v + dt * g + xi.R * zeta.segment<3>(6);
  return xj;
}

}  // namespace fga
