#pragma once
// The LIO factors of SPEC section 2 with GTSAM 4.x residuals, signs and Jacobians.
// Every factor gives its unwhitened error e, its Jacobian J over the columns of the
// variables it touches (15 for unary, 30 = [x_i | x_{i+1}] for binary factors), and
// its linearization A = W J, b = -W e with W the square-root information
// (W^T W = Sigma^-1; for a dense Sigma, W is the upper Cholesky factor of Sigma^-1,
// as GTSAM's noiseModel::Gaussian::Covariance).

#include <Eigen/Dense>

#include "fga/imu.hpp"
#include "fga/lie.hpp"
#include "fga/linear_system.hpp"

namespace fga {

using Matrix15 = Eigen::Matrix<double, 15, 15>;

// Which GTSAM's Jacobians and IMU noise model to reproduce.
//  kGtsam43 (default; pip gtsam 4.3.0, the pinned baseline): exact Jacobians of the
//    Logmap residuals (PriorFactor<Pose3>: H = LogmapDerivative(prior^-1 T);
//    BetweenFactor<Pose3>: H1 = -J Ad(h^-1), H2 = J, J = LogmapDerivative(Z^-1 h)), and
//    the ImuFactor residual in NavState's Logmap chart (ImuResidualChart) and its
//    covariance moved into the residual's coordinates:
//    Sigma_e = T Sigma T^T, T = blkdiag(Jr(theta), Exp(theta)^T, Exp(theta)^T)
//    (theta from the preintegration at biasHat; found by comparison with pip gtsam
//    4.3.0, where NavState::localCoordinates is still the product chart).
//  kGtsam42: the approximations SPEC section 2 names (GTSAM <= 4.2 defaults):
//    prior H = I, between H1 = -Ad(h^-1), H2 = I, ImuFactor residual in the product
//    chart X_j.localCoordinates(X_pred) with the covariance Sigma as is.
enum class GtsamConvention { kGtsam43, kGtsam42 };

// Upper-triangular W with W^T W = cov^-1.
Eigen::MatrixXd sqrtInformation(const Eigen::MatrixXd& cov);

// Prior on x_0 (GTSAM PriorFactor<Pose3>, <Vector3>, <ConstantBias>, stacked):
// e = [ Logmap(T_prior^-1 T) | v - v_prior | b - b_prior ] (= -Local(x, prior));
// J = blkdiag(LogmapDerivative(T_prior^-1 T), I) (kGtsam43) or I (kGtsam42).
struct PriorFactor {
  State prior;
  Vector15 sigmas = Vector15::Ones();
  GtsamConvention convention = GtsamConvention::kGtsam43;
  Vector15 error(const State& x, Matrix15* J = nullptr) const;
  FactorBlock linearize(const State& x, int var) const;
  double cost(const State& x) const;
};

// GPSFactor: e = p - z, J = [0 | R | 0 | 0 | 0].
struct GpsFactor {
  Vector3 z = Vector3::Zero();
  double sigma = 1.0;
  Vector3 error(const State& x, Eigen::Matrix<double, 3, 15>* J = nullptr) const;
  FactorBlock linearize(const State& x, int var) const;
  double cost(const State& x) const;
};

// BetweenFactor<Pose3>: e = Logmap(Z^-1 T_i^-1 T_j), h = T_i^-1 T_j;
// kGtsam43: H_i = -J Ad(h^-1), H_j = J with J = LogmapDerivative(Z^-1 h);
// kGtsam42: H_i = -Ad(h^-1), H_j = I (drops the Jacobian of Logmap itself).
struct LidarFactor {
  Pose3 z;
  Vector6 sigmas = Vector6::Ones();  // [rot (rad) x3 | trans (m) x3]
  GtsamConvention convention = GtsamConvention::kGtsam43;
  Vector6 error(const State& xi, const State& xj, Eigen::Matrix<double, 6, 30>* J = nullptr) const;
  FactorBlock linearize(const State& xi, const State& xj, int var) const;
  double cost(const State& xi, const State& xj) const;
};

// ImuFactor (9 rows, dense 9x9 covariance from the preintegration).
struct ImuFactor {
  PreintegratedImu pim;
  Eigen::Matrix<double, 9, 9> sqrt_info = Eigen::Matrix<double, 9, 9>::Identity();
  ImuResidualChart chart = ImuResidualChart::kNavStateLogmap;
  ImuFactor() = default;
  explicit ImuFactor(const PreintegratedImu& preintegrated,
                     GtsamConvention convention = GtsamConvention::kGtsam43);
  // The residual's covariance for the convention (see GtsamConvention).
  static Matrix9 residualCovariance(const PreintegratedImu& pim, GtsamConvention convention);
  Vector9 error(const State& xi, const State& xj, Eigen::Matrix<double, 9, 30>* J = nullptr) const;
  FactorBlock linearize(const State& xi, const State& xj, int var) const;
  double cost(const State& xi, const State& xj) const;
};

// BetweenFactor<ConstantBias> with zero measurement: e = b_j - b_i, sigma * sqrt(dt).
struct BiasFactor {
  Vector6 sigmas = Vector6::Ones();  // [acc x3 | gyro x3], already scaled by sqrt(dt)
  Vector6 error(const State& xi, const State& xj, Eigen::Matrix<double, 6, 30>* J = nullptr) const;
  FactorBlock linearize(const State& xi, const State& xj, int var) const;
  double cost(const State& xi, const State& xj) const;
};

// A marginalized tau kept as a linear prior (GTSAM's LinearContainerFactor):
// ||R * Local(x_lin, x) - d||^2, so A = R and b = d - R * Local(x_lin, x).
struct LinearPriorFactor {
  Eigen::MatrixXd R;  // k x 15, upper triangular, k <= 15
  Eigen::VectorXd d;  // k
  State x_lin;
  FactorBlock linearize(const State& x, int var) const;
  double cost(const State& x) const;
};

// LM damping rows sqrt(lambda) * I on one keyframe (GTSAM's default, diagonalDamping = false).
FactorBlock dampingBlock(double lambda, int var);

}  // namespace fga
