#pragma once
// The LIO problem (sensor data and noise figures), its factor graph, window
// linearization in chain order, cost evaluation and marginalization (SPEC 2, 3).

#include <optional>
#include <string>
#include <vector>

#include "fga/factors.hpp"
#include "fga/imu.hpp"
#include "fga/linear_system.hpp"

namespace fga {

// Noise figures and fixed parameters of a profile (SPEC section 7).
struct NoiseProfile {
  ImuParams imu;                  // gravity, accel / gyro densities, integration covariance
  double imu_rate_hz = 500.0;
  double acc_bias_sigma = 6.44e-5;   // random-walk density
  double gyro_bias_sigma = 3.56e-5;
  double lidar_rot_sigma = 0.05 * 3.14159265358979323846 / 180.0;  // rad
  double lidar_pos_sigma = 0.01;                                   // m
  double gps_sigma = 0.5;                                          // m
  double prior_pose_sigma = 1e-2;  // rad and m
  double prior_vel_sigma = 0.1;    // m/s
  double prior_bias_sigma = 1e-3;
};

// One LIO run: keyframes with their sensor data in chain order.
struct Problem {
  std::string dataset;
  NoiseProfile noise;
  std::vector<double> times;                  // keyframe times (s)
  std::vector<State> truth;                   // ground truth per keyframe (may be empty)
  std::vector<std::vector<ImuSample>> imu;    // imu[i]: samples from t_i to t_{i+1}
  std::vector<Pose3> lidar;                   // lidar[i]: measured T_i^-1 T_{i+1}
  std::vector<std::optional<Vector3>> gps;    // per keyframe
  State prior;                                // prior mean on x_0
  int keyframes() const { return static_cast<int>(times.size()); }
};

// All factors of a run. The IMU factors are preintegrated when their interval is
// added, with the bias estimate of x_i at that time (as LIO-SAM does).
class FactorGraph {
 public:
  explicit FactorGraph(const Problem& problem,
                       GtsamConvention convention = GtsamConvention::kGtsam43);
  GtsamConvention convention() const { return convention_; }

  // Adds the LiDAR, IMU and bias factors between keyframes k and k+1; k must be the
  // number of intervals added so far.
  void addInterval(int k, const Vector3& bias_acc_hat, const Vector3& bias_gyro_hat);
  int intervals() const { return static_cast<int>(imu_.size()); }

  const Problem& problem() const { return *problem_; }
  const PriorFactor& prior() const { return prior_; }
  const std::optional<GpsFactor>& gps(int k) const { return gps_[k]; }
  const LidarFactor& lidar(int k) const { return lidar_[k]; }
  const ImuFactor& imu(int k) const { return imu_[k]; }
  const BiasFactor& bias(int k) const { return bias_[k]; }

 private:
  const Problem* problem_;
  GtsamConvention convention_;
  PriorFactor prior_;
  std::vector<std::optional<GpsFactor>> gps_;
  std::vector<LidarFactor> lidar_;
  std::vector<ImuFactor> imu_;
  std::vector<BiasFactor> bias_;
};

// A window of keyframes [first, first + count) of a graph. The first keyframe carries
// the prior (first == 0) or the linear prior of the marginalized past (may be null).
struct WindowSpec {
  int first = 0;
  int count = 0;
  const LinearPriorFactor* linear_prior = nullptr;
};

// Linearizes the window at the states x (indexed globally) into chain order:
// for each keyframe j: [linear prior | prior] (j = first), GPS_j, LiDAR(j,j+1),
// IMU(j,j+1), bias(j,j+1), damping_j (lambda > 0). Variable indices are window-local.
LinearWindow linearizeWindow(const FactorGraph& graph, const WindowSpec& window,
                             const std::vector<State>& x, double lambda = 0.0);

// Nonlinear cost 0.5 * sum ||W e||^2 of the window's factors at x.
double windowCost(const FactorGraph& graph, const WindowSpec& window, const std::vector<State>& x);

// 0.5 * ||A delta - b||^2 of a linear window (the linearized cost at delta).
double linearCost(const LinearWindow& window, const std::vector<Vector15>& delta);

// Eliminates variable 0 from blocks that touch only variables 0 and 1 (unary blocks on
// var 0 or 1, binary on (0, 1)); returns the tau on variable 1 (<= 15 rows, upper
// triangular) as R, d (x_lin is left for the caller to set).
LinearPriorFactor eliminateFirst(const std::vector<FactorBlock>& blocks);

// Marginalizes keyframe `window.first` at the states x: the linear prior on first+1,
// linearized at x[first + 1].
LinearPriorFactor marginalizeFirst(const FactorGraph& graph, const WindowSpec& window,
                                   const std::vector<State>& x);

// The whole run as one graph: every interval preintegrated with the prior's bias as
// biasHat, and initial values by IMU dead reckoning from the prior mean.
void addAllIntervals(FactorGraph& graph);
std::vector<State> deadReckoning(const FactorGraph& graph);

}  // namespace fga
