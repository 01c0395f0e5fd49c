#pragma once
// Gauss-Newton / Levenberg-Marquardt over one window and a fixed-lag smoother over a
// whole run (SPEC section 3). The linear solver is a parameter, so the RTL (or the
// FP32 model) can stand in for the FP64 solvers.

#include <functional>
#include <vector>

#include "fga/graph.hpp"
#include "fga/solvers.hpp"

namespace fga {

using LinearSolver = std::function<LinearSolution(const LinearWindow&)>;

// Defaults are GTSAM's LevenbergMarquardtParams: lambda 1e-5, factor 10, bounds
// [0, 1e5], minModelFidelity 1e-3, relative / absolute error tolerance 1e-5,
// diagonalDamping = false (damping rows sqrt(lambda) * I), fixed lambda factor.
struct LmParams {
  bool gauss_newton = false;
  double lambda_initial = 1e-5;
  double lambda_factor = 10.0;
  double lambda_lower = 0.0;
  double lambda_upper = 1e5;
  double min_model_fidelity = 1e-3;
  double relative_tol = 1e-5;
  double absolute_tol = 1e-5;
  double delta_tol = 1e-9;  // also stop when max |delta| falls below this (not in GTSAM)
  // Also (not in GTSAM): a rejected trial whose predicted decrease is below the
  // tolerances ends the optimization as converged instead of raising lambda further.
  int max_iterations = 100;
};

struct OptimizeStats {
  int iterations = 0;     // linearizations (outer iterations)
  int linear_solves = 0;  // includes rejected LM trials
  int rejected = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double last_lambda = 0.0;
  bool converged = false;
  std::vector<double> solve_us;  // wall time of each linear solve
  // Predicted (linearized) and actual cost decrease of each accepted step.
  std::vector<double> predicted_decrease, actual_decrease;
};

// Inserts a damping block sqrt(lambda) * I after each keyframe's factors (chain order).
LinearWindow addDamping(const LinearWindow& window, double lambda);

// Optimizes the states x[first .. first+count) of the window in place.
OptimizeStats optimizeWindow(const FactorGraph& graph, const WindowSpec& window,
                             std::vector<State>& x, const LinearSolver& solver,
                             const LmParams& params = LmParams());

struct SmootherOptions {
  int window = 30;
  LmParams lm;
  // The paper's schedule: batch (whole window) at steps 5, 15, 25 and every 10 after,
  // incremental between (only the three newest keyframes move, from the tau of the
  // older part at their current estimates). false: batch at every step.
  bool paper_schedule = false;
  int incremental_size = 3;
  // Compare solveChainSerial with solveDense on the first linearization of the first
  // full window (or of the largest window reached).
  bool compare_chain_dense = true;
};

struct SmootherResult {
  std::vector<State> estimate;  // per keyframe: its value when it left the window (smoothed)
  std::vector<State> online;    // per keyframe: its value right after the step that added it
  // per keyframe i: the value of x_{i+1} when x_i left the window (the pair estimated
  // together; the last window's pairs take their final values)
  std::vector<State> next_at_marginalization;
  int steps = 0;
  int batch_steps = 0;
  int incremental_steps = 0;
  long long iterations = 0;
  long long linear_solves = 0;
  std::vector<double> solve_us;
  std::vector<int> iterations_per_step;
  double chain_vs_dense_max_abs = -1.0;  // -1: not computed
  // On the same first full-window linearization: the FP32 chain solver against the
  // FP64 serial one (max |delta| difference, and relative to max |delta|), and the
  // multiply-adds of one solve in the tau-compressed and the paper's growing form.
  double fp32_vs_fp64_max_abs = -1.0;
  double fp32_vs_fp64_max_rel = -1.0;
  long long macs_compressed_update = 0, macs_compressed_evaluate = 0;
  long long macs_paper_update = 0, macs_paper_evaluate = 0;
  int compared_window = 0;
  int marginalized = 0;
};

class FixedLagSmoother {
 public:
  FixedLagSmoother(const Problem& problem, LinearSolver solver, SmootherOptions options);
  // progress(step, total) is called after every step.
  SmootherResult run(const std::function<void(int, int)>& progress = {});

 private:
  const Problem& problem_;
  LinearSolver solver_;
  SmootherOptions options_;
};

bool isBatchStep(int step);

}  // namespace fga
