// FP32 solver in the RTL's operation order (docs/arithmetic-order.md): against FP64
// within stated bounds, the reduction order, sign rule, zero columns, NaN
// canonicalization, flags, the hash, and the contraction canary.

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <chrono>
#include <cstring>
#include <iostream>
#include <random>

#include "../test_fp32_hash/hash_problem.hpp"
#include "fga/dataset.hpp"
#include "fga/fp32_solver.hpp"
#include "fga/random_window.hpp"
#include "fga/solvers.hpp"
#include "fga/stream.hpp"
#include "solver_test_util.hpp"

namespace fga {
namespace {

using testutil::bits;
float fromBits(std::uint32_t u) {
  float x;
  std::memcpy(&x, &u, 4);
  return x;
}

// The reduction order as docs/arithmetic-order.md states it, written independently
// of the solver: partial q holds terms q, q+K, q+2K, ... summed left to right; the
// tree pairs (0,1), (2,3), ... level by level over K padded to a power of two; an
// absent operand passes its partner through.
float referenceDot(const std::vector<float>& a, const std::vector<float>& b, int k) {
  int size = 1;
  while (size < k) size *= 2;
  std::vector<float> part(size, 0.0f);
  std::vector<bool> have(size, false);
  for (std::size_t r = 0; r < a.size(); ++r) {
    volatile float prod = a[r] * b[r];
    const int q = int(r % k);
    if (have[q]) {
      volatile float s = part[q] + prod;
      part[q] = s;
    } else {
      part[q] = prod;
    }
    have[q] = true;
  }
  while (size > 1) {
    for (int i = 0; i < size / 2; ++i) {
      const bool x = have[2 * i], y = have[2 * i + 1];
      volatile float s = part[2 * i] + part[2 * i + 1];
      part[i] = x && y ? float(s) : (x ? part[2 * i] : part[2 * i + 1]);
      have[i] = x || y;
    }
    size /= 2;
  }
  return have[0] ? part[0] : 0.0f;
}

TEST(Fp32Reduction, MatchesTheDocumentedOrder) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int k : {1, 2, 3, 4, 5, 8, 16}) {
    for (int n = 0; n <= 41; ++n) {
      std::vector<float> a(n), b(n);
      for (int i = 0; i < n; ++i) {
        // Mixed magnitudes so that a different order gives different bits.
        a[i] = u(gen) * std::ldexp(1.0f, int(gen() % 40) - 20);
        b[i] = u(gen);
      }
      Fp32Order order;
      order.reduction_width = k;
      EXPECT_EQ(bits(dotFp32(a.data(), b.data(), n, order)), bits(referenceDot(a, b, k)))
          << "K " << k << " n " << n;
      EXPECT_EQ(bits(sumSquaresFp32(a.data(), n, order)), bits(referenceDot(a, a, k)));
    }
  }
}

TEST(Fp32Reduction, OrderIsObservableAndSignedZerosPass) {
  // 1e8 + 1 - 1e8 + 1 ...: K = 1 loses the ones, K = 2 keeps them in partial 1.
  const std::vector<float> a{1e8f, 1.0f, -1e8f, 1.0f}, one(4, 1.0f);
  Fp32Order k1, k2;
  k1.reduction_width = 1;
  k2.reduction_width = 2;
  EXPECT_EQ(dotFp32(a.data(), one.data(), 4, k1), 1.0f);  // ((1e8+1)-1e8)+1 = 0+1
  EXPECT_EQ(dotFp32(a.data(), one.data(), 4, k2), 2.0f);  // (1e8-1e8)+(1+1)
  // A single -0 term stays -0 (missing partials are skipped, not +0); empty is +0.
  const float mz = -0.0f, onef = 1.0f;
  EXPECT_EQ(bits(dotFp32(&mz, &onef, 1)), 0x80000000u);
  EXPECT_EQ(bits(dotFp32(&mz, &onef, 0)), 0x00000000u);
}

TEST(Fp32Qr, SignRuleWithSignedZeroPivots) {
  // Column (x0, 3, 4): s = 25 exactly, sqrt = 5.
  for (float x0 : {-0.0f, 0.0f}) {
    float blk[6] = {x0, 3.0f, 4.0f, 1.0f, 2.0f, 3.0f};  // column-major 3x2
    QrBlockStatus st;
    EXPECT_EQ(qrBlockFp32(blk, 3, 2, 1, Fp32Order(), &st), 0u);
    EXPECT_EQ(blk[0], std::signbit(x0) ? 5.0f : -5.0f);
    EXPECT_EQ(bits(blk[1]), 0u);
    EXPECT_EQ(bits(blk[2]), 0u);
  }
}

TEST(Fp32Qr, ZeroColumnIsFlaggedNotDivided) {
  // 4x3, column 1 becomes exactly zero below the diagonal after column 0.
  float blk[12] = {1, 0, 0, 0, /*col1*/ 2, 0, 0, 0, /*col2*/ 1, 2, 3, 4};
  QrBlockStatus st;
  const std::uint32_t status = qrBlockFp32(blk, 4, 3, 3, Fp32Order(), &st);
  EXPECT_TRUE(status & kFp32RankDeficient);
  EXPECT_EQ(st.first_deficient_column, 1);
  EXPECT_EQ(st.deficient_columns, 1);
  EXPECT_FALSE(status & kFp32NonFiniteResult);
  EXPECT_FALSE(st.flags & kFlagDivideByZero);
  EXPECT_EQ(blk[5], 0.0f);  // R_11 keeps x_0 = 0
  for (float v : blk) EXPECT_FALSE(std::isnan(v));
}

TEST(Fp32Qr, NansAreCanonical) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const int rows = 10, cols = 6;
  for (std::uint32_t nan : {0x7FA00001u, 0xFFC00000u, 0x7FC00000u}) {
    std::vector<float> blk(rows * cols);
    for (float& v : blk) v = u(gen);
    blk[3 * rows + 5] = fromBits(nan);
    QrBlockStatus st;
    const std::uint32_t status = qrBlockFp32(blk.data(), rows, cols, 5, Fp32Order(), &st);
    EXPECT_TRUE(status & kFp32NonFiniteInput);
    EXPECT_TRUE(status & kFp32NonFiniteResult);
    int nans = 0;
    for (float v : blk)
      if (std::isnan(v)) {
        EXPECT_EQ(bits(v), kCanonicalNan);
        ++nans;
      }
    EXPECT_GT(nans, 0);
  }
  // A NaN made by an operation (inf - inf) is canonical too, and raises invalid.
  float blk[4] = {INFINITY, INFINITY, 1.0f, 1.0f};
  QrBlockStatus st;
  qrBlockFp32(blk, 2, 2, 1, Fp32Order(), &st);
  EXPECT_TRUE(st.flags & kFlagInvalid);
  for (float v : blk) {
    if (std::isnan(v)) {
      EXPECT_EQ(bits(v), kCanonicalNan);
    }
  }
}

TEST(Fp32Qr, OverflowAndUnderflowAreReported) {
  float big[4] = {3e19f, 3e19f, 1.0f, 1.0f};
  QrBlockStatus st;
  qrBlockFp32(big, 2, 2, 1, Fp32Order(), &st);
  EXPECT_TRUE(st.flags & kFlagOverflow);
  float tiny[4] = {1e-25f, 1e-25f, 1.0f, 1.0f};
  qrBlockFp32(tiny, 2, 2, 1, Fp32Order(), &st);
  EXPECT_TRUE(st.flags & kFlagUnderflow);
  EXPECT_TRUE(st.status & kFp32RankDeficient);  // the squares underflowed to +0
}

TEST(Fp32Qr, GramMatrixWithinRoundingBound) {
  // ||R'R - A'A||_F <= c * m * n * u * ||A||_F^2 with c = 0.01 (measured worst 6e-4; FP64 products of the FP32 values).
  std::mt19937 gen(5);
  std::normal_distribution<float> nd(0.0f, 1.0f);
  const int rows = 39, cols = 31;
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<float> blk(rows * cols);
    for (float& v : blk) v = nd(gen);
    Eigen::MatrixXd a(rows, cols);
    for (int c = 0; c < cols; ++c)
      for (int r = 0; r < rows; ++r) a(r, c) = blk[c * rows + r];
    qrBlockFp32(blk.data(), rows, cols, 30);
    Eigen::MatrixXd q(rows, cols);
    for (int c = 0; c < cols; ++c)
      for (int r = 0; r < rows; ++r) q(r, c) = blk[c * rows + r];
    const double err = (q.transpose() * q - a.transpose() * a).norm();
    const double base = double(rows) * cols * std::ldexp(1.0, -24) * a.squaredNorm();
    const double bound = 0.01 * base;
    worst = std::max(worst, err / base);
    EXPECT_LT(err, bound);
  }
  std::cout << "[ figures  ] FP32 39x31 QR: ||R'R - A'A|| / (m n u ||A||^2) worst " << worst << "\n";
}

TEST(Fp32Qr, IllConditionedBlockWithinRoundingBound) {
  // Householder is backward stable: the normwise bound holds at condition 1e7 too.
  std::mt19937 gen(8);
  const int rows = 39, cols = 31;
  std::vector<float> blk = testutil::illConditionedBlock(gen, rows, cols, 1e7);
  Eigen::MatrixXd a(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) a(r, c) = blk[c * rows + r];
  qrBlockFp32(blk.data(), rows, cols, 30);
  Eigen::MatrixXd q(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) q(r, c) = blk[c * rows + r];
  const double base = double(rows) * cols * std::ldexp(1.0, -24) * a.squaredNorm();
  EXPECT_LT((q.transpose() * q - a.transpose() * a).norm(), 0.01 * base);
}

TEST(Fp32Qr, PowerOfTwoScalingIsExactInsideTheSupportedRange) {
  // Without scaling in the datapath, a block scaled by 2^e gives R scaled by 2^e bit
  // for bit as long as no sum of squares leaves the normal range: no flags, exact.
  std::mt19937 gen(9);
  std::normal_distribution<float> nd(0.0f, 1.0f);
  const int rows = 39, cols = 31;
  std::vector<float> base(rows * cols);
  for (float& x : base) x = nd(gen);
  std::vector<float> ref = base;
  qrBlockFp32(ref.data(), rows, cols, 30);
  for (int e : {-40, -20, -1, 1, 20, 40}) {
    std::vector<float> blk = base;
    for (float& x : blk) x = std::ldexp(x, e);
    QrBlockStatus st;
    EXPECT_EQ(qrBlockFp32(blk.data(), rows, cols, 30, Fp32Order(), &st), 0u);
    EXPECT_EQ(st.flags & (kFlagOverflow | kFlagUnderflow | kFlagInvalid | kFlagDivideByZero), 0u) << e;
    for (int i = 0; i < rows * cols; ++i) ASSERT_EQ(bits(blk[i]), bits(std::ldexp(ref[i], e))) << e << " " << i;
  }
  // Beyond it the flags say so.
  std::vector<float> big = base, small = base;
  for (float& x : big) x = std::ldexp(x, 70);
  for (float& x : small) x = std::ldexp(x, -70);
  QrBlockStatus st;
  qrBlockFp32(big.data(), rows, cols, 30, Fp32Order(), &st);
  EXPECT_TRUE(st.flags & kFlagOverflow);
  qrBlockFp32(small.data(), rows, cols, 30, Fp32Order(), &st);
  EXPECT_TRUE(st.flags & kFlagUnderflow);
}

TEST(Fp32Chain, AgreesWithFp64) {
  double worstDelta = 0.0, worstR = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    RandomWindowOptions o;
    o.keyframes = 30;
    o.seed = seed;
    o.lambda = seed == 5 ? 0.1 : 0.0;
    const LinearWindow w = makeRandomWindow(o);
    const LinearSolution ref = solveChainSerial(w);
    const Fp32Solution f = solveChainFp32(w);
    EXPECT_EQ(f.status, 0u);
    // A healthy solve raises inexact and nothing else.
    EXPECT_EQ(f.flags & ~std::uint32_t(kFlagDenormalOperand), std::uint32_t(kFlagInexact));
    const LinearSolution got = toLinearSolution(f);
    EXPECT_EQ(got.update_macs, ref.update_macs);
    EXPECT_EQ(got.evaluate_macs, ref.evaluate_macs);
    double num = 0.0, den = 0.0;
    for (int j = 0; j < o.keyframes; ++j) {
      num += (got.delta[j] - ref.delta[j]).squaredNorm();
      den += ref.delta[j].squaredNorm();
      // Same sign rule: the conditionals agree without any row-sign normalization.
      worstR = std::max(worstR, (got.conditionals[j].R - ref.conditionals[j].R).norm() /
                                    ref.conditionals[j].R.norm());
    }
    worstDelta = std::max(worstDelta, std::sqrt(num / den));
    EXPECT_LT(std::sqrt(num / den), 1e-5) << seed;
    EXPECT_NEAR(got.residual_norm, ref.residual_norm, 1e-4 * ref.residual_norm);
  }
  std::cout << "[ figures  ] FP32 vs FP64, 30 keyframes: delta relative error worst " << worstDelta
            << ", R relative error worst " << worstR << "\n";
  EXPECT_LT(worstR, 1e-5);
}

TEST(Fp32Chain, AgreesWithFp64OnLioWindows) {
  // Linearized LIO windows at dead reckoning: information spans ~1e0 .. 1e9 (bias
  // random walk), so FP32 loses more than on the random windows; stated bound: the
  // FP32 delta within 1e-3 of the FP64 one relative to the largest |delta| entry
  // (measured 1.8e-5 walking, 9.3e-5 park on 2026-12-14's linearization).
  for (const char* name : {"walking", "park"}) {
    const LinearWindow w = testutil::deadReckoningWindow(name, 30, 3);
    const LinearSolution ref = solveChainSerial(w);
    const Fp32Solution f = solveChainFp32(w);
    const LinearSolution got = toLinearSolution(f);
    double maxDiff = 0.0, maxRef = 0.0, maxPosDiff = 0.0;
    for (std::size_t j = 0; j < ref.delta.size(); ++j) {
      maxDiff = std::max(maxDiff, (got.delta[j] - ref.delta[j]).cwiseAbs().maxCoeff());
      maxRef = std::max(maxRef, ref.delta[j].cwiseAbs().maxCoeff());
      maxPosDiff = std::max(maxPosDiff, (got.delta[j] - ref.delta[j]).segment<3>(3).cwiseAbs().maxCoeff());
    }
    std::cout << "[ figures  ] " << name << " 30 keyframes at dead reckoning: FP32 status " << f.status
              << ", max |delta32 - delta64| " << maxDiff << " (max |delta| " << maxRef
              << ", position " << maxPosDiff << " m), residual " << got.residual_norm << " vs "
              << ref.residual_norm << "\n";
    EXPECT_EQ(f.status & ~std::uint32_t(kFp32RankDeficient), 0u);
    EXPECT_LT(maxDiff, 1e-3 * maxRef) << name;
  }
}

TEST(Fp32Chain, ParallelAgreesWithSerialAndFp64) {
  for (int keyframes : {1, 2, 3, 8, 30}) {
    RandomWindowOptions o;
    o.keyframes = keyframes;
    o.seed = 21;
    o.gps_every = 2;
    const LinearWindow w = makeRandomWindow(o);
    const LinearSolution ref = solveChainParallel(w);
    const Fp32Solution par = solveChainParallelFp32(w);
    const Fp32Solution ser = solveChainFp32(w);
    EXPECT_EQ(par.status, 0u);
    const LinearSolution got = toLinearSolution(par);
    const LinearSolution serial = toLinearSolution(ser);
    EXPECT_EQ(got.update_macs, ref.update_macs);
    for (int j = 0; j < keyframes; ++j) {
      // Same sign rule and block order: FP32 parallel's conditionals track FP64 parallel's.
      EXPECT_LT((got.conditionals[j].R - ref.conditionals[j].R).norm(), 1e-5 * ref.conditionals[j].R.norm());
      EXPECT_LT((got.delta[j] - ref.delta[j]).norm(), 1e-5 * (ref.delta[j].norm() + 1.0)) << keyframes << " " << j;
      EXPECT_LT((got.delta[j] - serial.delta[j]).norm(), 1e-5 * (ref.delta[j].norm() + 1.0));
    }
    EXPECT_NEAR(got.residual_norm, ref.residual_norm, 1e-4 * ref.residual_norm + 1e-6);
  }
  const LinearWindow h = makeHashProblem();
  std::cout << "[ figures  ] FP32 parallel hash (K=8) " << std::hex << hashFp32Solution(solveChainParallelFp32(h))
            << std::dec << "\n";
}

TEST(Fp32Chain, BlocksEqualTheSingleBlockQr) {
  // The chain's first block through qrBlockFp32 gives conditional 0 and tau 1 bit for bit.
  const LinearWindow w = makeHashProblem(4);
  const Fp32Solution s = solveChainFp32(w);
  int rows = 0;
  for (const FactorBlock& f : w.factors)
    if (f.var == 0) rows += int(f.A.rows());
  const int cols = 31;
  std::vector<float> blk(rows * cols, 0.0f);
  int r0 = 0;
  for (const FactorBlock& f : w.factors) {
    if (f.var != 0) continue;
    for (int r = 0; r < f.A.rows(); ++r, ++r0) {
      for (int c = 0; c < f.A.cols(); ++c) blk[c * rows + r0] = float(f.A(r, c));
      blk[30 * rows + r0] = float(f.b(r));
    }
  }
  qrBlockFp32(blk.data(), rows, cols, 30);
  for (int r = 0; r < 15; ++r) {
    for (int c = r; c < 15; ++c) EXPECT_EQ(bits(blk[c * rows + r]), bits(s.conditionals[0].R[r * 15 + c]));
    for (int c = 0; c < 15; ++c) EXPECT_EQ(bits(blk[(15 + c) * rows + r]), bits(s.conditionals[0].T[r * 15 + c]));
    EXPECT_EQ(bits(blk[30 * rows + r]), bits(s.conditionals[0].d[r]));
    for (int c = r; c < 15; ++c) EXPECT_EQ(bits(blk[(15 + c) * rows + 15 + r]), bits(s.tau[1][r * 16 + c]));
    EXPECT_EQ(bits(blk[30 * rows + 15 + r]), bits(s.tau[1][r * 16 + 15]));
  }
}

TEST(Fp32Chain, IncrementalMatchesSerialBitForBit) {
  // Same linearization: the newest three keyframes equal the serial FP32 solve's
  // bits (the same operations on the same tau); older delta stay frozen.
  const LinearWindow full = makeHashProblem(10);
  auto prefix = [&full](int keyframes) {
    LinearWindow w;
    w.keyframes = keyframes;
    for (const FactorBlock& f : full.factors)
      if (f.var < keyframes && !(f.binary() && f.var + 1 >= keyframes)) w.factors.push_back(f);
    return w;
  };
  Fp32Solution prev = solveChainFp32(prefix(4));
  for (int n = 5; n <= 10; ++n) {
    const Fp32Solution inc = solveChainIncrementalFp32(prefix(n), prev);
    const Fp32Solution ref = solveChainFp32(prefix(n));
    for (int j = n - 3; j < n; ++j)
      for (int k = 0; k < 15; ++k) {
        EXPECT_EQ(bits(inc.delta[j][k]), bits(ref.delta[j][k])) << n << " " << j;
        EXPECT_EQ(bits(inc.conditionals[j].d[k]), bits(ref.conditionals[j].d[k]));
      }
    for (int j = 0; j < n - 3; ++j) EXPECT_EQ(inc.delta[j], prev.delta[j]);
    EXPECT_EQ(bits(inc.residual_norm), bits(ref.residual_norm));
    EXPECT_LT(inc.update_macs, ref.update_macs);
    prev = inc;
  }
}

TEST(Fp32Chain, TraceReplaysBlockByBlock) {
  // Each traced block through qrBlockFp32 gives its traced output bit for bit, and
  // the outputs hold the solution's conditionals.
  const LinearWindow w = makeHashProblem(6);
  for (int mode = 0; mode < 4; ++mode) {
    const bool parallel = mode & 1;
    Fp32Order order;
    order.skip_structural_zeros = (mode & 2) != 0;
    std::vector<Fp32BlockTrace> trace;
    const Fp32Solution s = parallel ? solveChainParallelFp32(w, order, &trace)
                                    : solveChainFp32(w, order, &trace);
    ASSERT_EQ(trace.size(), std::size_t(w.keyframes));
    for (const Fp32BlockTrace& t : trace) {
      std::vector<float> blk = t.input;
      std::vector<std::uint8_t> pattern = t.pattern;
      EXPECT_EQ(pattern.empty(), !order.skip_structural_zeros);
      EXPECT_EQ(qrBlockFp32(blk.data(), t.rows, t.cols, t.n_elim, order, nullptr,
                            pattern.empty() ? nullptr : pattern.data()),
                t.status);
      ASSERT_EQ(blk.size(), t.output.size());
      for (std::size_t i = 0; i < blk.size(); ++i) ASSERT_EQ(bits(blk[i]), bits(t.output[i])) << i;
      for (int r = 0; r < 15; ++r)
        EXPECT_EQ(bits(t.output[std::size_t(r) * t.rows + r]), bits(s.conditionals[t.var].R[r * 15 + r]));
    }
  }
}

TEST(Fp32Chain, NanInTheWindowIsFlaggedAndCanonical) {
  LinearWindow w = makeHashProblem(5);
  w.factors[3].A(2, 4) = std::nan("0x1234");
  const Fp32Solution s = solveChainFp32(w);
  EXPECT_TRUE(s.status & kFp32NonFiniteInput);
  EXPECT_TRUE(s.status & kFp32NonFiniteResult);
  // Quiet NaNs propagate without raising invalid (inputs are quieted at load).
  EXPECT_FALSE(s.flags & kFlagInvalid);
  int nans = 0;
  for (const auto& d : s.delta)
    for (float v : d)
      if (std::isnan(v)) {
        EXPECT_EQ(bits(v), kCanonicalNan);
        ++nans;
      }
  EXPECT_GT(nans, 0);
  EXPECT_EQ(bits(s.residual_norm), kCanonicalNan);
}

// Equal bits, or both zero (the structural-zero mode may differ in a zero's sign).
bool sameUpToZeroSign(float a, float b) {
  return bits(a) == bits(b) || (a == 0.0f && b == 0.0f);
}

TEST(Fp32SkipZeros, FullPatternIsTheDenseOrder) {
  std::mt19937 gen(12);
  std::normal_distribution<float> nd(0.0f, 1.0f);
  const int rows = 39, cols = 31;
  std::vector<float> a(rows * cols);
  for (float& x : a) x = nd(gen);
  std::vector<float> dense = a, sparse = a;
  Fp32Order skip;
  skip.skip_structural_zeros = true;
  QrBlockStatus sd, ss;
  qrBlockFp32(dense.data(), rows, cols, 30, Fp32Order(), &sd);
  qrBlockFp32(sparse.data(), rows, cols, 30, skip, &ss);  // no pattern: all may be non-zero
  for (int i = 0; i < rows * cols; ++i) ASSERT_EQ(bits(dense[i]), bits(sparse[i])) << i;
  EXPECT_EQ(ss.update_macs, sd.update_macs);
  EXPECT_EQ(sd.update_macs, 27280);
}

TEST(Fp32SkipZeros, ChainMatchesDenseAndCountsTheSkippedWork) {
  Fp32Order skip;
  skip.skip_structural_zeros = true;
  for (std::uint64_t seed : {1u, 2u}) {
    RandomWindowOptions o;
    o.keyframes = 30;
    o.seed = seed;
    o.lambda = seed == 2 ? 0.2 : 0.0;
    LinearWindow w = makeRandomWindow(o);
    // Entries inside a declared pattern made non-zero (the generator's diagonal
    // velocity and bias priors have zeros there), so that the value-based FP64 count
    // sees the declared pattern.
    for (FactorBlock& f : w.factors)
      for (int r = 0; r < f.A.rows(); ++r)
        for (int c : patternColumns(f.type, r))
          if (f.A(r, c) == 0.0) f.A(r, c) = 1e-3;
    const Fp32Solution dense = solveChainFp32(w);
    const Fp32Solution sparse = solveChainFp32(w, skip);
    EXPECT_EQ(sparse.status, 0u);
    // Skipped terms are exact zeros: the same values (up to the sign of zeros).
    int compared = 0;
    for (int j = 0; j < o.keyframes; ++j) {
      for (int i = 0; i < 225; ++i) {
        EXPECT_TRUE(sameUpToZeroSign(sparse.conditionals[j].R[i], dense.conditionals[j].R[i])) << j << " " << i;
        EXPECT_TRUE(sameUpToZeroSign(sparse.conditionals[j].T[i], dense.conditionals[j].T[i])) << j << " " << i;
        compared += 2;
      }
      for (int k = 0; k < 15; ++k) {
        EXPECT_TRUE(sameUpToZeroSign(sparse.delta[j][k], dense.delta[j][k]));
        EXPECT_TRUE(sameUpToZeroSign(sparse.conditionals[j].d[k], dense.conditionals[j].d[k]));
        compared += 2;
      }
    }
    EXPECT_EQ(compared, 30 * 480);
    EXPECT_EQ(bits(sparse.residual_norm), bits(dense.residual_norm));
    // The work done is the symbolic count of the FP64 model.
    const MacCount expected = chainMacsSkippingZeros(w);
    EXPECT_EQ(sparse.update_macs, expected.update);
    EXPECT_EQ(sparse.evaluate_macs, expected.evaluate);
    EXPECT_LT(sparse.update_macs, dense.update_macs * 6 / 10);
    if (seed == 1)
      std::cout << "[ figures  ] FP32 structural-zero mode, 30 keyframes: " << sparse.update_macs
                << " update multiply-adds (dense " << dense.update_macs << ")\n";
  }
}

TEST(Fp32SkipZeros, PatternViolationIsFlagged) {
  LinearWindow w = makeHashProblem(3);
  for (FactorBlock& f : w.factors)
    if (f.type == FactorType::kGps) {
      f.A(0, 0) = 1.0;  // outside GPS's position columns
      break;
    }
  Fp32Order skip;
  skip.skip_structural_zeros = true;
  EXPECT_TRUE(solveChainFp32(w, skip).status & kFp32PatternViolation);
  EXPECT_FALSE(solveChainFp32(w).status & kFp32PatternViolation);
}

TEST(Fp32SkipZeros, ParallelAndIncrementalFollowTheSameRule) {
  Fp32Order skip;
  skip.skip_structural_zeros = true;
  const LinearWindow w = makeHashProblem(9);
  const Fp32Solution par = solveChainParallelFp32(w, skip);
  const Fp32Solution parDense = solveChainParallelFp32(w);
  for (int j = 0; j < 9; ++j)
    for (int k = 0; k < 15; ++k) EXPECT_TRUE(sameUpToZeroSign(par.delta[j][k], parDense.delta[j][k]));
  LinearWindow shorter;
  shorter.keyframes = 8;
  for (const FactorBlock& f : w.factors)
    if (f.var < 8 && !(f.binary() && f.var + 1 >= 8)) shorter.factors.push_back(f);
  const Fp32Solution inc = solveChainIncrementalFp32(w, solveChainFp32(shorter, skip), 3, skip);
  const Fp32Solution ref = solveChainFp32(w, skip);
  for (int j = 6; j < 9; ++j)
    for (int k = 0; k < 15; ++k) EXPECT_EQ(bits(inc.delta[j][k]), bits(ref.delta[j][k]));
}

TEST(Fp32Chain, ZeroDiagonalInBackSubstitution) {
  // x_0 seen only by a GPS factor: 3 rows for 15 columns.
  LinearWindow w;
  w.keyframes = 1;
  FactorBlock g;
  g.type = FactorType::kGps;
  g.A = Eigen::MatrixXd::Zero(3, 15);
  g.A.block(0, 3, 3, 3) = Eigen::Matrix3d::Identity();
  g.b = Eigen::Vector3d(1, 2, 3);
  w.factors.push_back(g);
  const Fp32Solution s = solveChainFp32(w);
  EXPECT_TRUE(s.status & kFp32RankDeficient);
  EXPECT_TRUE(s.status & kFp32ZeroDiagonal);
  EXPECT_EQ(s.first_deficient_var, 0);
  EXPECT_EQ(s.first_deficient_column, 0);
  for (float v : s.delta[0]) EXPECT_FALSE(std::isnan(v));
}

TEST(Fp32Chain, HashIsFixed) {
  // Output hash of the fixed problem; the -O0 and -O2 builds of model/test_fp32_hash
  // print the same (CTest fp32_hash_O0_vs_O2). A change here means the operation
  // order changed: update docs/arithmetic-order.md and the RTL in the same commit
  // (last: back substitution's g term, column k + 1's term of row k as
  // (R_{k,k+1} * (1 / R_{k+1,k+1})) * acc_{k+1}).
  const LinearWindow w = makeHashProblem();
  Fp32Order k1, k4, k8;
  k1.reduction_width = 1;
  k4.reduction_width = 4;
  EXPECT_EQ(hashFp32Solution(solveChainFp32(w, k1)), 0xefeefdcc2216fb6aULL);
  EXPECT_EQ(hashFp32Solution(solveChainFp32(w, k4)), 0x477042e9fe7aa0b8ULL);
  EXPECT_EQ(hashFp32Solution(solveChainFp32(w, k8)), 0xbfe3f7334fa35f19ULL);
  EXPECT_EQ(hashFp32Solution(solveChainParallelFp32(w, k1)), 0xbb2b1cf5b43660ccULL);
  EXPECT_EQ(hashFp32Solution(solveChainParallelFp32(w, k8)), 0xdde15da863ecc44aULL);
  // The structural-zero mode gives the same words on this problem (no zero whose
  // sign depends on the mode arises).
  Fp32Order skip;
  skip.skip_structural_zeros = true;
  EXPECT_EQ(hashFp32Solution(solveChainFp32(w, skip)), 0xbfe3f7334fa35f19ULL);
  EXPECT_EQ(solveChainFp32(w).status, 0u);
}

TEST(Fp32Chain, TimingPerThirtyKeyframeWindow) {
  RandomWindowOptions o;
  o.keyframes = 30;
  const LinearWindow w = makeRandomWindow(o);
  const int reps = 20;
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t sink = 0;
  for (int i = 0; i < reps; ++i) sink += hashFp32Solution(solveChainFp32(w)) | 1u;
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_NE(sink, 0u);
  std::cout << "[ figures  ] 30-keyframe window, FP32 model solve time (us): "
            << std::chrono::duration<double, std::micro>(t1 - t0).count() / reps << "\n";
}

TEST(Fp32Engine, ResidualSumsqIsTheChainSolversReduction) {
  // Every traced block through qrBlockEngineFp32 gives the traced output, status and
  // the chain's per-block residual sum of squares, bit for bit, in both modes.
  for (int mode = 0; mode < 2; ++mode) {
    Fp32Order order;
    order.skip_structural_zeros = mode == 1;
    for (std::uint64_t seed : {3u, 4u}) {
      RandomWindowOptions o;
      o.keyframes = 6;
      o.seed = seed;
      o.gps_every = 2;
      o.lambda = seed == 4 ? 0.3 : 0.0;
      const LinearWindow w = makeRandomWindow(o);
      std::vector<Fp32BlockTrace> trace;
      const Fp32Solution s = solveChainFp32(w, order, &trace);
      ASSERT_EQ(trace.size(), std::size_t(w.keyframes));
      int withResidual = 0;
      for (const Fp32BlockTrace& t : trace) {
        std::vector<float> blk = t.input;
        std::vector<std::uint8_t> pattern = t.pattern;
        QrBlockStatus st;
        float residual = -1.0f;
        EXPECT_EQ(qrBlockEngineFp32(blk.data(), t.rows, t.cols, t.n_elim, order, &st,
                                    pattern.empty() ? nullptr : pattern.data(), &residual),
                  t.status);
        for (std::size_t i = 0; i < blk.size(); ++i) ASSERT_EQ(bits(blk[i]), bits(t.output[i])) << i;
        EXPECT_EQ(bits(residual), bits(s.residual_sumsq[t.var])) << "block " << t.var;
        if (t.rows > t.n_elim) ++withResidual;
        // The same value from the public reduction on the output and its pattern.
        EXPECT_EQ(bits(residualSumsqFp32(blk.data(), pattern.empty() ? nullptr : pattern.data(), t.rows,
                                         t.cols, t.n_elim, order)),
                  bits(residual));
      }
      EXPECT_GT(withResidual, 0);
    }
  }
}

TEST(Fp32Engine, ResidualSumsqSkipsAbsentRowsOnly) {
  // Squares are >= +0, so absent terms give the same sum as +0 entries (only the
  // all-absent case is special: +0); relative row index r - nElim picks the partial.
  std::mt19937 rng(5);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  const int rows = 23, cols = 4;
  for (int nElim : {0, 3, 4}) {
    std::vector<float> blk(std::size_t(rows) * cols);
    std::vector<std::uint8_t> pattern(blk.size(), 1);
    for (float& x : blk) x = n01(rng);
    std::vector<float> col(rows - nElim);
    for (int r = nElim; r < rows; ++r) {
      if ((r * 7) % 5 == 0) pattern[std::size_t(cols - 1) * rows + r] = 0;
      col[r - nElim] = pattern[std::size_t(cols - 1) * rows + r] ? blk[std::size_t(cols - 1) * rows + r] : 0.0f;
    }
    EXPECT_EQ(bits(residualSumsqFp32(blk.data(), pattern.data(), rows, cols, nElim)),
              bits(sumSquaresFp32(col.data(), int(col.size()))));
    EXPECT_EQ(bits(residualSumsqFp32(blk.data(), nullptr, rows, cols, nElim)),
              bits(sumSquaresFp32(blk.data() + std::size_t(cols - 1) * rows + nElim, rows - nElim)));
    EXPECT_EQ(bits(referenceDot(col, col, 8)), bits(sumSquaresFp32(col.data(), int(col.size()))));
  }
  // No residual row, or none marked: +0.
  std::vector<float> blk(6, -1.0f);
  EXPECT_EQ(bits(residualSumsqFp32(blk.data(), nullptr, 3, 2, 3)), 0u);
  std::vector<std::uint8_t> none(6, 0);
  EXPECT_EQ(bits(residualSumsqFp32(blk.data(), none.data(), 3, 2, 1)), 0u);
}

TEST(Fp32Engine, OneFlagScopeCoversTheResidual) {
  // The elimination is exact (s = 1, beta = 1/2, w = +0); only the residual's
  // squares overflow: qrBlockFp32 reports no flag, qrBlockEngineFp32 overflow and
  // inexact (the status bits stay qrBlockFp32's: the block's entries are finite).
  Fp32Order order;
  order.skip_structural_zeros = true;
  const std::vector<float> in = {1.0f, 0.0f, 0.0f, 0.0f, 2e19f, -2e19f};
  std::vector<float> a = in, b = in;
  QrBlockStatus sa, sb;
  qrBlockFp32(a.data(), 3, 2, 1, order, &sa);
  EXPECT_EQ(sa.flags & ~std::uint32_t(kFlagDenormalOperand), 0u);
  EXPECT_EQ(sa.status, 0u);
  float residual = 0.0f;
  EXPECT_EQ(qrBlockEngineFp32(b.data(), 3, 2, 1, order, &sb, nullptr, &residual), 0u);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(bits(a[i]), bits(b[i]));
  EXPECT_EQ(bits(residual), 0x7F800000u);
  EXPECT_EQ(sb.flags & ~std::uint32_t(kFlagDenormalOperand), std::uint32_t(kFlagOverflow | kFlagInexact));
  EXPECT_EQ(sb.update_macs, sa.update_macs);
  // Bad shape: nothing computed, residual +0.
  residual = 1.0f;
  EXPECT_EQ(qrBlockEngineFp32(b.data(), 3, 2, 4, order, &sb, nullptr, &residual), kFp32BadShape);
  EXPECT_EQ(bits(residual), 0u);
}

TEST(Fp32Canary, MultiplyAddIsNotFused) {
  // a*b = 1 + 2^-11 + 2^-24 rounds (tie to even) to 1 + 2^-11; adding c = -(1 + 2^-11)
  // gives 0 unfused and 2^-24 fused. Shown to fail once with -mfma -ffp-contract=fast
  // (docs/arithmetic-order.md).
  volatile float a = 1.0f + std::ldexp(1.0f, -12);
  volatile float c = -(1.0f + std::ldexp(1.0f, -11));
  EXPECT_EQ(bits(fp32Canary(a, a, c)), 0u);
  EXPECT_EQ(std::fma(double(a), double(a), double(c)), std::ldexp(1.0, -24));
  EXPECT_EQ(FLT_EVAL_METHOD, 0);
}

}  // namespace
}  // namespace fga
