// Input stream (docs/stream-format.md): round trip, record patterns, memory figure,
// and every error the reader must name.

#include <gtest/gtest.h>

#include <cstring>
#include <iostream>

#include "fga/dataset.hpp"
#include "fga/fp32_solver.hpp"
#include "fga/random_window.hpp"
#include "fga/solvers.hpp"
#include "fga/stream.hpp"

namespace fga {
namespace {

std::uint32_t floatBits(float x) {
  std::uint32_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

LinearWindow window(int keyframes, std::uint64_t seed, double lambda = 0.0, int gpsEvery = 1) {
  RandomWindowOptions o;
  o.keyframes = keyframes;
  o.seed = seed;
  o.lambda = lambda;
  o.gps_every = gpsEvery;
  return makeRandomWindow(o);
}

std::vector<AxisWord> write(const LinearWindow& w, float lambda = 0.0f) {
  StreamHeader h;
  h.lambda = lambda;
  std::vector<AxisWord> out;
  EXPECT_EQ(writeStream(w, h, &out), StreamError::kOk);
  return out;
}

StreamError read(const std::vector<AxisWord>& s, LinearWindow* w = nullptr, std::size_t* pos = nullptr) {
  LinearWindow local;
  StreamHeader h;
  std::size_t p = 0;
  return readStream(s, pos ? pos : &p, w ? w : &local, &h, 1024);
}

TEST(StreamFormat, RoundTripIsExactInFloat) {
  const LinearWindow w = window(7, 3, 0.25, 2);
  StreamHeader h;
  h.keyframes = 7;
  h.mode = StreamMode::kIncremental;
  h.debug = true;
  h.lambda = 0.25f;
  std::vector<AxisWord> s;
  ASSERT_EQ(writeStream(w, h, &s), StreamError::kOk);
  EXPECT_EQ(s.size(), streamWords(w));
  for (std::size_t i = 0; i < s.size(); ++i) EXPECT_EQ(s[i].last, i + 1 == s.size());
  LinearWindow back;
  StreamHeader hb;
  std::size_t pos = 0;
  ASSERT_EQ(readStream(s, &pos, &back, &hb), StreamError::kOk);
  EXPECT_EQ(pos, s.size());
  EXPECT_EQ(hb.keyframes, 7);
  EXPECT_EQ(hb.mode, StreamMode::kIncremental);
  EXPECT_TRUE(hb.debug);
  EXPECT_EQ(hb.lambda, 0.25f);
  EXPECT_EQ(hb.records, int(w.factors.size()));
  ASSERT_EQ(back.factors.size(), w.factors.size());
  for (std::size_t i = 0; i < w.factors.size(); ++i) {
    const FactorBlock& a = w.factors[i];
    const FactorBlock& b = back.factors[i];
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.var, b.var);
    ASSERT_EQ(a.A.rows(), b.A.rows());
    ASSERT_EQ(a.A.cols(), b.A.cols());
    // Every value is the double rounded once to float; the rest exactly zero.
    EXPECT_EQ(Eigen::MatrixXd(a.A.cast<float>().cast<double>()), b.A) << i;
    EXPECT_EQ(Eigen::VectorXd(a.b.cast<float>().cast<double>()), b.b) << i;
  }
  // The read-back window solves to the same answer as the float-rounded original.
  EXPECT_LT((solveChainSerial(back).delta[6] - solveChainSerial(w).delta[6]).norm(), 1e-4);
}

TEST(StreamFormat, CarriesExactlyWhatTheFp32ModelEats) {
  // The FP32 solve of the read-back window is the FP32 solve of the original, bit
  // for bit (the stream holds the same round-to-nearest floats).
  const LinearWindow w = window(9, 8, 0.3, 2);
  LinearWindow back;
  ASSERT_EQ(read(write(w, 0.3f), &back), StreamError::kOk);
  EXPECT_EQ(hashFp32Solution(solveChainFp32(back)), hashFp32Solution(solveChainFp32(w)));
}

TEST(StreamFormat, ResultStreamRoundTrip) {
  const LinearWindow w = window(5, 3);
  const Fp32Solution sol = solveChainFp32(w);
  for (bool debug : {false, true}) {
    const std::vector<AxisWord> s = writeResultStream(sol, debug);
    EXPECT_EQ(s.size(), std::size_t(5 * 15 + 2 + (debug ? 5 * (120 + 15) + 4 * 225 : 0)));
    // Delta_{N-1} first, each delta_j's words in order (docs/stream-format.md).
    const std::size_t d0 = debug ? 5 * (120 + 15) + 4 * 225 : 0;
    EXPECT_EQ(s[d0].data, floatBits(sol.delta[4][0]));
    EXPECT_EQ(s[d0 + 1].data, floatBits(sol.delta[4][1]));
    EXPECT_EQ(s[d0 + 4 * 15 + 14].data, floatBits(sol.delta[0][14]));
    ResultStream back;
    ASSERT_TRUE(readResultStream(s, 5, debug, &back));
    for (int j = 0; j < 5; ++j) EXPECT_EQ(back.delta[j], sol.delta[j]);
    if (debug)
      for (int j = 0; j < 5; ++j) {
        EXPECT_EQ(back.conditionals[j].R, sol.conditionals[j].R);
        EXPECT_EQ(back.conditionals[j].T, sol.conditionals[j].T);
      }
    EXPECT_EQ(back.residual_norm, sol.residual_norm);
    // A healthy solve: error 0, inexact only, no rank-deficient variable.
    EXPECT_EQ(back.status, (16u << 8) | (0xFFFFu << 16));
    std::vector<AxisWord> broken = s;
    broken[3].last = true;
    EXPECT_FALSE(readResultStream(broken, 5, debug, &back));
  }
  EXPECT_EQ(streamErrorStatusWord(StreamError::kEarlyTlast) & 0xFFu, 16u + unsigned(StreamError::kEarlyTlast));
}

TEST(StreamFormat, ModelBlocksHaveNothingOutsideTheirPattern) {
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const LinearWindow w = window(12, seed, seed % 2 ? 0.1 : 0.0, int(seed % 3));
    for (const FactorBlock& f : w.factors) {
      EXPECT_TRUE(outsidePatternIsZero(f)) << "type " << int(f.type) << " var " << f.var;
      ++checked;
    }
  }
  // A marginalized tau (upper triangle) as a linear prior.
  IncrementalState state;
  solveChainBatch(window(5, 9), state);
  FactorBlock tau;
  tau.type = FactorType::kLinearPrior;
  tau.var = 0;
  tau.A = state.tau[3].leftCols(kStateDim);
  tau.b = state.tau[3].col(kStateDim);
  EXPECT_TRUE(outsidePatternIsZero(tau));
  EXPECT_GT(checked, 100);
  LinearWindow one;
  one.keyframes = 1;
  one.factors.push_back(tau);
  LinearWindow back;
  EXPECT_EQ(read(write(one), &back), StreamError::kOk);
  EXPECT_EQ(back.factors[0].A, Eigen::MatrixXd(tau.A.cast<float>().cast<double>()));
}

TEST(StreamFormat, NonZeroOutsidePatternIsRefused) {
  const LinearWindow good = window(3, 1);
  // One entry just outside each type's pattern.
  struct Poke {
    FactorType type;
    int row, col;
  };
  for (const Poke& p : {Poke{FactorType::kPrior, 0, 6}, Poke{FactorType::kGps, 1, 2},
                        Poke{FactorType::kLidar, 2, 6}, Poke{FactorType::kImu, 8, 24},
                        Poke{FactorType::kBias, 0, 10}}) {
    LinearWindow w = good;
    for (FactorBlock& f : w.factors)
      if (f.type == p.type) {
        f.A(p.row, p.col) = 1e-30;
        break;
      }
    std::vector<AxisWord> s;
    EXPECT_EQ(writeStream(w, StreamHeader(), &s), StreamError::kOutsidePattern) << int(p.type);
    EXPECT_TRUE(s.empty());
  }
}

TEST(StreamFormat, MemoryAtThirtyKeyframes) {
  // Undamped, GPS on every keyframe: SPEC section 8's dense A_b is 714 x 451 words.
  const LinearWindow w = window(30, 2);
  int rows = 0;
  for (const FactorBlock& f : w.factors) rows += int(f.A.rows());
  EXPECT_EQ(rows, 714);
  const std::size_t dense = std::size_t(rows) * (30 * kStateDim + 1);
  EXPECT_EQ(dense, 322014u);
  const std::size_t words = streamWords(w);
  // 5 header + prior 97 + 30 GPS x 13 + 29 x (LiDAR 79 + IMU 226 + bias 19).
  EXPECT_EQ(words, 5u + 97u + 30u * 13u + 29u * (79u + 226u + 19u));
  std::cout << "[ figures  ] stream words at 30 keyframes: " << words << " vs dense " << dense << " ("
            << double(dense) / double(words) << "x smaller)\n";
  EXPECT_EQ(write(w).size(), words);
}

TEST(StreamFormat, ReaderNamesEveryError) {
  const LinearWindow w = window(4, 5);
  const std::vector<AxisWord> good = write(w);
  ASSERT_EQ(read(good), StreamError::kOk);
  auto mutate = [&good](auto&& change) {
    std::vector<AxisWord> s = good;
    change(s);
    return read(s);
  };
  EXPECT_EQ(read({}), StreamError::kEmpty);
  EXPECT_EQ(mutate([](auto& s) { s[0].data ^= 0x100u; }), StreamError::kBadMagic);
  EXPECT_EQ(mutate([](auto& s) { s[0].data += 1; }), StreamError::kBadVersion);
  EXPECT_EQ(mutate([](auto& s) { s[1].data = 0; }), StreamError::kBadKeyframes);
  EXPECT_EQ(mutate([](auto& s) { s[1].data = 5000; }), StreamError::kBadKeyframes);
  EXPECT_EQ(mutate([](auto& s) { s[2].data = 7; }), StreamError::kUnsupportedMode);
  EXPECT_EQ(mutate([](auto& s) { s[5].data = (9u << 24) | (s[5].data & 0xFFFFFFu); }),
            StreamError::kUnknownRecordType);
  EXPECT_EQ(mutate([](auto& s) { s[5].data = (s[5].data & 0xFF00FFFFu) | (14u << 16); }),
            StreamError::kBadRowCount);
  // The first record is the prior on x_0; move it to x_9 (out of range) or x_1 (order).
  EXPECT_EQ(mutate([](auto& s) { s[5].data |= 9u; }), StreamError::kVariableOutOfRange);
  EXPECT_EQ(mutate([](auto& s) { s[5].data |= 1u; }), StreamError::kOutOfOrder);
  EXPECT_EQ(mutate([](auto& s) { s[40].last = true; }), StreamError::kEarlyTlast);
  EXPECT_EQ(mutate([](auto& s) { s.back().last = false; }), StreamError::kMissingTlast);
  EXPECT_EQ(mutate([](auto& s) { s.resize(s.size() - 3); }), StreamError::kShortStream);
  // One word too many: the declared last word carries no TLAST.
  EXPECT_EQ(mutate([](auto& s) {
              s.back().last = false;
              s.push_back(AxisWord{0u, true});
            }),
            StreamError::kMissingTlast);
  // A damping record needs lambda > 0 in the header.
  const LinearWindow damped = window(2, 5, 0.5);
  std::vector<AxisWord> s;
  EXPECT_EQ(writeStream(damped, StreamHeader(), &s), StreamError::kBadDamping);
}

TEST(StreamFormat, BadProblemIsDrainedAndTheNextOneRead) {
  const LinearWindow a = window(3, 1), b = window(5, 2);
  std::vector<AxisWord> s = write(a);
  s[5].data = 0xFF000000u;  // unknown record type in the first problem
  const std::size_t firstEnd = s.size();
  const std::vector<AxisWord> second = write(b);
  s.insert(s.end(), second.begin(), second.end());
  std::size_t pos = 0;
  LinearWindow got;
  EXPECT_EQ(read(s, &got, &pos), StreamError::kUnknownRecordType);
  EXPECT_EQ(pos, firstEnd);
  EXPECT_EQ(read(s, &got, &pos), StreamError::kOk);
  EXPECT_EQ(pos, s.size());
  EXPECT_EQ(got.keyframes, 5);
  EXPECT_EQ(got.factors.size(), b.factors.size());
}

TEST(StreamFormat, LinearizedLioWindowsKeepTheirPattern) {
  // Real linearizations (the LIO graph at dead reckoning, damped and undamped).
  for (const char* name : {"walking", "park"}) {
    DatasetOptions o;
    o.dataset = name;
    o.keyframes = 12;
    o.seed = 4;
    const Problem p = makeDataset(o);
    FactorGraph g(p);
    addAllIntervals(g);
    const std::vector<State> x = deadReckoning(g);
    for (double lambda : {0.0, 1e-2}) {
      const LinearWindow w = linearizeWindow(g, WindowSpec{0, p.keyframes(), nullptr}, x, lambda);
      for (const FactorBlock& f : w.factors)
        EXPECT_TRUE(outsidePatternIsZero(f)) << name << " type " << int(f.type) << " var " << f.var;
      StreamHeader h;
      h.lambda = float(lambda);
      std::vector<AxisWord> s;
      ASSERT_EQ(writeStream(w, h, &s), StreamError::kOk) << name;
      EXPECT_EQ(s.size(), streamWords(w));
      EXPECT_EQ(read(s), StreamError::kOk);
    }
    // A window after marginalization starts with the linear prior (kLinearPrior).
    const LinearPriorFactor lp = marginalizeFirst(g, WindowSpec{0, p.keyframes(), nullptr}, x);
    const LinearWindow m = linearizeWindow(g, WindowSpec{1, p.keyframes() - 1, &lp}, x);
    ASSERT_FALSE(m.factors.empty());
    EXPECT_EQ(m.factors.front().type, FactorType::kLinearPrior);
    for (const FactorBlock& f : m.factors) EXPECT_TRUE(outsidePatternIsZero(f)) << int(f.type);
    std::vector<AxisWord> s;
    EXPECT_EQ(writeStream(m, StreamHeader(), &s), StreamError::kOk);
  }
}

// The core's limits (docs/stream-format.md, "Capacity"): each one refuses a problem that
// is otherwise good, at the record that crosses it, and an unsupported mode is refused at
// the header.
TEST(StreamFormat, CapacityLimitsAndSupportedModes) {
  StreamLimits core;
  core.max_keyframes = 64;
  core.max_block_rows = 54;
  core.max_records_per_keyframe = 8;
  core.max_words = 32768;
  core.supported_modes = 0x1u;
  auto readWith = [](const std::vector<AxisWord>& s, const StreamLimits& l) {
    LinearWindow w;
    StreamHeader h;
    std::size_t p = 0;
    const StreamError e = readStream(s, &p, &w, &h, l);
    EXPECT_EQ(p, s.size());
    return e;
  };
  const LinearWindow w = window(5, 11, 0.5);
  const std::vector<AxisWord> s = write(w, 0.5f);
  EXPECT_EQ(readWith(s, core), StreamError::kOk) << "an LIO window with damping fits";
  StreamLimits tight = core;
  tight.max_words = long(streamWords(w)) - 200;  // value words < stream words
  EXPECT_EQ(readWith(s, tight), StreamError::kCapacity);
  tight = core;
  tight.max_block_rows = 53;  // damped inner keyframe: 15 + 3 + 6 + 9 + 6 + 15 = 54 rows
  EXPECT_EQ(readWith(s, tight), StreamError::kCapacity);
  tight = core;
  tight.max_records_per_keyframe = 5;  // prior/GPS/LiDAR/IMU/bias/damping at keyframe 0
  EXPECT_EQ(readWith(s, tight), StreamError::kCapacity);
  std::vector<AxisWord> parallel = s;
  parallel[2].data = 1u;
  EXPECT_EQ(readWith(parallel, core), StreamError::kUnsupportedMode);
  StreamLimits all = core;
  all.supported_modes = 0x7u;
  EXPECT_EQ(readWith(parallel, all), StreamError::kOk);
}

// expectedResultStream: the whole answer (what the RTL must send) for a good and a bad
// problem, one after the other in one stream.
TEST(StreamFormat, ExpectedResultStream) {
  const LinearWindow w = window(4, 12);
  std::vector<AxisWord> s = write(w);
  s[0].data ^= 0x100u;  // first problem: bad magic
  const std::vector<AxisWord> good = write(w);
  s.insert(s.end(), good.begin(), good.end());
  StreamLimits l;
  std::size_t pos = 0;
  StreamError e = StreamError::kOk;
  const std::vector<AxisWord> bad = expectedResultStream(s, &pos, l, nullptr, nullptr, &e);
  EXPECT_EQ(e, StreamError::kBadMagic);
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_EQ(bad[0].data, streamErrorStatusWord(StreamError::kBadMagic));
  EXPECT_TRUE(bad[0].last);
  EXPECT_EQ(pos, good.size());
  Fp32Solution sol;
  const std::vector<AxisWord> ok = expectedResultStream(s, &pos, l, &sol, nullptr, &e);
  EXPECT_EQ(e, StreamError::kOk);
  EXPECT_EQ(pos, s.size());
  EXPECT_EQ(ok.size(), std::size_t(4 * kStateDim + 2));
  const Fp32Solution direct = solveChainFp32(w, acceleratorOrder());
  EXPECT_EQ(hashFp32Solution(sol), hashFp32Solution(direct));
  ResultStream rs;
  ASSERT_TRUE(readResultStream(ok, 4, false, &rs));
  for (int j = 0; j < 4; ++j)
    for (int k = 0; k < kStateDim; ++k) EXPECT_EQ(rs.delta[j][k], direct.delta[j][k]);
  EXPECT_TRUE(expectedResultStream(s, &pos, l).empty()) << "nothing left";
}

}  // namespace
}  // namespace fga
