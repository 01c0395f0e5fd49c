// Data-set generators (determinism, keyframe rule, GPS placement, noise statistics
// through the factors), loaders' errors, TUM round trip, metrics.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>

#include "fga/dataset.hpp"
#include "fga/metrics.hpp"

namespace fga {
namespace {

// The shared KITTI files live outside the repository (SPEC section 7); without them
// the tests that need them are skipped, not failed.
inline bool haveKittiData() {
  return static_cast<bool>(std::ifstream(dataDirectory() + "/KittiGps_converted.txt"));
}
#define FGA_REQUIRE_KITTI()                                                   \
  if (!haveKittiData()) GTEST_SKIP() << "no shared data at " << dataDirectory()

Problem small(const std::string& name, std::uint64_t seed = 1, int keyframes = 60) {
  DatasetOptions o;
  o.dataset = name;
  o.seed = seed;
  o.keyframes = keyframes;
  return makeDataset(o);
}

TEST(Dataset, DeterministicBySeed) {
  const Problem a = small("walking", 7), b = small("walking", 7), c = small("walking", 8);
  ASSERT_EQ(a.keyframes(), b.keyframes());
  for (int i = 0; i < a.keyframes(); ++i) {
    EXPECT_EQ(a.times[i], b.times[i]);
    EXPECT_EQ(a.truth[i].p, b.truth[i].p);
  }
  EXPECT_EQ(a.imu[3][10].acc, b.imu[3][10].acc);
  EXPECT_NE(a.imu[3][10].acc, c.imu[3][10].acc);
}

class DatasetProfile : public ::testing::TestWithParam<const char*> {};

TEST_P(DatasetProfile, KeyframeRuleAndGps) {
  if (std::string(GetParam()) == "kitti-gps") FGA_REQUIRE_KITTI();
  const Problem p = small(GetParam());
  ASSERT_EQ(p.keyframes(), 60);
  ASSERT_EQ(p.imu.size(), 59u);
  ASSERT_EQ(p.lidar.size(), 59u);
  int gps = 0;
  for (int i = 0; i + 1 < p.keyframes(); ++i) {
    const double dist = (p.truth[i + 1].p - p.truth[i].p).norm();
    const double ang = so3Log(p.truth[i].R.transpose() * p.truth[i + 1].R).norm();
    EXPECT_TRUE(dist >= 1.0 || ang >= 0.2) << i;
    EXPECT_LT(dist, 1.2) << i;  // one IMU step past the threshold at most
    double dt = 0.0;
    for (const auto& s : p.imu[i]) dt += s.dt;
    EXPECT_NEAR(dt, p.times[i + 1] - p.times[i], 1e-9);
  }
  for (int i = 0; i < p.keyframes(); ++i) {
    if (!p.gps[i]) continue;
    ++gps;
    EXPECT_LT((*p.gps[i] - p.truth[i].p).norm(), 6.0 * p.noise.gps_sigma);
  }
  const double span = p.times.back() - p.times.front();
  EXPECT_GE(gps, static_cast<int>(span) - 3);  // ~1 Hz
  EXPECT_LE(gps, static_cast<int>(span) + 2);
}

// Whitened factor errors at the ground truth are chi-square distributed: their mean
// squared norm per factor is close to the factor's dimension. This checks generator,
// preintegration and noise models together.
TEST_P(DatasetProfile, FactorErrorsAtTruthAreChiSquare) {
  if (std::string(GetParam()) == "kitti-gps") FGA_REQUIRE_KITTI();
  const Problem p = small(GetParam(), 3, 120);
  FactorGraph g(p);
  for (int k = 0; k + 1 < p.keyframes(); ++k) g.addInterval(k, p.truth[k].bias_acc, p.truth[k].bias_gyro);
  double imu = 0.0, lidar = 0.0, bias = 0.0, gps = 0.0;
  int n_gps = 0;
  const int m = g.intervals();
  for (int k = 0; k < m; ++k) {
    imu += 2.0 * g.imu(k).cost(p.truth[k], p.truth[k + 1]);
    lidar += 2.0 * g.lidar(k).cost(p.truth[k], p.truth[k + 1]);
    bias += 2.0 * g.bias(k).cost(p.truth[k], p.truth[k + 1]);
  }
  for (int k = 0; k < p.keyframes(); ++k) {
    if (g.gps(k)) {
      gps += 2.0 * g.gps(k)->cost(p.truth[k]);
      ++n_gps;
    }
  }
  // Means of m chi-square(d) draws: sd = sqrt(2d/m).
  EXPECT_NEAR(imu / m, 9.0, 4.0 * std::sqrt(18.0 / m)) << GetParam();
  EXPECT_NEAR(lidar / m, 6.0, 4.0 * std::sqrt(12.0 / m)) << GetParam();
  EXPECT_NEAR(bias / m, 6.0, 4.0 * std::sqrt(12.0 / m)) << GetParam();
  EXPECT_NEAR(gps / n_gps, 3.0, 4.0 * std::sqrt(6.0 / n_gps)) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Profiles, DatasetProfile, ::testing::Values("walking", "park", "kitti-gps"));

TEST(Dataset, KittiFollowsTheRealTrack) {
  FGA_REQUIRE_KITTI();
  const Problem p = small("kitti-gps", 1, 400);
  const auto fixes = loadKittiGps(dataDirectory() + "/KittiGps_converted.txt");
  EXPECT_LT((p.truth[0].p - fixes[0].p).norm(), 1e-9);
  EXPECT_EQ(p.noise.imu_rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(p.noise.imu.gravity.z(), -9.8);
  EXPECT_DOUBLE_EQ(p.noise.imu.acc_sigma, 0.01);
  EXPECT_DOUBLE_EQ(p.noise.gyro_bias_sigma, 2.91e-6);
  // Keyframes close to a fix time lie on the track (the spline interpolates it).
  int checked = 0;
  for (const auto& f : fixes) {
    const double t = f.t - fixes[0].t;
    for (int i = 0; i < p.keyframes(); ++i) {
      if (std::abs(p.times[i] - t) < 0.011) {
        EXPECT_LT((p.truth[i].p - f.p).norm(), 0.2) << t;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 3);
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

void expectDataError(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no DataError thrown";
  } catch (const DataError& e) {
    const std::string msg = e.what();
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

TEST(Loaders, KittiGpsErrorsNameFileLineField) {
  const std::string bad = writeTemp("gps_bad.txt", "Time,X,Y,Z\n1.0,2.0,3.0,4.0\n2.0,2.5,abc,4.0\n");
  expectDataError([&] { loadKittiGps(bad); }, {"gps_bad.txt", ":3:", "'Y'", "abc"});
  const std::string short_row = writeTemp("gps_short.txt", "Time,X,Y,Z\n1.0,2.0,3.0\n");
  expectDataError([&] { loadKittiGps(short_row); }, {"gps_short.txt", ":2:", "4 fields"});
  const std::string header = writeTemp("gps_header.txt", "T,X,Y,Z\n1,2,3,4\n");
  expectDataError([&] { loadKittiGps(header); }, {"gps_header.txt", ":1:", "header"});
  expectDataError([&] { loadKittiGps("/nonexistent/file.txt"); }, {"/nonexistent/file.txt", "cannot open"});
  if (haveKittiData()) {
    const auto fixes = loadKittiGps(dataDirectory() + "/KittiGps_converted.txt");
    EXPECT_EQ(fixes.size(), 470u);
  }
}

TEST(Loaders, KittiMetadata) {
  FGA_REQUIRE_KITTI();
  const auto md = loadKittiImuMetadata(dataDirectory() + "/KittiEquivBiasedImu_metadata.txt");
  EXPECT_DOUBLE_EQ(md.accelerometer_sigma, 0.01);
  EXPECT_DOUBLE_EQ(md.gyroscope_sigma, 0.000175);
  EXPECT_DOUBLE_EQ(md.accelerometer_bias_sigma, 0.000167);
  EXPECT_NEAR(md.average_delta_t, 0.0100395, 1e-7);
  const std::string bad = writeTemp(
      "meta_bad.txt",
      "BodyPtx BodyPty BodyPtz BodyPrx BodyPry BodyPrz AccelerometerSigma GyroscopeSigma "
      "IntegrationSigma AccelerometerBiasSigma GyroscopeBiasSigma AverageDeltaT\n"
      "0 0 0 0 0 0 0.01 x 0 0.000167 2.91e-006 0.01\n");
  expectDataError([&] { loadKittiImuMetadata(bad); }, {"meta_bad.txt", ":2:", "GyroscopeSigma"});
}

TEST(Loaders, TumRoundTripAndErrors) {
  std::mt19937_64 rng(5);
  std::vector<Pose3> poses;
  std::vector<double> times;
  for (int i = 0; i < 5; ++i) {
    poses.push_back(se3Exp(Vector6::Random()));
    times.push_back(0.1 * i);
  }
  const std::string path = ::testing::TempDir() + "/traj.tum";
  writeTum(path, times, poses);
  const auto back = loadTum(path);
  ASSERT_EQ(back.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(back[i].t, times[i], 1e-12);
    EXPECT_LT((back[i].pose.p - poses[i].p).norm(), 1e-10);
    EXPECT_LT((back[i].pose.R - poses[i].R).norm(), 1e-10);
  }
  const std::string bad = writeTemp("bad.tum", "# c\n0 1 2 3 0 0 0 1\n1 1 2 3 0 0 zz 1\n");
  expectDataError([&] { loadTum(bad); }, {"bad.tum", ":3:", "'qz'"});
  const std::string few = writeTemp("few.tum", "0 1 2 3 0 0 0\n");
  expectDataError([&] { loadTum(few); }, {"few.tum", ":1:", "8 fields"});
  const std::string norm = writeTemp("norm.tum", "0 1 2 3 0 0 0 2\n");
  expectDataError([&] { loadTum(norm); }, {"norm.tum", ":1:", "quaternion"});
}

TEST(Loaders, KittiPoseChain) {
  FGA_REQUIRE_KITTI();
  const auto chain = loadPoseChain(dataDirectory() + "/pose_chains/VO_camera_poses00.txt");
  ASSERT_EQ(chain.size(), 135u);
  double length = 0.0;
  for (size_t i = 1; i < chain.size(); ++i) length += (chain[i].pose.p - chain[i - 1].pose.p).norm();
  EXPECT_NEAR(length, 110.7, 1.0);  // the data README's figure
  EXPECT_EQ(chain.front().t, 0.0);
  const std::string bad = writeTemp("chain_bad.txt", "0 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n1 1 0 0 x 0 1 0 0 0 0 1 0 0 0 0 1\n");
  expectDataError([&] { loadPoseChain(bad); }, {"chain_bad.txt", ":2:", "'tx'"});
  const std::string notrot = writeTemp("chain_rot.txt", "0 2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n");
  expectDataError([&] { loadPoseChain(notrot); }, {"chain_rot.txt", ":1:", "rotation"});
}

TEST(Metrics, RpeAndAteOnKnownErrors) {
  std::vector<Pose3> truth, est;
  for (int i = 0; i < 10; ++i) truth.push_back(Pose3(so3Exp(Vector3(0, 0, 0.1 * i)), Vector3(i, 0, 0)));
  est = truth;
  est[4].p += Vector3(0.0, 0.1, 0.0);  // one displaced pose: two pairs see 0.1 m
  const TrajectoryErrors e = trajectoryErrors(est, truth);
  EXPECT_EQ(e.pairs, 9);
  EXPECT_NEAR(e.rpe_trans_max, 0.1, 1e-12);
  EXPECT_NEAR(e.rpe_trans_rmse, std::sqrt(2 * 0.01 / 9), 1e-12);
  EXPECT_NEAR(e.ate_rmse, std::sqrt(0.01 / 10), 1e-12);
  EXPECT_NEAR(e.rpe_rot_max_deg, 0.0, 1e-9);
  // A rigid offset of the whole estimate changes ATE, not RPE.
  std::vector<Pose3> shifted = truth;
  for (auto& p : shifted) p.p += Vector3(1, 2, 3);
  const TrajectoryErrors s = trajectoryErrors(shifted, truth);
  EXPECT_NEAR(s.rpe_trans_max, 0.0, 1e-12);
  EXPECT_NEAR(s.ate_rmse, std::sqrt(14.0), 1e-12);
}

}  // namespace
}  // namespace fga
