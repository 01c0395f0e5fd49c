#pragma once
// Helpers for the nonlinear-model tests: random states and numerical Jacobians on
// the State chart (retract by a 15-vector).
#include <functional>
#include <random>

#include "fga/imu.hpp"

namespace fga {
namespace testutil {

inline Vector3 randomVector(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Vector3(u(rng), u(rng), u(rng));
}

inline State randomState(std::mt19937_64& rng) {
  State x;
  x.R = so3Exp(randomVector(rng, 2.0));
  x.p = randomVector(rng, 5.0);
  x.v = randomVector(rng, 2.0);
  x.bias_acc = randomVector(rng, 0.05);
  x.bias_gyro = randomVector(rng, 0.01);
  return x;
}

// Central-difference Jacobian of f over [x_i (15) | x_j (15)].
template <int Rows>
Eigen::Matrix<double, Rows, 30> numericalJacobian2(
    const std::function<Eigen::Matrix<double, Rows, 1>(const State&, const State&)>& f,
    const State& xi, const State& xj, double h = 1e-6) {
  Eigen::Matrix<double, Rows, 30> J;
  for (int k = 0; k < 30; ++k) {
    Vector15 d = Vector15::Zero();
    d(k % 15) = h;
    if (k < 15) {
      J.col(k) = (f(xi.retract(d), xj) - f(xi.retract(-d), xj)) / (2 * h);
    } else {
      J.col(k) = (f(xi, xj.retract(d)) - f(xi, xj.retract(-d))) / (2 * h);
    }
  }
  return J;
}

template <int Rows>
Eigen::Matrix<double, Rows, 15> numericalJacobian1(
    const std::function<Eigen::Matrix<double, Rows, 1>(const State&)>& f, const State& x,
    double h = 1e-6) {
  Eigen::Matrix<double, Rows, 15> J;
  for (int k = 0; k < 15; ++k) {
    Vector15 d = Vector15::Zero();
    d(k) = h;
    J.col(k) = (f(x.retract(d)) - f(x.retract(-d))) / (2 * h);
  }
  return J;
}

}  // namespace testutil
}  // namespace fga
