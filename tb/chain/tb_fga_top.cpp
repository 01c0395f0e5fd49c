// End-to-end bench of fga_top: whole problems (linearized LIO windows, random windows,
// bad inputs) through the Verilated core, every result word compared with the FP32
// model's expectedResultStream, Δ against the FP64 chain solve, the registers read
// back over AXI4-Lite. docs/verification.md "Chain solver".
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>

#include "chain_bench.hpp"
#include "fga/fp32_solver.hpp"
#include "fga/random_window.hpp"
#include "fga/solvers.hpp"
#include "qr_blocks.hpp"
#include "tb_options.hpp"

// The RTL (ChainTop, mutants compiled in) or the Yosys proc netlist of a small
// configuration (ChainTopProc): same tests, the core's limits from the build.
#ifdef FGA_TOP_NETLIST
#include "Vfga_top_proc.h"
#define FGA_CHAIN_SUITE ChainTopProc
using TopModel = Vfga_top_proc;
#else
#include "Vfga_top.h"
#define FGA_CHAIN_SUITE ChainTop
using TopModel = Vfga_top;
#endif
#ifndef FGA_TOP_MAX_KEYFRAMES
#define FGA_TOP_MAX_KEYFRAMES 64
#endif
#ifndef FGA_TOP_MEM_WORDS
#define FGA_TOP_MEM_WORDS 32768
#endif

namespace fga::tb {
namespace {

constexpr std::uint32_t kSupportedModes = 0x1u;

StreamLimits coreLimits() {
  StreamLimits l;
  l.max_keyframes = FGA_TOP_MAX_KEYFRAMES;
  l.max_block_rows = 54;
  l.max_records_per_keyframe = 8;
  l.max_words = FGA_TOP_MEM_WORDS;
  l.supported_modes = kSupportedModes;
  return l;
}

std::vector<AxisWord> streamOf(const LinearWindow& w, bool debug, float lambda) {
  StreamHeader h;
  h.debug = debug;
  h.lambda = lambda;
  std::vector<AxisWord> words;
  const StreamError e = writeStream(w, h, &words);
  EXPECT_EQ(e, StreamError::kOk) << streamErrorName(e);
  return words;
}

LinearWindow randomWindow(int keyframes, double lambda, std::uint64_t seed, int gpsEvery = 1) {
  RandomWindowOptions o;
  o.keyframes = keyframes;
  o.lambda = lambda;
  o.seed = seed;
  o.gps_every = gpsEvery;
  return makeRandomWindow(o);
}

using Bench = ChainBench<TopModel>;

// Checks one solved problem: frame equal to the model's, registers consistent.
void expectSolved(const ChainResult& r, const std::vector<AxisWord>& expected, const std::string& what) {
  ASSERT_FALSE(r.watchdog) << what << ": watchdog (no progress)";
  EXPECT_EQ(r.mismatches, 0u) << what << ": " << r.first_mismatch;
  EXPECT_EQ(r.compared, expected.size()) << what;
  const std::uint32_t status = expected.back().data;
  EXPECT_EQ(r.regs_result, status) << what;
  EXPECT_EQ(r.regs_error, status & 0xFFu) << what;
  EXPECT_EQ(r.regs_flags, (status >> 8) & 0x1Fu) << what;
  EXPECT_EQ(r.regs_status & 0x3u, 0x2u) << what << ": STATUS busy/done";
  EXPECT_EQ((r.regs_status >> 2) & 1u, (status & 0xFFu) != 0 ? 1u : 0u) << what;
  // Loading and elimination overlap; back substitution follows the elimination.
  EXPECT_GE(r.cyc_total, r.cyc_elim + r.cyc_bsub) << what;
  EXPECT_GE(r.cyc_total, r.cyc_load) << what;
}

// Each problem's figures as a fragment of build/results/chain_verify.json.
void count(const ChainResult& r) {
  static int n = 0;
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  char buf[256];
  std::snprintf(buf, sizeof buf, "{\"problems\": 1, \"words\": %zu, \"mismatches\": %zu}\n", r.compared,
                r.mismatches);
  writeResult("chain_verify/" + std::string(info->test_suite_name()) + "." + info->name() + "_" +
                  std::to_string(n++) + ".json",
              buf);
}

// Δ of the RTL (from its frame) against the FP64 chain solve.
double deltaRelErrorFp64(const LinearWindow& w, const std::vector<AxisWord>& frame, bool debug) {
  const LinearSolution ref = solveChainSerial(w);
  ResultStream rs;
  if (!readResultStream(frame, w.keyframes, debug, &rs)) return -1.0;
  double num = 0.0, den = 0.0;
  for (int j = 0; j < w.keyframes; ++j)
    for (int k = 0; k < kStateDim; ++k) {
      const double d = double(rs.delta[j][k]) - ref.delta[j](k);
      num += d * d;
      den += ref.delta[j](k) * ref.delta[j](k);
    }
  return std::sqrt(num / std::max(den, 1e-300));
}

void windowTest(const LinearWindow& w, float lambda, bool debug, const std::string& what,
                ChainTiming timing = ChainTiming()) {
  const std::vector<AxisWord> in = streamOf(w, debug, lambda);
  std::size_t pos = 0;
  const std::vector<AxisWord> expected = expectedResultStream(in, &pos, coreLimits());
  ASSERT_EQ(pos, in.size());
  Bench bench(tbOptions().seed, timing, 0, traceFileForCurrentTest());
  const auto t0 = std::chrono::steady_clock::now();
  const ChainResult r = bench.solve(in, expected);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expectSolved(r, expected, what);
  count(r);
  const double rel = deltaRelErrorFp64(w, r.words, debug);
  std::printf("%s: %d keyframes, %zu words in, %zu out, cycles load %u elim %u bsub %u total %u "
              "(%.0f per keyframe), %.0f cycles/s, delta vs FP64 rel %.2e\n",
              what.c_str(), w.keyframes, in.size(), r.words.size(), r.cyc_load, r.cyc_elim, r.cyc_bsub,
              r.cyc_total, double(r.cyc_total) / w.keyframes, double(r.cycles) / wall, rel);
  EXPECT_GE(rel, 0.0);
  EXPECT_LT(rel, 1e-3) << what << ": delta against FP64";
  EXPECT_EQ(r.regs_keyframes, std::uint32_t(w.keyframes));
  EXPECT_GT(r.regs_mem_words, 0u);
}

void lioTest(const std::string& dataset, int keyframes, double lambda, bool debug) {
  std::string why;
  const LinearWindow w = lioWindow(dataset, keyframes, lambda, tbOptions().seed, &why);
  if (w.keyframes == 0) GTEST_SKIP() << dataset << ": " << why;
  windowTest(w, float(lambda), debug, dataset + (lambda > 0 ? " damped" : "") + (debug ? " debug" : ""));
}

TEST(FGA_CHAIN_SUITE, LioWalkingWindow) { lioTest("walking", 8, 0.0, false); }
TEST(FGA_CHAIN_SUITE, LioParkDampedDebug) { lioTest("park", 6, 1e-2, true); }
TEST(FGA_CHAIN_SUITE, LioKittiGpsWindow) { lioTest("kitti-gps", 6, 0.0, false); }

TEST(FGA_CHAIN_SUITE, RandomWindowsBackToBack) {
  Bench bench(tbOptions().seed, ChainTiming(), 0, traceFileForCurrentTest());
  std::mt19937_64 rng(tbOptions().seed + 7);
  const int n = std::max(3, int(4 * tbOptions().scale));
  for (int i = 0; i < n; ++i) {
    const int kf = 2 + int(rng() % 5);
    const double lambda = (i % 2) ? 0.0 : 1e-3 * double(1 + rng() % 100);
    const bool debug = (i % 3) == 1;
    const LinearWindow w = randomWindow(kf, lambda, rng(), int(rng() % 3));
    const std::vector<AxisWord> in = streamOf(w, debug, float(lambda));
    std::size_t pos = 0;
    const std::vector<AxisWord> expected = expectedResultStream(in, &pos, coreLimits());
    const ChainResult r = bench.solve(in, expected);
    expectSolved(r, expected, "random window " + std::to_string(i));
    count(r);
    EXPECT_EQ(r.regs_problems, std::uint32_t(i + 1));
  }
}

// A problem's cycles do not depend on the problems before it: the same window (an odd
// number of keyframes, so that its blocks end on the other Evaluate lane) solved twice
// at full rate on one core takes the same cycles in every phase.
TEST(FGA_CHAIN_SUITE, SameProblemSameCycles) {
  std::string why;
  const LinearWindow w = lioWindow("walking", 3, 0.0, tbOptions().seed, &why);
  if (w.keyframes == 0) GTEST_SKIP() << why;
  const std::vector<AxisWord> in = streamOf(w, false, 0.0f);
  std::size_t pos = 0;
  const std::vector<AxisWord> expected = expectedResultStream(in, &pos, coreLimits());
  ChainTiming full_rate;
  full_rate.in_idle = full_rate.out_stall = full_rate.axil_delay = 0.0;
  // Two solves on one core. (One Verilated model at a time: Verilator 5.006 can hang
  // deleting a model while another one lives.)
  auto twice = [&](unsigned mutant, ChainResult* a, ChainResult* b) {
    Bench bench(tbOptions().seed, full_rate, mutant, traceFileForCurrentTest());
    *a = bench.solve(in, expected);
    *b = bench.solve(in, expected);
  };
  ChainResult a, b;
  twice(0, &a, &b);
  expectSolved(a, expected, "first solve");
  expectSolved(b, expected, "second solve");
  count(a);
  count(b);
  EXPECT_GT(a.cyc_elim, 0u);
  EXPECT_EQ(b.cyc_load, a.cyc_load);
  EXPECT_EQ(b.cyc_elim, a.cyc_elim);
  EXPECT_EQ(b.cyc_bsub, a.cyc_bsub);
  EXPECT_EQ(b.cyc_total, a.cyc_total);
#ifndef FGA_TOP_NETLIST
  // The check can fail: with the lane sequence running on from one problem to the next
  // (mutant 27) the second solve starts on the other lane and takes other cycles.
  ChainResult ma, mb;
  twice(27, &ma, &mb);
  expectSolved(mb, expected, "mutant 27's second solve");
  EXPECT_NE(mb.cyc_elim, ma.cyc_elim) << "mutant 27 not caught";
  std::printf("same problem twice: elimination %u and %u cycles; with mutant 27, %u and %u\n", a.cyc_elim,
              b.cyc_elim, ma.cyc_elim, mb.cyc_elim);
#endif
}

// Words of a stream: where each record header sits.
std::vector<std::size_t> recordHeaders(const std::vector<AxisWord>& s) {
  std::vector<std::size_t> at;
  std::size_t p = kStreamHeaderWords;
  while (p < s.size()) {
    at.push_back(p);
    const std::uint32_t h = s[p].data;
    p += std::size_t(recordWords(FactorType(h >> 24), int((h >> 16) & 0xFF)));
  }
  return at;
}

std::uint32_t floatWord(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}

TEST(FGA_CHAIN_SUITE, BadInputsThenGood) {
  const LinearWindow w = randomWindow(3, 0.0, tbOptions().seed);
  const LinearWindow wd = randomWindow(3, 0.5, tbOptions().seed + 1);
  const std::vector<AxisWord> good = streamOf(w, false, 0.0f);
  const std::vector<AxisWord> damped = streamOf(wd, false, 0.5f);
  const std::vector<std::size_t> rec = recordHeaders(good);
  struct Case {
    std::string name;
    std::vector<AxisWord> words;
    StreamError want;
  };
  std::vector<Case> cases;
  auto with = [&](const std::string& name, StreamError want, auto edit) {
    std::vector<AxisWord> s = good;
    edit(s);
    cases.push_back(Case{name, s, want});
  };
  with("bad magic", StreamError::kBadMagic, [](auto& s) { s[0].data ^= 0x100u; });
  with("bad version", StreamError::kBadVersion, [](auto& s) { s[0].data = (kStreamMagic << 8) | 2u; });
  with("parallel mode (unsupported here)", StreamError::kUnsupportedMode, [](auto& s) { s[2].data = 1u; });
  with("reserved mode bit", StreamError::kUnsupportedMode, [](auto& s) { s[2].data = 0x200u; });
  with("zero keyframes", StreamError::kBadKeyframes, [](auto& s) { s[1].data = 0u; });
  with("65 keyframes", StreamError::kBadKeyframes, [](auto& s) { s[1].data = 65u; });
  with("NaN lambda", StreamError::kBadDamping, [](auto& s) { s[3].data = 0x7FC00000u; });
  with("negative lambda", StreamError::kBadDamping, [](auto& s) { s[3].data = floatWord(-1.0f); });
  with("record type 0", StreamError::kUnknownRecordType, [&](auto& s) { s[rec[1]].data &= 0x00FFFFFFu; });
  with("record type 8", StreamError::kUnknownRecordType,
       [&](auto& s) { s[rec[1]].data = (s[rec[1]].data & 0x00FFFFFFu) | (8u << 24); });
  with("GPS with 4 rows", StreamError::kBadRowCount,
       [&](auto& s) { s[rec[1]].data = (s[rec[1]].data & 0xFF00FFFFu) | (4u << 16); });
  with("variable out of range", StreamError::kVariableOutOfRange,
       [&](auto& s) { s[rec.back()].data = (s[rec.back()].data & 0xFFFF0000u) | 3u; });
  with("record out of order", StreamError::kOutOfOrder,
       [&](auto& s) { s[rec.back()].data &= 0xFFFF0000u; });
  // An early TLAST ends the problem there (the words after it would be the next one).
  with("early TLAST", StreamError::kEarlyTlast, [&](auto& s) {
    s[rec[2] + 3].last = true;
    s.resize(rec[2] + 4);
  });
  with("early TLAST on a record header", StreamError::kEarlyTlast, [&](auto& s) {
    s[rec[1]].last = true;
    s.resize(rec[1] + 1);
  });
  with("early TLAST in the header", StreamError::kEarlyTlast, [](auto& s) {
    s[2].last = true;
    s.resize(3);
  });
  with("missing TLAST (long problem)", StreamError::kMissingTlast, [](auto& s) {
    s.back().last = false;
    s.push_back(AxisWord{0x12345678u, false});
    s.push_back(AxisWord{0x9ABCDEF0u, true});
  });
  {
    std::vector<AxisWord> s = damped;
    s[3].data = 0u;  // damping records with lambda 0
    cases.push_back(Case{"damping record, lambda 0", s, StreamError::kBadDamping});
  }
  {
    LinearWindow many = w;  // nine GPS records at keyframe 1: more than a keyframe holds
    FactorBlock gps;
    for (const FactorBlock& f : w.factors)
      if (f.type == FactorType::kGps) gps = f;
    gps.var = 1;
    std::vector<FactorBlock> fs;
    for (const FactorBlock& f : w.factors) {
      if (f.var == 2 && gps.var == 1) {
        for (int i = 0; i < 9; ++i) fs.push_back(gps);
        gps.var = -1;
      }
      fs.push_back(f);
    }
    many.factors = fs;
    cases.push_back(Case{"nine records at one keyframe", streamOf(many, false, 0.0f), StreamError::kCapacity});
  }
  Bench bench(tbOptions().seed, ChainTiming(), 0, traceFileForCurrentTest());
  std::size_t words = 0;
  for (const Case& c : cases) {
    std::size_t pos = 0;
    StreamError got = StreamError::kOk;
    const std::vector<AxisWord> expected = expectedResultStream(c.words, &pos, coreLimits(), nullptr, nullptr, &got);
    ASSERT_EQ(got, c.want) << c.name << ": the model reader gives " << streamErrorName(got);
    ASSERT_EQ(pos, c.words.size()) << c.name;
    const ChainResult r = bench.solve(c.words, expected);
    expectSolved(r, expected, c.name);
    EXPECT_EQ(r.regs_error, 16u + unsigned(c.want)) << c.name;
    count(r);
    words += r.compared;
    // The next problem is solved correctly.
    std::size_t p2 = 0;
    const std::vector<AxisWord> ok = expectedResultStream(good, &p2, coreLimits());
    const ChainResult r2 = bench.solve(good, ok);
    expectSolved(r2, ok, c.name + ", then a good problem");
    count(r2);
    words += r2.compared;
  }
  std::printf("%zu bad problems, each rejected with its code and followed by a good one; %zu words compared\n",
              cases.size(), words);
}

TEST(FGA_CHAIN_SUITE, ResetMidSolveThenCorrect) {
  const LinearWindow w = randomWindow(4, 0.0, tbOptions().seed + 3);
  const std::vector<AxisWord> in = streamOf(w, false, 0.0f);
  std::size_t pos = 0;
  const std::vector<AxisWord> expected = expectedResultStream(in, &pos, coreLimits());
  Bench bench(tbOptions().seed, ChainTiming(), 0, traceFileForCurrentTest());
  // Reset while the problem streams in, then while its blocks are eliminated.
  for (std::size_t abortAt : {in.size() / 3, in.size()}) {
    ChainResult partial = bench.solve(in, expected, abortAt);
    EXPECT_TRUE(partial.words.empty());
    if (abortAt == in.size())
      for (int i = 0; i < 3000; ++i) bench.cycle(nullptr);  // blocks in the engine
    bench.reset();
    const ChainResult r = bench.solve(in, expected);
    expectSolved(r, expected, "after a reset at input word " + std::to_string(abortAt));
    count(r);
  }
}

TEST(FGA_CHAIN_SUITE, NonFiniteInputAndRankDeficiency) {
  Bench bench(tbOptions().seed, ChainTiming(), 0, traceFileForCurrentTest());
  {
    const LinearWindow w = randomWindow(3, 0.0, tbOptions().seed + 5);
    std::vector<AxisWord> in = streamOf(w, false, 0.0f);
    const std::vector<std::size_t> rec = recordHeaders(in);
    in[rec[2] + 5].data = 0x7F800000u;  // +Inf in a value
    std::size_t pos = 0;
    const std::vector<AxisWord> expected = expectedResultStream(in, &pos, coreLimits());
    EXPECT_EQ(expected.back().data & 0xFFu, 1u) << "model: NaN/Inf in the input";
    const ChainResult r = bench.solve(in, expected);
    expectSolved(r, expected, "Inf in a value");
    count(r);
  }
  {
    // Keyframe 1 has only tau (6 rows) and keyframe 2 nothing: rows < 15, an empty block.
    const LinearWindow full = randomWindow(3, 0.0, tbOptions().seed + 6);
    LinearWindow w;
    w.keyframes = 3;
    for (const FactorBlock& f : full.factors)
      if ((f.var == 0 && (f.type == FactorType::kPrior || f.type == FactorType::kLidar))) w.factors.push_back(f);
    const std::vector<AxisWord> in = streamOf(w, true, 0.0f);
    std::size_t pos = 0;
    const std::vector<AxisWord> expected = expectedResultStream(in, &pos, coreLimits());
    EXPECT_EQ(expected.back().data & 0xFFu, 2u) << "model: rank deficient";
    const ChainResult r = bench.solve(in, expected);
    expectSolved(r, expected, "rank-deficient window (debug)");
    count(r);
  }
}

TEST(FGA_CHAIN_SUITE, Registers) {
  Bench bench(tbOptions().seed, ChainTiming(), 0, traceFileForCurrentTest());
  unsigned resp = 0;
  EXPECT_EQ(bench.readReg(kRegId, &resp), 0x46474101u);
  EXPECT_EQ(resp, 0u);
  EXPECT_EQ(bench.readReg(kRegModes), kSupportedModes);
  EXPECT_EQ(bench.readReg(kRegStatus) & 0x3u, 0u) << "idle, not done after reset";
  bench.readReg(0x40, &resp);
  EXPECT_EQ(resp, 2u) << "unmapped read: SLVERR";
  EXPECT_EQ(bench.writeReg(kRegId, 1u), 2u) << "write to a read-only register: SLVERR";
  EXPECT_EQ(bench.readReg(kRegStatus) & 0x1u, 0u) << "a bad write does not start the core";
}

TEST(FGA_CHAIN_SUITE, MutantsAreCaught) {
  const LinearWindow w = randomWindow(3, 0.0, tbOptions().seed + 9);
  const std::vector<AxisWord> in = streamOf(w, true, 0.0f);
  std::size_t pos = 0;
  const std::vector<AxisWord> expected = expectedResultStream(in, &pos, coreLimits());
#ifdef FGA_TOP_NETLIST
  GTEST_SKIP() << "mutants are RTL-only (FGA_MUTANTS)";
#endif
  for (unsigned m : {30u, 31u, 32u, 33u}) {
    Bench bench(tbOptions().seed, ChainTiming(), m, traceFileForCurrentTest());
    const ChainResult r = bench.solve(in, expected);
    EXPECT_GT(r.mismatches + (r.watchdog ? 1u : 0u), 0u) << "mutant " << m << " not caught";
    std::printf("mutant %u: %zu mismatching words%s\n", m, r.mismatches, r.watchdog ? " (watchdog)" : "");
  }
}

}  // namespace
}  // namespace fga::tb
