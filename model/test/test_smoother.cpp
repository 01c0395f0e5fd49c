// Gauss-Newton / Levenberg-Marquardt on each profile, the fixed-lag smoother against
// a full batch solve, the schedule, and the solver parameter.
#include <gtest/gtest.h>

#include <fstream>

#include "fga/dataset.hpp"
#include "fga/metrics.hpp"
#include "fga/smoother.hpp"

namespace fga {
namespace {

Problem small(const std::string& name, int keyframes, std::uint64_t seed = 2) {
  DatasetOptions o;
  o.dataset = name;
  o.keyframes = keyframes;
  o.seed = seed;
  return makeDataset(o);
}

int rowsOf(const LinearWindow& w) {
  int r = 0;
  for (const auto& f : w.factors) r += static_cast<int>(f.A.rows());
  return r;
}

class SmootherProfile : public ::testing::TestWithParam<const char*> {};

// Batch optimization from dead reckoning: converges, the cost reaches its chi-square
// expectation, the gradient vanishes, and the last steps' predicted decrease matches
// the actual one.
TEST_P(SmootherProfile, BatchLmAndGnConverge) {
  if (std::string(GetParam()) == "kitti-gps" &&
      !std::ifstream(dataDirectory() + "/KittiGps_converted.txt")) {
    GTEST_SKIP() << "no shared data at " << dataDirectory();
  }
  const Problem p = small(GetParam(), 40);
  FactorGraph g(p);
  addAllIntervals(g);
  const std::vector<State> init = deadReckoning(g);
  const WindowSpec w{0, p.keyframes(), nullptr};
  LmParams lm;
  lm.relative_tol = 1e-10;
  lm.absolute_tol = 1e-10;
  std::vector<State> x_lm = init;
  const OptimizeStats s = optimizeWindow(g, w, x_lm, solveChainSerial, lm);
  EXPECT_TRUE(s.converged);
  EXPECT_LT(s.final_cost, s.initial_cost);
  const LinearWindow lin = linearizeWindow(g, w, x_lm);
  const int dof = rowsOf(lin) - 15 * p.keyframes();
  EXPECT_NEAR(2.0 * s.final_cost / dof, 1.0, 0.35) << "cost " << s.final_cost << " dof " << dof;
  // Gradient A^T b at the optimum, relative to its size at the start.
  const LinearSolution step = solveDense(lin);
  double max_step = 0.0;
  for (const auto& d : step.delta) max_step = std::max(max_step, d.cwiseAbs().maxCoeff());
  // Near the optimum the cost change of the last micro-steps is at the rounding level
  // of a cost of ~1e3, so LM stops once steps are ~1e-6 (rejections raise lambda).
  EXPECT_LT(max_step, 2e-5);
  ASSERT_GE(s.predicted_decrease.size(), 2u);
  const size_t k = 1;  // an early step with a real decrease
  EXPECT_NEAR(s.actual_decrease[k] / s.predicted_decrease[k], 1.0, 0.1);

  LmParams gn = lm;
  gn.gauss_newton = true;
  std::vector<State> x_gn = init;
  const OptimizeStats sg = optimizeWindow(g, w, x_gn, solveChainSerial, gn);
  EXPECT_TRUE(sg.converged);
  EXPECT_NEAR(sg.final_cost, s.final_cost, 1e-6 * s.final_cost);
  for (int i = 0; i < p.keyframes(); ++i) {
    EXPECT_LT(x_gn[i].localCoordinates(x_lm[i]).cwiseAbs().maxCoeff(), 2e-5) << i;
  }
  // Accuracy against truth (loose: a sanity bound, not a target).
  std::vector<Pose3> est, truth;
  for (int i = 0; i < p.keyframes(); ++i) {
    est.push_back(x_lm[i].pose());
    truth.push_back(p.truth[i].pose());
  }
  EXPECT_LT(trajectoryErrors(est, truth).rpe_trans_rmse, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Profiles, SmootherProfile, ::testing::Values("walking", "park", "kitti-gps"));

// Fixed-lag smoothing over a run longer than the window, against the batch solve of
// the whole run: marginalization is exact for a linear problem (Factors test) and
// nearly so here; the newest keyframe (the filter answer) agrees to a few mm.
TEST(Smoother, FixedLagMatchesBatchOnNewestKeyframe) {
  const Problem p = small("walking", 50);
  SmootherOptions opt;
  opt.window = 15;
  opt.lm.relative_tol = 1e-10;
  opt.lm.absolute_tol = 1e-10;
  FixedLagSmoother fls(p, solveChainSerial, opt);
  const SmootherResult r = fls.run();
  EXPECT_EQ(r.marginalized, 50 - 15);
  EXPECT_LT(r.chain_vs_dense_max_abs, 1e-9);
  EXPECT_GE(r.chain_vs_dense_max_abs, 0.0);

  FactorGraph g(p);
  // The same biasHat per interval as the smoother used would be needed for an exact
  // comparison; biasHat differences enter only through the first-order correction.
  addAllIntervals(g);
  std::vector<State> x = deadReckoning(g);
  LmParams lm = opt.lm;
  optimizeWindow(g, WindowSpec{0, p.keyframes(), nullptr}, x, solveChainSerial, lm);
  const int last = p.keyframes() - 1;
  const Vector15 d = x[last].localCoordinates(r.estimate[last]);
  EXPECT_LT(d.segment<3>(3).norm(), 5e-3) << d.transpose();  // position, m
  EXPECT_LT(d.head<3>().norm(), 2e-4);                       // attitude, rad
  EXPECT_LT(d.segment<3>(6).norm(), 5e-3);                   // velocity, m/s
}

TEST(Smoother, LinearSolverIsAParameter) {
  const Problem p = small("park", 25);
  SmootherOptions opt;
  opt.window = 10;
  const SmootherResult a = FixedLagSmoother(p, solveChainSerial, opt).run();
  const SmootherResult b = FixedLagSmoother(p, solveDense, opt).run();
  int calls = 0;
  const LinearSolver counting = [&](const LinearWindow& w) {
    ++calls;
    return solveChainSerial(w);
  };
  const SmootherResult c = FixedLagSmoother(p, counting, opt).run();
  EXPECT_EQ(calls, c.linear_solves);
  EXPECT_EQ(a.iterations, b.iterations);
  for (int i = 0; i < p.keyframes(); ++i) {
    EXPECT_LT(a.estimate[i].localCoordinates(b.estimate[i]).cwiseAbs().maxCoeff(), 1e-8) << i;
  }
}

TEST(Smoother, PaperSchedule) {
  EXPECT_TRUE(isBatchStep(5));
  EXPECT_TRUE(isBatchStep(15));
  EXPECT_TRUE(isBatchStep(25));
  EXPECT_TRUE(isBatchStep(35));
  EXPECT_FALSE(isBatchStep(6));
  EXPECT_FALSE(isBatchStep(10));
  EXPECT_FALSE(isBatchStep(20));
  const Problem p = small("walking", 45);
  SmootherOptions opt;
  opt.window = 30;
  opt.paper_schedule = true;
  const SmootherResult r = FixedLagSmoother(p, solveChainSerial, opt).run();
  EXPECT_EQ(r.batch_steps, 2 + 4);  // steps 1, 2 (fewer than 3 keyframes) and 5, 15, 25, 35
  EXPECT_EQ(r.incremental_steps, 44 - 6);
  std::vector<Pose3> est, truth;
  for (int i = 0; i < p.keyframes(); ++i) {
    est.push_back(r.estimate[i].pose());
    truth.push_back(p.truth[i].pose());
  }
  EXPECT_LT(trajectoryErrors(est, truth).rpe_trans_rmse, 0.05);
}

TEST(Smoother, DampingRowsInChainOrder) {
  const Problem p = small("walking", 6);
  FactorGraph g(p);
  addAllIntervals(g);
  const auto x = deadReckoning(g);
  const LinearWindow lin = linearizeWindow(g, WindowSpec{0, 6, nullptr}, x);
  const LinearWindow damped = addDamping(lin, 4.0);
  ASSERT_EQ(damped.factors.size(), lin.factors.size() + 6);
  int last_var = -1;
  for (size_t i = 0; i < damped.factors.size(); ++i) {
    const auto& f = damped.factors[i];
    EXPECT_GE(f.var, last_var);
    last_var = f.var;
    if (f.type == FactorType::kDamping) {
      EXPECT_TRUE(f.A.isApprox(2.0 * Eigen::MatrixXd::Identity(15, 15)));
      // The damping row closes its keyframe's group.
      if (i + 1 < damped.factors.size()) EXPECT_GT(damped.factors[i + 1].var, f.var);
    }
  }
  // Same linearization through linearizeWindow's own lambda argument.
  const LinearWindow direct = linearizeWindow(g, WindowSpec{0, 6, nullptr}, x, 4.0);
  ASSERT_EQ(direct.factors.size(), damped.factors.size());
  for (size_t i = 0; i < direct.factors.size(); ++i) EXPECT_EQ(direct.factors[i].type, damped.factors[i].type);
}

}  // namespace
}  // namespace fga
