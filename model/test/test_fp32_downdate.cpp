// Norm down-dating (docs/arithmetic-order.md, "Norm down-dating"): the down-dated sum
// of squares against a reduction written here, the guard's fallback to the direct
// sum, its corner cases (zero, non-finite and cancelling columns), exact power-of-two
// scaling, and accuracy against FP64 on random, ill-conditioned and LIO blocks.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "fga/dataset.hpp"
#include "fga/fp32_solver.hpp"
#include "fga/random_window.hpp"
#include "fga/solvers.hpp"
#include "fga/stream.hpp"
#include "solver_test_util.hpp"

namespace fga {
namespace {

using testutil::bits;

Fp32Order downdating(int k, bool skip) {
  Fp32Order o;
  o.reduction_width = k;
  o.skip_structural_zeros = skip;
  o.downdate_norms = true;
  return o;
}

// Sum of squares in the documented reduction order, written independently of the
// solver: term r into partial r mod K left to right, then the pairwise tree.
float referenceSumsq(const float* x, int n, int k) {
  int size = 1;
  while (size < k) size *= 2;
  std::vector<float> part(size, 0.0f);
  std::vector<bool> have(size, false);
  for (int r = 0; r < n; ++r) {
    volatile float sq = x[r] * x[r];
    const int q = r % k;
    volatile float s = part[q] + sq;
    part[q] = have[q] ? float(s) : float(sq);
    have[q] = true;
  }
  for (; size > 1; size /= 2) {
    for (int i = 0; i < size / 2; ++i) {
      volatile float s = part[2 * i] + part[2 * i + 1];
      const bool a = have[2 * i], b = have[2 * i + 1];
      part[i] = a && b ? float(s) : (a ? part[2 * i] : part[2 * i + 1]);
      have[i] = a || b;
    }
  }
  return have[0] ? part[0] : 0.0f;
}

std::vector<float> normalBlock(std::mt19937& gen, int rows, int cols) {
  std::normal_distribution<float> nd(0.0f, 1.0f);
  std::vector<float> blk(std::size_t(rows) * cols);
  for (float& v : blk) v = nd(gen);
  return blk;
}

// ||R'R - A'A||_F / (m n u ||A||_F^2), FP64 products of the FP32 values.
double gramError(const std::vector<float>& in, const std::vector<float>& out, int rows, int cols) {
  Eigen::MatrixXd a(rows, cols), q(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) {
      a(r, c) = in[std::size_t(c) * rows + r];
      q(r, c) = out[std::size_t(c) * rows + r];
    }
  const double base = double(rows) * cols * std::ldexp(1.0, -24) * a.squaredNorm();
  return (q.transpose() * q - a.transpose() * a).norm() / base;
}

// A rows x 3 block (two columns eliminated, then the rhs) whose column 1 is given.
std::vector<float> twoColumnBlock(int rows, const std::vector<float>& col1) {
  std::vector<float> blk(std::size_t(rows) * 3);
  for (int r = 0; r < rows; ++r) {
    blk[r] = 0.25f * float(r + 1) - 1.0f;
    blk[rows + r] = col1[r];
    blk[2 * rows + r] = float(r % 3) - 0.5f;
  }
  return blk;
}

TEST(Fp32Downdate, KeptSumIsTheNormBeforeLessTheNewPivotRowSquared) {
  // Column 1's s = q - y*y: q its sum of squares over rows 0 .. before reflection 0
  // (reference order), y its row-0 entry after (R_01); |R_11| = sqrt(s) bit for bit.
  std::mt19937 gen(21);
  std::normal_distribution<float> nd(0.0f, 1.0f);
  for (int k : {1, 4, 8}) {
    for (int rows : {2, 5, 12, 39}) {
      // A random column 1 nearly parallel to column 0 is guarded: draw until kept.
      std::vector<float> col1(rows), in, out;
      QrBlockStatus st;
      for (int draw = 0; draw < 20 && st.downdated_columns == 0; ++draw) {
        for (float& v : col1) v = nd(gen);
        in = twoColumnBlock(rows, col1);
        out = in;
        ASSERT_EQ(qrBlockFp32(out.data(), rows, 3, 2, downdating(k, false), &st), 0u);
        EXPECT_EQ(st.downdated_columns + st.guarded_columns, 1);
      }
      ASSERT_EQ(st.downdated_columns, 1) << "K " << k << " rows " << rows;
      const float q = referenceSumsq(col1.data(), rows, k);
      const float y = out[rows];
      volatile float yy = y * y;
      volatile float s = q - yy;
      EXPECT_EQ(bits(std::fabs(out[rows + 1])), bits(std::sqrt(float(s))))
          << "K " << k << " rows " << rows;
      // Column 0 is the direct order's: its s has no earlier column.
      std::vector<float> direct = in;
      Fp32Order plain;
      plain.reduction_width = k;
      qrBlockFp32(direct.data(), rows, 3, 2, plain);
      for (int r = 0; r < rows; ++r) EXPECT_EQ(bits(out[r]), bits(direct[r]));
    }
  }
}

TEST(Fp32Downdate, CancellationFallsBackToTheDirectSum) {
  // Column 1 nearly parallel to column 0: after reflection 0 almost all of its norm
  // sits in row 0, q - y*y cancels, the guard rejects it and the block equals the
  // direct order's bit for bit (the only down-dated candidate is column 1).
  const int rows = 12;
  std::vector<float> col1(rows);
  for (int r = 0; r < rows; ++r) col1[r] = 2.0f * (0.25f * float(r + 1) - 1.0f);
  col1[7] += 1e-3f;
  for (bool skip : {false, true}) {
    const std::vector<float> in = twoColumnBlock(rows, col1);
    std::vector<float> down = in, direct = in;
    QrBlockStatus st, ref;
    Fp32Order plain;
    plain.skip_structural_zeros = skip;
    const std::uint32_t status = qrBlockFp32(down.data(), rows, 3, 2, downdating(8, skip), &st);
    EXPECT_EQ(status, qrBlockFp32(direct.data(), rows, 3, 2, plain, &ref));
    EXPECT_EQ(st.guarded_columns, 1);
    EXPECT_EQ(st.downdated_columns, 0);
    EXPECT_EQ(st.flags, ref.flags);
    for (int i = 0; i < rows * 3; ++i) ASSERT_EQ(bits(down[i]), bits(direct[i])) << i;
  }
}

TEST(Fp32Downdate, ZeroAndNonFiniteColumnsTakeTheDirectSum) {
  // q = +0 (a zero column: still flagged rank-deficient at column 1), q = Inf and
  // q = NaN: the guard rejects every one, so status, flags and words are the direct
  // order's (and the NaN is the canonical one).
  const int rows = 6;
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<std::vector<float>> cols = {std::vector<float>(rows, 0.0f),
                                          {0.5f, 1.0f, inf, 0.0f, -2.0f, 1.0f},
                                          {0.5f, nan, 1.0f, 0.0f, -2.0f, 1.0f}};
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const std::vector<float> in = twoColumnBlock(rows, cols[c]);
    std::vector<float> down = in, direct = in;
    QrBlockStatus st, ref;
    const std::uint32_t status = qrBlockFp32(down.data(), rows, 3, 2, downdating(4, false), &st);
    Fp32Order plain;
    plain.reduction_width = 4;
    EXPECT_EQ(status, qrBlockFp32(direct.data(), rows, 3, 2, plain, &ref)) << c;
    EXPECT_EQ(st.guarded_columns, 1) << c;
    EXPECT_EQ(st.flags, ref.flags) << c;
    EXPECT_EQ(st.first_deficient_column, ref.first_deficient_column) << c;
    for (int i = 0; i < rows * 3; ++i) ASSERT_EQ(bits(down[i]), bits(direct[i])) << c << " " << i;
  }
  std::vector<float> zero = twoColumnBlock(rows, cols[0]);
  QrBlockStatus st;
  EXPECT_TRUE(qrBlockFp32(zero.data(), rows, 3, 2, downdating(4, false), &st) & kFp32RankDeficient);
  EXPECT_EQ(st.first_deficient_column, 1);
}

TEST(Fp32Downdate, RandomBlocksWithinTheRoundingBound) {
  // 39 x 31 N(0,1) blocks: every column after the first meets the guard, almost all
  // keep the down-dated s, the words differ from the direct order's (the option acts)
  // and the Gram bound of the direct order (0.01 m n u ||A||^2) holds.
  std::mt19937 gen(5);
  const int rows = 39, cols = 31;
  double worst = 0.0, worstDirect = 0.0;
  int kept = 0, guarded = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<float> in = normalBlock(gen, rows, cols);
    for (bool skip : {false, true}) {
      std::vector<float> down = in, direct = in;
      QrBlockStatus st;
      EXPECT_EQ(qrBlockFp32(down.data(), rows, cols, 30, downdating(4, skip), &st), 0u);
      Fp32Order plain;
      plain.reduction_width = 4;
      plain.skip_structural_zeros = skip;
      qrBlockFp32(direct.data(), rows, cols, 30, plain);
      EXPECT_EQ(st.downdated_columns + st.guarded_columns, 29);
      kept += st.downdated_columns;
      guarded += st.guarded_columns;
      int differ = 0;
      for (std::size_t i = 0; i < in.size(); ++i) differ += bits(down[i]) != bits(direct[i]);
      EXPECT_GT(differ, 0);
      const double e = gramError(in, down, rows, cols);
      worst = std::max(worst, e);
      worstDirect = std::max(worstDirect, gramError(in, direct, rows, cols));
      EXPECT_LT(e, 0.01);
    }
  }
  EXPECT_GT(kept, 29 * 40 * 9 / 10);
  std::cout << "[ figures  ] FP32 39x31 QR, down-dated norms: "
            << "||R'R - A'A|| / (m n u ||A||^2) worst "
            << worst << " (direct " << worstDirect << "); " << kept << " columns kept, " << guarded
            << " guarded\n";
}

TEST(Fp32Downdate, IllConditionedBlocksWithinTheRoundingBound) {
  // Condition 1e7 (singular values 1 .. 1e-7): backward stability holds with the guard.
  std::mt19937 gen(8);
  const int rows = 39, cols = 31;
  double worst = 0.0;
  int kept = 0, guarded = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const std::vector<float> in = testutil::illConditionedBlock(gen, rows, cols, 1e7);
    std::vector<float> out = in;
    QrBlockStatus st;
    qrBlockFp32(out.data(), rows, cols, 30, downdating(4, true), &st);
    kept += st.downdated_columns;
    guarded += st.guarded_columns;
    const double e = gramError(in, out, rows, cols);
    worst = std::max(worst, e);
    EXPECT_LT(e, 0.01) << trial;
  }
  std::cout << "[ figures  ] FP32 39x31 QR at condition 1e7, down-dated norms: Gram error worst "
            << worst
            << " m n u ||A||^2; " << kept << " columns kept, " << guarded << " guarded\n";
}

TEST(Fp32Downdate, PowerOfTwoScalingStaysExact) {
  // The guard compares exponents and bit patterns, so scaling by 2^e inside the
  // normal range scales every word by 2^e and keeps the same columns.
  std::mt19937 gen(9);
  const int rows = 39, cols = 31;
  const std::vector<float> base = normalBlock(gen, rows, cols);
  std::vector<float> ref = base;
  QrBlockStatus st0;
  qrBlockFp32(ref.data(), rows, cols, 30, downdating(4, true), &st0);
  for (int e : {-40, -20, -1, 1, 20, 40}) {
    std::vector<float> blk = base;
    for (float& x : blk) x = std::ldexp(x, e);
    QrBlockStatus st;
    EXPECT_EQ(qrBlockFp32(blk.data(), rows, cols, 30, downdating(4, true), &st), 0u);
    EXPECT_EQ(st.downdated_columns, st0.downdated_columns) << e;
    for (int i = 0; i < rows * cols; ++i)
      ASSERT_EQ(bits(blk[i]), bits(std::ldexp(ref[i], e))) << e << " " << i;
  }
}

TEST(Fp32Downdate, ChainAgreesWithFp64) {
  // 30-keyframe random windows (one damped) and linearized LIO windows in the
  // accelerator's order with down-dating: the bounds of the direct order hold.
  Fp32Order order = acceleratorOrder();
  order.downdate_norms = true;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    RandomWindowOptions o;
    o.keyframes = 30;
    o.seed = seed;
    o.lambda = seed == 5 ? 0.1 : 0.0;
    const LinearWindow w = makeRandomWindow(o);
    const LinearSolution ref = solveChainSerial(w);
    const Fp32Solution f = solveChainFp32(w, order);
    EXPECT_EQ(f.status, 0u);
    EXPECT_GT(f.downdated_columns, 0);
    const LinearSolution got = toLinearSolution(f);
    double num = 0.0, den = 0.0;
    for (int j = 0; j < o.keyframes; ++j) {
      num += (got.delta[j] - ref.delta[j]).squaredNorm();
      den += ref.delta[j].squaredNorm();
    }
    EXPECT_LT(std::sqrt(num / den), 1e-5) << seed;
  }
  for (const char* name : {"walking", "park", "kitti-gps"}) {
    const LinearWindow w = testutil::deadReckoningWindow(name, 30, 3);
    const LinearSolution ref = solveChainSerial(w);
    Fp32Order directOrder = acceleratorOrder();
    directOrder.downdate_norms = false;
    const Fp32Solution plain = solveChainFp32(w, directOrder);
    const LinearSolution direct = toLinearSolution(plain);
    const Fp32Solution f = solveChainFp32(w, order);
    const LinearSolution got = toLinearSolution(f);
    double maxDiff = 0.0, maxDirect = 0.0, maxRef = 0.0;
    for (std::size_t j = 0; j < ref.delta.size(); ++j) {
      maxDiff = std::max(maxDiff, (got.delta[j] - ref.delta[j]).cwiseAbs().maxCoeff());
      maxDirect = std::max(maxDirect, (direct.delta[j] - ref.delta[j]).cwiseAbs().maxCoeff());
      maxRef = std::max(maxRef, ref.delta[j].cwiseAbs().maxCoeff());
    }
    std::cout << "[ figures  ] " << name << " 30 keyframes, down-dated norms: "
              << "max |delta32 - delta64| "
              << maxDiff << " (direct order " << maxDirect << ", max |delta| " << maxRef << "); "
              << f.downdated_columns << " columns kept, " << f.guarded_columns << " guarded\n";
    EXPECT_EQ(f.status, plain.status) << name;
    EXPECT_LT(maxDiff, 1e-3 * maxRef) << name;
  }
}

}  // namespace
}  // namespace fga
