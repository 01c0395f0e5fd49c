#pragma once
// The linearized LIO window: what the factor graph hands to the linear solvers
// and what the accelerator's input stream carries (SPEC section 2 and 3).

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace fga {

constexpr int kStateDim = 15;  // [dtheta | dp | dv | dbacc | dbgyro]

enum class FactorType : std::uint8_t {
  kPrior = 1,        // x_var, 15 rows
  kGps = 2,          // x_var, 3 rows
  kLidar = 3,        // x_var, x_var+1, 6 rows
  kImu = 4,          // x_var, x_var+1, 9 rows
  kBias = 5,         // x_var, x_var+1, 6 rows
  kDamping = 6,      // x_var, 15 rows, diagonal
  kLinearPrior = 7,  // x_var, <= 15 rows, upper triangle (marginalized tau)
};

// One whitened, linearized factor: A = W * de/ddelta, b = -W * e.
// Unary factors have 15 columns (x_var); binary ones 30 columns ([x_var | x_var+1]).
struct FactorBlock {
  FactorType type = FactorType::kPrior;
  int var = 0;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  bool binary() const {
    return type == FactorType::kLidar || type == FactorType::kImu || type == FactorType::kBias;
  }
};

// Factors in chain order: all factors whose lowest variable is j come before those of j+1.
struct LinearWindow {
  int keyframes = 0;
  std::vector<FactorBlock> factors;
};

}  // namespace fga
