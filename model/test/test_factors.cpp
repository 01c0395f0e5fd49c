// LIO factors: GTSAM residual definitions and Jacobians against central
// differences (exact Jacobians anywhere; GTSAM's approximate ones at zero residual
// and within a tolerance proportional to the residual), whitening, marginalization.
#include <gtest/gtest.h>

#include <random>

#include "fga/factors.hpp"
#include "fga/graph.hpp"
#include "nav_test_util.hpp"

namespace fga {
namespace {

using testutil::randomState;
using testutil::randomVector;

TEST(Factors, GpsJacobianAndWhitening) {
  std::mt19937_64 rng(21);
  for (int t = 0; t < 10; ++t) {
    const State x = randomState(rng);
    GpsFactor f;
    f.z = randomVector(rng, 3.0);
    f.sigma = 0.5;
    Eigen::Matrix<double, 3, 15> J;
    const Vector3 e = f.error(x, &J);
    EXPECT_LT((e - (x.p - f.z)).norm(), 1e-15);
    const auto fn = [&](const State& s) -> Vector3 { return f.error(s); };
    EXPECT_LT((J - testutil::numericalJacobian1<3>(fn, x)).cwiseAbs().maxCoeff(), 1e-8);
    const FactorBlock b = f.linearize(x, 3);
    EXPECT_EQ(b.var, 3);
    EXPECT_LT((b.A - J / 0.5).norm(), 1e-14);
    EXPECT_LT((b.b + e / 0.5).norm(), 1e-14);
    EXPECT_NEAR(f.cost(x), 0.5 * b.b.squaredNorm(), 1e-12);
  }
}

TEST(Factors, LidarJacobianExactAtZeroResidual) {
  std::mt19937_64 rng(22);
  for (int t = 0; t < 10; ++t) {
    const State xi = randomState(rng), xj = randomState(rng);
    LidarFactor f;
    f.z = xi.pose().between(xj.pose());  // zero residual
    Eigen::Matrix<double, 6, 30> J;
    EXPECT_LT(f.error(xi, xj, &J).norm(), 1e-12);
    const auto fn = [&](const State& a, const State& b) -> Vector6 { return f.error(a, b); };
    const Eigen::Matrix<double, 6, 30> Jn = testutil::numericalJacobian2<6>(fn, xi, xj);
    EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, Jn.cwiseAbs().maxCoeff()));
  }
}

TEST(Factors, LidarJacobianExactWithGtsam43) {
  std::mt19937_64 rng(29);
  for (int t = 0; t < 10; ++t) {
    const State xi = randomState(rng), xj = randomState(rng);
    LidarFactor f;  // kGtsam43 by default
    f.z = se3Exp((Vector6() << randomVector(rng, 1.0), randomVector(rng, 2.0)).finished());
    Eigen::Matrix<double, 6, 30> J;
    f.error(xi, xj, &J);
    const auto fn = [&](const State& a, const State& b) -> Vector6 { return f.error(a, b); };
    const Eigen::Matrix<double, 6, 30> Jn = testutil::numericalJacobian2<6>(fn, xi, xj);
    EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, Jn.cwiseAbs().maxCoeff()));
  }
}

TEST(Factors, LidarJacobianApproximationScalesWithResidual) {
  std::mt19937_64 rng(23);
  for (double r : {1e-3, 1e-2, 1e-1}) {
    const State xi = randomState(rng), xj = randomState(rng);
    LidarFactor f;
    f.convention = GtsamConvention::kGtsam42;
    Vector6 noise;
    noise << randomVector(rng, r), randomVector(rng, r);
    f.z = xi.pose().between(xj.pose()) * se3Exp(noise);
    Eigen::Matrix<double, 6, 30> J;
    const Vector6 e = f.error(xi, xj, &J);
    const auto fn = [&](const State& a, const State& b) -> Vector6 { return f.error(a, b); };
    const Eigen::Matrix<double, 6, 30> Jn = testutil::numericalJacobian2<6>(fn, xi, xj);
    // H2 = I drops Jr^-1(e) = I + e^/2 + ...: the difference is about |e| * |J| / 2.
    const double scale = std::max(1.0, Jn.cwiseAbs().maxCoeff());
    EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 2.0 * e.norm() * scale);
  }
}

TEST(Factors, ImuFactorWhitensWithUpperCholesky) {
  std::mt19937_64 rng(24);
  ImuParams p;
  PreintegratedImu pim(p, Vector3::Zero(), Vector3::Zero());
  for (int k = 0; k < 300; ++k) pim.integrate(Vector3(0.1, 0.2, 9.9), Vector3(0.1, -0.2, 0.3), 0.002);
  const ImuFactor f(pim);
  const Matrix9 W = f.sqrt_info;
  EXPECT_LT(W.triangularView<Eigen::StrictlyLower>().toDenseMatrix().cwiseAbs().maxCoeff(), 0.0 + 1e-300);
  const Matrix9 info = ImuFactor::residualCovariance(pim, GtsamConvention::kGtsam43).inverse();
  // kGtsam42 whitens with the preintegration covariance itself.
  const ImuFactor f42(pim, GtsamConvention::kGtsam42);
  EXPECT_LT((f42.sqrt_info.transpose() * f42.sqrt_info - pim.covariance().inverse()).norm() /
                pim.covariance().inverse().norm(),
            1e-9);
  EXPECT_LT((W.transpose() * W - info).norm() / info.norm(), 1e-9);
  const State xi = randomState(rng), xj = randomState(rng);
  Eigen::Matrix<double, 9, 30> J;
  const Vector9 e = f.error(xi, xj, &J);
  const FactorBlock b = f.linearize(xi, xj, 0);
  const Eigen::MatrixXd AtA = b.A.transpose() * b.A;
  const Eigen::MatrixXd ref = J.transpose() * info * J;
  EXPECT_LT((AtA - ref).norm() / ref.norm(), 1e-9);
  EXPECT_LT((b.A.transpose() * b.b + J.transpose() * info * e).norm() /
                (J.transpose() * info * e).norm(),
            1e-9);
  EXPECT_NEAR(f.cost(xi, xj), 0.5 * b.b.squaredNorm(), 1e-9 * f.cost(xi, xj));
}

TEST(Factors, PriorMatchesGtsamDefinition) {
  std::mt19937_64 rng(25);
  for (int t = 0; t < 10; ++t) {
    PriorFactor f;
    f.prior = randomState(rng);
    f.convention = GtsamConvention::kGtsam42;
    Vector15 small;
    for (int k = 0; k < 15; ++k) small(k) = 1e-3 * (k + 1);
    const State x = f.prior.retract(small);
    Matrix15 J;
    const Vector15 e = f.error(x, &J);
    // -Local(x, prior) = Logmap(prior^-1 x) for the pose; plain differences otherwise.
    EXPECT_LT((e.head<6>() - se3Log(f.prior.pose().between(x.pose()))).norm(), 1e-12);
    EXPECT_LT((e.head<6>() - small.head<6>()).norm(), 1e-12);
    EXPECT_LT((e.tail<9>() - small.tail<9>()).norm(), 1e-14);
    EXPECT_TRUE(J.isIdentity());
    // GTSAM's H = I is the exact Jacobian at zero residual.
    const auto fn = [&](const State& s) -> Vector15 { return f.error(s); };
    EXPECT_LT((testutil::numericalJacobian1<15>(fn, f.prior) - Matrix15::Identity()).cwiseAbs().maxCoeff(), 1e-8);
    // kGtsam43: the exact Jacobian anywhere.
    PriorFactor g = f;
    g.convention = GtsamConvention::kGtsam43;
    const State y = randomState(rng);
    Matrix15 Jg;
    g.error(y, &Jg);
    const auto gn = [&](const State& s) -> Vector15 { return g.error(s); };
    EXPECT_LT((testutil::numericalJacobian1<15>(gn, y) - Jg).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(Factors, BiasBetweenJacobian) {
  std::mt19937_64 rng(26);
  const State xi = randomState(rng), xj = randomState(rng);
  BiasFactor f;
  Eigen::Matrix<double, 6, 30> J;
  const Vector6 e = f.error(xi, xj, &J);
  EXPECT_LT((e.head<3>() - (xj.bias_acc - xi.bias_acc)).norm(), 1e-15);
  const auto fn = [&](const State& a, const State& b) -> Vector6 { return f.error(a, b); };
  EXPECT_LT((J - testutil::numericalJacobian2<6>(fn, xi, xj)).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Factors, LinearPriorRhsFollowsEstimate) {
  std::mt19937_64 rng(27);
  LinearPriorFactor f;
  f.x_lin = randomState(rng);
  f.R = Eigen::MatrixXd::Random(15, 15).triangularView<Eigen::Upper>();
  f.d = Eigen::VectorXd::Random(15);
  Vector15 delta;
  for (int k = 0; k < 15; ++k) delta(k) = 1e-2 * (k - 7);
  const State x = f.x_lin.retract(delta);
  const FactorBlock b = f.linearize(x, 0);
  EXPECT_LT((b.b - (f.d - f.R * delta)).norm(), 1e-12);
  EXPECT_NEAR(f.cost(x), 0.5 * b.b.squaredNorm(), 1e-12);
}

// Marginalizing x_0 of a linear-Gaussian chain and solving the rest equals the
// full least-squares solution restricted to x_1.. (1e-9).
TEST(Factors, EliminateFirstMatchesFullSolve) {
  std::mt19937_64 rng(28);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto randomBlock = [&](FactorType type, int var, int rows, int cols) {
    FactorBlock f;
    f.type = type;
    f.var = var;
    f.A = Eigen::MatrixXd(rows, cols);
    f.b = Eigen::VectorXd(rows);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) f.A(r, c) = n01(rng);
      f.b(r) = n01(rng);
    }
    return f;
  };
  std::vector<FactorBlock> first = {randomBlock(FactorType::kPrior, 0, 15, 15),
                                    randomBlock(FactorType::kGps, 0, 3, 15),
                                    randomBlock(FactorType::kLidar, 0, 6, 30),
                                    randomBlock(FactorType::kImu, 0, 9, 30),
                                    randomBlock(FactorType::kBias, 0, 6, 30)};
  std::vector<FactorBlock> rest = {randomBlock(FactorType::kGps, 1, 3, 15),
                                   randomBlock(FactorType::kImu, 1, 9, 30),
                                   randomBlock(FactorType::kLidar, 1, 6, 30),
                                   randomBlock(FactorType::kGps, 2, 3, 15)};
  auto stack = [](const std::vector<FactorBlock>& blocks, int vars, int offset) {
    int rows = 0;
    for (const auto& f : blocks) rows += static_cast<int>(f.A.rows());
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, 15 * vars);
    Eigen::VectorXd b(rows);
    int r = 0;
    for (const auto& f : blocks) {
      A.block(r, 15 * (f.var - offset), f.A.rows(), f.A.cols()) = f.A;
      b.segment(r, f.b.size()) = f.b;
      r += static_cast<int>(f.A.rows());
    }
    return std::make_pair(A, b);
  };
  std::vector<FactorBlock> all = first;
  all.insert(all.end(), rest.begin(), rest.end());
  const auto full = stack(all, 3, 0);
  const Eigen::VectorXd x_full = full.first.colPivHouseholderQr().solve(full.second);

  const LinearPriorFactor tau = eliminateFirst(first);
  EXPECT_EQ(tau.R.rows(), 15);
  EXPECT_LT(tau.R.triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm(), 1e-300);
  FactorBlock tb;
  tb.type = FactorType::kLinearPrior;
  tb.var = 1;
  tb.A = tau.R;
  tb.b = tau.d;
  std::vector<FactorBlock> reduced = {tb};
  reduced.insert(reduced.end(), rest.begin(), rest.end());
  const auto red = stack(reduced, 2, 1);
  const Eigen::VectorXd x_red = red.first.colPivHouseholderQr().solve(red.second);
  EXPECT_LT((x_red - x_full.tail(30)).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, x_full.cwiseAbs().maxCoeff()));
}

}  // namespace
}  // namespace fga
