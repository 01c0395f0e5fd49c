// Random LIO-shaped windows (see random_window.hpp).

#include "fga/random_window.hpp"

#include <cmath>
#include <random>

namespace fga {

namespace {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  double normal() { return normal_(gen_); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform_(gen_); }
  Eigen::MatrixXd normal(int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) m(i, j) = normal();
    return m;
  }
  // Upper-triangular square-root information with a positive, moderate diagonal.
  Eigen::MatrixXd sqrtInfo(int n, bool dense) {
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      w(i, i) = uniform(1.0, 3.0);
      if (dense)
        for (int j = i + 1; j < n; ++j) w(i, j) = 0.5 * normal();
    }
    return w;
  }
  // A well-conditioned dense block (like -Ad or a rotation Jacobian).
  Eigen::MatrixXd wellConditioned(int n) {
    return Eigen::MatrixXd::Identity(n, n) * 2.0 + 0.4 * normal(n, n);
  }

 private:
  std::mt19937_64 gen_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

FactorBlock whiten(FactorType type, int var, const Eigen::MatrixXd& w, const Eigen::MatrixXd& j,
                   const Eigen::VectorXd& e, double scale) {
  FactorBlock f;
  f.type = type;
  f.var = var;
  f.A = scale * (w * j);
  f.b = -scale * (w * e);
  return f;
}

}  // namespace

LinearWindow makeRandomWindow(const RandomWindowOptions& o) {
  Rng rng(o.seed);
  LinearWindow win;
  win.keyframes = o.keyframes;
  const int n = kStateDim;
  const double sc = o.scale;
  for (int j = 0; j < o.keyframes; ++j) {
    const bool hasNext = j + 1 < o.keyframes;
    if (j == 0) {
      Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(15, n);
      jac.block(0, 0, 6, 6) = rng.wellConditioned(6);
      jac.block(6, 6, 3, 3).setIdentity();
      jac.block(9, 9, 6, 6).setIdentity();
      win.factors.push_back(whiten(FactorType::kPrior, 0, rng.sqrtInfo(15, false), jac,
                                   0.1 * rng.normal(15, 1), sc));
    }
    if (o.gps_every > 0 && j % o.gps_every == 0) {
      Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(3, n);
      jac.block(0, 3, 3, 3) = rng.wellConditioned(3);
      win.factors.push_back(whiten(FactorType::kGps, j, rng.sqrtInfo(3, true), jac,
                                   0.1 * rng.normal(3, 1), sc));
    }
    if (hasNext) {
      Eigen::MatrixXd lidar = Eigen::MatrixXd::Zero(6, 2 * n);
      lidar.block(0, 0, 6, 6) = -rng.wellConditioned(6);
      lidar.block(0, n, 6, 6).setIdentity();
      win.factors.push_back(whiten(FactorType::kLidar, j, rng.sqrtInfo(6, true), lidar,
                                   0.1 * rng.normal(6, 1), sc));
      Eigen::MatrixXd imu = Eigen::MatrixXd::Zero(9, 2 * n);
      imu.block(0, 0, 9, 9) = -rng.wellConditioned(9);
      imu.block(0, 9, 9, 6) = 0.3 * rng.normal(9, 6);
      imu.block(0, n, 9, 9) = rng.wellConditioned(9);
      win.factors.push_back(whiten(FactorType::kImu, j, rng.sqrtInfo(9, true), imu,
                                   0.1 * rng.normal(9, 1), sc));
      Eigen::MatrixXd bias = Eigen::MatrixXd::Zero(6, 2 * n);
      bias.block(0, 9, 6, 6) = -Eigen::MatrixXd::Identity(6, 6);
      bias.block(0, n + 9, 6, 6).setIdentity();
      win.factors.push_back(whiten(FactorType::kBias, j, rng.sqrtInfo(6, false), bias,
                                   0.1 * rng.normal(6, 1), sc));
    }
    if (o.lambda > 0.0) {
      FactorBlock d;
      d.type = FactorType::kDamping;
      d.var = j;
      d.A = Eigen::MatrixXd::Zero(n, n);
      for (int i = 0; i < n; ++i) d.A(i, i) = sc * std::sqrt(o.lambda) * rng.uniform(1.0, 3.0);
      d.b = Eigen::VectorXd::Zero(n);
      win.factors.push_back(d);
    }
  }
  return win;
}

}  // namespace fga
