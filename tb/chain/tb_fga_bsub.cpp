// Bench of fga_bsub: every delta word bit for bit against the FP32 model
// (backSubstituteFp32 chained over j = N-1 .. 0, delta_{j+1} the model's own), the
// sticky IEEE flags and the zero-diagonal flag; random, LIO, zero-diagonal, non-finite
// and subnormal conditionals, the two mutants, back-to-back runs and a reset mid-run.
//
// Layers: BnMemory (the Bayes-net memory, two 1-cycle synchronous read ports: the driver
// of bn_data_i and tp_data_i), DeltaMonitor (the delta write port; never drives), Scoreboard (the
// model's prediction and the comparison), BsubRun (start, idle start pulses while
// busy, watchdog).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "Vfga_bsub.h"
#include "fga/dataset.hpp"
#include "fga/fp32_solver.hpp"
#include "fga/graph.hpp"
#include "fga/smoother.hpp"
#include "qr_blocks.hpp"
#include "rtl_sim.hpp"
#include "tb_options.hpp"

namespace fga::tb {
namespace {

constexpr int kN = kStateDim;  // 15
constexpr int kMaxKeyframes = 64;
constexpr int kBnStride = 360;
constexpr unsigned kAddrBits = 15;  // fga_bsub's BnAddrBits: clog2(64 * 360)
constexpr std::uint32_t kAddrMask = (1u << kAddrBits) - 1u;
constexpr unsigned kMutOrder = 30;  // fga_pkg::MUT_BSUB_ORDER
constexpr unsigned kMutStale = 31;  // fga_pkg::MUT_BSUB_STALE

using Sim = RtlSim<Vfga_bsub>;

std::uint32_t bitsOf(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}
float fromBits(std::uint32_t u) {
  float x;
  std::memcpy(&x, &u, 4);
  return x;
}

std::string testName() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string(info->test_suite_name()) + "." + info->name();
}

std::uint64_t testSeed(std::uint64_t salt) { return tbOptions().seed * 1000003u + salt; }

// Model Fp32Flag bits (MXCSR positions) -> {nv, dz, of, uf, nx}.
unsigned ieeeFlags(std::uint32_t f) {
  return ((f & kFlagInvalid) ? 16u : 0u) | ((f & kFlagDivideByZero) ? 8u : 0u) |
         ((f & kFlagOverflow) ? 4u : 0u) | ((f & kFlagUnderflow) ? 2u : 0u) |
         ((f & kFlagInexact) ? 1u : 0u);
}

// ---------------------------------------------------------------------------- memory
// The Bayes-net memory in the layout of docs/architecture.md: keyframe j at j*360; an
// inner row i at i*31 - i(i-1)/2 holds R_ii..R_i14, T_i0..T_i14, d_i; the last
// keyframe's row i at i*16 - i(i-1)/2 holds R_ii..R_i14, d_i.
class BnMemory {
 public:
  explicit BnMemory(std::uint64_t seed) : words_(kMaxKeyframes * kBnStride), rng_(seed) {
    for (auto& w : words_) w = static_cast<std::uint32_t>(rng_());
  }
  void load(const std::vector<Fp32Conditional>& c) {
    const int n = int(c.size());
    for (int j = 0; j < n; ++j) {
      const bool last = (j == n - 1);
      std::uint32_t* base = &words_[std::size_t(j) * kBnStride];
      for (int i = 0; i < kN; ++i) {
        int a = last ? i * 16 - i * (i - 1) / 2 : i * 31 - i * (i - 1) / 2;
        for (int col = i; col < kN; ++col) base[a++] = bitsOf(c[j].R[i * kN + col]);
        if (!last)
          for (int col = 0; col < kN; ++col) base[a++] = bitsOf(c[j].T[i * kN + col]);
        base[a] = bitsOf(c[j].d[i]);
      }
    }
  }
  // The driver of one port (0: A, bn_*; 1 and 2: B and C, tp_*[0] and tp_*[1]): called
  // after each rising edge with what the engine asked for in the cycle that ended;
  // garbage when it asked for nothing (must not be used).
  std::uint32_t read(int port, bool re, std::uint32_t addr) {
    if (!re) return static_cast<std::uint32_t>(rng_());
    ++reads_[port];
    if (addr >= words_.size()) {
      ++bad_addresses_;
      return 0xDEADBEEFu;
    }
    return words_[addr];
  }
  void clearCounts() { reads_[0] = reads_[1] = reads_[2] = bad_addresses_ = 0; }
  long reads_[3] = {0, 0, 0};
  long bad_addresses_ = 0;

 private:
  std::vector<std::uint32_t> words_;
  std::mt19937_64 rng_;
};

// ---------------------------------------------------------------------------- monitor
struct DeltaMonitor {
  std::vector<std::uint32_t> words = std::vector<std::uint32_t>(kMaxKeyframes * kN, 0);
  std::vector<int> writes = std::vector<int>(kMaxKeyframes * kN, 0);
  long out_of_range = 0;
  void clear() {
    std::fill(writes.begin(), writes.end(), 0);
    out_of_range = 0;
  }
  void sample(const Vfga_bsub& top, int n) {
    if (!top.dl_we_o) return;
    const unsigned a = top.dl_addr_o;
    if (a >= unsigned(n * kN)) {
      ++out_of_range;
      return;
    }
    words[a] = top.dl_data_o;
    ++writes[a];
  }
};

// ---------------------------------------------------------------------------- scoreboard
struct Prediction {
  std::vector<std::array<float, kN>> delta;
  unsigned flags = 0;  // {nv, dz, of, uf, nx}
  bool zero_diag = false;
};

Prediction predict(const std::vector<Fp32Conditional>& c) {
  const int n = int(c.size());
  Prediction p;
  p.delta.resize(n);
  for (int j = n - 1; j >= 0; --j) {
    std::uint32_t f = 0;
    const std::uint32_t st =
        backSubstituteFp32(c[j], j + 1 < n ? p.delta[j + 1].data() : nullptr, p.delta[j].data(),
                           Fp32Order(), &f);
    p.flags |= ieeeFlags(f);
    if (st & kFp32ZeroDiagonal) p.zero_diag = true;
  }
  return p;
}

struct RunResult {
  long words_compared = 0;
  long mismatches = 0;
  bool watchdog = false;
  bool flags_ok = true;
  bool zero_diag_ok = true;
  bool writes_ok = true;       // every word written exactly once, none out of range
  std::uint64_t cycles = 0;    // bench-measured, start cycle to done cycle
  std::uint32_t cycles_o = 0;
  unsigned flags_o = 0;
  long reads[3] = {0, 0, 0};   // words read on ports A, B and C
  long bad_addresses = 0;      // reads outside the memory
  std::string first_mismatch;
};

RunResult compare(const Prediction& p, const DeltaMonitor& m, const Vfga_bsub& top, int n) {
  RunResult r;
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < kN; ++k) {
      const int a = j * kN + k;
      if (m.writes[a] != 1) r.writes_ok = false;
      ++r.words_compared;
      const std::uint32_t want = bitsOf(p.delta[j][k]);
      if (m.words[a] != want) {
        if (r.mismatches++ == 0) {
          char buf[160];
          std::snprintf(buf, sizeof buf, "delta[%d][%d]: rtl 0x%08X (%g), model 0x%08X (%g)", j, k,
                        m.words[a], double(fromBits(m.words[a])), want, double(p.delta[j][k]));
          r.first_mismatch = buf;
        }
      }
    }
  if (m.out_of_range) r.writes_ok = false;
  r.flags_o = top.flags_o;
  r.flags_ok = (top.flags_o == p.flags);
  r.zero_diag_ok = (bool(top.zero_diag_o) == p.zero_diag);
  return r;
}

// ---------------------------------------------------------------------------- run control
class BsubBench {
 public:
  explicit BsubBench(std::uint64_t seed, unsigned mutant = 0)
      : sim_(std::make_unique<Sim>(seed, traceFileForCurrentTest(), mutant)),
        mem_(seed ^ 0x5A5A),
        rng_(seed) {
    sim_->reset([](Vfga_bsub& t) { idle(t); });
  }
  static void idle(Vfga_bsub& t) {
    t.start_i = 0;
    t.keyframes_i = 0;
    t.bn_data_i = 0;
    t.tp_data_i = 0;
  }
  Sim& sim() { return *sim_; }
  BnMemory& memory() { return mem_; }

  // One cycle: inputs, evaluate, monitors, edge, memory read.
  void cycle() {
    Vfga_bsub& t = sim_->top();
    sim_->evalLow();
    mon_.sample(t, n_);
    const bool re_a = t.bn_re_o, re_b = t.tp_re_o & 1u, re_c = (t.tp_re_o >> 1) & 1u;
    const std::uint32_t addr_a = t.bn_addr_o;
    const std::uint32_t addr_b = t.tp_addr_o & kAddrMask, addr_c = t.tp_addr_o >> kAddrBits;
    done_seen_ = t.done_o;
    sim_->edge();
    t.bn_data_i = mem_.read(0, re_a, addr_a);
    t.tp_data_i = std::uint64_t(mem_.read(1, re_b, addr_b)) |
                  (std::uint64_t(mem_.read(2, re_c, addr_c)) << 32);
  }

  // Loads the conditionals, starts, runs to done_o (or the watchdog); compares.
  // maxCycles < 0: the default bound. stopAfter > 0: stop early (reset test), no compare.
  RunResult run(const std::vector<Fp32Conditional>& c, long stopAfter = -1) {
    Vfga_bsub& t = sim_->top();
    n_ = int(c.size());
    mem_.load(c);
    mem_.clearCounts();
    mon_.clear();
    const Prediction p = predict(c);
    // Random idle before the start.
    for (int i = int(rng_() % 4); i > 0; --i) cycle();
    t.start_i = 1;
    t.keyframes_i = n_;
    const std::uint64_t start = sim_->cycles();
    cycle();
    t.start_i = 0;
    const long bound = 2000L * n_ + 2000;
    RunResult r;
    long elapsed = 0;
    for (;;) {
      // Start pulses while busy must be ignored.
      if (t.busy_o && rng_() % 64 == 0) {
        t.start_i = 1;
        t.keyframes_i = 1 + rng_() % kMaxKeyframes;
      }
      cycle();
      t.start_i = 0;
      t.keyframes_i = 0;
      ++elapsed;
      if (done_seen_) break;
      if (stopAfter > 0 && elapsed >= stopAfter) return r;
      if (elapsed > bound) {
        r.watchdog = true;
        sim_->flushTrace();
        return r;
      }
    }
    // done_o was high in the cycle that just ended.
    r = compare(p, mon_, t, n_);
    r.cycles = sim_->cycles() - 1 - start;
    r.cycles_o = t.cycles_o;
    r.reads[0] = mem_.reads_[0];
    r.reads[1] = mem_.reads_[1];
    r.reads[2] = mem_.reads_[2];
    r.bad_addresses = mem_.bad_addresses_;
    if (r.mismatches) sim_->flushTrace();
    return r;
  }

 private:
  std::unique_ptr<Sim> sim_;
  BnMemory mem_;
  DeltaMonitor mon_;
  std::mt19937_64 rng_;
  int n_ = 0;
  bool done_seen_ = false;
};

void report(const RunResult& r, int n, const char* what = "") {
  std::printf("%s%s: N %d, %ld words compared, %ld mismatches, %llu cycles, cycles_o %u, "
              "%.1f cycles/keyframe, flags_o 0x%02X%s%s\n",
              testName().c_str(), what, n, r.words_compared, r.mismatches,
              static_cast<unsigned long long>(r.cycles), r.cycles_o,
              n ? double(r.cycles_o) / n : 0.0,
              r.flags_o,
              r.first_mismatch.empty() ? "" : "; first: ", r.first_mismatch.c_str());
}

// A correct run: every check.
void expectCorrect(const RunResult& r, int n) {
  report(r, n);
  ASSERT_FALSE(r.watchdog) << "no done_o within the bound";
  EXPECT_EQ(r.words_compared, long(n) * kN);
  EXPECT_EQ(r.mismatches, 0) << r.first_mismatch;
  EXPECT_TRUE(r.writes_ok) << "a delta word not written exactly once, or out of range";
  EXPECT_TRUE(r.flags_ok) << "flags_o";
  EXPECT_TRUE(r.zero_diag_ok) << "zero_diag_o";
  EXPECT_EQ(std::uint64_t(r.cycles_o), r.cycles) << "cycles_o against the bench's count";
  // Every word once: port A the R program's 91, the g factors' 14 R_{c-1,c} and the 15
  // divisors of every keyframe,
  // ports B and C the T words and d words of the 8 even and the 7 odd rows of every
  // keyframe (16 words a row; only d in the last keyframe).
  EXPECT_EQ(r.bad_addresses, 0) << "reads outside the Bayes-net memory";
  if (n > 0) {
    EXPECT_EQ(r.reads[0], 120L * n) << "port A reads";
    EXPECT_EQ(r.reads[1], 128L * (n - 1) + 8) << "port B reads (even rows)";
    EXPECT_EQ(r.reads[2], 112L * (n - 1) + 7) << "port C reads (odd rows)";
  }
}

// ---------------------------------------------------------------------------- stimulus
// Well conditioned: R upper triangular, diagonal of magnitude 1..10 with random sign,
// off-diagonal N(0, 1)/4, T N(0, 1)/4, d N(0, 1) times dScale.
std::vector<Fp32Conditional> randomConditionals(int n, std::uint64_t seed, double dScale = 1.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> mag(1.0, 10.0);
  std::vector<Fp32Conditional> c(n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < kN; ++i) {
      for (int col = 0; col < kN; ++col) {
        float r = 0.0f;
        if (col == i) r = float((rng() & 1 ? -1.0 : 1.0) * mag(rng));
        else if (col > i) r = float(0.25 * n01(rng));
        c[j].R[i * kN + col] = r;
        c[j].T[i * kN + col] = (j == n - 1) ? 0.0f : float(0.25 * n01(rng));
      }
      c[j].d[i] = float(dScale * n01(rng));
    }
  }
  return c;
}

// Conditionals of a real LIO window (dead reckoning, FP32 serial chain in the QR
// engine's order); *delta gets the solver's own delta (the same chain).
std::vector<Fp32Conditional> lioConditionals(const std::string& dataset, int keyframes,
                                             std::uint64_t seed,
                                             std::vector<std::array<float, kN>>* delta) {
  DatasetOptions o;
  o.dataset = dataset;
  o.keyframes = keyframes;
  o.seed = seed;
  const Problem p = makeDataset(o);
  FactorGraph g(p);
  addAllIntervals(g);
  const std::vector<State> x = deadReckoning(g);
  const LinearWindow w = linearizeWindow(g, WindowSpec{0, p.keyframes(), nullptr}, x);
  const Fp32Solution s = solveChainFp32(w, Fp32Order());
  if (delta) *delta = s.delta;
  return s.conditionals;
}

// ---------------------------------------------------------------------------- tests
TEST(ChainBsub, RandomOneKeyframe) {
  BsubBench b(testSeed(1));
  expectCorrect(b.run(randomConditionals(1, testSeed(1))), 1);
}

TEST(ChainBsub, RandomTwoKeyframes) {
  BsubBench b(testSeed(2));
  expectCorrect(b.run(randomConditionals(2, testSeed(2))), 2);
}

TEST(ChainBsub, Random30Keyframes) {
  BsubBench b(testSeed(3));
  expectCorrect(b.run(randomConditionals(30, testSeed(3))), 30);
}

TEST(ChainBsub, Random64Keyframes) {
  BsubBench b(testSeed(4));
  expectCorrect(b.run(randomConditionals(64, testSeed(4))), 64);
}

void lioTest(const std::string& dataset, int keyframes, std::uint64_t salt) {
  if (dataset == "kitti-gps" && !haveSharedData()) GTEST_SKIP() << "no shared KITTI data";
  std::vector<std::array<float, kN>> solverDelta;
  const auto c = lioConditionals(dataset, keyframes, testSeed(salt), &solverDelta);
  ASSERT_GE(c.size(), 2u);
  ASSERT_LE(c.size(), std::size_t(kMaxKeyframes));
  // The chained model equals the solver's own back substitution.
  const Prediction p = predict(c);
  for (std::size_t j = 0; j < c.size(); ++j)
    for (int k = 0; k < kN; ++k) ASSERT_EQ(bitsOf(p.delta[j][k]), bitsOf(solverDelta[j][k]));
  BsubBench b(testSeed(salt));
  expectCorrect(b.run(c), int(c.size()));
}

TEST(ChainBsub, LioWalking) { lioTest("walking", 20, 10); }
TEST(ChainBsub, LioPark) { lioTest("park", 20, 11); }
TEST(ChainBsub, LioKittiGps) { lioTest("kitti-gps", 20, 12); }

TEST(ChainBsub, ZeroDiagonals) {
  auto c = randomConditionals(6, testSeed(20));
  c[5].R[3 * kN + 3] = 0.0f;                  // last keyframe, +0
  c[3].R[0 * kN + 0] = -0.0f;                 // inner, -0, row 0
  c[3].R[14 * kN + 14] = 0.0f;                // inner, +0, first column swept
  c[1].R[7 * kN + 7] = -0.0f;
  c[1].R[8 * kN + 8] = 0.0f;
  BsubBench b(testSeed(20));
  const RunResult r = b.run(c);
  expectCorrect(r, 6);
  EXPECT_TRUE(predict(c).zero_diag);
  // R_kk = 0 with acc != 0 would divide by zero: no dz, the divide is not done.
  EXPECT_EQ(r.flags_o & 8u, 0u);
}

TEST(ChainBsub, GFactorCorners) {
  // The g term's corners: R_{c-1,c} non-finite or signed zero above a +-0 diagonal (its
  // term is R_{c-1,c} * +0: a signalling NaN must still raise invalid, an Inf too), and
  // a tiny diagonal whose reciprocal and g factor overflow.
  auto c = randomConditionals(5, testSeed(25));
  const float snan = fromBits(0x7FA00001u);
  c[4].R[12 * kN + 13] = snan;       // last keyframe: sNaN above R_13,13 = +0
  c[4].R[13 * kN + 13] = 0.0f;
  c[3].R[6 * kN + 7] = -INFINITY;    // -Inf above R_7,7 = -0
  c[3].R[7 * kN + 7] = -0.0f;
  c[3].R[1 * kN + 2] = -0.0f;        // -0 above R_2,2 = +0
  c[3].R[2 * kN + 2] = 0.0f;
  c[2].R[4 * kN + 5] = fromBits(0x80000003u);  // a subnormal above +0
  c[2].R[5 * kN + 5] = 0.0f;
  c[2].R[9 * kN + 10] = NAN;         // a quiet NaN above a non-zero diagonal
  c[1].R[3 * kN + 3] = 1.0e-39f;     // 1 / R overflows, and so does g_3
  c[1].R[2 * kN + 3] = 2.0f;
  c[0].R[13 * kN + 14] = snan;       // an sNaN above a non-zero diagonal: invalid at g
  BsubBench b(testSeed(25));
  const RunResult r = b.run(c);
  expectCorrect(r, 5);
  const Prediction p = predict(c);
  EXPECT_TRUE(p.zero_diag);
  EXPECT_NE(p.flags & 16u, 0u) << "the case should raise invalid";
}

TEST(ChainBsub, GFactorSignallingNanAboveZeroDiagonal) {
  // Alone, so that its invalid flag is the only one: R_{c-1,c} * +0 of an sNaN raises
  // invalid, whatever the g factor's path.
  auto c = randomConditionals(3, testSeed(26));
  c[1].R[9 * kN + 10] = fromBits(0x7F800001u);
  c[1].R[10 * kN + 10] = -0.0f;
  BsubBench b(testSeed(26));
  const RunResult r = b.run(c);
  expectCorrect(r, 3);
  EXPECT_NE(predict(c).flags & 16u, 0u) << "the case should raise invalid";
}

TEST(ChainBsub, NonFiniteOverflowInvalid) {
  auto c = randomConditionals(5, testSeed(30));
  c[4].d[2] = 3.0e38f;          // last keyframe: huge values, then overflow downstream
  c[4].R[2 * kN + 2] = 1.0e-3f;  // 3e41: overflow
  c[3].T[5 * kN + 0] = INFINITY; // Inf in a T product
  c[2].R[1 * kN + 9] = INFINITY; // Inf * x - ... ; Inf - Inf later: invalid
  c[2].R[0 * kN + 9] = -INFINITY;
  c[1].d[4] = NAN;
  c[0].T[0 * kN + 3] = 0.0f;
  BsubBench b(testSeed(30));
  const RunResult r = b.run(c);
  expectCorrect(r, 5);
  const Prediction p = predict(c);
  EXPECT_NE(p.flags & 4u, 0u) << "the case should overflow";
  EXPECT_NE(p.flags & 16u, 0u) << "the case should raise invalid";
}

TEST(ChainBsub, SubnormalResults) {
  // Tiny d: deltas and products near and below 2^-126 (underflow).
  auto c = randomConditionals(4, testSeed(40), 1.0e-37);
  c[3].d[0] = 1.0e-44f;  // subnormal input
  BsubBench b(testSeed(40));
  const RunResult r = b.run(c);
  expectCorrect(r, 4);
  EXPECT_NE(predict(c).flags & 2u, 0u) << "the case should underflow";
}

void mutantTest(unsigned mutant, std::uint64_t salt) {
  const auto c = randomConditionals(4, testSeed(salt));
  BsubBench b(testSeed(salt), mutant);
  const RunResult r = b.run(c);
  report(r, 4, " (mutant)");
  ASSERT_FALSE(r.watchdog);
  EXPECT_EQ(r.words_compared, 4L * kN);
  EXPECT_GT(r.mismatches, 0) << "mutant " << mutant << " not detected";
}

TEST(ChainBsub, MutantOrderDetected) { mutantTest(kMutOrder, 50); }
TEST(ChainBsub, MutantStaleDetected) { mutantTest(kMutStale, 51); }

TEST(ChainBsub, BackToBack) {
  BsubBench b(testSeed(60));
  const int sizes[] = {3, 1, 7, 2};
  std::uint64_t salt = 61;
  for (int n : sizes) {
    const RunResult r = b.run(randomConditionals(n, testSeed(salt++)));
    expectCorrect(r, n);
  }
}

TEST(ChainBsub, ResetMidRun) {
  BsubBench b(testSeed(70));
  // About half of the five keyframes' 1,430 cycles.
  const RunResult aborted = b.run(randomConditionals(5, testSeed(71)), 700);
  EXPECT_FALSE(aborted.watchdog);
  EXPECT_TRUE(b.sim().top().busy_o) << "the run should still be busy when reset";
  b.sim().reset([](Vfga_bsub& t) { BsubBench::idle(t); }, 3);
  EXPECT_FALSE(b.sim().top().busy_o);
  expectCorrect(b.run(randomConditionals(4, testSeed(72))), 4);
}

}  // namespace
}  // namespace fga::tb
