// LIO factor graph, window linearization and marginalization (see fga/graph.hpp).
#include "fga/graph.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fga {

FactorGraph::FactorGraph(const Problem& problem, GtsamConvention convention)
    : problem_(&problem), convention_(convention) {
  const NoiseProfile& n = problem.noise;
  prior_.prior = problem.prior;
  prior_.convention = convention;
  prior_.sigmas.head<6>().setConstant(n.prior_pose_sigma);
  prior_.sigmas.segment<3>(6).setConstant(n.prior_vel_sigma);
  prior_.sigmas.tail<6>().setConstant(n.prior_bias_sigma);
  gps_.resize(problem.keyframes());
  for (int k = 0; k < problem.keyframes(); ++k) {
    if (k < static_cast<int>(problem.gps.size()) && problem.gps[k]) {
      GpsFactor f;
      f.z = *problem.gps[k];
      f.sigma = n.gps_sigma;
      gps_[k] = f;
    }
  }
}

void FactorGraph::addInterval(int k, const Vector3& bias_acc_hat, const Vector3& bias_gyro_hat) {
  if (k != intervals()) throw std::logic_error("FactorGraph::addInterval: intervals out of order");
  const Problem& pb = *problem_;
  const NoiseProfile& n = pb.noise;

  LidarFactor lidar;
  lidar.z = pb.lidar[k];
  lidar.convention = convention_;
  lidar.sigmas.head<3>().setConstant(n.lidar_rot_sigma);
  lidar.sigmas.tail<3>().setConstant(n.lidar_pos_sigma);
  lidar_.push_back(lidar);

  PreintegratedImu pim(n.imu, bias_acc_hat, bias_gyro_hat);
  for (const ImuSample& s : pb.imu[k]) pim.integrate(s);
  imu_.emplace_back(pim, convention_);

  BiasFactor bias;
  const double sq = std::sqrt(pim.deltaT());
  bias.sigmas.head<3>().setConstant(n.acc_bias_sigma * sq);
  bias.sigmas.tail<3>().setConstant(n.gyro_bias_sigma * sq);
  bias_.push_back(bias);
}

LinearWindow linearizeWindow(const FactorGraph& graph, const WindowSpec& w,
                             const std::vector<State>& x, double lambda) {
  LinearWindow out;
  out.keyframes = w.count;
  const int last = w.first + w.count - 1;
  if (last >= graph.intervals() + 1) throw std::logic_error("linearizeWindow: window beyond graph");
  for (int j = w.first; j <= last; ++j) {
    const int var = j - w.first;
    if (j == w.first) {
      if (w.linear_prior) out.factors.push_back(w.linear_prior->linearize(x[j], var));
      if (j == 0) out.factors.push_back(graph.prior().linearize(x[j], var));
    }
    if (graph.gps(j)) out.factors.push_back(graph.gps(j)->linearize(x[j], var));
    if (j < last) {
      out.factors.push_back(graph.lidar(j).linearize(x[j], x[j + 1], var));
      out.factors.push_back(graph.imu(j).linearize(x[j], x[j + 1], var));
      out.factors.push_back(graph.bias(j).linearize(x[j], x[j + 1], var));
    }
    if (lambda > 0.0) out.factors.push_back(dampingBlock(lambda, var));
  }
  return out;
}

double windowCost(const FactorGraph& graph, const WindowSpec& w, const std::vector<State>& x) {
  double cost = 0.0;
  const int last = w.first + w.count - 1;
  for (int j = w.first; j <= last; ++j) {
    if (j == w.first) {
      if (w.linear_prior) cost += w.linear_prior->cost(x[j]);
      if (j == 0) cost += graph.prior().cost(x[j]);
    }
    if (graph.gps(j)) cost += graph.gps(j)->cost(x[j]);
    if (j < last) {
      cost += graph.lidar(j).cost(x[j], x[j + 1]);
      cost += graph.imu(j).cost(x[j], x[j + 1]);
      cost += graph.bias(j).cost(x[j], x[j + 1]);
    }
  }
  return cost;
}

double linearCost(const LinearWindow& window, const std::vector<Vector15>& delta) {
  double sum = 0.0;
  for (const FactorBlock& f : window.factors) {
    Eigen::VectorXd r = -f.b;
    r.noalias() += f.A.leftCols<kStateDim>() * delta[f.var];
    if (f.binary()) r.noalias() += f.A.rightCols<kStateDim>() * delta[f.var + 1];
    sum += r.squaredNorm();
  }
  return 0.5 * sum;
}

LinearPriorFactor eliminateFirst(const std::vector<FactorBlock>& blocks) {
  int rows = 0;
  for (const FactorBlock& f : blocks) rows += static_cast<int>(f.A.rows());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows, 2 * kStateDim + 1);
  int r = 0;
  for (const FactorBlock& f : blocks) {
    const int n = static_cast<int>(f.A.rows());
    if (f.binary()) {
      if (f.var != 0) throw std::logic_error("eliminateFirst: binary block not on (0, 1)");
      M.block(r, 0, n, 2 * kStateDim) = f.A;
    } else {
      if (f.var != 0 && f.var != 1) throw std::logic_error("eliminateFirst: unary block not on 0/1");
      M.block(r, f.var * kStateDim, n, kStateDim) = f.A;
    }
    M.block(r, 2 * kStateDim, n, 1) = f.b;
    r += n;
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(M);
  const Eigen::MatrixXd& QR = qr.matrixQR();
  const int tau_rows = std::max(0, std::min(rows, 2 * kStateDim) - kStateDim);
  LinearPriorFactor tau;
  tau.R = Eigen::MatrixXd::Zero(tau_rows, kStateDim);
  tau.d = Eigen::VectorXd::Zero(tau_rows);
  for (int i = 0; i < tau_rows; ++i) {
    for (int c = i; c < kStateDim; ++c) tau.R(i, c) = QR(kStateDim + i, kStateDim + c);
    tau.d(i) = QR(kStateDim + i, 2 * kStateDim);
  }
  return tau;
}

LinearPriorFactor marginalizeFirst(const FactorGraph& graph, const WindowSpec& w,
                                   const std::vector<State>& x) {
  const int j = w.first;
  if (j + 1 > graph.intervals()) throw std::logic_error("marginalizeFirst: no next keyframe");
  std::vector<FactorBlock> blocks;
  if (w.linear_prior) blocks.push_back(w.linear_prior->linearize(x[j], 0));
  if (j == 0) blocks.push_back(graph.prior().linearize(x[j], 0));
  if (graph.gps(j)) blocks.push_back(graph.gps(j)->linearize(x[j], 0));
  blocks.push_back(graph.lidar(j).linearize(x[j], x[j + 1], 0));
  blocks.push_back(graph.imu(j).linearize(x[j], x[j + 1], 0));
  blocks.push_back(graph.bias(j).linearize(x[j], x[j + 1], 0));
  LinearPriorFactor tau = eliminateFirst(blocks);
  tau.x_lin = x[j + 1];
  return tau;
}

void addAllIntervals(FactorGraph& graph) {
  const Problem& pb = graph.problem();
  for (int k = graph.intervals(); k + 1 < pb.keyframes(); ++k) {
    graph.addInterval(k, pb.prior.bias_acc, pb.prior.bias_gyro);
  }
}

std::vector<State> deadReckoning(const FactorGraph& graph) {
  std::vector<State> x(graph.intervals() + 1);
  x[0] = graph.problem().prior;
  for (int k = 0; k < graph.intervals(); ++k) x[k + 1] = imuPredict(graph.imu(k).pim, x[k]);
  return x;
}

}  // namespace fga
