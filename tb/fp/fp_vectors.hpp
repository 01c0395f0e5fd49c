#pragma once
// Operand generators for the FP32 unit benches: random bit patterns plus the
// corner cases each operation needs (ties, near-midpoints, cancellation, ...).

#include <cstdint>
#include <random>
#include <vector>

#include "fp_oracle.hpp"

namespace fga::tb {

struct FpVector {
  std::uint32_t a = 0;
  std::uint32_t b = 0;
};

// Every special-value pair, the 2^-126 landings and exact subnormal results.
std::vector<FpVector> directedVectors(FpOp op);

// count vectors mixing all categories for op; deterministic in rng.
std::vector<FpVector> randomVectors(FpOp op, std::mt19937_64& rng, std::size_t count);

}  // namespace fga::tb
