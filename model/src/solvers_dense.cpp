// Dense FP64 reference (SPEC section 3): Eigen's Householder QR of the whole stacked
// [A | b]. Deliberately not the chain code's Householder, so that the two check each
// other.

#include <cmath>
#include <stdexcept>
#include <string>

#include "fga/solvers.hpp"

namespace fga {

LinearSolution solveDense(const LinearWindow& window) {
  const int n = window.keyframes;
  if (n < 1) throw std::invalid_argument("LinearWindow: keyframes must be >= 1");
  const int cols = kStateDim * n;
  int rows = 0;
  for (const FactorBlock& f : window.factors) rows += int(f.A.rows());
  Eigen::MatrixXd ab = Eigen::MatrixXd::Zero(rows, cols + 1);
  int r = 0;
  for (const FactorBlock& f : window.factors) {
    const int width = f.binary() ? 2 * kStateDim : kStateDim;
    if (f.var < 0 || f.var * kStateDim + width > cols || f.A.cols() != width ||
        f.A.rows() != f.b.size())
      throw std::invalid_argument("LinearWindow: bad factor on variable " + std::to_string(f.var));
    ab.block(r, f.var * kStateDim, f.A.rows(), width) = f.A;
    ab.block(r, cols, f.A.rows(), 1) = f.b;
    r += int(f.A.rows());
  }
  // QR of [A | b]: R's last column is Q'b, its entry below R (row `cols`) is the
  // residual norm up to sign.
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(ab);
  const Eigen::MatrixXd& qrm = qr.matrixQR();
  if (rows < cols) throw std::invalid_argument("solveDense: fewer rows than variables");
  const Eigen::VectorXd x = qrm.topLeftCorner(cols, cols).triangularView<Eigen::Upper>().solve(
      qrm.block(0, cols, cols, 1));
  LinearSolution sol;
  sol.delta.resize(n);
  for (int j = 0; j < n; ++j) sol.delta[j] = x.segment<kStateDim>(j * kStateDim);
  sol.residual_norm = rows > cols ? std::abs(qrm(cols, cols)) : 0.0;
  // Dense count (SPEC section 3's convention, see MacCount): column k of m x (n+1).
  for (long long k = 0; k < cols; ++k) {
    const long long p = rows - k;
    sol.evaluate_macs += p;
    sol.update_macs += 2 * p * (cols - k);
  }
  return sol;
}

}  // namespace fga
