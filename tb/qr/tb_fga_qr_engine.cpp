// Bench of fga_qr_engine at the RTL's default NU / Lanes / Contexts: every output word
// bit for bit against the FP32 model (qrBlockEngineFp32, K = 4, structural zeros
// skipped), FP64 checks on the RTL's results, framing errors, reset, mutants.
// Built twice: on the RTL (Vfga_qr_engine) and on the Yosys proc netlist of a small
// configuration (FGA_QR_NETLIST, Vfga_qr_engine_proc: no mutants compiled in).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#ifdef FGA_QR_NETLIST
#include "Vfga_qr_engine_proc.h"
using QrModel = Vfga_qr_engine_proc;
#define FGA_QR_SUITE QrEngineProc
#else
#include "Vfga_qr_engine.h"
using QrModel = Vfga_qr_engine;
#define FGA_QR_SUITE QrEngine
#endif
#include "qr_bench.hpp"
#include "qr_blocks.hpp"
#include "qr_results.hpp"
#include "tb_options.hpp"

namespace fga::tb {
namespace {

constexpr int kLanes = FGA_QR_LANES;
constexpr int kContexts = FGA_QR_CONTEXTS;

std::size_t scaled(std::size_t n) {
  return std::max<std::size_t>(1, static_cast<std::size_t>(double(n) * tbOptions().scale));
}

std::string testName() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string(info->test_suite_name()) + "." + info->name();
}

QrRunConfig baseConfig(std::uint64_t salt) {
  QrRunConfig cfg;
  cfg.seed = tbOptions().seed * 1000003u + salt;
  cfg.lane_limit = kLanes;
  cfg.max_in_flight = kContexts;
  cfg.trace_file = traceFileForCurrentTest();
  return cfg;
}

// Sends items, checks every word, the counts and the counters; returns the stats.
QrRunStats runAndCheck(const std::vector<QrItem>& items, const QrRunConfig& cfg, QrVerifyFragment* frag,
                       QrSim<QrModel>* existing = nullptr) {
  std::unique_ptr<QrSim<QrModel>> own;
  QrSim<QrModel>* sim = existing;
  if (!sim) {
    own = std::make_unique<QrSim<QrModel>>(cfg);
    sim = own.get();
    sim->setStatic(cfg.lane_limit);
    sim->reset();
  }
  const QrRunStats s = runQrItems(*sim, items, cfg);
  std::printf("%s: %zu blocks, %zu words compared, %zu mismatches, %llu cycles (%.2f s)%s%s\n",
              testName().c_str(), s.blocks_done, s.words_compared, s.mismatches,
              static_cast<unsigned long long>(s.cycles), s.wall_s, s.first_mismatch.empty() ? "" : "; first: ",
              s.first_mismatch.c_str());
  EXPECT_FALSE(s.watchdog_fired) << "watchdog: no progress for " << cfg.watchdog_cycles << " cycles ("
                                 << s.blocks_done << " of " << items.size() << " blocks out)";
  EXPECT_EQ(s.mismatches, 0u) << s.first_mismatch;
  EXPECT_EQ(s.blocks_sent, items.size());
  EXPECT_EQ(s.blocks_done, items.size());
  EXPECT_EQ(s.words_compared, s.words_expected) << "words compared must equal the words predicted";
  std::size_t expected = 0;
  for (const QrItem& it : items) expected += it.expected.words.size();
  EXPECT_EQ(s.words_expected, expected);
  if (frag) {
    frag->blocks += long(s.blocks_compared);
    frag->words_compared += long(s.words_compared);
    frag->mismatches += long(s.mismatches);
  }
  return s;
}

void finish(const QrVerifyFragment& f) { writeQrVerify(f); }

QrVerifyFragment fragment() {
  QrVerifyFragment f;
  f.test = testName();
  return f;
}

// FP64 checks of the RTL's words (decoded) for each block: ||MᵀM - ĀᵀĀ||_F <= c m n u
// ||Ā||_F², c = 0.01 (docs/arithmetic-order.md's stated bound for 39x31) for blocks of
// at least 500 entries; small blocks have few terms to average the rounding errors
// over, so c = 0.5 there (measured up to 0.12 for 3x7). R and Δ only where well
// conditioned.
void checkFp64(const std::vector<QrBlock>& blocks, const QrRunStats& s, bool wellConditioned) {
  double worstGram = 0.0, worstR = 0.0, worstDelta = 0.0;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    std::vector<std::uint32_t> w = s.outputs[i];
    if (w.size() < 2) continue;
    w.pop_back();  // the cycles word
    std::vector<float> out;
    int m = 0, n = 0, e = 0;
    float residual = 0.0f;
    ASSERT_TRUE(decodeQrOutput(w, &out, &m, &n, &e, &residual)) << blocks[i].name;
    const QrFp64Check ck = checkAgainstFp64(blocks[i], out, residual);
    if (!ck.finite) continue;
    const double c = blocks[i].rows * blocks[i].cols >= 500 ? 0.01 : 0.5;
    EXPECT_LE(ck.gram, c) << blocks[i].name;
    worstGram = std::max(worstGram, ck.gram);
    if (wellConditioned) {
      EXPECT_LE(ck.r_rel, 1e-5) << blocks[i].name;
      worstR = std::max(worstR, ck.r_rel);
      if (ck.delta_rel >= 0) {
        EXPECT_LE(ck.delta_rel, 1e-4) << blocks[i].name;
        EXPECT_LE(ck.residual_rel, 1e-3) << blocks[i].name;
        worstDelta = std::max(worstDelta, ck.delta_rel);
      }
    }
  }
  std::printf("  FP64: worst gram %.3g m n u |A|^2, R rel %.3g, delta rel %.3g\n", worstGram, worstR, worstDelta);
}

std::vector<QrBlock> denseMix(std::mt19937_64& rng, std::size_t perShape) {
  const int shapes[][3] = {{39, 31, 30}, {39, 31, 31}, {54, 31, 30}, {16, 16, 15}, {39, 30, 30},
                           {7, 5, 3},    {1, 1, 1},    {3, 7, 2},    {13, 9, 9},   {31, 31, 31},
                           {33, 20, 10}, {54, 2, 1},   {20, 12, 0},  {9, 31, 9}};
  std::vector<QrBlock> blocks;
  for (std::size_t k = 0; k < perShape; ++k)
    for (const auto& s : shapes) blocks.push_back(randomDenseBlock(rng, s[0], s[1], s[2]));
  std::shuffle(blocks.begin(), blocks.end(), rng);
  return blocks;
}

TEST(FGA_QR_SUITE, RandomDenseBlocks) {
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 1);
  const std::vector<QrBlock> blocks = denseMix(rng, scaled(2));
  const std::vector<QrItem> items = qrItemsFromBlocks(blocks);
  const QrRunStats s = runAndCheck(items, baseConfig(1), &f);
  checkFp64(blocks, s, true);
  // Counters: blocks_o counts status words that left; a done pulse per block.
  EXPECT_EQ(s.blocks_o, items.size());
  EXPECT_EQ(s.done_pulses, items.size());
  EXPECT_GT(s.lane_busy_o, 0u);
  for (std::size_t i = 0; i < items.size(); ++i) EXPECT_GT(s.cycle_words[i], 0u) << items[i].name;
  finish(f);
}

void lioTest(const std::string& dataset, double lambda) {
  QrVerifyFragment f = fragment();
  std::string why;
  std::vector<QrBlock> blocks = lioTraceBlocks(dataset, 30, lambda, tbOptions().seed + 2, &why);
  if (blocks.empty()) GTEST_SKIP() << dataset << ": " << why;
  const std::size_t n = std::min(blocks.size(), scaled(12));
  // The later blocks (real tau rows), then at scale the whole chain.
  std::vector<QrBlock> pick(blocks.end() - long(n), blocks.end());
  const std::vector<QrItem> items = qrItemsFromBlocks(pick);
  const QrRunStats s = runAndCheck(items, baseConfig(2), &f);
  checkFp64(pick, s, false);
  finish(f);
}

TEST(FGA_QR_SUITE, LioWalkingBlocks) { lioTest("walking", 0.0); }
TEST(FGA_QR_SUITE, LioParkBlocks) { lioTest("park", 0.0); }
TEST(FGA_QR_SUITE, LioKittiGpsBlocks) { lioTest("kitti-gps", 0.0); }

// Up to n undamped 39x31 blocks of the walking trace (none, with why, if the trace
// cannot be made).
std::vector<QrBlock> walking39x31(std::uint64_t seedOffset, std::size_t n, std::string* why) {
  std::vector<QrBlock> pick;
  for (const QrBlock& b : lioTraceBlocks("walking", 12, 0.0, tbOptions().seed + seedOffset, why))
    if (b.rows == 39 && b.cols == 31 && pick.size() < n) pick.push_back(b);
  return pick;
}

// One block at a time, no idle, no back-pressure: the latency of one block alone (its
// cycles word: header accepted to the end of its elimination), the figure the column
// chain sets. Printed, not asserted (a benchmark figure); the words are checked.
TEST(FGA_QR_SUITE, SingleBlockLatency) {
  QrVerifyFragment f = fragment();
  std::string why;
  std::vector<QrBlock> pick = walking39x31(12, 4, &why);
  if (pick.empty() && !why.empty()) GTEST_SKIP() << why;
  ASSERT_FALSE(pick.empty()) << "no 39x31 block in the walking trace";
  const std::vector<QrBlock> damped = lioTraceBlocks("walking", 12, 1e-3, tbOptions().seed + 12, &why);
  for (const QrBlock& b : damped)
    if (b.rows == 54 && b.cols == 31 && pick.size() < 8) pick.push_back(b);
  QrRunConfig cfg = baseConfig(12);
  cfg.idle_prob = 0.0;
  cfg.backpressure_prob = 0.0;
  cfg.max_in_flight = 1;
  const QrRunStats s = runAndCheck(qrItemsFromBlocks(pick), cfg, &f);
  double sum[2] = {0, 0};
  int n[2] = {0, 0};
  for (std::size_t i = 0; i < pick.size() && i < s.cycle_words.size(); ++i) {
    const int kind = pick[i].rows == 54 ? 1 : 0;
    sum[kind] += s.cycle_words[i];
    ++n[kind];
  }
  std::printf("  one block alone: 39x31 LIO %.0f cycles (%d blocks), 54x31 damped %.0f cycles (%d blocks)\n",
              n[0] ? sum[0] / n[0] : 0.0, n[0], n[1] ? sum[1] / n[1] : 0.0, n[1]);
  finish(f);
}

// A block's result leaves while it is eliminated (docs/qr-engine.md, "Output block"):
// with no back-pressure, by its done pulse every upper row but the last is out, so its
// context is free a few words after its elimination ends.
TEST(FGA_QR_SUITE, OutputDuringElimination) {
  QrVerifyFragment f = fragment();
  std::string why;
  const std::vector<QrBlock> pick = walking39x31(13, 4, &why);
  if (pick.empty() && !why.empty()) GTEST_SKIP() << why;
  ASSERT_FALSE(pick.empty()) << "no 39x31 block in the walking trace";
  QrRunConfig cfg = baseConfig(13);
  cfg.idle_prob = 0.0;
  cfg.backpressure_prob = 0.0;
  cfg.max_in_flight = 1;
  const QrRunStats s = runAndCheck(qrItemsFromBlocks(pick), cfg, &f);
  for (std::size_t i = 0; i < pick.size(); ++i) {
    const QrBlock& b = pick[i];
    long before = 1;  // the header echo
    for (int r = 0; r + 1 < b.n_elim; ++r) before += b.cols - r;
    const long total = long(qrOutputWords(b.rows, b.cols, b.n_elim));
    std::printf("  block %zu: %ld of %ld words out at its done pulse\n", i, s.words_at_done[i], total);
    EXPECT_GE(s.words_at_done[i], before) << "block " << i << ": its upper rows did not leave during its elimination";
  }
  finish(f);
}

TEST(FGA_QR_SUITE, DampedBlocks) {
  QrVerifyFragment f = fragment();
  std::string why;
  std::vector<QrBlock> blocks = lioTraceBlocks("walking", 12, 1e-3, tbOptions().seed + 3, &why);
  const std::vector<QrBlock> rnd = randomWindowBlocks(int(scaled(6)), 0.1, tbOptions().seed + 3);
  blocks.insert(blocks.end(), rnd.begin(), rnd.end());
  int damped54 = 0;
  for (const QrBlock& b : blocks) damped54 += b.rows == 54;
  EXPECT_GT(damped54, 0) << "no 54-row damped block";
  const QrRunStats s = runAndCheck(qrItemsFromBlocks(blocks), baseConfig(3), &f);
  checkFp64(blocks, s, false);
  finish(f);
}

TEST(FGA_QR_SUITE, IllConditionedBlocks) {
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 4);
  std::vector<QrBlock> blocks;
  for (std::size_t i = 0; i < scaled(4); ++i) {
    blocks.push_back(illConditionedBlock(rng, 39, 31, 30, 1e7));
    blocks.push_back(illConditionedBlock(rng, 16, 16, 15, 1e7));
  }
  const QrRunStats s = runAndCheck(qrItemsFromBlocks(blocks), baseConfig(4), &f);
  checkFp64(blocks, s, false);
  finish(f);
}

TEST(FGA_QR_SUITE, PowerOfTwoScaling) {
  // 2^-40 .. 2^40: no flag but inexact, and every word is the unscaled one times 2^e;
  // 2^70 must report overflow, 2^-70 underflow (the model says so and the RTL must match).
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 5);
  const QrBlock base = randomDenseBlock(rng, 39, 31, 30);
  const int exps[] = {0, -40, -17, 23, 40, 70, -70};
  std::vector<QrBlock> blocks;
  for (int e : exps) blocks.push_back(scaledBlock(base, e));
  const std::vector<QrItem> items = qrItemsFromBlocks(blocks);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::uint32_t flags = items[i].expected.words.back() & 0x3Fu;
    if (std::abs(exps[i]) <= 40) {
      EXPECT_EQ(flags & ~std::uint32_t(kFlagInexact), 0u) << exps[i];
    }
    if (exps[i] == 70) {
      EXPECT_TRUE(flags & kFlagOverflow);
    }
    if (exps[i] == -70) {
      EXPECT_TRUE(flags & kFlagUnderflow);
    }
  }
  const QrRunStats s = runAndCheck(items, baseConfig(5), &f);
  // Exact scaling on the RTL's own words (R, T, d, remainder; residual by 2^2e).
  for (std::size_t i = 1; i < items.size(); ++i) {
    if (std::abs(exps[i]) > 40 || s.outputs[i].size() != s.outputs[0].size()) continue;
    const std::size_t size = s.outputs[0].size();  // header, data .., residual, status, cycles
    for (std::size_t k = 1; k + 3 < size; ++k)
      ASSERT_EQ(s.outputs[i][k], floatBits(std::ldexp(bitsFloat(s.outputs[0][k]), exps[i])))
          << "2^" << exps[i] << " word " << k;
    EXPECT_EQ(s.outputs[i][size - 3], floatBits(std::ldexp(bitsFloat(s.outputs[0][size - 3]), 2 * exps[i])));
    EXPECT_EQ(s.outputs[i][size - 2], s.outputs[0][size - 2]) << "status";
  }
  finish(f);
}

TEST(FGA_QR_SUITE, RankDeficientAndSignedZeroPivots) {
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 6);
  std::vector<QrBlock> blocks;
  for (std::size_t i = 0; i < scaled(1); ++i) {
    QrBlock a = randomDenseBlock(rng, 39, 31, 30);  // column 3 stored zeros (+0 and -0)
    for (int r = 0; r < a.rows; ++r) a.values[std::size_t(3) * a.rows + r] = (r & 1) ? -0.0f : 0.0f;
    a.name += " zero column 3";
    blocks.push_back(a);
    QrBlock b = randomDenseBlock(rng, 39, 31, 30);  // column 7 structurally empty, 20 all -0
    for (int r = 0; r < b.rows; ++r) {
      b.pattern[std::size_t(7) * b.rows + r] = 0;
      b.values[std::size_t(20) * b.rows + r] = -0.0f;
    }
    b.name += " empty column 7, -0 column 20";
    normalizeQrBlock(b);
    blocks.push_back(b);
    QrBlock c = randomDenseBlock(rng, 16, 16, 15);  // duplicate column: deficient after elimination
    for (int r = 0; r < c.rows; ++r) c.values[std::size_t(5) * c.rows + r] = c.values[std::size_t(4) * c.rows + r];
    c.name += " column 5 = column 4";
    blocks.push_back(c);
    for (float z : {0.0f, -0.0f}) {  // pivot x_0 = +-0 with the rest non-zero
      QrBlock d = randomDenseBlock(rng, 39, 31, 30);
      d.values[0] = z;
      d.name += std::signbit(z) ? " pivot -0" : " pivot +0";
      blocks.push_back(d);
      QrBlock e = randomDenseBlock(rng, 12, 6, 5);  // whole first column +-0 except structure
      for (int r = 0; r < e.rows; ++r) e.values[r] = z;
      e.name += std::signbit(z) ? " column 0 all -0" : " column 0 all +0";
      blocks.push_back(e);
    }
  }
  const std::vector<QrItem> items = qrItemsFromBlocks(blocks);
  int deficient = 0;
  for (const QrItem& it : items) deficient += (it.expected.words.back() >> 24) != 0;
  EXPECT_GE(deficient, 3);
  runAndCheck(items, baseConfig(6), &f);
  finish(f);
}

TEST(FGA_QR_SUITE, NanAndInfInputs) {
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 7);
  const std::uint32_t specials[] = {0x7FC00000u, 0x7FA00001u, 0xFFC12345u, 0x7F800001u, 0x7F800000u, 0xFF800000u};
  std::vector<QrBlock> blocks;
  for (std::size_t i = 0; i < scaled(1); ++i) {
    for (std::uint32_t sp : specials) {
      QrBlock b = randomDenseBlock(rng, 39, 31, 30);
      const std::size_t at = rng() % b.values.size();
      b.values[at] = bitsFloat(sp);
      b.name += " special 0x" + QrScoreboard::hex(sp) + " at " + std::to_string(at);
      blocks.push_back(b);
    }
    QrBlock r = randomDenseBlock(rng, 39, 31, 30);  // Inf only in a residual row of the rhs
    r.values[std::size_t(30) * r.rows + 35] = bitsFloat(0x7F800000u);
    r.name += " Inf in a residual row";
    blocks.push_back(r);
  }
  const std::vector<QrItem> items = qrItemsFromBlocks(blocks);
  for (const QrItem& it : items)
    EXPECT_TRUE(it.expected.words.back() & (kFp32NonFiniteInput << 6)) << it.name;
  runAndCheck(items, baseConfig(7), &f);
  finish(f);
}

TEST(FGA_QR_SUITE, ManyInFlightRandomArrivalAndBackPressure) {
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 8);
  std::vector<QrBlock> blocks = denseMix(rng, 1);
  const std::vector<QrBlock> lio = randomWindowBlocks(int(scaled(4)) + 2, 0.0, tbOptions().seed + 8);
  blocks.insert(blocks.end(), lio.begin(), lio.end());
  std::shuffle(blocks.begin(), blocks.end(), rng);
  const std::vector<QrItem> items = qrItemsFromBlocks(blocks);
  struct Mode { double idle, bp, gap; int inFlight; };
  for (const Mode& m : {Mode{0.0, 0.0, 0.0, 0}, Mode{0.3, 0.5, 0.002, 0}, Mode{0.05, 0.9, 0.0, kContexts},
                        Mode{0.5, 0.1, 0.01, 1}}) {
    QrRunConfig cfg = baseConfig(8);
    cfg.idle_prob = m.idle;
    cfg.backpressure_prob = m.bp;
    cfg.start_gap_prob = m.gap;
    cfg.max_in_flight = m.inFlight;
    runAndCheck(items, cfg, &f);
  }
  finish(f);
}

TEST(FGA_QR_SUITE, FramingErrors) {
  // Each faulty frame is answered with header | bit 18, status with the framing (or bad
  // shape) bit, cycles; the next block is eliminated normally.
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 9);
  std::vector<QrItem> items;
  auto good = [&](int rows, int cols, int e) {
    const QrBlock b = randomDenseBlock(rng, rows, cols, e);
    QrItem it;
    const std::uint8_t tag = qrTagOf(items.size());
    it.input = encodeQrBlock(b, tag);
    it.expected = predictQrBlock(b, tag);
    it.name = "block " + std::to_string(items.size()) + " [" + b.name + "]";
    items.push_back(std::move(it));
  };
  good(16, 16, 15);
  for (QrFault fault : {QrFault::kBadHeader, QrFault::kBadPattern, QrFault::kShortFrame, QrFault::kLongFrame}) {
    const int variants = fault == QrFault::kBadHeader ? 6 : 3;
    for (int v = 0; v < variants; ++v) {
      const QrBlock b = randomDenseBlock(rng, 12 + v, 5 + v, 4);
      QrItem it;
      const std::uint8_t tag = qrTagOf(items.size());
      QrFaultyFrame ff = makeFaultyFrame(b, fault, tag, v * 7 + 1);
      it.input = ff.words;
      it.expected = ff.prediction;
      it.name = "block " + std::to_string(items.size()) + " [" + faultName(fault) + " " + std::to_string(v) + "]";
      items.push_back(std::move(it));
      good(9 + v, 6, 5);
    }
  }
  QrRunConfig cfg = baseConfig(9);
  cfg.stop_on_mismatch = false;  // every frame's verdict, for the report
  runAndCheck(items, cfg, &f);
  finish(f);
}

// A chain solver's blocks with forwarding: block j + 1's first rows (tau_{j+1}, rows
// 15 .. n_elim - 1 of block j) are not sent but taken by the engine from block j, which
// holds them (docs/qr-engine.md, "Forwarding"). The trace puts tau's full trapezoid
// first (rows 0 .. T-1: columns r .. 14 and the last); the expected words are those of
// the whole block, so every forwarded word is checked through the results.
std::vector<QrBlock> forwardedChain(std::vector<QrBlock> blocks) {
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    QrBlock& b = blocks[i];
    b.hold = i + 1 < blocks.size();
    b.fwd_rows = i == 0 ? 0 : std::max(0, blocks[i - 1].n_elim - 15);
    for (int r = 0; r < b.fwd_rows; ++r)
      for (int c = 0; c < b.cols; ++c) {
        const bool tau = (c >= r && c < 15) || c == b.cols - 1;
        EXPECT_EQ(b.pattern[std::size_t(c) * b.rows + r] != 0, tau)
            << b.name << ": tau row " << r << " column " << c << " not the trapezoid";
      }
  }
  return blocks;
}

TEST(FGA_QR_SUITE, ChainForwarding) {
  QrVerifyFragment f = fragment();
  std::vector<QrBlock> chain = lioTraceBlocks("walking", int(scaled(12)) + 2, 0.0, tbOptions().seed + 13, nullptr);
  ASSERT_GE(chain.size(), 3u);
  const std::vector<QrBlock> damped = randomWindowBlocks(int(scaled(4)) + 2, 1e-2, tbOptions().seed + 13);
  std::vector<QrBlock> blocks = forwardedChain(chain);
  const std::vector<QrBlock> second = forwardedChain(damped);
  blocks.insert(blocks.end(), second.begin(), second.end());
  const std::vector<QrItem> items = qrItemsFromBlocks(blocks);
  struct Mode { double idle, bp, gap; int inFlight; };
  for (const Mode& m : {Mode{0.0, 0.0, 0.0, 0}, Mode{0.0, 0.0, 0.0, 2}, Mode{0.0, 0.0, 0.0, 3},
                        Mode{0.3, 0.5, 0.002, 0}, Mode{0.5, 0.2, 0.01, 1}}) {
#ifdef FGA_QR_NETLIST
    if (m.inFlight == 2 || m.inFlight == 3) continue;  // the figures are the RTL's (Contexts 2 here)
#endif
    QrRunConfig cfg = baseConfig(13);
    cfg.idle_prob = m.idle;
    cfg.backpressure_prob = m.bp;
    cfg.start_gap_prob = m.gap;
    cfg.max_in_flight = m.inFlight;
    const QrRunStats s = runAndCheck(items, cfg, &f);
    // A benchmark figure (printed, not asserted): the chain's cycles per block with all
    // contexts usable, or with 2 or 3 blocks outstanding (a smaller Contexts).
    if (m.idle == 0.0)
      std::printf("  %zu chained blocks, %s in flight: %llu cycles, %.0f per block\n", items.size(),
                  m.inFlight == 0 ? "all contexts" : std::to_string(m.inFlight).c_str(),
                  static_cast<unsigned long long>(s.cycles), double(s.cycles) / double(items.size()));
  }
  finish(f);
}

TEST(FGA_QR_SUITE, ForwardingErrors) {
  // A held block whose successor does not forward is released (else every such pair
  // would keep a context: the engine would run out and the watchdog fire); forwarded
  // rows asked of a block that was rejected, or of none held, give a bad header.
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 14);
  std::vector<QrItem> items;
  auto add = [&](QrBlock b, bool hold) {
    b.hold = hold;
    QrItem it;
    const std::uint8_t tag = qrTagOf(items.size());
    it.input = encodeQrBlock(b, tag);
    it.expected = predictQrBlock(b, tag);
    it.name = "block " + std::to_string(items.size()) + " [" + b.name + (hold ? " held" : "") + "]";
    items.push_back(std::move(it));
  };
  auto badForward = [&](int fwdRows) {
    QrBlock b = randomDenseBlock(rng, 20, 16, 15);
    b.fwd_rows = fwdRows;
    QrItem it;
    const std::uint8_t tag = qrTagOf(items.size());
    it.input = encodeQrBlock(b, tag);
    QrBlockStatus st;
    st.status = kFp32BadShape;
    it.expected.rejected = true;
    it.expected.words = {qrHeader(b.rows, b.cols, b.n_elim, tag, fwdRows, false) | kQrRejected, qrStatusWord(st)};
    it.name = "block " + std::to_string(items.size()) + " [" + std::to_string(fwdRows) + " rows asked, none held]";
    items.push_back(std::move(it));
  };
  for (int i = 0; i < 2 * kContexts + 1; ++i) {
    add(randomDenseBlock(rng, 39, 31, 30), true);
    add(randomDenseBlock(rng, 12, 9, 8), false);
  }
  badForward(3);  // the block before did not hold
  // A held block rejected (short frame), then a block asking for its rows.
  {
    QrBlock b = randomDenseBlock(rng, 30, 31, 30);
    b.hold = true;
    QrItem it;
    const std::uint8_t tag = qrTagOf(items.size());
    QrFaultyFrame ff = makeFaultyFrame(b, QrFault::kShortFrame, tag, 40);
    it.input = ff.words;
    it.expected = ff.prediction;
    it.name = "block " + std::to_string(items.size()) + " [held, short frame]";
    items.push_back(std::move(it));
  }
  badForward(5);
  add(randomDenseBlock(rng, 16, 16, 15), false);
  QrRunConfig cfg = baseConfig(14);
  cfg.stop_on_mismatch = false;
  runAndCheck(items, cfg, &f);
  finish(f);
}

TEST(FGA_QR_SUITE, ResetMidBlockThenCorrectBlock) {
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 10);
  const std::vector<QrItem> first = qrItemsFromBlocks({randomDenseBlock(rng, 39, 31, 30), randomDenseBlock(rng, 39, 31, 30)});
  QrRunConfig cfg = baseConfig(10);
  QrSim<QrModel> sim(cfg);
  sim.setStatic(cfg.lane_limit);
  sim.reset();
  // In the middle of the second block's input (the first in flight), then after all
  // input (both computing).
  for (std::size_t cut : {first[0].input.size() + first[1].input.size() / 2,
                          first[0].input.size() + first[1].input.size()}) {
    QrRunConfig c = cfg;
    c.abort_after_words = cut;
    runQrItems(sim, first, c);
    sim.reset();
    const std::vector<QrItem> after = qrItemsFromBlocks({randomDenseBlock(rng, 39, 31, 30), randomDenseBlock(rng, 7, 5, 3)});
    const QrRunStats s = runAndCheck(after, cfg, &f, &sim);
    EXPECT_EQ(s.blocks_o, after.size()) << "blocks_o restarts at reset";
  }
  finish(f);
}

TEST(FGA_QR_SUITE, LaneLimit) {
  // lane_limit_i caps the lanes per job: the words must not change, only the cycles.
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 12);
  const std::vector<QrItem> items = qrItemsFromBlocks(
      {randomDenseBlock(rng, 16, 16, 15), randomDenseBlock(rng, 13, 9, 9), randomDenseBlock(rng, 39, 31, 30)});
  for (unsigned lanes : {1u, unsigned(std::max(1, kLanes / 2)), 3u, unsigned(kLanes)}) {
    QrRunConfig cfg = baseConfig(12);
    cfg.lane_limit = std::min<unsigned>(lanes, kLanes);
    cfg.watchdog_cycles = 40000;
    SCOPED_TRACE("lane_limit " + std::to_string(cfg.lane_limit));
    runAndCheck(items, cfg, &f);
  }
  finish(f);
}

TEST(FGA_QR_SUITE, MutantsAreCaught) {
#ifdef FGA_QR_NETLIST
  GTEST_SKIP() << "the netlist is made without the mutants";
#endif
  QrVerifyFragment f = fragment();
  std::mt19937_64 rng(tbOptions().seed + 11);
  std::vector<QrBlock> blocks = denseMix(rng, 1);
  // Ill-conditioned blocks: the down-dating guard rejects about half of their columns
  // (mutant 24 keeps them).
  blocks.push_back(illConditionedBlock(rng, 39, 31, 30, 1e7));
  blocks.push_back(illConditionedBlock(rng, 16, 16, 15, 1e7));
  // The LIO blocks as a chain with forwarding (mutant 33 breaks forwarding only).
  const std::vector<QrBlock> lio = forwardedChain(randomWindowBlocks(4, 0.0, tbOptions().seed + 11));
  blocks.insert(blocks.end(), lio.begin(), lio.end());
  const std::vector<QrItem> items = qrItemsFromBlocks(blocks);
  std::vector<unsigned> mutants = {0u, 20u, 21u, 22u, 23u, 25u, 26u, 33u};
  if (kAcceleratorDowndate) mutants.push_back(24u);
  for (unsigned mutant : mutants) {
    QrRunConfig cfg = baseConfig(11);
    cfg.mutant = mutant;
    cfg.max_in_flight = 0;
    cfg.stop_on_mismatch = mutant == 0;
    cfg.watchdog_cycles = 30000;
    QrSim<QrModel> sim(cfg);
    sim.setStatic(cfg.lane_limit);
    sim.reset();
    const QrRunStats s = runQrItems(sim, items, cfg);
    std::printf("mutant %u: %zu mismatches in %zu words of %zu blocks%s%s%s\n", mutant, s.mismatches,
                s.words_compared, s.blocks_done, s.watchdog_fired ? " (watchdog)" : "",
                s.first_mismatch.empty() ? "" : "; first: ", s.first_mismatch.c_str());
    if (mutant == 0) {
      EXPECT_EQ(s.mismatches, 0u) << s.first_mismatch;
      EXPECT_FALSE(s.watchdog_fired);
      f.blocks += long(s.blocks_compared);
      f.words_compared += long(s.words_compared);
      f.mismatches += long(s.mismatches);
    } else {
      EXPECT_TRUE(s.mismatches > 0 || s.watchdog_fired) << "mutant " << mutant << " not caught";
      EXPECT_GT(s.mismatches, 0u) << "mutant " << mutant << " gave no mismatching word";
      f.mutants++;
      if (s.mismatches > 0) f.mutants_caught++;
    }
  }
  finish(f);
}

}  // namespace
}  // namespace fga::tb
