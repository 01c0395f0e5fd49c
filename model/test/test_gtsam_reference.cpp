// Reference values printed by pip gtsam 4.3.0 (the pinned baseline) for fixed
// inputs, so that the GTSAM-4.3 conventions stay checked without Python. The
// script that printed them builds the same PIM, states and factors:
// PreintegrationParams.MakeSharedU(9.80511), accelerometer / gyroscope covariance
// (3.99e-3)^2 I, (1.56e-3)^2 I, integration 1e-8 I, biasHat ([.02,-.01,.03],
// [.002,-.001,.003]), 200 samples of 5 ms (formulas below); poses from
// Rot3.RzRyRx; ImuFactor / BetweenFactorPose3 / PriorFactorPose3 with unit noise
// for the last two; `linearize(values).jacobian()`.
#include <gtest/gtest.h>

#include <cmath>

#include "fga/factors.hpp"

namespace fga {
namespace {

Matrix3 rzryrx(double x, double y, double z) { return rotationFromRpy(x, y, z); }

struct Fixture {
  PreintegratedImu pim;
  State xi, xj;
  Fixture() {
    ImuParams p;
    p.gravity = Vector3(0, 0, -9.80511);
    pim = PreintegratedImu(p, Vector3(0.02, -0.01, 0.03), Vector3(0.002, -0.001, 0.003));
    for (int k = 0; k < 200; ++k) {
      const double t = k * 0.005;
      const Vector3 a(0.3 + 0.5 * std::sin(t), -0.2 + 0.1 * t, 9.9 + 0.2 * std::cos(2 * t));
      const Vector3 w(0.1 * std::cos(t), -0.2 + 0.05 * t, 0.4 * std::sin(t));
      pim.integrate(a, w, 0.005);
    }
    xi.R = rzryrx(0.1, -0.2, 0.3);
    xi.p = Vector3(1.0, 2.0, 3.0);
    xi.v = Vector3(0.8, 0.3, -0.1);
    xi.bias_acc = Vector3(0.025, -0.012, 0.028);
    xi.bias_gyro = Vector3(0.0022, -0.0013, 0.0027);
    xj.R = rzryrx(0.12, -0.25, 0.55);
    xj.p = Vector3(1.9, 2.5, 2.95);
    xj.v = Vector3(1.0, 0.2, -0.05);
  }
};

template <int N>
void expectVector(const Eigen::Matrix<double, N, 1>& got, const double (&ref)[N], double tol) {
  for (int k = 0; k < N; ++k) EXPECT_NEAR(got(k), ref[k], tol * std::max(1.0, std::abs(ref[k]))) << k;
}

TEST(GtsamReference, PreintegrationAndImuFactor) {
  const Fixture f;
  const double zeta[9] = {0.07647089454341251, -0.17712144147139114, 0.17969559446153766,
                          -0.08489810666920479, -0.2288511534666716, 5.002741440066716,
                          -0.3737543848584627, -0.5720199807839461, 9.944523437743884};
  expectVector<9>(f.pim.preintegrated(), zeta, 1e-12);
  const double cov[9] = {2.4465820904882205e-06, 2.4413908407409423e-06, 2.4411703477668220e-06,
                         1.7306401152829698e-05, 1.7283968921611076e-05, 5.3664067468138281e-06,
                         9.5199494071948360e-05, 9.5081661987256522e-05, 1.6511809011280230e-05};
  const Vector9 cd = f.pim.covariance().diagonal();
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(cd(k) / cov[k], 1.0, 1e-10) << k;

  const ImuFactor factor(f.pim);  // kGtsam43
  const double err[9] = {-0.01916570882501359, -0.15519682949931746, -0.06121752709702027,
                         -1.3474179140349885, -0.5698041080005284, 0.4052949490416647,
                         -2.6763089406151273, -0.7809632556354911, 0.6951224825020439};
  expectVector<9>(factor.error(f.xi, f.xj), err, 1e-11);
  const FactorBlock b = factor.linearize(f.xi, f.xj, 0);
  EXPECT_NEAR((b.A.transpose() * b.A).trace() / 13530392.87685556, 1.0, 1e-9);
  EXPECT_NEAR((b.A.transpose() * b.b).norm() / 553760.457032098, 1.0, 1e-9);
  EXPECT_NEAR(factor.cost(f.xi, f.xj) / 88677.31049720568, 1.0, 1e-9);
}

TEST(GtsamReference, BetweenAndPriorPose3) {
  const Fixture f;
  LidarFactor between;  // unit noise, kGtsam43
  between.z = Pose3(rzryrx(0.01, -0.02, 0.25), Vector3(0.9, 0.4, -0.1));
  const FactorBlock lb = between.linearize(f.xi, f.xj, 0);
  const double b_ref[6] = {-0.06204816059214739, 0.01188429357601306, 0.00279310583608464,
                           -0.01808860554909781, 0.23353110311753592, 0.1601673550649933};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(lb.b(k), b_ref[k], 1e-12) << k;
  // Rows 0 and 3 of GTSAM's [X_i (6) | X_j (6)] Jacobian.
  const double a0[12] = {-0.9689674047420653, -0.24585210896504303, -0.02591006313089284, 0, 0, 0,
                         0.9999875793493032, 0.00133509894231135, -0.00595659000729987, 0, 0, 0};
  const double a3[12] = {-5.2600348358766799e-02, 2.0081904530091516e-01, 5.1239593804240043e-02,
                         -9.6896740474206533e-01, -2.4585210896504303e-01, -2.5910063130892842e-02,
                         -5.3715702883440093e-04, 7.8858158140437812e-02, -1.1759799356466662e-01,
                         9.9998757934930316e-01, 1.3350989423113508e-03, -5.9565900072998702e-03};
  for (int c = 0; c < 6; ++c) {
    EXPECT_NEAR(lb.A(0, c), a0[c], 1e-12);
    EXPECT_NEAR(lb.A(0, 15 + c), a0[6 + c], 1e-12);
    EXPECT_NEAR(lb.A(3, c), a3[c], 1e-12);
    EXPECT_NEAR(lb.A(3, 15 + c), a3[6 + c], 1e-12);
  }

  PriorFactor prior;  // PriorFactorPose3(X(1), pose_i) with unit noise
  prior.prior = f.xi;
  const FactorBlock pb = prior.linearize(f.xj, 0);
  const double pb_ref[6] = {-0.07567912649057662, 0.02268557297417581, -0.24773822835812936,
                            -0.9920093216941771, -0.05344365600693376, 0.28560045367496817};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(pb.b(k), pb_ref[k], 1e-12) << k;
  const double pa4[6] = {-1.4434028896891410e-01, -7.2143532217904677e-04, -4.9435960080967256e-01,
                         1.2372588399416115e-01, 9.9440189157286962e-01, -3.8308432191071357e-02};
  for (int c = 0; c < 6; ++c) EXPECT_NEAR(pb.A(4, c), pa4[c], 1e-12) << c;
}

}  // namespace
}  // namespace fga
