// Trajectory error metrics (see fga/metrics.hpp).
#include "fga/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fga {

TrajectoryErrors trajectoryErrors(const std::vector<Pose3>& estimate, const std::vector<Pose3>& truth,
                                  const std::vector<Pose3>* next) {
  if (estimate.size() != truth.size()) throw std::invalid_argument("trajectoryErrors: size mismatch");
  constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
  TrajectoryErrors e;
  double sum_t = 0.0, sum_r = 0.0, sum_a = 0.0;
  for (size_t i = 0; i + 1 < estimate.size(); ++i) {
    const Pose3 E = truth[i].between(truth[i + 1]).inverse() * estimate[i].between(next ? (*next)[i] : estimate[i + 1]);
    const double t = E.p.norm();
    const double r = so3Log(E.R).norm() * kRadToDeg;
    e.rpe_trans.push_back(t);
    sum_t += t * t;
    sum_r += r * r;
    e.rpe_trans_max = std::max(e.rpe_trans_max, t);
    e.rpe_rot_max_deg = std::max(e.rpe_rot_max_deg, r);
  }
  e.pairs = static_cast<int>(e.rpe_trans.size());
  if (e.pairs > 0) {
    e.rpe_trans_rmse = std::sqrt(sum_t / e.pairs);
    e.rpe_rot_rmse_deg = std::sqrt(sum_r / e.pairs);
  }
  for (size_t i = 0; i < estimate.size(); ++i) {
    const double a = (estimate[i].p - truth[i].p).norm();
    e.ate.push_back(a);
    sum_a += a * a;
    e.ate_max = std::max(e.ate_max, a);
  }
  if (!estimate.empty()) e.ate_rmse = std::sqrt(sum_a / estimate.size());
  return e;
}

}  // namespace fga
