// GN / LM and the fixed-lag smoother (see fga/smoother.hpp).
#include "fga/smoother.hpp"

#include "fga/fp32_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

namespace fga {
namespace {

double squaredNorm(const LinearWindow& w) {
  double s = 0.0;
  for (const FactorBlock& f : w.factors) s += f.b.squaredNorm();
  return s;
}

}  // namespace

LinearWindow addDamping(const LinearWindow& window, double lambda) {
  LinearWindow out;
  out.keyframes = window.keyframes;
  out.factors.reserve(window.factors.size() + window.keyframes);
  size_t k = 0;
  for (int j = 0; j < window.keyframes; ++j) {
    while (k < window.factors.size() && window.factors[k].var <= j) out.factors.push_back(window.factors[k++]);
    out.factors.push_back(dampingBlock(lambda, j));
  }
  while (k < window.factors.size()) out.factors.push_back(window.factors[k++]);
  return out;
}

OptimizeStats optimizeWindow(const FactorGraph& graph, const WindowSpec& w, std::vector<State>& x,
                             const LinearSolver& solver, const LmParams& p) {
  OptimizeStats st;
  double cost = windowCost(graph, w, x);
  st.initial_cost = cost;
  double lambda = p.lambda_initial;
  std::vector<State> trial(x);
  for (int iter = 0; iter < p.max_iterations; ++iter) {
    const LinearWindow lin = linearizeWindow(graph, w, x, 0.0);
    const double lin_cost0 = 0.5 * squaredNorm(lin);
    ++st.iterations;
    bool accepted = false, stop = false;
    double new_cost = cost, max_delta = 0.0;
    while (true) {
      const LinearWindow system = p.gauss_newton ? lin : addDamping(lin, lambda);
      const auto t0 = std::chrono::steady_clock::now();
      const LinearSolution sol = solver(system);
      const auto t1 = std::chrono::steady_clock::now();
      st.solve_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      ++st.linear_solves;
      max_delta = 0.0;
      for (int j = 0; j < w.count; ++j) {
        trial[w.first + j] = x[w.first + j].retract(sol.delta[j]);
        max_delta = std::max(max_delta, sol.delta[j].cwiseAbs().maxCoeff());
      }
      new_cost = windowCost(graph, w, trial);
      const double predicted = lin_cost0 - linearCost(lin, sol.delta);
      const double actual = cost - new_cost;
      if (p.gauss_newton) {
        accepted = std::isfinite(new_cost);
        if (!accepted) stop = true;
      } else {
        const double fidelity = predicted > 0.0 ? actual / predicted : -1.0;
        accepted = std::isfinite(new_cost) && predicted >= 0.0 && fidelity >= p.min_model_fidelity;
        // A rejected step whose predicted decrease is already below the convergence
        // tolerances ends the loop as converged: nothing measurable is left to gain
        // (GTSAM would keep raising lambda up to its bound first).
        if (!accepted && predicted <= std::max(p.absolute_tol, p.relative_tol * cost)) stop = true;
      }
      if (accepted) {
        st.predicted_decrease.push_back(predicted);
        st.actual_decrease.push_back(actual);
        for (int j = 0; j < w.count; ++j) x[w.first + j] = trial[w.first + j];
        if (!p.gauss_newton) lambda = std::max(p.lambda_lower, lambda / p.lambda_factor);
        break;
      }
      if (stop) break;
      ++st.rejected;
      lambda *= p.lambda_factor;
      if (lambda > p.lambda_upper) {
        stop = true;
        break;
      }
    }
    st.last_lambda = lambda;
    if (!accepted) {
      st.converged = stop;
      break;
    }
    const double decrease = cost - new_cost;
    cost = new_cost;
    if ((decrease >= 0.0 && (decrease <= p.absolute_tol || decrease <= p.relative_tol * (cost + decrease))) ||
        max_delta < p.delta_tol) {
      st.converged = true;
      break;
    }
  }
  st.final_cost = cost;
  return st;
}

bool isBatchStep(int step) { return step == 5 || (step >= 15 && (step - 5) % 10 == 0); }

FixedLagSmoother::FixedLagSmoother(const Problem& problem, LinearSolver solver, SmootherOptions options)
    : problem_(problem), solver_(std::move(solver)), options_(std::move(options)) {}

SmootherResult FixedLagSmoother::run(const std::function<void(int, int)>& progress) {
  const int n = problem_.keyframes();
  SmootherResult res;
  res.estimate.resize(n);
  res.online.resize(n);
  res.next_at_marginalization.resize(n);
  FactorGraph graph(problem_);
  std::vector<State> x(n);
  x[0] = problem_.prior;
  res.online[0] = x[0];
  std::optional<LinearPriorFactor> lp;
  int first = 0;
  const int window = std::max(2, options_.window);
  const int compare_size = std::min(window, n);

  for (int k = 1; k < n; ++k) {
    // New keyframe: its factors (preintegrated with the current bias estimate) and an
    // initial value by IMU dead reckoning.
    graph.addInterval(k - 1, x[k - 1].bias_acc, x[k - 1].bias_gyro);
    x[k] = imuPredict(graph.imu(k - 1).pim, x[k - 1]);
    // Marginalize the oldest keyframes beyond the window.
    while (k - first + 1 > window) {
      const WindowSpec old{first, k - first, lp ? &*lp : nullptr};
      LinearPriorFactor tau = marginalizeFirst(graph, old, x);
      res.estimate[first] = x[first];
      res.next_at_marginalization[first] = x[first + 1];
      lp = std::move(tau);
      ++first;
      ++res.marginalized;
    }
    const WindowSpec spec{first, k - first + 1, lp ? &*lp : nullptr};
    if (options_.compare_chain_dense && res.chain_vs_dense_max_abs < 0.0 && spec.count == compare_size) {
      const LinearWindow lin = linearizeWindow(graph, spec, x, 0.0);
      const LinearSolution a = solveChainSerial(lin), b = solveDense(lin);
      const LinearSolution paper = solveChainPaper(lin);
      const LinearSolution f32 = toLinearSolution(solveChainFp32(lin));
      double m = 0.0, m32 = 0.0, scale = 0.0;
      for (int j = 0; j < spec.count; ++j) {
        m = std::max(m, (a.delta[j] - b.delta[j]).cwiseAbs().maxCoeff());
        m32 = std::max(m32, (a.delta[j] - f32.delta[j]).cwiseAbs().maxCoeff());
        scale = std::max(scale, a.delta[j].cwiseAbs().maxCoeff());
      }
      res.chain_vs_dense_max_abs = m;
      res.fp32_vs_fp64_max_abs = m32;
      res.fp32_vs_fp64_max_rel = scale > 0.0 ? m32 / scale : 0.0;
      res.macs_compressed_update = a.update_macs;
      res.macs_compressed_evaluate = a.evaluate_macs;
      res.macs_paper_update = paper.update_macs;
      res.macs_paper_evaluate = paper.evaluate_macs;
      res.compared_window = spec.count;
    }
    OptimizeStats st;
    const bool batch = !options_.paper_schedule || isBatchStep(k) || k < options_.incremental_size;
    if (batch) {
      st = optimizeWindow(graph, spec, x, solver_, options_.lm);
      ++res.batch_steps;
    } else {
      // Incremental: the older part of the window is summarized by its tau at the
      // current estimates (it stays frozen); only the newest keyframes move.
      const int s = std::max(first, k - options_.incremental_size + 1);
      std::optional<LinearPriorFactor> tau = lp;
      for (int f = first; f < s; ++f) {
        const WindowSpec part{f, k - f + 1, tau ? &*tau : nullptr};
        tau = marginalizeFirst(graph, part, x);
      }
      const WindowSpec sub{s, k - s + 1, tau ? &*tau : nullptr};
      st = optimizeWindow(graph, sub, x, solver_, options_.lm);
      ++res.incremental_steps;
    }
    res.online[k] = x[k];
    ++res.steps;
    res.iterations += st.iterations;
    res.linear_solves += st.linear_solves;
    res.iterations_per_step.push_back(st.iterations);
    res.solve_us.insert(res.solve_us.end(), st.solve_us.begin(), st.solve_us.end());
    if (progress) progress(k, n - 1);
  }
  for (int j = first; j < n; ++j) {
    res.estimate[j] = x[j];
    if (j + 1 < n) res.next_at_marginalization[j] = x[j + 1];
  }
  return res;
}

}  // namespace fga
