#pragma once
// Blocks for the QR engine bench: random dense, LIO-shaped (the FP32 chain trace of
// linearized windows), damped, ill-conditioned, power-of-two scaled, rank deficient,
// signed-zero pivots, NaN/Inf; and the FP64 checks of an engine result.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "fga/linear_system.hpp"
#include "qr_stream.hpp"

namespace fga::tb {

// N(0,1) entries times scale, dense pattern.
QrBlock randomDenseBlock(std::mt19937_64& rng, int rows, int cols, int nElim, double scale = 1.0);
// U diag(sigma) V^T with sigma log-spaced from 1 to 1/condition (FP64, then rounded).
QrBlock illConditionedBlock(std::mt19937_64& rng, int rows, int cols, int nElim, double condition);
// Every exactly representable entry times 2^e (ldexp; the block must stay normal).
QrBlock scaledBlock(const QrBlock& block, int e);

// A linearized LIO window (dataset walking | park | kitti-gps, at dead reckoning;
// lambda > 0 adds the LM damping rows). keyframes 0: the dataset's own count. Empty
// (keyframes 0) when the dataset cannot be made (kitti-gps without the shared files):
// *why says so.
LinearWindow lioWindow(const std::string& dataset, int keyframes, double lambda, std::uint64_t seed,
                       std::string* why);
// The engine-sized blocks of the skip-mode FP32 chain trace of a linearized LIO window
// (dataset walking | park | kitti-gps, at dead reckoning; lambda > 0 adds the LM
// damping rows). Empty when the dataset cannot be made (kitti-gps without the shared
// files): *why says so.
std::vector<QrBlock> lioTraceBlocks(const std::string& dataset, int keyframes, double lambda,
                                    std::uint64_t seed, std::string* why);
// The same from a random LIO window (makeRandomWindow: GPS every keyframe).
std::vector<QrBlock> randomWindowBlocks(int keyframes, double lambda, std::uint64_t seed);

bool haveSharedData();

// FP64 checks of one result (column-major rows x cols output, as decodeQrOutput):
// gram = ||Mᵀ M - ĀᵀĀ||_F / (m n u ||Ā||_F²) over all columns (M the output with
// zeros below R), r_rel = ||R - S R64||_F / ||R64||_F against Eigen's HouseholderQR
// (row signs S matched), delta_rel = ||Δ - Δ64|| / ||Δ64|| of R Δ = d when
// nElim = cols - 1 (else -1), residual_rel the residual sum of squares against FP64.
struct QrFp64Check {
  double gram = 0.0;
  double r_rel = 0.0;
  double delta_rel = -1.0;
  double residual_rel = -1.0;
  bool finite = true;
};
QrFp64Check checkAgainstFp64(const QrBlock& input, const std::vector<float>& output, float residual);

}  // namespace fga::tb
