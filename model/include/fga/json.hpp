#pragma once
// Problem and linearization export for the GTSAM peer check (bench/gtsam_baseline.py).
//
// writeProblemJson: format "fgacc-lio-problem/1", one JSON object:
//   dataset, keyframes, gravity [3], imu {rate_hz, acc_sigma, gyro_sigma,
//   integration_sigma2, acc_bias_sigma, gyro_bias_sigma}, lidar_sigmas [6]
//   ([rot rad x3 | trans m x3]), gps_sigma, prior_sigmas [15], prior (a state),
//   times [N], gps [N] ([x,y,z] or null), initial [N] (states: IMU dead reckoning from
//   the prior), truth [N] (states), intervals [N-1] of {bias_hat [6] ([acc | gyro], the
//   preintegration's bias estimate), lidar {R [9] row-major, p [3]} (the measured
//   T_i^-1 T_{i+1}), imu [[dt, ax, ay, az, gx, gy, gz], ...] (held for dt each)}.
//   A state is {R [9] row-major, p [3], v [3], bias_acc [3], bias_gyro [3]}.
// writeLinearizationJson: format "fgacc-lio-linear/1": the whole run as one graph
//   (biasHat = prior bias), linearized at linearization_point [N] (the ground truth,
//   where every factor has a real residual), factors in chain order, each {type, var, rows, cols,
//   A [rows*cols] row-major, b [rows]}; type is prior | gps | lidar | imu | bias;
//   columns [x_var | x_var+1] in the tangent order [dtheta dp dv dba dbg]; then
//   linearization_point [N], initial [N] (dead reckoning), initial_cost, and optimized [N]: the
//   model's batch Levenberg-Marquardt optimum of the whole run (tolerances 1e-12),
//   with optimized_iterations and optimized_cost (0.5 * sum ||W e||^2); and timings of
//   the model on the same graph: model_linearize_us, model_serial_solve_us,
//   model_lm_ms, model_lm_iterations (LM with default parameters).

#include <string>

#include "fga/graph.hpp"

namespace fga {

void writeProblemJson(const std::string& path, const Problem& problem);
void writeLinearizationJson(const std::string& path, const Problem& problem);
const char* factorTypeName(FactorType type);

}  // namespace fga
