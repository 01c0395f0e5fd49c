#pragma once
// LIO problem generators (SPEC section 7) and loaders for the shared data files
// and TUM trajectories. A malformed file throws DataError naming file, line, field.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "fga/graph.hpp"

namespace fga {

class DataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The shared data folder: $FGA_DATA_DIR if set, else <repo>/../shared/data/gtsam-kitti.
std::string dataDirectory();

// Noise figures and fixed parameters of "walking", "park" or "kitti-gps".
NoiseProfile noiseProfile(const std::string& dataset);

struct DatasetOptions {
  std::string dataset = "walking";  // walking | park | kitti-gps
  int keyframes = 200;              // stop after this many keyframes (0: the whole run)
  std::uint64_t seed = 1;
  double keyframe_distance = 1.0;   // m
  double keyframe_angle = 0.2;      // rad
  double max_duration = 0.0;        // s of simulated motion (0: the profile's default)
};

// Generates a problem: smooth ground truth, 500 Hz (100 Hz for kitti-gps) IMU with
// white noise and random-walk biases, keyframes every ~1 m or 0.2 rad, LiDAR relative
// poses with noise, GPS at 1 Hz on the keyframe nearest each fix. Deterministic by seed.
Problem makeDataset(const DatasetOptions& options);

// ------------------------------------------------------------------ loaders
struct GpsFix {
  double t = 0.0;
  Vector3 p = Vector3::Zero();
};
// KittiGps_converted.txt: header "Time,X,Y,Z", then CSV rows.
std::vector<GpsFix> loadKittiGps(const std::string& path);

struct KittiImuMetadata {
  Vector6 body_p_sensor = Vector6::Zero();  // x y z roll pitch yaw
  double accelerometer_sigma = 0.0;
  double gyroscope_sigma = 0.0;
  double integration_sigma = 0.0;
  double accelerometer_bias_sigma = 0.0;
  double gyroscope_bias_sigma = 0.0;
  double average_delta_t = 0.0;
};
// KittiEquivBiasedImu_metadata.txt: one header line, one line of 12 numbers.
KittiImuMetadata loadKittiImuMetadata(const std::string& path);

// TUM trajectory: "timestamp tx ty tz qx qy qz qw" per line; '#' comments.
struct StampedPose {
  double t = 0.0;
  Pose3 pose;
};
std::vector<StampedPose> loadTum(const std::string& path);
// pose_chains/VO_camera_poses00.txt: "id r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz
// 0 0 0 1" per line (a 4x4 row-major pose); t of each StampedPose is the id.
std::vector<StampedPose> loadPoseChain(const std::string& path);

void writeTum(const std::string& path, const std::vector<double>& times,
              const std::vector<Pose3>& poses);

}  // namespace fga
