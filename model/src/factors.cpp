// LIO factors (see fga/factors.hpp).
#include "fga/factors.hpp"

#include <cmath>

namespace fga {
namespace {

template <int Rows, int Cols>
FactorBlock whitenDiagonal(FactorType type, int var, const Eigen::Matrix<double, Rows, 1>& e,
                           const Eigen::Matrix<double, Rows, Cols>& J,
                           const Eigen::Matrix<double, Rows, 1>& sigmas) {
  FactorBlock block;
  block.type = type;
  block.var = var;
  const Eigen::Matrix<double, Rows, 1> w = sigmas.cwiseInverse();
  block.A = w.asDiagonal() * J;
  block.b = -(w.asDiagonal() * e);
  return block;
}

template <int Rows>
double diagonalCost(const Eigen::Matrix<double, Rows, 1>& e,
                    const Eigen::Matrix<double, Rows, 1>& sigmas) {
  return 0.5 * e.cwiseQuotient(sigmas).squaredNorm();
}

}  // namespace

Eigen::MatrixXd sqrtInformation(const Eigen::MatrixXd& cov) {
  const Eigen::Index n = cov.rows();
  const Eigen::MatrixXd info = cov.llt().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::MatrixXd info_sym = 0.5 * (info + info.transpose());
  return info_sym.llt().matrixU();
}

// ---------------------------------------------------------------- prior
Vector15 PriorFactor::error(const State& x, Matrix15* J) const {
  Vector15 e;
  const Pose3 d = prior.pose().between(x.pose());
  e.head<6>() = se3Log(d);
  e.segment<3>(6) = x.v - prior.v;
  e.segment<3>(9) = x.bias_acc - prior.bias_acc;
  e.segment<3>(12) = x.bias_gyro - prior.bias_gyro;
  if (J) {
    J->setIdentity();
    if (convention == GtsamConvention::kGtsam43) J->topLeftCorner<6, 6>() = se3LogmapDerivative(d);
  }
  return e;
}

FactorBlock PriorFactor::linearize(const State& x, int var) const {
  Matrix15 J;
  const Vector15 e = error(x, &J);
  return whitenDiagonal<15, 15>(FactorType::kPrior, var, e, J, sigmas);
}

double PriorFactor::cost(const State& x) const { return diagonalCost<15>(error(x), sigmas); }

// ---------------------------------------------------------------- GPS
Vector3 GpsFactor::error(const State& x, Eigen::Matrix<double, 3, 15>* J) const {
  if (J) {
    J->setZero();
    J->block<3, 3>(0, 3) = x.R;
  }
  return x.p - z;
}

FactorBlock GpsFactor::linearize(const State& x, int var) const {
  Eigen::Matrix<double, 3, 15> J;
  const Vector3 e = error(x, &J);
  return whitenDiagonal<3, 15>(FactorType::kGps, var, e, J, Vector3::Constant(sigma));
}

double GpsFactor::cost(const State& x) const {
  return diagonalCost<3>(error(x), Vector3::Constant(sigma));
}

// ---------------------------------------------------------------- LiDAR odometry
Vector6 LidarFactor::error(const State& xi, const State& xj,
                           Eigen::Matrix<double, 6, 30>* J) const {
  const Pose3 h = xi.pose().between(xj.pose());
  const Pose3 zh = z.between(h);
  if (J) {
    J->setZero();
    if (convention == GtsamConvention::kGtsam43) {
      const Matrix6 L = se3LogmapDerivative(zh);
      J->block<6, 6>(0, 0) = -L * h.inverse().adjoint();
      J->block<6, 6>(0, 15) = L;
    } else {
      J->block<6, 6>(0, 0) = -h.inverse().adjoint();
      J->block<6, 6>(0, 15).setIdentity();
    }
  }
  return se3Log(zh);
}

FactorBlock LidarFactor::linearize(const State& xi, const State& xj, int var) const {
  Eigen::Matrix<double, 6, 30> J;
  const Vector6 e = error(xi, xj, &J);
  return whitenDiagonal<6, 30>(FactorType::kLidar, var, e, J, sigmas);
}

double LidarFactor::cost(const State& xi, const State& xj) const {
  return diagonalCost<6>(error(xi, xj), sigmas);
}

// ---------------------------------------------------------------- IMU
Matrix9 ImuFactor::residualCovariance(const PreintegratedImu& pim, GtsamConvention convention) {
  if (convention == GtsamConvention::kGtsam42) return pim.covariance();
  const Vector3 theta = pim.preintegrated().head<3>();
  const Matrix3 RT = so3Exp(theta).transpose();
  Matrix9 T = Matrix9::Zero();
  T.block<3, 3>(0, 0) = so3RightJacobian(theta);
  T.block<3, 3>(3, 3) = RT;
  T.block<3, 3>(6, 6) = RT;
  return T * pim.covariance() * T.transpose();
}

ImuFactor::ImuFactor(const PreintegratedImu& preintegrated, GtsamConvention convention)
    : pim(preintegrated),
      chart(convention == GtsamConvention::kGtsam43 ? ImuResidualChart::kNavStateLogmap
                                                     : ImuResidualChart::kProduct) {
  sqrt_info = sqrtInformation(residualCovariance(pim, convention));
}

Vector9 ImuFactor::error(const State& xi, const State& xj, Eigen::Matrix<double, 9, 30>* J) const {
  return imuFactorError(pim, xi, xj, J, chart);
}

FactorBlock ImuFactor::linearize(const State& xi, const State& xj, int var) const {
  Eigen::Matrix<double, 9, 30> J;
  const Vector9 e = error(xi, xj, &J);
  FactorBlock block;
  block.type = FactorType::kImu;
  block.var = var;
  block.A = sqrt_info * J;
  block.b = -(sqrt_info * e);
  return block;
}

double ImuFactor::cost(const State& xi, const State& xj) const {
  return 0.5 * (sqrt_info * error(xi, xj)).squaredNorm();
}

// ---------------------------------------------------------------- bias random walk
Vector6 BiasFactor::error(const State& xi, const State& xj, Eigen::Matrix<double, 6, 30>* J) const {
  if (J) {
    J->setZero();
    J->block<6, 6>(0, 9) = -Matrix6::Identity();
    J->block<6, 6>(0, 24) = Matrix6::Identity();
  }
  Vector6 e;
  e.head<3>() = xj.bias_acc - xi.bias_acc;
  e.tail<3>() = xj.bias_gyro - xi.bias_gyro;
  return e;
}

FactorBlock BiasFactor::linearize(const State& xi, const State& xj, int var) const {
  Eigen::Matrix<double, 6, 30> J;
  const Vector6 e = error(xi, xj, &J);
  return whitenDiagonal<6, 30>(FactorType::kBias, var, e, J, sigmas);
}

double BiasFactor::cost(const State& xi, const State& xj) const {
  return diagonalCost<6>(error(xi, xj), sigmas);
}

// ---------------------------------------------------------------- linear prior, damping
FactorBlock LinearPriorFactor::linearize(const State& x, int var) const {
  FactorBlock block;
  block.type = FactorType::kLinearPrior;
  block.var = var;
  block.A = R;
  block.b = d - R * x_lin.localCoordinates(x);
  return block;
}

double LinearPriorFactor::cost(const State& x) const {
  return 0.5 * (R * x_lin.localCoordinates(x) - d).squaredNorm();
}

FactorBlock dampingBlock(double lambda, int var) {
  FactorBlock block;
  block.type = FactorType::kDamping;
  block.var = var;
  block.A = std::sqrt(lambda) * Eigen::MatrixXd::Identity(kStateDim, kStateDim);
  block.b = Eigen::VectorXd::Zero(kStateDim);
  return block;
}

}  // namespace fga
