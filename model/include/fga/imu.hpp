#pragma once
// IMU preintegration equivalent to GTSAM 4.x PreintegratedImuMeasurements with
// tangent-space preintegration (TangentPreintegration), and the ImuFactor residual.
//
// Preintegrated vector zeta = [theta | position | velocity] (9), in the frame of
// keyframe i, integrated with the bias estimate biasHat:
//   w_t   = Jr(theta)^-1 * (omega - bg_hat)
//   theta += w_t * dt
//   a_nav = Exp(theta_old) * (acc - ba_hat)
//   pos   += vel * dt + a_nav * dt^2 / 2
//   vel   += a_nav * dt
// Covariance (9x9, same order): Sigma <- A Sigma A^T + B (Qa/dt) B^T + C (Qg/dt) C^T,
// plus Qint*dt on the position block (Qa = sigma_a^2 I continuous-time density).
// Bias correction is first order: zeta(b) = zeta + H_ba (ba - ba_hat) + H_bg (bg - bg_hat).

#include <Eigen/Dense>

#include "fga/lie.hpp"

namespace fga {

struct ImuParams {
  Vector3 gravity = Vector3(0.0, 0.0, -9.80511);  // navigation frame, z up (MakeSharedU)
  double acc_sigma = 3.99e-3;                      // m/s^2/sqrt(Hz)
  double gyro_sigma = 1.56e-3;                     // rad/s/sqrt(Hz)
  double integration_sigma2 = 1e-8;                // integration covariance per unit time
};

// One IMU sample: measured specific force and angular rate (body frame), held for dt.
struct ImuSample {
  double dt = 0.0;
  Vector3 acc = Vector3::Zero();
  Vector3 gyro = Vector3::Zero();
};

// Accelerometer and gyroscope bias, [acc | gyro] (GTSAM's imuBias::ConstantBias order).
using Vector15 = Eigen::Matrix<double, 15, 1>;

class PreintegratedImu {
 public:
  PreintegratedImu() = default;
  PreintegratedImu(const ImuParams& params, const Vector3& bias_acc_hat,
                   const Vector3& bias_gyro_hat);

  void integrate(const ImuSample& sample);
  void integrate(const Vector3& acc, const Vector3& gyro, double dt);

  const ImuParams& params() const { return params_; }
  double deltaT() const { return delta_t_; }
  const Vector9& preintegrated() const { return zeta_; }
  const Matrix9& covariance() const { return covariance_; }
  const Eigen::Matrix<double, 9, 3>& hBiasAcc() const { return h_bias_acc_; }
  const Eigen::Matrix<double, 9, 3>& hBiasGyro() const { return h_bias_gyro_; }
  const Vector3& biasAccHat() const { return bias_acc_hat_; }
  const Vector3& biasGyroHat() const { return bias_gyro_hat_; }

  // zeta corrected to the bias (ba, bg), first order; H (9x6, [acc | gyro]) optional.
  Vector9 biasCorrectedDelta(const Vector3& bias_acc, const Vector3& bias_gyro,
                             Eigen::Matrix<double, 9, 6>* H = nullptr) const;

  // One step of the mean propagation with its Jacobians (TangentPreintegration's
  // UpdatePreintegrated); public for the tests.
  static Vector9 updatePreintegrated(const Vector3& a_body, const Vector3& w_body, double dt,
                                     const Vector9& zeta, Matrix9* A,
                                     Eigen::Matrix<double, 9, 3>* B,
                                     Eigen::Matrix<double, 9, 3>* C);

 private:
  ImuParams params_;
  Vector3 bias_acc_hat_ = Vector3::Zero();
  Vector3 bias_gyro_hat_ = Vector3::Zero();
  double delta_t_ = 0.0;
  Vector9 zeta_ = Vector9::Zero();
  Matrix9 covariance_ = Matrix9::Zero();
  Eigen::Matrix<double, 9, 3> h_bias_acc_ = Eigen::Matrix<double, 9, 3>::Zero();
  Eigen::Matrix<double, 9, 3> h_bias_gyro_ = Eigen::Matrix<double, 9, 3>::Zero();
};

// Navigation state with biases: one keyframe.
struct State {
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();
  Vector3 v = Vector3::Zero();
  Vector3 bias_acc = Vector3::Zero();
  Vector3 bias_gyro = Vector3::Zero();

  Pose3 pose() const { return Pose3(R, p); }
  // [dtheta | dp] by the SE(3) exponential, v += dv, b += db.
  State retract(const Vector15& delta) const;
  // Inverse of retract: [Logmap(T^-1 T_other) | v_o - v | b_o - b].
  Vector15 localCoordinates(const State& other) const;
};

// Which chart the ImuFactor residual uses on NavState (R, p, v).
//  kNavStateLogmap (GTSAM 4.3.0): e = NavState::Logmap(X_j^-1 * X_pred), the SE_2(3)
//    logarithm: [phi | Jl(phi)^-1 dp | Jl(phi)^-1 dv];
//  kProduct (GTSAM <= 4.2, X_j.localCoordinates(X_pred)): [phi | dp | dv];
// with phi = Log(Rj^T R_pred), dp = Rj^T (p_pred - pj), dv = Rj^T (v_pred - vj).
enum class ImuResidualChart { kNavStateLogmap, kProduct };

// GTSAM's ImuFactor error for (pose_i, vel_i, pose_j, vel_j, bias_i):
//   R_pred = Ri Exp(theta), p_pred = pi + vi dt + g dt^2/2 + Ri pos,
//   v_pred = vi + g dt + Ri vel,
// with [theta, pos, vel] the bias-corrected preintegrated vector, in the chart above.
// J (9 x 30) is with respect to [x_i (15) | x_j (15)] in the State tangent order;
// the x_j bias columns are zero. The Jacobians are exact (as GTSAM's).
Vector9 imuFactorError(const PreintegratedImu& pim, const State& xi, const State& xj,
                       Eigen::Matrix<double, 9, 30>* J = nullptr,
                       ImuResidualChart chart = ImuResidualChart::kNavStateLogmap);

// Predict x_j from x_i (bias held constant): dead reckoning for initial values.
State imuPredict(const PreintegratedImu& pim, const State& xi);

}  // namespace fga
