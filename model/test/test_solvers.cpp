// FP64 solvers: chain forms against the dense QR, parallel and incremental against
// serial, Householder identities, multiply-add counts (SPEC sections 3 and 8).

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>

#include "fga/dataset.hpp"
#include "fga/random_window.hpp"
#include "fga/solvers.hpp"

namespace fga {
namespace {

Eigen::VectorXd stacked(const LinearSolution& s) {
  Eigen::VectorXd v(kStateDim * s.delta.size());
  for (std::size_t j = 0; j < s.delta.size(); ++j) v.segment<kStateDim>(kStateDim * j) = s.delta[j];
  return v;
}

double relativeDiff(const LinearSolution& a, const LinearSolution& b) {
  return (stacked(a) - stacked(b)).norm() / stacked(b).norm();
}

LinearWindow window(int keyframes, std::uint64_t seed, int gpsEvery = 1, double lambda = 0.0) {
  RandomWindowOptions o;
  o.keyframes = keyframes;
  o.seed = seed;
  o.gps_every = gpsEvery;
  o.lambda = lambda;
  return makeRandomWindow(o);
}

// The same graph one keyframe shorter: x_{N-1} and the factors that reach it removed.
LinearWindow dropNewest(const LinearWindow& w) {
  LinearWindow out;
  out.keyframes = w.keyframes - 1;
  for (const FactorBlock& f : w.factors)
    if (f.var < out.keyframes && !(f.binary() && f.var + 1 >= out.keyframes)) out.factors.push_back(f);
  return out;
}

// Rows of R, T, d normalized to a non-negative diagonal (the forms may differ in row signs).
Eigen::MatrixXd normalizedConditional(const Conditional& c) {
  Eigen::MatrixXd m(kStateDim, 2 * kStateDim + 1);
  m << c.R, c.T, c.d;
  for (int r = 0; r < kStateDim; ++r)
    if (c.R(r, r) < 0) m.row(r) *= -1.0;
  return m;
}

TEST(Householder, PreservesGramMatrixAndIsTriangular) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(39, 31);
  const Eigen::MatrixXd gram = a.transpose() * a;
  MacCount macs;
  Eigen::MatrixXd q = a;
  EXPECT_EQ(householderQr(q, 30, &macs), 0);
  // Q'A keeps A'A (Q orthogonal); R's lower part exactly zero.
  EXPECT_LT((q.transpose() * q - gram).norm() / gram.norm(), 1e-14);
  for (int c = 0; c < 30; ++c)
    for (int r = c + 1; r < 39; ++r) EXPECT_EQ(q(r, c), 0.0);
  // SPEC section 8: a 39x31 block, 30 columns eliminated: 27,280 Update multiply-adds.
  EXPECT_EQ(macs.update, 27280);
  EXPECT_EQ(macs.evaluate, 735);
}

TEST(Householder, SignRuleAndZeroColumn) {
  Eigen::MatrixXd a(3, 2);
  a << -0.0, 1.0, 3.0, 2.0, 4.0, 5.0;
  householderQr(a, 1);
  EXPECT_EQ(a(0, 0), 5.0);  // x_0 = -0: sigma = -1, alpha = +5
  Eigen::MatrixXd b(3, 2);
  b << 0.0, 1.0, 3.0, 2.0, 4.0, 5.0;
  householderQr(b, 1);
  EXPECT_EQ(b(0, 0), -5.0);  // x_0 = +0: sigma = +1, alpha = -5
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(3, 2);
  z(0, 1) = 1.0;
  EXPECT_EQ(householderQr(z, 1), 1);
  EXPECT_EQ(z(0, 1), 1.0);
}

TEST(ChainSolvers, MatchDense) {
  struct Case {
    int keyframes, gpsEvery;
    double lambda;
  };
  for (const Case& c : {Case{1, 1, 0.0}, Case{2, 1, 0.0}, Case{10, 1, 0.0}, Case{12, 3, 0.0},
                        Case{9, 0, 0.0}, Case{10, 1, 0.5}, Case{7, 2, 1e-3}}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const LinearWindow w = window(c.keyframes, seed, c.gpsEvery, c.lambda);
      const LinearSolution dense = solveDense(w);
      const LinearSolution serial = solveChainSerial(w);
      const LinearSolution paper = solveChainPaper(w);
      const LinearSolution parallel = solveChainParallel(w);
      SCOPED_TRACE("keyframes " + std::to_string(c.keyframes) + " seed " + std::to_string(seed));
      EXPECT_LT(relativeDiff(serial, dense), 1e-9);
      EXPECT_LT(relativeDiff(paper, dense), 1e-9);
      EXPECT_LT(relativeDiff(parallel, dense), 1e-9);
      EXPECT_LT(relativeDiff(parallel, serial), 1e-9);
      // The residual left after elimination is min ||A delta - b||.
      EXPECT_NEAR(serial.residual_norm, dense.residual_norm, 1e-9 * dense.residual_norm + 1e-12);
      EXPECT_NEAR(paper.residual_norm, dense.residual_norm, 1e-9 * dense.residual_norm + 1e-12);
      EXPECT_NEAR(parallel.residual_norm, dense.residual_norm, 1e-9 * dense.residual_norm + 1e-12);
      ASSERT_EQ(serial.conditionals.size(), std::size_t(c.keyframes));
      ASSERT_EQ(paper.conditionals.size(), std::size_t(c.keyframes));
      // Both forms give the same conditionals up to row signs and rounding.
      for (int j = 0; j < c.keyframes; ++j) {
        const Eigen::MatrixXd a = normalizedConditional(serial.conditionals[j]);
        const Eigen::MatrixXd b = normalizedConditional(paper.conditionals[j]);
        EXPECT_LT((a - b).norm(), 1e-10 * b.norm()) << "keyframe " << j;
      }
    }
  }
}

TEST(ChainSolvers, MatchDenseOnLioWindows) {
  for (const char* name : {"walking", "park"}) {
    DatasetOptions o;
    o.dataset = name;
    o.keyframes = 20;
    o.seed = 6;
    const Problem p = makeDataset(o);
    FactorGraph g(p);
    addAllIntervals(g);
    const std::vector<State> x = deadReckoning(g);
    for (double lambda : {0.0, 1e-3}) {
      const LinearWindow w = linearizeWindow(g, WindowSpec{0, p.keyframes(), nullptr}, x, lambda);
      const LinearSolution dense = solveDense(w);
      SCOPED_TRACE(std::string(name) + " lambda " + std::to_string(lambda));
      EXPECT_LT(relativeDiff(solveChainSerial(w), dense), 1e-9);
      EXPECT_LT(relativeDiff(solveChainPaper(w), dense), 1e-9);
      EXPECT_LT(relativeDiff(solveChainParallel(w), dense), 1e-9);
      EXPECT_NEAR(solveChainSerial(w).residual_norm, dense.residual_norm, 1e-9 * dense.residual_norm);
    }
  }
}

TEST(ChainSolvers, ConditionalsReproduceTheNormalEquations) {
  // Stacking every conditional and the residual gives R'R = A'A of the whole window.
  const LinearWindow w = window(6, 11);
  const LinearSolution s = solveChainSerial(w);
  const int n = w.keyframes * kStateDim;
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < w.keyframes; ++j) {
    r.block(j * kStateDim, j * kStateDim, kStateDim, kStateDim) = s.conditionals[j].R;
    if (j + 1 < w.keyframes)
      r.block(j * kStateDim, (j + 1) * kStateDim, kStateDim, kStateDim) = s.conditionals[j].T;
  }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(0, n);
  for (const FactorBlock& f : w.factors) {
    Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(f.A.rows(), n);
    rows.middleCols(f.var * kStateDim, f.A.cols()) = f.A;
    Eigen::MatrixXd grown(a.rows() + rows.rows(), n);
    grown << a, rows;
    a = grown;
  }
  const Eigen::MatrixXd gram = a.transpose() * a;
  EXPECT_LT((r.transpose() * r - gram).norm() / gram.norm(), 1e-13);
  for (int j = 0; j < w.keyframes; ++j)
    EXPECT_TRUE(s.conditionals[j].R.isUpperTriangular(0.0)) << j;
}

TEST(ChainSolvers, IncrementalMatchesSerialOnTheNewest) {
  const LinearWindow full = window(14, 5, 2, 0.0);
  // Grow the window one keyframe at a time: batch at 4, incremental after.
  std::vector<LinearWindow> prefixes{full};
  while (prefixes.back().keyframes > 4) prefixes.push_back(dropNewest(prefixes.back()));
  IncrementalState state;
  LinearSolution prev = solveChainBatch(prefixes.back(), state);
  EXPECT_LT(relativeDiff(prev, solveChainSerial(prefixes.back())), 1e-12);
  for (int i = int(prefixes.size()) - 2; i >= 0; --i) {
    const LinearWindow& w = prefixes[i];
    const LinearSolution inc = solveChainIncremental(w, state);
    const LinearSolution ref = solveChainSerial(w);
    const int n = w.keyframes;
    ASSERT_EQ(inc.delta.size(), std::size_t(n));
    // The three newest at the same linearization point: as serial.
    for (int j = n - 3; j < n; ++j)
      EXPECT_LT((inc.delta[j] - ref.delta[j]).norm(), 1e-9 * ref.delta[j].norm()) << n << " " << j;
    // Older delta frozen at what the previous step gave them.
    for (int j = 0; j < n - 3; ++j) EXPECT_EQ(inc.delta[j], prev.delta[j]) << n << " " << j;
    // Conditionals of the re-eliminated part equal serial's (same operations).
    for (int j = n - 3; j < n; ++j)
      EXPECT_LT((inc.conditionals[j].R - ref.conditionals[j].R).norm(), 1e-12 * ref.conditionals[j].R.norm());
    EXPECT_NEAR(inc.residual_norm, ref.residual_norm, 1e-9 * ref.residual_norm);
    // Three steps of work, not N.
    EXPECT_LT(inc.update_macs, ref.update_macs);
    prev = inc;
  }
}

TEST(ChainSolvers, IncrementalFallsBackToBatch) {
  IncrementalState state;
  const LinearWindow w = window(8, 9);
  const LinearSolution a = solveChainIncremental(w, state);
  EXPECT_LT(relativeDiff(a, solveChainSerial(w)), 1e-12);
  EXPECT_EQ(state.keyframes, 8);
}

// SPEC section 3's table: dense count, undamped, GPS on every keyframe.
TEST(ChainSolvers, MultiplyAddCountsMatchSpecTable) {
  struct Row {
    int keyframes;
    double paperM, compressedM;
  };
  for (const Row& row : {Row{10, 0.46, 0.26}, Row{30, 3.32, 0.82}, Row{60, 12.4, 1.66}}) {
    const LinearWindow w = window(row.keyframes, 3);
    const LinearSolution serial = solveChainSerial(w);
    const LinearSolution paper = solveChainPaper(w);
    const double s = double(serial.update_macs + serial.evaluate_macs);
    const double p = double(paper.update_macs + paper.evaluate_macs);
    std::cout << "[ figures  ] " << row.keyframes << " keyframes: compressed " << serial.update_macs
              << " update + " << serial.evaluate_macs << " evaluate = " << s / 1e6 << " M; paper "
              << paper.update_macs << " + " << paper.evaluate_macs << " = " << p / 1e6 << " M\n";
    EXPECT_NEAR(s / 1e6, row.compressedM, 0.006);
    EXPECT_NEAR(p / 1e6, row.paperM, row.paperM * 0.006);
    // Closed form of the compressed count: (N-1) 39x31 steps + one 18x16 last step.
    EXPECT_EQ(serial.update_macs, (row.keyframes - 1) * 27280LL + 3200);
    EXPECT_EQ(serial.evaluate_macs, (row.keyframes - 1) * 735LL + 165);
  }
}

TEST(ChainSolvers, MultiplyAddsWithZeroSkipping) {
  // A dense pattern skips nothing: the dense count.
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> dense(39, 31);
  dense.setConstant(true);
  const MacCount all = householderMacsSkippingZeros(dense, 30);
  EXPECT_EQ(all.update, 27280);
  EXPECT_EQ(all.evaluate, 735);
  // A diagonal block: nothing to reflect against, no update at all.
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> diag(5, 6);
  diag.setConstant(false);
  for (int i = 0; i < 5; ++i) diag(i, i) = true;
  EXPECT_EQ(householderMacsSkippingZeros(diag, 5).update, 0);
  for (int keyframes : {10, 30}) {
    const LinearWindow w = window(keyframes, 3);
    const MacCount skip = chainMacsSkippingZeros(w);
    const LinearSolution serial = solveChainSerial(w);
    std::cout << "[ figures  ] " << keyframes << " keyframes, tau compressed, structural zeros skipped: "
              << skip.update << " update + " << skip.evaluate << " evaluate (dense: "
              << serial.update_macs << " + " << serial.evaluate_macs << ")\n";
    EXPECT_LT(skip.update, serial.update_macs);
    EXPECT_GT(skip.update, serial.update_macs / 3);
  }
  // One inner LIO step (tau + GPS + LiDAR + IMU + bias = 39 x 31): the difference
  // between windows of 30 and 29 keyframes.
  const MacCount k30 = chainMacsSkippingZeros(window(30, 3));
  const MacCount k29 = chainMacsSkippingZeros(dropNewest(window(30, 3)));
  std::cout << "[ figures  ] one inner 39x31 step with structural zeros skipped: "
            << k30.update - k29.update << " update (dense 27280)\n";
  const auto parallel = solveChainParallel(window(30, 3));
  std::cout << "[ figures  ] 30 keyframes, parallel (both engines): " << parallel.update_macs << " update + "
            << parallel.evaluate_macs << " evaluate; 16 dependent blocks instead of 30\n";
}

TEST(ChainSolvers, TimingPerThirtyKeyframeWindow) {
  const LinearWindow w = window(30, 4);
  auto time = [&w](LinearSolution (*solve)(const LinearWindow&), int reps) {
    const auto t0 = std::chrono::steady_clock::now();
    double sink = 0.0;
    for (int i = 0; i < reps; ++i) sink += solve(w).residual_norm;
    const auto t1 = std::chrono::steady_clock::now();
    EXPECT_GT(sink, 0.0);
    return std::chrono::duration<double, std::micro>(t1 - t0).count() / reps;
  };
  const double serial = time(solveChainSerial, 50);
  const double parallel = time(solveChainParallel, 50);
  const double paper = time(solveChainPaper, 20);
  const double dense = time(solveDense, 3);
  std::cout << "[ figures  ] 30-keyframe window, FP64 solve time (us): serial " << serial
            << ", parallel (both engines on one core) " << parallel << ", paper form " << paper
            << ", dense " << dense << "\n";
  RecordProperty("serial_us", std::to_string(serial));
}

}  // namespace
}  // namespace fga
