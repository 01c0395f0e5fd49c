// IMU preintegration: closed forms, step Jacobians and bias Jacobians against
// central differences, the 9x9 covariance against Monte Carlo, and the ImuFactor
// residual (zero on consistent data) and Jacobians.
#include <gtest/gtest.h>

#include <random>

#include "fga/factors.hpp"
#include "fga/imu.hpp"
#include "nav_test_util.hpp"

namespace fga {
namespace {

using testutil::randomState;
using testutil::randomVector;

ImuParams testParams() {
  ImuParams p;
  p.gravity = Vector3(0, 0, -9.80511);
  return p;
}

TEST(Imu, ConstantAccelerationClosedForm) {
  const Vector3 a(0.3, -0.2, 9.9);
  PreintegratedImu pim(testParams(), Vector3::Zero(), Vector3::Zero());
  const double dt = 0.002;
  const int n = 500;
  for (int k = 0; k < n; ++k) pim.integrate(a, Vector3::Zero(), dt);
  const double T = n * dt;
  EXPECT_NEAR(pim.deltaT(), T, 1e-12);
  const Vector9 z = pim.preintegrated();
  EXPECT_LT(z.segment<3>(0).norm(), 1e-15);
  EXPECT_LT((z.segment<3>(3) - 0.5 * a * T * T).norm(), 1e-11);
  EXPECT_LT((z.segment<3>(6) - a * T).norm(), 1e-11);
}

TEST(Imu, ConstantRotationClosedForm) {
  const Vector3 w(0.2, -0.5, 0.9);
  const Vector3 a(1.0, 0.5, -0.3);
  PreintegratedImu pim(testParams(), Vector3::Zero(), Vector3::Zero());
  const double dt = 0.002;
  const int n = 1000;
  for (int k = 0; k < n; ++k) pim.integrate(a, w, dt);
  const double T = n * dt;
  const Vector9 z = pim.preintegrated();
  // theta stays parallel to w, where Jr^-1(theta) w = w: exact.
  EXPECT_LT((z.segment<3>(0) - w * T).norm(), 1e-12);
  // Continuous velocity: int_0^T Exp(w t) a dt = T Jl(w T) a; the zero-order hold
  // (GTSAM's: acceleration rotated at the start of each step) differs by O(dt).
  const Vector3 vel = T * so3LeftJacobian(w * T) * a;
  const double tol = dt * w.norm() * a.norm() * T;
  EXPECT_LT((z.segment<3>(6) - vel).norm(), tol);
  // Discrete closed form: sum_k Exp(k w dt) a dt, exactly what the update does.
  Vector3 v_sum = Vector3::Zero(), p_sum = Vector3::Zero();
  for (int k = 0; k < n; ++k) {
    const Vector3 an = so3Exp(w * (k * dt)) * a;
    p_sum += v_sum * dt + 0.5 * an * dt * dt;
    v_sum += an * dt;
  }
  EXPECT_LT((z.segment<3>(6) - v_sum).norm(), 1e-11);
  EXPECT_LT((z.segment<3>(3) - p_sum).norm(), 1e-11);
}

TEST(Imu, StepJacobiansNumerical) {
  std::mt19937_64 rng(11);
  const double h = 1e-6, dt = 0.01;
  for (int trial = 0; trial < 10; ++trial) {
    Vector9 zeta;
    zeta << randomVector(rng, trial == 0 ? 0.0 : 1.0), randomVector(rng, 1.0), randomVector(rng, 1.0);
    const Vector3 a = randomVector(rng, 10.0), w = randomVector(rng, 1.0);
    Matrix9 A;
    Eigen::Matrix<double, 9, 3> B, C;
    PreintegratedImu::updatePreintegrated(a, w, dt, zeta, &A, &B, &C);
    Matrix9 An;
    Eigen::Matrix<double, 9, 3> Bn, Cn;
    for (int k = 0; k < 9; ++k) {
      Vector9 d = Vector9::Zero();
      d(k) = h;
      An.col(k) = (PreintegratedImu::updatePreintegrated(a, w, dt, zeta + d, nullptr, nullptr, nullptr) -
                   PreintegratedImu::updatePreintegrated(a, w, dt, zeta - d, nullptr, nullptr, nullptr)) /
                  (2 * h);
    }
    for (int k = 0; k < 3; ++k) {
      const Vector3 d = h * Vector3::Unit(k);
      Bn.col(k) = (PreintegratedImu::updatePreintegrated(a + d, w, dt, zeta, nullptr, nullptr, nullptr) -
                   PreintegratedImu::updatePreintegrated(a - d, w, dt, zeta, nullptr, nullptr, nullptr)) /
                  (2 * h);
      Cn.col(k) = (PreintegratedImu::updatePreintegrated(a, w + d, dt, zeta, nullptr, nullptr, nullptr) -
                   PreintegratedImu::updatePreintegrated(a, w - d, dt, zeta, nullptr, nullptr, nullptr)) /
                  (2 * h);
    }
    EXPECT_LT((A - An).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((B - Bn).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((C - Cn).cwiseAbs().maxCoeff(), 1e-8);
  }
}

// A short random IMU stream with real-looking values.
std::vector<ImuSample> randomStream(std::mt19937_64& rng, int n, double dt) {
  std::vector<ImuSample> s(n);
  const Vector3 a0 = randomVector(rng, 2.0) + Vector3(0, 0, 9.8);
  const Vector3 w0 = randomVector(rng, 1.0);
  for (int k = 0; k < n; ++k) {
    s[k].dt = dt;
    s[k].acc = a0 + randomVector(rng, 0.5);
    s[k].gyro = w0 + randomVector(rng, 0.2);
  }
  return s;
}

TEST(Imu, BiasJacobiansNumerical) {
  std::mt19937_64 rng(12);
  const auto stream = randomStream(rng, 200, 0.005);
  const Vector3 ba = randomVector(rng, 0.05), bg = randomVector(rng, 0.01);
  auto run = [&](const Vector3& a, const Vector3& g) {
    PreintegratedImu pim(testParams(), a, g);
    for (const auto& s : stream) pim.integrate(s);
    return pim;
  };
  const PreintegratedImu pim = run(ba, bg);
  const double h = 1e-6;
  Eigen::Matrix<double, 9, 3> Ha, Hg;
  for (int k = 0; k < 3; ++k) {
    const Vector3 d = h * Vector3::Unit(k);
    Ha.col(k) = (run(ba + d, bg).preintegrated() - run(ba - d, bg).preintegrated()) / (2 * h);
    Hg.col(k) = (run(ba, bg + d).preintegrated() - run(ba, bg - d).preintegrated()) / (2 * h);
  }
  EXPECT_LT((pim.hBiasAcc() - Ha).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((pim.hBiasGyro() - Hg).cwiseAbs().maxCoeff(), 1e-7);
  // First-order correction predicts a re-integration with a slightly different bias.
  const Vector3 dba = randomVector(rng, 1e-3), dbg = randomVector(rng, 1e-4);
  const Vector9 predicted = pim.biasCorrectedDelta(ba + dba, bg + dbg);
  const Vector9 actual = run(ba + dba, bg + dbg).preintegrated();
  EXPECT_LT((predicted - actual).norm(), 1e-6);
}

TEST(Imu, CovarianceMatchesMonteCarlo) {
  std::mt19937_64 rng(13);
  ImuParams params = testParams();
  params.acc_sigma = 3.99e-3;
  params.gyro_sigma = 1.56e-3;
  params.integration_sigma2 = 0.0;  // a modelling term, not a noise the simulation draws
  const double dt = 0.002;
  const auto stream = randomStream(rng, 100, dt);
  PreintegratedImu pim(params, Vector3::Zero(), Vector3::Zero());
  for (const auto& s : stream) pim.integrate(s);

  const int trials = 4000;
  std::normal_distribution<double> n01(0.0, 1.0);
  const double sa = params.acc_sigma / std::sqrt(dt), sg = params.gyro_sigma / std::sqrt(dt);
  Eigen::Matrix<double, 9, Eigen::Dynamic> samples(9, trials);
  for (int t = 0; t < trials; ++t) {
    Vector9 z = Vector9::Zero();
    for (const auto& s : stream) {
      const Vector3 a = s.acc + sa * Vector3(n01(rng), n01(rng), n01(rng));
      const Vector3 w = s.gyro + sg * Vector3(n01(rng), n01(rng), n01(rng));
      z = PreintegratedImu::updatePreintegrated(a, w, dt, z, nullptr, nullptr, nullptr);
    }
    samples.col(t) = z - pim.preintegrated();
  }
  const Vector9 mean = samples.rowwise().mean();
  const Eigen::MatrixXd centered = samples.colwise() - mean;
  const Matrix9 S = centered * centered.transpose() / (trials - 1);
  // Whitened sample covariance against the identity (Monte-Carlo sd ~ 1/sqrt(4000)).
  Eigen::LLT<Matrix9> llt(pim.covariance());
  const Matrix9 L = llt.matrixL();
  const Matrix9 E = L.inverse() * S * L.inverse().transpose();
  EXPECT_LT((E - Matrix9::Identity()).cwiseAbs().maxCoeff(), 0.12) << E;
}

// The ImuFactor residual's covariance at the true states under IMU noise: GTSAM
// 4.3's transformed covariance T Sigma T^T (the kGtsam43 whitening) whitens it to
// the identity; the raw Sigma (GTSAM 4.2) does not once the interval rotates.
TEST(Imu, FactorResidualCovarianceMonteCarlo) {
  std::mt19937_64 rng(16);
  ImuParams params = testParams();
  params.integration_sigma2 = 0.0;
  const double dt = 0.002;
  std::vector<ImuSample> stream(150);
  for (int k = 0; k < 150; ++k) {
    stream[k].dt = dt;
    stream[k].acc = Vector3(1.5, -0.8, 9.8) + randomVector(rng, 0.3);
    stream[k].gyro = Vector3(0.3, -0.5, 2.5) + randomVector(rng, 0.1);  // ~0.8 rad over the run
  }
  PreintegratedImu pim(params, Vector3::Zero(), Vector3::Zero());
  for (const auto& s : stream) pim.integrate(s);
  const State xi;  // identity, at rest
  const State xj = imuPredict(pim, xi);
  const int trials = 2000;
  std::normal_distribution<double> n01(0.0, 1.0);
  const double sa = params.acc_sigma / std::sqrt(dt), sg = params.gyro_sigma / std::sqrt(dt);
  Eigen::Matrix<double, 9, Eigen::Dynamic> e(9, trials);
  for (int t = 0; t < trials; ++t) {
    PreintegratedImu noisy(params, Vector3::Zero(), Vector3::Zero());
    for (const auto& s : stream) {
      noisy.integrate(s.acc + sa * Vector3(n01(rng), n01(rng), n01(rng)),
                      s.gyro + sg * Vector3(n01(rng), n01(rng), n01(rng)), s.dt);
    }
    e.col(t) = imuFactorError(noisy, xi, xj);
  }
  const Eigen::MatrixXd c = e.colwise() - e.rowwise().mean();
  const Matrix9 S = c * c.transpose() / (trials - 1);
  auto deviation = [&](const Matrix9& cov) {
    const Matrix9 Linv = Eigen::LLT<Matrix9>(cov).matrixL().toDenseMatrix().inverse();
    return (Linv * S * Linv.transpose() - Matrix9::Identity()).cwiseAbs().maxCoeff();
  };
  const double d43 = deviation(ImuFactor::residualCovariance(pim, GtsamConvention::kGtsam43));
  const double d42 = deviation(pim.covariance());
  EXPECT_LT(d43, 0.12);
  EXPECT_GT(d42, 0.15) << "the raw covariance should not whiten the rotated residual";
}

TEST(Imu, FactorZeroResidualOnConsistentData) {
  // Integrate the true state with the same zero-order hold the preintegration uses.
  std::mt19937_64 rng(14);
  const ImuParams params = testParams();
  const auto stream = randomStream(rng, 300, 0.002);
  State xi = randomState(rng);
  State x = xi;
  for (const auto& s : stream) {
    const Vector3 a_w = x.R * (s.acc - x.bias_acc) + params.gravity;
    x.p += x.v * s.dt + 0.5 * a_w * s.dt * s.dt;
    x.v += a_w * s.dt;
    x.R = x.R * so3Exp((s.gyro - x.bias_gyro) * s.dt);
  }
  PreintegratedImu pim(params, xi.bias_acc, xi.bias_gyro);
  for (const auto& s : stream) pim.integrate(s);
  // Tangent preintegration adds Jr^-1(theta) w dt to theta, which equals the exact
  // product of Exp(w dt) only to first order per step: an O(dt) error over the run
  // (GTSAM's approximation too), ~1e-6 here, far below the IMU noise (~1e-3).
  EXPECT_LT(imuFactorError(pim, xi, x).norm(), 1e-5);
  const State pred = imuPredict(pim, xi);
  EXPECT_LT((pred.p - x.p).norm(), 1e-5);
  EXPECT_LT(so3Log(pred.R.transpose() * x.R).norm(), 1e-5);
}

TEST(Imu, FactorJacobiansNumerical) {
  std::mt19937_64 rng(15);
  for (int trial = 0; trial < 10; ++trial) {
    const auto stream = randomStream(rng, 100, 0.005);
    PreintegratedImu pim(testParams(), randomVector(rng, 0.02), randomVector(rng, 0.005));
    for (const auto& s : stream) pim.integrate(s);
    const State xi = randomState(rng), xj = randomState(rng);
    for (ImuResidualChart chart : {ImuResidualChart::kNavStateLogmap, ImuResidualChart::kProduct}) {
      Eigen::Matrix<double, 9, 30> J;
      imuFactorError(pim, xi, xj, &J, chart);
      const auto f = [&](const State& a, const State& b) -> Vector9 {
        return imuFactorError(pim, a, b, nullptr, chart);
      };
      const Eigen::Matrix<double, 9, 30> Jn = testutil::numericalJacobian2<9>(f, xi, xj);
      EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, Jn.cwiseAbs().maxCoeff()))
          << "trial " << trial;
    }
    // The two charts agree in rotation and differ by Jl(phi)^-1 in position / velocity.
    const Vector9 a = imuFactorError(pim, xi, xj, nullptr, ImuResidualChart::kNavStateLogmap);
    const Vector9 b = imuFactorError(pim, xi, xj, nullptr, ImuResidualChart::kProduct);
    EXPECT_LT((a.head<3>() - b.head<3>()).norm(), 1e-14);
    EXPECT_LT((a.segment<3>(3) - so3LeftJacobianInverse(a.head<3>()) * b.segment<3>(3)).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace fga
