#include "qr_blocks.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <fstream>

#include "fga/dataset.hpp"
#include "fga/graph.hpp"
#include "fga/random_window.hpp"
#include "fga/smoother.hpp"

namespace fga::tb {

QrBlock randomDenseBlock(std::mt19937_64& rng, int rows, int cols, int nElim, double scale) {
  std::normal_distribution<double> n01(0.0, 1.0);
  QrBlock b;
  b.rows = rows;
  b.cols = cols;
  b.n_elim = nElim;
  b.values.resize(std::size_t(rows) * cols);
  for (float& x : b.values) x = static_cast<float>(scale * n01(rng));
  b.name = "dense " + std::to_string(rows) + "x" + std::to_string(cols) + "/" + std::to_string(nElim);
  normalizeQrBlock(b);
  return b;
}

QrBlock illConditionedBlock(std::mt19937_64& rng, int rows, int cols, int nElim, double condition) {
  std::normal_distribution<double> n01(0.0, 1.0);
  const int n = cols;
  Eigen::MatrixXd g1(rows, n), g2(n, n);
  for (int i = 0; i < g1.size(); ++i) g1.data()[i] = n01(rng);
  for (int i = 0; i < g2.size(); ++i) g2.data()[i] = n01(rng);
  const Eigen::MatrixXd u = Eigen::HouseholderQR<Eigen::MatrixXd>(g1).householderQ() *
                            Eigen::MatrixXd::Identity(rows, n);
  const Eigen::MatrixXd v = Eigen::HouseholderQR<Eigen::MatrixXd>(g2).householderQ() *
                            Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd sigma(n);
  for (int i = 0; i < n; ++i) sigma(i) = std::pow(condition, -double(i) / double(n - 1));
  const Eigen::MatrixXd a = u * sigma.asDiagonal() * v.transpose();
  QrBlock b;
  b.rows = rows;
  b.cols = cols;
  b.n_elim = nElim;
  b.values.resize(std::size_t(rows) * cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) b.values[std::size_t(c) * rows + r] = static_cast<float>(a(r, c));
  b.name = "ill-conditioned " + std::to_string(rows) + "x" + std::to_string(cols);
  normalizeQrBlock(b);
  return b;
}

QrBlock scaledBlock(const QrBlock& in, int e) {
  QrBlock b = in;
  for (float& x : b.values) x = std::ldexp(x, e);
  b.name = in.name + " * 2^" + std::to_string(e);
  return b;
}

bool haveSharedData() {
  return static_cast<bool>(std::ifstream(dataDirectory() + "/KittiGps_converted.txt"));
}

namespace {

std::vector<QrBlock> traceBlocks(const LinearWindow& w, const std::string& name) {
  std::vector<Fp32BlockTrace> trace;
  solveChainFp32(w, qrEngineOrder(), &trace);
  std::vector<QrBlock> out;
  for (const Fp32BlockTrace& t : trace) {
    if (t.rows > kQrMaxRows || t.cols > kQrMaxCols || t.rows < 1) continue;
    QrBlock b;
    b.rows = t.rows;
    b.cols = t.cols;
    b.n_elim = t.n_elim;
    b.values = t.input;
    b.pattern = t.pattern;
    b.name = name + " block " + std::to_string(t.var) + " (" + std::to_string(t.rows) + "x" +
             std::to_string(t.cols) + ")";
    normalizeQrBlock(b);
    out.push_back(std::move(b));
  }
  return out;
}

}  // namespace

LinearWindow lioWindow(const std::string& dataset, int keyframes, double lambda, std::uint64_t seed,
                       std::string* why) {
  if (dataset == "kitti-gps" && !haveSharedData()) {
    if (why) *why = "no shared data at " + dataDirectory();
    return LinearWindow();
  }
  DatasetOptions o;
  o.dataset = dataset;
  o.keyframes = keyframes;
  o.seed = seed;
  const Problem p = makeDataset(o);
  FactorGraph g(p);
  addAllIntervals(g);
  const std::vector<State> x = deadReckoning(g);
  LinearWindow w = linearizeWindow(g, WindowSpec{0, p.keyframes(), nullptr}, x);
  if (lambda > 0.0) w = addDamping(w, lambda);
  return w;
}

std::vector<QrBlock> lioTraceBlocks(const std::string& dataset, int keyframes, double lambda,
                                    std::uint64_t seed, std::string* why) {
  const LinearWindow w = lioWindow(dataset, keyframes, lambda, seed, why);
  if (w.keyframes == 0) return {};
  return traceBlocks(w, dataset + (lambda > 0.0 ? " damped" : ""));
}

std::vector<QrBlock> randomWindowBlocks(int keyframes, double lambda, std::uint64_t seed) {
  RandomWindowOptions o;
  o.keyframes = keyframes;
  o.lambda = lambda;
  o.seed = seed;
  o.gps_every = 1;
  return traceBlocks(makeRandomWindow(o), std::string("random window") + (lambda > 0.0 ? " damped" : ""));
}

QrFp64Check checkAgainstFp64(const QrBlock& in, const std::vector<float>& out, float residual) {
  const int m = in.rows, n = in.cols, e = in.n_elim;
  Eigen::MatrixXd a(m, n), r(m, n);
  for (int c = 0; c < n; ++c)
    for (int i = 0; i < m; ++i) {
      a(i, c) = in.values[std::size_t(c) * m + i];
      r(i, c) = out[std::size_t(c) * m + i];
    }
  QrFp64Check ck;
  ck.finite = a.allFinite() && r.allFinite();
  if (!ck.finite) return ck;
  const double u = std::ldexp(1.0, -24);
  const double an2 = a.squaredNorm();
  ck.gram = (r.transpose() * r - a.transpose() * a).norm() / (double(m) * n * u * (an2 > 0 ? an2 : 1.0));
  if (e > 0) {
    // Eigen's R of the first e columns (and the rows it gives the later columns).
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
    const Eigen::MatrixXd r64 = qr.matrixQR().topRows(e).triangularView<Eigen::Upper>();
    Eigen::MatrixXd rs = r.topRows(e);
    for (int i = 0; i < e; ++i)
      if ((rs(i, i) < 0) != (r64(i, i) < 0)) rs.row(i) *= -1.0;
    ck.r_rel = (rs - r64).norm() / std::max(r64.norm(), 1e-300);
  }
  if (e == n - 1 && m >= e && e > 0) {
    const Eigen::MatrixXd rr = r.topLeftCorner(e, e);
    const Eigen::VectorXd d = r.col(n - 1).head(e);
    const Eigen::VectorXd delta = rr.triangularView<Eigen::Upper>().solve(d);
    const Eigen::VectorXd ref = a.leftCols(e).householderQr().solve(a.col(n - 1));
    ck.delta_rel = (delta - ref).norm() / std::max(ref.norm(), 1e-300);
    const double res64 = (a.col(n - 1) - a.leftCols(e) * ref).squaredNorm();
    ck.residual_rel = std::abs(double(residual) - res64) / std::max(res64, 1e-30);
  }
  return ck;
}

}  // namespace fga::tb
