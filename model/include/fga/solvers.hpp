#pragma once
// Linear solvers on one linearized window (SPEC section 3). Every solver returns
// the Gauss-Newton step for all keyframes and the residual norm left after
// elimination (the norm of the rows below the triangles, i.e. min ||A*delta - b||).

#include <Eigen/Dense>
#include <vector>

#include "fga/linear_system.hpp"

namespace fga {

using Vector15 = Eigen::Matrix<double, 15, 1>;
using Matrix15 = Eigen::Matrix<double, 15, 15>;

// One conditional p(x_j | x_{j+1}) = R_j x_j + T_j x_{j+1} = d_j.
struct Conditional {
  Matrix15 R = Matrix15::Zero();
  Matrix15 T = Matrix15::Zero();  // zero for the last keyframe
  Vector15 d = Vector15::Zero();
};

struct LinearSolution {
  std::vector<Vector15> delta;            // one per keyframe
  std::vector<Conditional> conditionals;  // one per keyframe (empty for the dense solver)
  double residual_norm = 0.0;
  long long update_macs = 0;              // multiply-adds of Update (Householder sweeps)
  long long evaluate_macs = 0;            // multiply-adds of Evaluate (norms)
};

// Dense FP64 reference: Householder QR of the whole stacked [A | b].
LinearSolution solveDense(const LinearWindow& window);
// Chain elimination, tau compressed (what the RTL does).
LinearSolution solveChainSerial(const LinearWindow& window);
// Chain elimination in the paper's form (leftover rows grow by 9 a step).
LinearSolution solveChainPaper(const LinearWindow& window);
// Two ends toward the middle (paper Sect. 3.3). Keyframes j < m = N/2 are eliminated
// from the left (conditional on x_{j+1}), keyframes j > m from the right (their
// conditional's T multiplies x_{j-1}), x_m last from both tau's. MAC counts are the
// sum over both engines.
LinearSolution solveChainParallel(const LinearWindow& window);

// ---------------------------------------------------------------------------
// Building blocks and the incremental mode (additions to the API above).

// Multiply-adds of one Householder elimination, counted densely (no structural zero
// skipped): eliminating column k of a block with p = rows - k active rows costs
// p for the sum of squares (Evaluate) and 2p per later column, rhs included
// (w = v'c and c -= t*v, Update). A 39x31 block with 30 columns eliminated:
// 27,280 Update and 735 Evaluate multiply-adds.
struct MacCount {
  long long update = 0;
  long long evaluate = 0;
};

// FP64 Householder QR of the first nElim columns of block, in place, with SPEC
// section 4's formula and sign rule (sigma = -1 iff x_0's sign bit is set). After
// the call the upper triangle of the first nElim columns holds R, the entries below
// it are exactly zero and the other columns hold Q'c. A column whose sum of squares
// is zero is left as it is (no reflection). Returns the number of such columns.
int householderQr(Eigen::MatrixXd& block, int nElim, MacCount* macs = nullptr);

// Multiply-adds of the same elimination when structural zeros are skipped, from a
// block's non-zero pattern (true = may be non-zero), followed symbolically: column
// k's reflection involves S = {k} and the rows r > k with a non-zero in column k
// (Evaluate |S|); a later column c with no non-zero in S is skipped, otherwise its
// dot product costs the rows of S non-zero in c and its update |S| (all of S
// become non-zero in c). Entries below the diagonal of finished columns are zero.
// The pattern is updated in place (to the pattern after elimination).
MacCount householderMacsSkippingZeros(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& nonzero,
                                      int nElim);
// The tau-compressed chain with structural zeros skipped: block patterns from the
// window's exactly-zero entries and the previous step's symbolic tau.
MacCount chainMacsSkippingZeros(const LinearWindow& window);

// What a chain solve leaves behind for the incremental mode (paper Alg. 2).
// tau[j] is the factor on x_j passed into step j (rows x 16: 15 columns on x_j and
// the rhs; empty for j = 0). The caller may rewrite a stored tau's rhs when its
// linearization point moves (d - R*Local(x_lin, x), SPEC section 3).
struct IncrementalState {
  int keyframes = 0;
  std::vector<Conditional> conditionals;
  std::vector<Eigen::MatrixXd> tau;
  std::vector<double> residual_sq_before;  // residual^2 of steps 0..j-1, per j
  std::vector<Vector15> delta;
};

// Serial tau-compressed solve that also fills state (a batch step of Alg. 2).
LinearSolution solveChainBatch(const LinearWindow& window, IncrementalState& state);
// Incremental step: re-eliminates only x_s .. x_{N-1}, s = max(0, N - newest),
// starting from the stored state.tau[s]; factors whose lowest variable is below s
// are ignored (they live in that tau); conditionals and delta of x_0 .. x_{s-1} stay
// frozen. Falls back to solveChainBatch when state holds no tau[s]. Updates state.
LinearSolution solveChainIncremental(const LinearWindow& window, IncrementalState& state,
                                     int newest = 3);

}  // namespace fga
