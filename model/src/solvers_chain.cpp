// FP64 chain elimination (SPEC section 3): serial tau-compressed, the paper's growing
// form, two ends toward the middle, incremental; Householder of SPEC section 4.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "fga/solvers.hpp"

namespace fga {

namespace {

constexpr int kN = kStateDim;

bool signBitSet(double x) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  return (bits >> 63) != 0;
}

// Factors bucketed by their lowest variable, window order kept inside a bucket.
std::vector<std::vector<const FactorBlock*>> bucketFactors(const LinearWindow& window) {
  const int n = window.keyframes;
  if (n < 1) throw std::invalid_argument("LinearWindow: keyframes must be >= 1");
  std::vector<std::vector<const FactorBlock*>> buckets(n);
  for (const FactorBlock& f : window.factors) {
    const int cols = f.binary() ? 2 * kN : kN;
    if (f.var < 0 || f.var >= n || (f.binary() && f.var + 1 >= n))
      throw std::invalid_argument("LinearWindow: factor variable " + std::to_string(f.var) +
                                  " out of range");
    if (f.A.cols() != cols || f.A.rows() != f.b.size())
      throw std::invalid_argument("LinearWindow: factor on variable " + std::to_string(f.var) +
                                  " has a bad shape");
    buckets[f.var].push_back(&f);
  }
  return buckets;
}

// One elimination block: columns [x_j | x_other | rhs] (31) or [x_j | rhs] (16).
struct BlockRows {
  // A source of rows: either a factor (optionally with its two column blocks swapped)
  // or a tau (rows x 16, on x_j and rhs).
  const FactorBlock* factor = nullptr;
  bool swapped = false;
  const Eigen::MatrixXd* tau = nullptr;
};

Eigen::MatrixXd assembleBlock(const std::vector<BlockRows>& parts, bool hasOther) {
  const int cols = hasOther ? 2 * kN + 1 : kN + 1;
  const int rhs = cols - 1;
  int rows = 0;
  for (const BlockRows& p : parts) rows += p.tau ? int(p.tau->rows()) : int(p.factor->A.rows());
  Eigen::MatrixXd block = Eigen::MatrixXd::Zero(rows, cols);
  int r = 0;
  for (const BlockRows& p : parts) {
    if (p.tau) {
      const Eigen::MatrixXd& t = *p.tau;
      // A tau has kN columns on x_j plus its rhs; in the paper's form it may also be a
      // leftover block with the same layout.
      block.block(r, 0, t.rows(), kN) = t.leftCols(kN);
      block.block(r, rhs, t.rows(), 1) = t.col(kN);
      r += int(t.rows());
      continue;
    }
    const FactorBlock& f = *p.factor;
    const int m = int(f.A.rows());
    if (f.binary()) {
      if (!hasOther) throw std::invalid_argument("binary factor in a last-keyframe block");
      const int first = p.swapped ? kN : 0;
      block.block(r, 0, m, kN) = f.A.middleCols(first, kN);
      block.block(r, kN, m, kN) = f.A.middleCols(kN - first, kN);
    } else {
      block.block(r, 0, m, kN) = f.A;
    }
    block.block(r, rhs, m, 1) = f.b;
    r += m;
  }
  return block;
}

struct StepResult {
  Conditional conditional;
  Eigen::MatrixXd tauNext;  // rows x 16 on x_other and rhs
  double residualSq = 0.0;
};

// Eliminates x_j (and, compressed, x_other's triangle) from an assembled block.
StepResult eliminateBlock(Eigen::MatrixXd& block, bool hasOther, bool compress, MacCount& macs) {
  const int rows = int(block.rows());
  const int cols = int(block.cols());
  const int rhs = cols - 1;
  const int nElim = std::min(rows, (hasOther && compress) ? 2 * kN : kN);
  householderQr(block, nElim, &macs);
  StepResult out;
  const int top = std::min(rows, kN);
  out.conditional.R.topRows(top) = block.block(0, 0, top, kN).triangularView<Eigen::Upper>();
  if (hasOther) out.conditional.T.topRows(top) = block.block(0, kN, top, kN);
  out.conditional.d.head(top) = block.block(0, rhs, top, 1);
  if (hasOther) {
    // Rows kN .. end (paper) or kN .. nElim-1 (compressed) carry on to x_other.
    const int passEnd = compress ? nElim : rows;
    const int pass = std::max(0, passEnd - kN);
    out.tauNext.resize(pass, kN + 1);
    if (pass > 0) {
      out.tauNext.leftCols(kN) = block.block(kN, kN, pass, kN);
      out.tauNext.col(kN) = block.block(kN, rhs, pass, 1);
    }
    if (compress && rows > nElim) out.residualSq = block.col(rhs).tail(rows - nElim).squaredNorm();
  } else if (rows > nElim) {
    out.residualSq = block.col(rhs).tail(rows - nElim).squaredNorm();
  }
  return out;
}

Vector15 backSubstitute(const Conditional& c, const Vector15* other) {
  Vector15 rhs = c.d;
  if (other) rhs -= c.T * (*other);
  return c.R.triangularView<Eigen::Upper>().solve(rhs);
}

// Serial chain from variable `start` with incoming tau `tauIn` (empty for start 0).
struct ChainRun {
  std::vector<Conditional> conditionals;  // indices start .. N-1
  std::vector<Eigen::MatrixXd> tau;       // tau entering step j, indices start+1 .. N-1
  std::vector<double> residualSq;         // per step
  MacCount macs;
};

ChainRun runChain(const std::vector<std::vector<const FactorBlock*>>& buckets, int start,
                  const Eigen::MatrixXd& tauIn, bool compress) {
  const int n = int(buckets.size());
  ChainRun run;
  Eigen::MatrixXd tau = tauIn;
  for (int j = start; j < n; ++j) {
    std::vector<BlockRows> parts;
    if (tau.rows() > 0) parts.push_back(BlockRows{nullptr, false, &tau});
    for (const FactorBlock* f : buckets[j]) parts.push_back(BlockRows{f, false, nullptr});
    const bool hasOther = j + 1 < n;
    Eigen::MatrixXd block = assembleBlock(parts, hasOther);
    StepResult step = eliminateBlock(block, hasOther, compress, run.macs);
    run.conditionals.push_back(step.conditional);
    run.residualSq.push_back(step.residualSq);
    tau = step.tauNext;
    if (hasOther) run.tau.push_back(tau);
  }
  return run;
}

LinearSolution serialSolution(const ChainRun& run, int n) {
  LinearSolution sol;
  sol.conditionals = run.conditionals;
  sol.delta.assign(n, Vector15::Zero());
  for (int j = n - 1; j >= 0; --j)
    sol.delta[j] = backSubstitute(sol.conditionals[j], j + 1 < n ? &sol.delta[j + 1] : nullptr);
  double r2 = 0.0;
  for (double r : run.residualSq) r2 += r;
  sol.residual_norm = std::sqrt(r2);
  sol.update_macs = run.macs.update;
  sol.evaluate_macs = run.macs.evaluate;
  return sol;
}

}  // namespace

int householderQr(Eigen::MatrixXd& block, int nElim, MacCount* macs) {
  const int rows = int(block.rows());
  const int cols = int(block.cols());
  if (nElim < 0 || nElim > std::min(rows, cols))
    throw std::invalid_argument("householderQr: nElim out of range");
  int deficient = 0;
  Eigen::RowVectorXd w(cols);
  for (int k = 0; k < nElim; ++k) {
    const int p = rows - k;
    const int later = cols - k - 1;
    if (macs) {
      macs->evaluate += p;
      macs->update += 2LL * p * later;
    }
    // v lives in the active column itself while the later columns are reflected.
    auto v = block.col(k).tail(p);
    const double s = v.squaredNorm();
    if (s == 0.0) {
      ++deficient;
      continue;
    }
    const double x0 = v(0);
    const double sigma = signBitSet(x0) ? -1.0 : 1.0;
    const double alpha = -sigma * std::sqrt(s);
    v(0) = x0 - alpha;
    const double beta = 1.0 / (s - x0 * alpha);
    if (later > 0) {
      auto rest = block.bottomRightCorner(p, later);
      auto wk = w.head(later);
      wk.noalias() = v.transpose() * rest;
      wk *= beta;
      rest.noalias() -= v * wk;
    }
    block(k, k) = alpha;
    block.col(k).tail(p - 1).setZero();
  }
  return deficient;
}

MacCount householderMacsSkippingZeros(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& nz,
                                      int nElim) {
  const int rows = int(nz.rows());
  const int cols = int(nz.cols());
  if (nElim < 0 || nElim > std::min(rows, cols))
    throw std::invalid_argument("householderMacsSkippingZeros: nElim out of range");
  MacCount macs;
  std::vector<int> active;
  for (int k = 0; k < nElim; ++k) {
    active.clear();
    active.push_back(k);
    for (int r = k + 1; r < rows; ++r)
      if (nz(r, k)) active.push_back(r);
    if (active.size() == 1 && !nz(k, k)) continue;  // zero column: no reflection
    macs.evaluate += long(active.size());
    for (int c = k + 1; c < cols; ++c) {
      long dot = 0;
      for (int r : active) dot += nz(r, c) ? 1 : 0;
      if (dot == 0) continue;
      macs.update += dot + long(active.size());
      for (int r : active) nz(r, c) = true;
    }
    nz(k, k) = true;
    for (int r = k + 1; r < rows; ++r) nz(r, k) = false;
  }
  return macs;
}

MacCount chainMacsSkippingZeros(const LinearWindow& window) {
  const auto buckets = bucketFactors(window);
  const int n = window.keyframes;
  MacCount total;
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> tau;  // pattern rows x 16
  for (int j = 0; j < n; ++j) {
    const bool hasOther = j + 1 < n;
    std::vector<BlockRows> parts;
    for (const FactorBlock* f : buckets[j]) parts.push_back(BlockRows{f, false, nullptr});
    const Eigen::MatrixXd values = assembleBlock(parts, hasOther);
    const int cols = int(values.cols());
    const int rows = int(tau.rows() + values.rows());
    Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> nz(rows, cols);
    nz.setConstant(false);
    for (int r = 0; r < tau.rows(); ++r) {
      for (int c = 0; c < kN; ++c) nz(r, c) = tau(r, c);
      nz(r, cols - 1) = tau(r, kN);
    }
    nz.bottomRows(values.rows()) = values.array() != 0.0;
    const int nElim = std::min(rows, hasOther ? 2 * kN : kN);
    const MacCount m = householderMacsSkippingZeros(nz, nElim);
    total.update += m.update;
    total.evaluate += m.evaluate;
    if (hasOther) {
      const int pass = std::max(0, nElim - kN);
      tau.resize(pass, kN + 1);
      for (int r = 0; r < pass; ++r) {
        for (int c = 0; c < kN; ++c) tau(r, c) = nz(kN + r, kN + c);
        tau(r, kN) = nz(kN + r, cols - 1);
      }
    }
  }
  return total;
}

LinearSolution solveChainSerial(const LinearWindow& window) {
  const auto buckets = bucketFactors(window);
  return serialSolution(runChain(buckets, 0, Eigen::MatrixXd(), true), window.keyframes);
}

LinearSolution solveChainPaper(const LinearWindow& window) {
  const auto buckets = bucketFactors(window);
  return serialSolution(runChain(buckets, 0, Eigen::MatrixXd(), false), window.keyframes);
}

LinearSolution solveChainParallel(const LinearWindow& window) {
  const auto buckets = bucketFactors(window);
  const int n = window.keyframes;
  const int m = n / 2;
  LinearSolution sol;
  sol.conditionals.assign(n, Conditional());
  sol.delta.assign(n, Vector15::Zero());
  MacCount macs;
  double r2 = 0.0;
  // Binary factors by their highest variable, for the right engine.
  std::vector<std::vector<const FactorBlock*>> unary(n), binaryByHigh(n);
  for (int j = 0; j < n; ++j)
    for (const FactorBlock* f : buckets[j]) (f->binary() ? binaryByHigh[j + 1] : unary[j]).push_back(f);

  // Left engine: x_0 .. x_{m-1}, conditionals on x_{j+1}. (The two engines run at the
  // same time in hardware; the model runs them one after the other.)
  Eigen::MatrixXd tauLeft;
  for (int j = 0; j < m; ++j) {
    std::vector<BlockRows> parts;
    if (tauLeft.rows() > 0) parts.push_back(BlockRows{nullptr, false, &tauLeft});
    for (const FactorBlock* f : buckets[j]) parts.push_back(BlockRows{f, false, nullptr});
    Eigen::MatrixXd block = assembleBlock(parts, true);
    StepResult step = eliminateBlock(block, true, true, macs);
    sol.conditionals[j] = step.conditional;
    r2 += step.residualSq;
    tauLeft = step.tauNext;
  }
  // Right engine: x_{N-1} .. x_{m+1}, column blocks swapped, conditionals on x_{j-1}.
  Eigen::MatrixXd tauRight;
  for (int j = n - 1; j > m; --j) {
    std::vector<BlockRows> parts;
    if (tauRight.rows() > 0) parts.push_back(BlockRows{nullptr, false, &tauRight});
    for (const FactorBlock* f : unary[j]) parts.push_back(BlockRows{f, false, nullptr});
    for (const FactorBlock* f : binaryByHigh[j]) parts.push_back(BlockRows{f, true, nullptr});
    Eigen::MatrixXd block = assembleBlock(parts, true);
    StepResult step = eliminateBlock(block, true, true, macs);
    sol.conditionals[j] = step.conditional;
    r2 += step.residualSq;
    tauRight = step.tauNext;
  }
  // Middle: both tau's and x_m's unary factors.
  {
    std::vector<BlockRows> parts;
    if (tauLeft.rows() > 0) parts.push_back(BlockRows{nullptr, false, &tauLeft});
    if (tauRight.rows() > 0) parts.push_back(BlockRows{nullptr, false, &tauRight});
    for (const FactorBlock* f : unary[m]) parts.push_back(BlockRows{f, false, nullptr});
    Eigen::MatrixXd block = assembleBlock(parts, false);
    StepResult step = eliminateBlock(block, false, true, macs);
    sol.conditionals[m] = step.conditional;
    r2 += step.residualSq;
  }
  // Back substitution outward on both sides.
  sol.delta[m] = backSubstitute(sol.conditionals[m], nullptr);
  for (int j = m - 1; j >= 0; --j) sol.delta[j] = backSubstitute(sol.conditionals[j], &sol.delta[j + 1]);
  for (int j = m + 1; j < n; ++j) sol.delta[j] = backSubstitute(sol.conditionals[j], &sol.delta[j - 1]);
  sol.residual_norm = std::sqrt(r2);
  sol.update_macs = macs.update;
  sol.evaluate_macs = macs.evaluate;
  return sol;
}

LinearSolution solveChainBatch(const LinearWindow& window, IncrementalState& state) {
  const auto buckets = bucketFactors(window);
  const int n = window.keyframes;
  ChainRun run = runChain(buckets, 0, Eigen::MatrixXd(), true);
  LinearSolution sol = serialSolution(run, n);
  state.keyframes = n;
  state.conditionals = sol.conditionals;
  state.tau.assign(n, Eigen::MatrixXd());
  for (int j = 1; j < n; ++j) state.tau[j] = run.tau[j - 1];
  state.residual_sq_before.assign(n, 0.0);
  for (int j = 1; j < n; ++j)
    state.residual_sq_before[j] = state.residual_sq_before[j - 1] + run.residualSq[j - 1];
  state.delta = sol.delta;
  return sol;
}

LinearSolution solveChainIncremental(const LinearWindow& window, IncrementalState& state,
                                     int newest) {
  const int n = window.keyframes;
  const int s = std::max(0, n - std::max(1, newest));
  const bool haveTau = s == 0 || (int(state.tau.size()) > s && state.tau[s].rows() > 0 &&
                                  int(state.delta.size()) >= s && int(state.conditionals.size()) >= s);
  if (s == 0 || !haveTau) return solveChainBatch(window, state);
  const auto buckets = bucketFactors(window);
  const Eigen::MatrixXd tauS = state.tau[s];
  ChainRun run = runChain(buckets, s, tauS, true);

  LinearSolution sol;
  sol.conditionals.assign(state.conditionals.begin(), state.conditionals.begin() + s);
  sol.conditionals.insert(sol.conditionals.end(), run.conditionals.begin(), run.conditionals.end());
  sol.delta.assign(state.delta.begin(), state.delta.begin() + s);
  sol.delta.resize(n, Vector15::Zero());
  for (int j = n - 1; j >= s; --j)
    sol.delta[j] = backSubstitute(sol.conditionals[j], j + 1 < n ? &sol.delta[j + 1] : nullptr);
  double r2 = state.residual_sq_before[s];
  for (double r : run.residualSq) r2 += r;
  sol.residual_norm = std::sqrt(r2);
  sol.update_macs = run.macs.update;
  sol.evaluate_macs = run.macs.evaluate;

  state.keyframes = n;
  state.conditionals = sol.conditionals;
  state.tau.resize(n);
  for (int j = s + 1; j < n; ++j) state.tau[j] = run.tau[j - s - 1];
  state.residual_sq_before.resize(n);
  for (int j = s + 1; j < n; ++j)
    state.residual_sq_before[j] = state.residual_sq_before[j - 1] + run.residualSq[j - 1 - s];
  state.delta = sol.delta;
  return sol;
}

}  // namespace fga
