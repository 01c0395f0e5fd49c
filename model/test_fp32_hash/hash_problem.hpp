#pragma once
// A fixed LIO-shaped problem for the FP32 hash check, built without any floating-point
// arithmetic (integer generator, values exactly representable in float), so that it is
// the same bits at every optimization level.

#include <cstdint>

#include "fga/linear_system.hpp"

namespace fga {

inline LinearWindow makeHashProblem(int keyframes = 12) {
  std::uint64_t state = 0x2545F4914F6CDD1DULL;
  auto next = [&state]() {  // value k / 256 with k in [-1024, 1023]
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const int k = int((state >> 33) % 2048) - 1024;
    return double(k) / 256.0;
  };
  auto fill = [&next](FactorBlock& f, int row0, int rows, int col0, int cols, double diag) {
    for (int r = row0; r < row0 + rows; ++r)
      for (int c = col0; c < col0 + cols; ++c) f.A(r, c) = next() + ((r - row0) == (c - col0) ? diag : 0.0);
  };
  auto make = [&next](FactorType type, int var, int rows, int cols) {
    FactorBlock f;
    f.type = type;
    f.var = var;
    f.A = Eigen::MatrixXd::Zero(rows, cols);
    f.b = Eigen::VectorXd::Zero(rows);
    for (int r = 0; r < rows; ++r) f.b(r) = next();
    return f;
  };
  LinearWindow w;
  w.keyframes = keyframes;
  for (int j = 0; j < keyframes; ++j) {
    if (j == 0) {
      FactorBlock f = make(FactorType::kPrior, 0, 15, 15);
      fill(f, 0, 6, 0, 6, 8.0);
      fill(f, 6, 3, 6, 3, 8.0);
      fill(f, 9, 6, 9, 6, 8.0);
      w.factors.push_back(f);
    }
    if (j % 2 == 0) {
      FactorBlock f = make(FactorType::kGps, j, 3, 15);
      fill(f, 0, 3, 3, 3, 4.0);
      w.factors.push_back(f);
    }
    if (j + 1 < keyframes) {
      FactorBlock l = make(FactorType::kLidar, j, 6, 30);
      fill(l, 0, 6, 0, 6, -6.0);
      fill(l, 0, 6, 15, 6, 6.0);
      w.factors.push_back(l);
      FactorBlock m = make(FactorType::kImu, j, 9, 30);
      fill(m, 0, 9, 0, 15, -6.0);
      fill(m, 0, 9, 15, 9, 6.0);
      w.factors.push_back(m);
      FactorBlock b = make(FactorType::kBias, j, 6, 30);
      for (int r = 0; r < 6; ++r) {
        const double s = 2.0 + (next() + 4.0) / 4.0;
        b.A(r, 9 + r) = -s;
        b.A(r, 24 + r) = s;
      }
      w.factors.push_back(b);
    }
  }
  return w;
}

}  // namespace fga
