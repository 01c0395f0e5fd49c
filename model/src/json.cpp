// Problem / linearization export (see fga/json.hpp).
#include "fga/json.hpp"

#include "fga/smoother.hpp"

#include <chrono>
#include <fstream>
#include <iomanip>
#include <stdexcept>

namespace fga {
namespace {

template <typename Derived>
void writeArray(std::ostream& o, const Eigen::DenseBase<Derived>& m) {
  // Row-major flattening.
  o << '[';
  bool first = true;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (!first) o << ',';
      o << m(r, c);
      first = false;
    }
  }
  o << ']';
}

void writeState(std::ostream& o, const State& x) {
  o << "{\"R\":";
  writeArray(o, x.R);
  o << ",\"p\":";
  writeArray(o, x.p.transpose());
  o << ",\"v\":";
  writeArray(o, x.v.transpose());
  o << ",\"bias_acc\":";
  writeArray(o, x.bias_acc.transpose());
  o << ",\"bias_gyro\":";
  writeArray(o, x.bias_gyro.transpose());
  o << '}';
}

std::ofstream openOut(const std::string& path) {
  std::ofstream o(path);
  if (!o) throw std::runtime_error(path + ": cannot write file");
  o << std::setprecision(17);
  return o;
}

}  // namespace

const char* factorTypeName(FactorType type) {
  switch (type) {
    case FactorType::kPrior: return "prior";
    case FactorType::kGps: return "gps";
    case FactorType::kLidar: return "lidar";
    case FactorType::kImu: return "imu";
    case FactorType::kBias: return "bias";
    case FactorType::kDamping: return "damping";
    case FactorType::kLinearPrior: return "linear_prior";
  }
  return "unknown";
}

void writeProblemJson(const std::string& path, const Problem& pb) {
  FactorGraph graph(pb);
  addAllIntervals(graph);
  const std::vector<State> init = deadReckoning(graph);
  const NoiseProfile& n = pb.noise;
  std::ofstream o = openOut(path);
  o << "{\"format\":\"fgacc-lio-problem/1\",\"dataset\":\"" << pb.dataset << "\",\"keyframes\":" << pb.keyframes()
    << ",\"gravity\":";
  writeArray(o, n.imu.gravity.transpose());
  o << ",\"imu\":{\"rate_hz\":" << n.imu_rate_hz << ",\"acc_sigma\":" << n.imu.acc_sigma
    << ",\"gyro_sigma\":" << n.imu.gyro_sigma << ",\"integration_sigma2\":" << n.imu.integration_sigma2
    << ",\"acc_bias_sigma\":" << n.acc_bias_sigma << ",\"gyro_bias_sigma\":" << n.gyro_bias_sigma << "}";
  o << ",\"lidar_sigmas\":";
  {
    Vector6 ls;
    ls << Vector3::Constant(n.lidar_rot_sigma), Vector3::Constant(n.lidar_pos_sigma);
    writeArray(o, ls.transpose());
  }
  o << ",\"gps_sigma\":" << n.gps_sigma << ",\"prior_sigmas\":";
  writeArray(o, graph.prior().sigmas.transpose());
  o << ",\"prior\":";
  writeState(o, pb.prior);
  o << ",\"times\":[";
  for (int i = 0; i < pb.keyframes(); ++i) o << (i ? "," : "") << pb.times[i];
  o << "],\"gps\":[";
  for (int i = 0; i < pb.keyframes(); ++i) {
    if (i) o << ',';
    if (pb.gps[i]) writeArray(o, pb.gps[i]->transpose());
    else o << "null";
  }
  o << "],\"initial\":[";
  for (int i = 0; i < pb.keyframes(); ++i) {
    if (i) o << ',';
    writeState(o, init[i]);
  }
  o << "],\"truth\":[";
  for (int i = 0; i < static_cast<int>(pb.truth.size()); ++i) {
    if (i) o << ',';
    writeState(o, pb.truth[i]);
  }
  o << "],\"intervals\":[";
  for (int k = 0; k < graph.intervals(); ++k) {
    if (k) o << ',';
    const PreintegratedImu& pim = graph.imu(k).pim;
    Vector6 bh;
    bh << pim.biasAccHat(), pim.biasGyroHat();
    o << "{\"bias_hat\":";
    writeArray(o, bh.transpose());
    o << ",\"lidar\":{\"R\":";
    writeArray(o, pb.lidar[k].R);
    o << ",\"p\":";
    writeArray(o, pb.lidar[k].p.transpose());
    o << "},\"imu\":[";
    for (size_t s = 0; s < pb.imu[k].size(); ++s) {
      const ImuSample& m = pb.imu[k][s];
      o << (s ? "," : "") << '[' << m.dt << ',' << m.acc.x() << ',' << m.acc.y() << ',' << m.acc.z() << ','
        << m.gyro.x() << ',' << m.gyro.y() << ',' << m.gyro.z() << ']';
    }
    o << "]}";
  }
  o << "]}\n";
}

void writeLinearizationJson(const std::string& path, const Problem& pb) {
  FactorGraph graph(pb);
  addAllIntervals(graph);
  const std::vector<State> init = deadReckoning(graph);
  // Linearized at the ground truth: every factor has a real residual there (at the
  // dead-reckoning values the IMU residuals are zero and A^T b would compare noise).
  const std::vector<State>& point = pb.truth.empty() ? init : pb.truth;
  const LinearWindow lin = linearizeWindow(graph, WindowSpec{0, pb.keyframes(), nullptr}, point, 0.0);
  std::ofstream o = openOut(path);
  o << "{\"format\":\"fgacc-lio-linear/1\",\"dataset\":\"" << pb.dataset << "\",\"keyframes\":" << pb.keyframes()
    << ",\"factors\":[";
  for (size_t i = 0; i < lin.factors.size(); ++i) {
    const FactorBlock& f = lin.factors[i];
    o << (i ? ",\n" : "\n") << "{\"type\":\"" << factorTypeName(f.type) << "\",\"var\":" << f.var
      << ",\"rows\":" << f.A.rows() << ",\"cols\":" << f.A.cols() << ",\"A\":";
    writeArray(o, f.A);
    o << ",\"b\":";
    writeArray(o, f.b.transpose());
    if (f.type == FactorType::kImu) {
      const PreintegratedImu& pim = graph.imu(f.var).pim;
      o << ",\"preintegrated\":";
      writeArray(o, pim.preintegrated().transpose());
      o << ",\"covariance\":";
      writeArray(o, pim.covariance());
      o << ",\"delta_t\":" << pim.deltaT();
    }
    o << '}';
  }
  o << "\n],\"linearization_point\":[";
  for (int i = 0; i < pb.keyframes(); ++i) {
    if (i) o << ',';
    writeState(o, point[i]);
  }
  o << "],\"initial\":[";
  for (int i = 0; i < pb.keyframes(); ++i) {
    if (i) o << ',';
    writeState(o, init[i]);
  }
  // Timing beside GTSAM's (same graph, same machine): linearization at the initial
  // values, one serial chain solve, and a full LM with default parameters.
  using Clock = std::chrono::steady_clock;
  const WindowSpec whole{0, pb.keyframes(), nullptr};
  const int reps = 20;
  auto t0 = Clock::now();
  for (int r = 0; r < reps; ++r) linearizeWindow(graph, whole, init, 0.0);
  const double lin_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / reps;
  const LinearWindow lin0 = linearizeWindow(graph, whole, init, 0.0);
  t0 = Clock::now();
  for (int r = 0; r < reps; ++r) solveChainSerial(lin0);
  const double solve_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / reps;
  std::vector<State> x_default = init;
  t0 = Clock::now();
  const OptimizeStats st_default = optimizeWindow(graph, whole, x_default, solveChainSerial, LmParams());
  const double lm_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  o << "],\"model_linearize_us\":" << lin_us << ",\"model_serial_solve_us\":" << solve_us
    << ",\"model_lm_ms\":" << lm_ms << ",\"model_lm_iterations\":" << st_default.iterations;
  // The batch optimum of the whole run from these initial values (tight tolerances).
  std::vector<State> x = init;
  LmParams lm;
  lm.relative_tol = 1e-12;
  lm.absolute_tol = 1e-12;
  lm.delta_tol = 1e-12;
  const OptimizeStats st = optimizeWindow(graph, WindowSpec{0, pb.keyframes(), nullptr}, x, solveChainSerial, lm);
  o << ",\"optimized_iterations\":" << st.iterations << ",\"optimized_cost\":" << st.final_cost
    << ",\"initial_cost\":" << st.initial_cost << ",\"optimized\":[";
  for (int i = 0; i < pb.keyframes(); ++i) {
    if (i) o << ',';
    writeState(o, x[i]);
  }
  o << "]}\n";
}

}  // namespace fga
