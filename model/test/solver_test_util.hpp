#pragma once
// Helpers for the FP32 solver tests: a float's bit pattern, and a linearized LIO
// window (the dataset's graph over its first `keyframes` keyframes with every
// interval factor, at dead reckoning).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "fga/dataset.hpp"
#include "fga/graph.hpp"

namespace fga {
namespace testutil {

inline std::uint32_t bits(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}

// A rows x cols block (column-major FP32) U Sigma V' with Haar-random U, V and
// singular values 1 .. 1/cond spaced geometrically.
inline std::vector<float> illConditionedBlock(std::mt19937& gen, int rows, int cols, double cond) {
  std::normal_distribution<double> nd(0.0, 1.0);
  const Eigen::MatrixXd u = Eigen::MatrixXd::NullaryExpr(rows, rows, [&]() { return nd(gen); });
  const Eigen::MatrixXd v = Eigen::MatrixXd::NullaryExpr(cols, cols, [&]() { return nd(gen); });
  const Eigen::MatrixXd qu = Eigen::HouseholderQR<Eigen::MatrixXd>(u).householderQ();
  const Eigen::MatrixXd qv = Eigen::HouseholderQR<Eigen::MatrixXd>(v).householderQ();
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(rows, cols);
  for (int i = 0; i < cols; ++i) sigma(i, i) = std::pow(cond, -double(i) / (cols - 1));
  const Eigen::MatrixXd a = qu * sigma * qv.transpose();
  std::vector<float> blk(std::size_t(rows) * cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) blk[std::size_t(c) * rows + r] = float(a(r, c));
  return blk;
}

inline LinearWindow deadReckoningWindow(const char* dataset, int keyframes, std::uint64_t seed) {
  DatasetOptions o;
  o.dataset = dataset;
  o.keyframes = keyframes;
  o.seed = seed;
  const Problem p = makeDataset(o);
  FactorGraph g(p);
  addAllIntervals(g);
  const std::vector<State> x = deadReckoning(g);
  return linearizeWindow(g, WindowSpec{0, p.keyframes(), nullptr}, x);
}

}  // namespace testutil
}  // namespace fga
