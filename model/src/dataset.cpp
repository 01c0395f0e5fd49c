// Dataset generators and loaders (see fga/dataset.hpp).
#include "fga/dataset.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iomanip>
#include <memory>
#include <random>
#include <sstream>

namespace fga {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ------------------------------------------------------------------ parsing
std::string where(const std::string& file, int line) {
  return file + ":" + std::to_string(line);
}

double parseNumber(const std::string& token, const std::string& file, int line,
                   const std::string& field) {
  const char* begin = token.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (token.empty() || end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    throw DataError(where(file, line) + ": field '" + field + "': cannot read '" + token +
                    "' as a finite number");
  }
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  if (sep == ' ') {
    std::istringstream in(s);
    std::string tok;
    while (in >> tok) out.push_back(tok);
    return out;
  }
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r' && c != ' ' && c != '\t') {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

std::ifstream openOrThrow(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DataError(path + ": cannot open file");
  return in;
}

// ------------------------------------------------------------------ random numbers
// Box-Muller on mt19937_64 (portable, unlike std::normal_distribution).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = 0.0;
    do {
      u1 = uniform();
    } while (u1 <= 0.0);
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * kPi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * kPi * u2);
  }
  Vector3 vector(double sigma) {
    const double a = (*this)(), b = (*this)(), c = (*this)();
    return sigma * Vector3(a, b, c);
  }
  double uniform() { return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0); }

 private:
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// ------------------------------------------------------------------ motion models
// A sum of sinusoids A sin(2 pi f t + phase) with its derivative.
struct SinSum {
  struct Term {
    double amplitude, frequency, phase;
  };
  std::vector<Term> terms;
  double value(double t) const {
    double s = 0.0;
    for (const Term& k : terms) s += k.amplitude * std::sin(2 * kPi * k.frequency * t + k.phase);
    return s;
  }
  double derivative(double t) const {
    double s = 0.0;
    for (const Term& k : terms) {
      s += k.amplitude * 2 * kPi * k.frequency * std::cos(2 * kPi * k.frequency * t + k.phase);
    }
    return s;
  }
};

// Natural cubic spline through (t_i, y_i).
class CubicSpline {
 public:
  CubicSpline() = default;
  CubicSpline(std::vector<double> t, std::vector<double> y) : t_(std::move(t)), y_(std::move(y)) {
    const int n = static_cast<int>(t_.size());
    m_.assign(n, 0.0);
    if (n < 3) return;
    std::vector<double> diag(n, 1.0), upper(n, 0.0), lower(n, 0.0), rhs(n, 0.0);
    for (int i = 1; i < n - 1; ++i) {
      const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
      lower[i] = h0;
      diag[i] = 2 * (h0 + h1);
      upper[i] = h1;
      rhs[i] = 6 * ((y_[i + 1] - y_[i]) / h1 - (y_[i] - y_[i - 1]) / h0);
    }
    // Thomas algorithm.
    for (int i = 1; i < n; ++i) {
      const double w = lower[i] / diag[i - 1];
      diag[i] -= w * upper[i - 1];
      rhs[i] -= w * rhs[i - 1];
    }
    m_[n - 1] = rhs[n - 1] / diag[n - 1];
    for (int i = n - 2; i >= 0; --i) m_[i] = (rhs[i] - upper[i] * m_[i + 1]) / diag[i];
  }
  double value(double t) const { return eval(t, false); }
  double derivative(double t) const { return eval(t, true); }
  double front() const { return t_.front(); }
  double back() const { return t_.back(); }

 private:
  double eval(double t, bool deriv) const {
    int lo = 0, hi = static_cast<int>(t_.size()) - 1;
    t = std::min(std::max(t, t_.front()), t_.back());
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      (t_[mid] > t ? hi : lo) = mid;
    }
    const double h = t_[hi] - t_[lo];
    const double A = (t_[hi] - t) / h, B = (t - t_[lo]) / h;
    if (deriv) {
      return (y_[hi] - y_[lo]) / h - (3 * A * A - 1) / 6 * h * m_[lo] + (3 * B * B - 1) / 6 * h * m_[hi];
    }
    return A * y_[lo] + B * y_[hi] + ((A * A * A - A) * m_[lo] + (B * B * B - B) * m_[hi]) * h * h / 6;
  }
  std::vector<double> t_, y_, m_;
};

// Attitude and world velocity as smooth functions of time.
struct Motion {
  Vector3 p0 = Vector3::Zero();
  double duration = 600.0;
  std::function<Matrix3(double)> attitude;
  std::function<Vector3(double)> velocity;
};

SinSum randomSinSum(Gaussian& g, std::initializer_list<std::pair<double, double>> amp_freq) {
  SinSum s;
  for (const auto& af : amp_freq) s.terms.push_back({af.first, af.second, 2 * kPi * g.uniform()});
  return s;
}

// Hand-held walking at ~1.4 m/s: slow turns, gait bounce (1.8 Hz) and sway (0.9 Hz).
Motion walkingMotion(Gaussian& g) {
  const SinSum heading = randomSinSum(g, {{0.9, 0.011}, {0.5, 0.03}});
  const SinSum speed = randomSinSum(g, {{0.07, 0.05}});
  const SinSum bounce = randomSinSum(g, {{0.03, 1.8}});
  const SinSum sway = randomSinSum(g, {{0.02, 0.9}});
  const SinSum yaw_wobble = randomSinSum(g, {{0.05, 0.9}});
  const SinSum pitch = randomSinSum(g, {{0.03, 1.8}, {0.05, 0.03}});
  const SinSum roll = randomSinSum(g, {{0.04, 0.9}});
  Motion m;
  m.duration = 900.0;
  m.velocity = [=](double t) {
    const double psi = heading.value(t);
    const Vector3 fwd(std::cos(psi), std::sin(psi), 0.0), left(-std::sin(psi), std::cos(psi), 0.0);
    return Vector3(1.4 * (1.0 + speed.value(t)) * fwd + sway.derivative(t) * left +
                   bounce.derivative(t) * Vector3::UnitZ());
  };
  m.attitude = [=](double t) {
    return rotationFromRpy(roll.value(t), pitch.value(t), heading.value(t) + yaw_wobble.value(t));
  };
  return m;
}

// Ground vehicle at ~2 m/s on rough ground: bumps, roll and pitch vibration.
Motion parkMotion(Gaussian& g) {
  const SinSum heading = randomSinSum(g, {{1.2, 0.007}, {0.6, 0.018}});
  const SinSum speed = randomSinSum(g, {{0.1, 0.03}});
  const SinSum bumps = randomSinSum(g, {{0.05, 0.7}, {0.02, 1.9}});
  const SinSum roll = randomSinSum(g, {{0.03, 1.3}, {0.015, 2.9}});
  const SinSum pitch = randomSinSum(g, {{0.03, 1.1}, {0.015, 3.3}});
  Motion m;
  m.duration = 1800.0;
  m.velocity = [=](double t) {
    const double psi = heading.value(t);
    return Vector3(2.0 * (1.0 + speed.value(t)) * std::cos(psi),
                   2.0 * (1.0 + speed.value(t)) * std::sin(psi), bumps.derivative(t));
  };
  m.attitude = [=](double t) {
    return rotationFromRpy(roll.value(t), pitch.value(t), heading.value(t));
  };
  return m;
}

// The KITTI drive: natural cubic splines through the GPS track (positions), heading
// from the track's direction (held while nearly stopped), small vibrations.
Motion kittiMotion(Gaussian& g) {
  const std::vector<GpsFix> fixes = loadKittiGps(dataDirectory() + "/KittiGps_converted.txt");
  std::vector<double> t, x, y, z, yaw;
  for (const GpsFix& f : fixes) {
    t.push_back(f.t - fixes.front().t);
    x.push_back(f.p.x());
    y.push_back(f.p.y());
    z.push_back(f.p.z());
  }
  auto sx = std::make_shared<CubicSpline>(t, x);
  auto sy = std::make_shared<CubicSpline>(t, y);
  auto sz = std::make_shared<CubicSpline>(t, z);
  double last = 0.0;
  bool have = false;
  for (size_t i = 0; i < t.size(); ++i) {
    const double vx = sx->derivative(t[i]), vy = sy->derivative(t[i]);
    if (std::hypot(vx, vy) > 1.0) {
      double a = std::atan2(vy, vx);
      if (have) {
        while (a - last > kPi) a -= 2 * kPi;
        while (a - last < -kPi) a += 2 * kPi;
      } else {
        // Back-fill the start with the first good heading.
        for (double& v : yaw) v = a;
      }
      last = a;
      have = true;
    }
    yaw.push_back(last);
  }
  auto syaw = std::make_shared<CubicSpline>(t, yaw);
  const SinSum roll = randomSinSum(g, {{0.004, 1.7}, {0.002, 4.1}});
  const SinSum pitch = randomSinSum(g, {{0.004, 1.3}, {0.002, 3.7}});
  Motion m;
  m.p0 = Vector3(x.front(), y.front(), z.front());
  m.duration = t.back();
  m.velocity = [=](double s) { return Vector3(sx->derivative(s), sy->derivative(s), sz->derivative(s)); };
  m.attitude = [=](double s) { return rotationFromRpy(roll.value(s), pitch.value(s), syaw->value(s)); };
  return m;
}

}  // namespace

// ------------------------------------------------------------------ public API
std::string dataDirectory() {
  if (const char* env = std::getenv("FGA_DATA_DIR")) {
    if (*env) return env;
  }
#ifdef FGA_SOURCE_DIR
  return std::string(FGA_SOURCE_DIR) + "/../shared/data/gtsam-kitti";
#else
  return "../shared/data/gtsam-kitti";
#endif
}

NoiseProfile noiseProfile(const std::string& dataset) {
  NoiseProfile n;
  const double deg = kPi / 180.0;
  n.imu.integration_sigma2 = 1e-8;
  if (dataset == "walking" || dataset == "park") {
    n.imu.gravity = Vector3(0, 0, -9.80511);
    n.imu_rate_hz = 500.0;
    n.imu.acc_sigma = 3.99e-3;
    n.imu.gyro_sigma = 1.56e-3;
    n.acc_bias_sigma = 6.44e-5;
    n.gyro_bias_sigma = 3.56e-5;
    if (dataset == "walking") {
      n.lidar_pos_sigma = 0.01;
      n.lidar_rot_sigma = 0.05 * deg;
      n.gps_sigma = 0.5;
    } else {
      n.lidar_pos_sigma = 0.02;
      n.lidar_rot_sigma = 0.1 * deg;
      n.gps_sigma = 2.0;
    }
  } else if (dataset == "kitti-gps") {
    const KittiImuMetadata md =
        loadKittiImuMetadata(dataDirectory() + "/KittiEquivBiasedImu_metadata.txt");
    n.imu.gravity = Vector3(0, 0, -9.8);
    n.imu_rate_hz = 100.0;
    n.imu.acc_sigma = md.accelerometer_sigma;
    n.imu.gyro_sigma = md.gyroscope_sigma;
    n.acc_bias_sigma = md.accelerometer_bias_sigma;
    n.gyro_bias_sigma = md.gyroscope_bias_sigma;
    n.lidar_pos_sigma = 0.02;
    n.lidar_rot_sigma = 0.1 * deg;
    n.gps_sigma = 0.3;
  } else {
    throw std::invalid_argument("unknown dataset '" + dataset + "' (walking, park, kitti-gps)");
  }
  n.prior_pose_sigma = 1e-2;
  n.prior_vel_sigma = 0.1;
  n.prior_bias_sigma = 1e-3;
  return n;
}

Problem makeDataset(const DatasetOptions& o) {
  Problem pb;
  pb.dataset = o.dataset;
  pb.noise = noiseProfile(o.dataset);
  const NoiseProfile& n = pb.noise;
  Gaussian motion_rng(o.seed * 0x9E3779B97F4A7C15ull + 1);
  Gaussian g(o.seed);

  Motion m;
  if (o.dataset == "walking") m = walkingMotion(motion_rng);
  else if (o.dataset == "park") m = parkMotion(motion_rng);
  else m = kittiMotion(motion_rng);
  const double duration = o.max_duration > 0.0 ? std::min(o.max_duration, m.duration) : m.duration;

  const double dt = 1.0 / n.imu_rate_hz;
  const double sa = n.imu.acc_sigma / std::sqrt(dt), sg = n.imu.gyro_sigma / std::sqrt(dt);
  const double sba = n.acc_bias_sigma * std::sqrt(dt), sbg = n.gyro_bias_sigma * std::sqrt(dt);

  State x;
  x.R = m.attitude(0.0);
  x.p = m.p0;
  x.v = m.velocity(0.0);
  x.bias_acc = g.vector(n.prior_bias_sigma);
  x.bias_gyro = g.vector(n.prior_bias_sigma);
  pb.times.push_back(0.0);
  pb.truth.push_back(x);
  std::vector<ImuSample> current;

  for (long k = 0;; ++k) {
    const double t0 = k * dt, t1 = (k + 1) * dt;
    if (t1 > duration) break;
    // True motion over [t0, t1): constant body rate, constant world acceleration.
    const Matrix3 R1 = m.attitude(t1);
    const Vector3 w = so3Log(x.R.transpose() * R1) / dt;
    const Vector3 a_w = (m.velocity(t1) - m.velocity(t0)) / dt;
    ImuSample s;
    s.dt = dt;
    s.acc = x.R.transpose() * (a_w - n.imu.gravity) + x.bias_acc + g.vector(sa);
    s.gyro = w + x.bias_gyro + g.vector(sg);
    current.push_back(s);
    x.p += x.v * dt + 0.5 * a_w * dt * dt;
    x.v += a_w * dt;
    x.R = x.R * so3Exp(w * dt);
    x.bias_acc += g.vector(sba);
    x.bias_gyro += g.vector(sbg);

    const State& kf = pb.truth.back();
    if ((x.p - kf.p).norm() >= o.keyframe_distance ||
        so3Log(kf.R.transpose() * x.R).norm() >= o.keyframe_angle) {
      pb.times.push_back(t1);
      pb.truth.push_back(x);
      pb.imu.push_back(current);
      current.clear();
      if (o.keyframes > 0 && pb.keyframes() >= o.keyframes) break;
    }
  }
  if (pb.keyframes() < 2) throw std::runtime_error("makeDataset: fewer than two keyframes");

  // LiDAR odometry: true relative pose times a random perturbation.
  for (int i = 0; i + 1 < pb.keyframes(); ++i) {
    Vector6 noise;
    noise << g.vector(n.lidar_rot_sigma), g.vector(n.lidar_pos_sigma);
    pb.lidar.push_back(pb.truth[i].pose().between(pb.truth[i + 1].pose()) * se3Exp(noise));
  }

  // GPS: 1 Hz fixes (kitti-gps: the track's own fix times) on the nearest keyframe.
  std::vector<double> fix_times;
  if (o.dataset == "kitti-gps") {
    const auto fixes = loadKittiGps(dataDirectory() + "/KittiGps_converted.txt");
    for (const auto& f : fixes) fix_times.push_back(f.t - fixes.front().t);
  } else {
    for (double t = 1.0; t <= pb.times.back() + 0.5; t += 1.0) fix_times.push_back(t);
  }
  pb.gps.assign(pb.keyframes(), std::nullopt);
  std::vector<double> gps_gap(pb.keyframes(), 1e9);
  for (double tf : fix_times) {
    if (tf > pb.times.back() + 0.5) break;
    int best = 0;
    for (int i = 1; i < pb.keyframes(); ++i) {
      if (std::abs(pb.times[i] - tf) < std::abs(pb.times[best] - tf)) best = i;
    }
    const double gap = std::abs(pb.times[best] - tf);
    if (gap < 0.5 && gap < gps_gap[best]) {
      gps_gap[best] = gap;
      pb.gps[best] = pb.truth[best].p;
    }
  }
  for (int i = 0; i < pb.keyframes(); ++i) {
    if (pb.gps[i]) pb.gps[i] = *pb.gps[i] + g.vector(n.gps_sigma);
  }

  // Prior on x_0: the truth moved by a draw of the prior's own noise; biases zero.
  Vector15 d = Vector15::Zero();
  d.head<3>() = g.vector(n.prior_pose_sigma);
  d.segment<3>(3) = g.vector(n.prior_pose_sigma);
  d.segment<3>(6) = g.vector(n.prior_vel_sigma);
  pb.prior = pb.truth[0].retract(d);
  pb.prior.bias_acc.setZero();
  pb.prior.bias_gyro.setZero();
  return pb;
}

// ------------------------------------------------------------------ loaders
std::vector<GpsFix> loadKittiGps(const std::string& path) {
  std::ifstream in = openOrThrow(path);
  std::string line;
  int lineno = 0;
  static const char* kFields[] = {"Time", "X", "Y", "Z"};
  if (!std::getline(in, line)) throw DataError(where(path, 1) + ": empty file, expected header Time,X,Y,Z");
  ++lineno;
  {
    const auto h = split(line, ',');
    if (h.size() != 4 || h[0] != "Time" || h[1] != "X" || h[2] != "Y" || h[3] != "Z") {
      throw DataError(where(path, 1) + ": header: expected 'Time,X,Y,Z', found '" + line + "'");
    }
  }
  std::vector<GpsFix> out;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto f = split(line, ',');
    if (f.size() != 4) {
      throw DataError(where(path, lineno) + ": expected 4 fields (Time,X,Y,Z), found " +
                      std::to_string(f.size()));
    }
    GpsFix fix;
    fix.t = parseNumber(f[0], path, lineno, kFields[0]);
    for (int k = 0; k < 3; ++k) fix.p(k) = parseNumber(f[k + 1], path, lineno, kFields[k + 1]);
    if (!out.empty() && fix.t <= out.back().t) {
      throw DataError(where(path, lineno) + ": field 'Time': not increasing");
    }
    out.push_back(fix);
  }
  if (out.size() < 2) throw DataError(path + ": fewer than two GPS rows");
  return out;
}

KittiImuMetadata loadKittiImuMetadata(const std::string& path) {
  std::ifstream in = openOrThrow(path);
  static const char* kFields[] = {"BodyPtx", "BodyPty", "BodyPtz", "BodyPrx",
                                  "BodyPry", "BodyPrz", "AccelerometerSigma", "GyroscopeSigma",
                                  "IntegrationSigma", "AccelerometerBiasSigma",
                                  "GyroscopeBiasSigma", "AverageDeltaT"};
  std::string header, values;
  if (!std::getline(in, header)) throw DataError(where(path, 1) + ": empty file");
  const auto names = split(header, ' ');
  if (names.size() != 12) {
    throw DataError(where(path, 1) + ": header: expected 12 names, found " + std::to_string(names.size()));
  }
  for (int k = 0; k < 12; ++k) {
    if (names[k] != kFields[k]) {
      throw DataError(where(path, 1) + ": header field " + std::to_string(k + 1) + ": expected '" +
                      kFields[k] + "', found '" + names[k] + "'");
    }
  }
  if (!std::getline(in, values)) throw DataError(where(path, 2) + ": missing the line of values");
  const auto v = split(values, ' ');
  if (v.size() != 12) {
    throw DataError(where(path, 2) + ": expected 12 values, found " + std::to_string(v.size()));
  }
  double x[12];
  for (int k = 0; k < 12; ++k) x[k] = parseNumber(v[k], path, 2, kFields[k]);
  KittiImuMetadata md;
  for (int k = 0; k < 6; ++k) md.body_p_sensor(k) = x[k];
  md.accelerometer_sigma = x[6];
  md.gyroscope_sigma = x[7];
  md.integration_sigma = x[8];
  md.accelerometer_bias_sigma = x[9];
  md.gyroscope_bias_sigma = x[10];
  md.average_delta_t = x[11];
  return md;
}

std::vector<StampedPose> loadTum(const std::string& path) {
  std::ifstream in = openOrThrow(path);
  static const char* kFields[] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  std::vector<StampedPose> out;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto f = split(line, ' ');
    if (f.size() != 8) {
      throw DataError(where(path, lineno) + ": expected 8 fields (timestamp tx ty tz qx qy qz qw), found " +
                      std::to_string(f.size()));
    }
    double v[8];
    for (int k = 0; k < 8; ++k) v[k] = parseNumber(f[k], path, lineno, kFields[k]);
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    const double qn = q.norm();
    if (std::abs(qn - 1.0) > 1e-3) {
      throw DataError(where(path, lineno) + ": field 'qw': quaternion norm " + std::to_string(qn) +
                      " is not 1");
    }
    StampedPose sp;
    sp.t = v[0];
    sp.pose = Pose3(q.normalized().toRotationMatrix(), Vector3(v[1], v[2], v[3]));
    out.push_back(sp);
  }
  return out;
}

std::vector<StampedPose> loadPoseChain(const std::string& path) {
  std::ifstream in = openOrThrow(path);
  static const char* kFields[] = {"id", "r11", "r12", "r13", "tx", "r21", "r22", "r23", "ty",
                                  "r31", "r32", "r33", "tz", "m41", "m42", "m43", "m44"};
  std::vector<StampedPose> out;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto f = split(line, ' ');
    if (f.size() != 17) {
      throw DataError(where(path, lineno) + ": expected 17 fields (id and a 4x4 row-major pose), found " +
                      std::to_string(f.size()));
    }
    double v[17];
    for (int k = 0; k < 17; ++k) v[k] = parseNumber(f[k], path, lineno, kFields[k]);
    Matrix3 R;
    R << v[1], v[2], v[3], v[5], v[6], v[7], v[9], v[10], v[11];
    if ((R.transpose() * R - Matrix3::Identity()).norm() > 1e-3 || R.determinant() < 0.0) {
      throw DataError(where(path, lineno) + ": field 'r11'..'r33': not a rotation matrix");
    }
    StampedPose sp;
    sp.t = v[0];
    sp.pose = Pose3(orthonormalize(R), Vector3(v[4], v[8], v[12]));
    out.push_back(sp);
  }
  return out;
}

void writeTum(const std::string& path, const std::vector<double>& times,
              const std::vector<Pose3>& poses) {
  std::ofstream out(path);
  if (!out) throw DataError(path + ": cannot write file");
  out << "# timestamp tx ty tz qx qy qz qw\n" << std::setprecision(12);
  for (size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Quaterniond q(poses[i].R);
    out << times[i] << ' ' << poses[i].p.x() << ' ' << poses[i].p.y() << ' ' << poses[i].p.z() << ' '
        << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
  }
}

}  // namespace fga
