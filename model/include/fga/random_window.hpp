#pragma once
// Random, well-conditioned linearized windows with the LIO shapes (SPEC section 2):
// each factor is built as A = W*J, b = -W*e from a random J with the factor's real
// structure and a random square-root information W of the factor's real kind, so
// the whitened blocks have the fill-in a real linearization has. For solver and
// stream tests and benches until the LIO linearization provides real windows.

#include <cstdint>

#include "fga/linear_system.hpp"

namespace fga {

struct RandomWindowOptions {
  int keyframes = 10;
  int gps_every = 1;      // a GPS factor on every k-th keyframe (0: none)
  double lambda = 0.0;    // > 0: a damping factor (sqrt(lambda)*D, diagonal) on every keyframe
  double scale = 1.0;     // overall magnitude of A and b
  std::uint64_t seed = 1;
};

// Factors per keyframe j, in chain order: prior (j = 0), GPS, LiDAR (j, j+1),
// IMU (j, j+1), bias (j, j+1), damping.
//   prior:   pose 6x6 dense J, velocity I, bias I; diagonal W per part
//   GPS:     J = [0 | R | 0 | 0], dense 3x3 upper-triangular W
//   LiDAR:   J = [-Ad (6x6 dense) on pose_j | I on pose_j+1], dense 6x6 upper-triangular W
//   IMU:     J dense on R,p,v of x_j, b_j and R,p,v of x_j+1 (24 columns), dense 9x9 W
//   bias:    J = [-I | I] on the bias columns, diagonal W
//   damping: diagonal sqrt(lambda)*D, b = 0
LinearWindow makeRandomWindow(const RandomWindowOptions& options);

}  // namespace fga
