#pragma once
// Accuracy metrics (SPEC section 7).
//
// RPE as evo_rpe computes it by default (delta = 1 frame, pose relation
// "translation part", no alignment): for consecutive keyframes,
//   E_i = (Q_i^-1 Q_{i+1})^-1 (P_i^-1 P_{i+1}),  Q truth, P estimate,
// error_i = |translation(E_i)|; RMSE and max over i. The rotation RPE is the angle
// of rotation(E_i) (evo's "angle_deg"). ATE: RMSE of |p_est - p_true| over all
// keyframes, with no alignment: estimate and truth share the world frame (the prior
// and GPS anchor the estimate there).

#include <vector>

#include "fga/lie.hpp"

namespace fga {

struct TrajectoryErrors {
  int pairs = 0;
  double rpe_trans_rmse = 0.0;  // m
  double rpe_trans_max = 0.0;   // m
  double rpe_rot_rmse_deg = 0.0;
  double rpe_rot_max_deg = 0.0;
  double ate_rmse = 0.0;        // m
  double ate_max = 0.0;         // m
  std::vector<double> rpe_trans;  // per pair i -> i+1
  std::vector<double> ate;        // per keyframe
};

// next (optional): next[i] replaces estimate[i+1] in pair i (a fixed-lag smoother's
// x_{i+1} at the time x_i was marginalized, i.e. the pair as estimated together).
TrajectoryErrors trajectoryErrors(const std::vector<Pose3>& estimate, const std::vector<Pose3>& truth,
                                  const std::vector<Pose3>* next = nullptr);

}  // namespace fga
