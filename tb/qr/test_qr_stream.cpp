// The QR engine bench's host side without the RTL: the encoder against the input
// format, the predicted words against the model's block, the scoreboard and the FP64
// checks on the model's own results (and that each can fail).
#include <gtest/gtest.h>

#include <cmath>

#include "qr_bench.hpp"
#include "qr_blocks.hpp"
#include "qr_stream.hpp"

namespace fga::tb {
namespace {

TEST(QrStream, EncoderFollowsTheInputFormat) {
  std::mt19937_64 rng(3);
  QrBlock b = randomDenseBlock(rng, 39, 31, 30);
  for (std::size_t i = 0; i < b.values.size(); ++i)
    if (i % 3 == 0) b.pattern[i] = 0;
  b.values[5] = -0.0f;  // kept as a value (in the pattern)
  normalizeQrBlock(b);
  const std::vector<QrWord> w = encodeQrBlock(b, 0x5A);
  ASSERT_EQ(w.size(), qrInputWords(b));
  EXPECT_EQ(w[0].data, 39u | (31u << 6) | (30u << 12) | (0x5Au << 24));
  std::size_t k = 1;
  for (int c = 0; c < b.cols; ++c) {
    const std::uint64_t p = std::uint64_t(w[k].data) | (std::uint64_t(w[k + 1].data) << 32);
    k += 2;
    EXPECT_EQ(p >> b.rows, 0u) << "bits at rows >= rows";
    for (int r = 0; r < b.rows; ++r) {
      EXPECT_EQ(((p >> r) & 1) != 0, b.pattern[std::size_t(c) * b.rows + r] != 0);
      if ((p >> r) & 1) EXPECT_EQ(w[k++].data, floatBits(b.values[std::size_t(c) * b.rows + r]));
    }
  }
  EXPECT_EQ(k, w.size());
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_EQ(w[i].last, i + 1 == w.size());
  // Dense 39x31: 1,272 words (docs/qr-engine.md).
  EXPECT_EQ(qrInputWords(randomDenseBlock(rng, 39, 31, 30)), 1272u);
}

TEST(QrStream, PredictionIsTheModelsBlock) {
  for (const QrBlock& b : randomWindowBlocks(4, 0.0, 2)) {
    const QrPrediction p = predictQrBlock(b, 7);
    ASSERT_EQ(p.words.size() + 1, qrOutputWords(b.rows, b.cols, b.n_elim)) << b.name;
    std::vector<float> out;
    int m = 0, n = 0, e = 0;
    float residual = 0.0f;
    ASSERT_TRUE(decodeQrOutput(p.words, &out, &m, &n, &e, &residual));
    EXPECT_EQ(m, b.rows);
    EXPECT_EQ(e, b.n_elim);
    for (std::size_t i = 0; i < out.size(); ++i) ASSERT_EQ(floatBits(out[i]), floatBits(p.output[i])) << i;
    EXPECT_EQ(floatBits(residual), floatBits(p.residual));
    EXPECT_EQ(p.words.back() & 0xFFFF0000u, 0x00FF0000u) << "no deficient column";
    // Bit 1 (denormal operand) never appears.
    EXPECT_EQ(p.words.back() & 2u, 0u);
  }
}

TEST(QrStream, WalkingBlockSizes) {
  std::string why;
  const std::vector<QrBlock> blocks = lioTraceBlocks("walking", 30, 0.0, 3, &why);
  ASSERT_FALSE(blocks.empty()) << why;
  int found = 0;
  for (const QrBlock& b : blocks) {
    if (b.rows == 39 && b.cols == 31) {
      if (found++ == 0)
        std::printf("[ figures  ] %s: %zu input words, %zu output words, %lld update MACs\n", b.name.c_str(),
                  qrInputWords(b), qrOutputWords(b.rows, b.cols, b.n_elim),
                  predictQrBlock(b, 0).status.update_macs);
    }
  }
  EXPECT_GT(found, 0);
}

TEST(QrStream, StatusWordLayout) {
  QrBlockStatus st;
  st.flags = kFlagInexact | kFlagDenormalOperand | kFlagOverflow;
  st.status = kFp32RankDeficient | kFp32NonFiniteResult | kFp32ZeroDiagonal | kFp32PatternViolation;
  st.first_deficient_column = 3;
  st.deficient_columns = 2;
  EXPECT_EQ(qrStatusWord(st, kQrLongFrame), 0x28u | (0x5u << 6) | kQrLongFrame | (3u << 16) | (2u << 24));
  EXPECT_EQ(qrStatusWord(QrBlockStatus()), 0x00FF0000u);
}

TEST(QrStream, FaultyFrames) {
  std::mt19937_64 rng(4);
  const QrBlock b = randomDenseBlock(rng, 12, 5, 4);
  for (QrFault f : {QrFault::kBadHeader, QrFault::kBadPattern, QrFault::kShortFrame, QrFault::kLongFrame}) {
    for (int v = 0; v < 12; ++v) {
      const QrFaultyFrame ff = makeFaultyFrame(b, f, 9, v);
      ASSERT_EQ(ff.prediction.words.size(), 2u);
      EXPECT_TRUE(ff.prediction.words[0] & kQrRejected);
      int lasts = 0;
      for (const QrWord& w : ff.words) lasts += w.last;
      EXPECT_EQ(lasts, 1) << faultName(f);
      EXPECT_TRUE(ff.words.back().last);
      if (f == QrFault::kShortFrame) {
        EXPECT_LT(ff.words.size(), qrInputWords(b));
      }
      if (f == QrFault::kLongFrame) {
        EXPECT_GT(ff.words.size(), qrInputWords(b));
      }
    }
  }
}

TEST(QrStream, ScoreboardCatchesABrokenWord) {
  std::mt19937_64 rng(5);
  std::vector<QrItem> items = qrItemsFromBlocks({randomDenseBlock(rng, 16, 16, 15), randomDenseBlock(rng, 9, 4, 3)});
  // broken 0: a word, 1: a status word, 2: TLAST early, 3: the second block's result
  // before the first's (the engine answers in load order).
  for (int broken = -1; broken < 4; ++broken) {
    QrRunStats stats;
    QrScoreboard board(items, stats);
    board.expect(0, qrTagOf(0));
    board.expect(1, qrTagOf(1));
    const std::vector<std::size_t> order =
        broken == 3 ? std::vector<std::size_t>{1, 0} : std::vector<std::size_t>{0, 1};
    for (std::size_t it : order) {
      std::vector<std::uint32_t> w = items[it].expected.words;
      if (broken == 0 && it == 0) w[5] ^= 1u;
      if (broken == 1 && it == 1) w.back() ^= 0x20u;
      w.push_back(1234);
      for (std::size_t k = 0; k < w.size(); ++k) {
        const bool last = broken == 2 && it == 0 ? k + 2 == w.size() : k + 1 == w.size();
        board.word(w[k], last);
        if (last) break;
      }
    }
    EXPECT_EQ(stats.mismatches > 0, broken >= 0) << broken << ": " << stats.first_mismatch;
    if (broken < 0) {
      EXPECT_EQ(stats.words_compared, stats.words_expected);
      EXPECT_EQ(stats.cycle_words[0], 1234u);
      EXPECT_EQ(stats.blocks_compared, 2u);
    }
  }
}

TEST(QrStream, Fp64ChecksOnTheModel) {
  std::mt19937_64 rng(6);
  for (int i = 0; i < 5; ++i) {
    const QrBlock b = randomDenseBlock(rng, 39, 31, 30);
    const QrPrediction p = predictQrBlock(b, 0);
    const QrFp64Check ck = checkAgainstFp64(b, p.output, p.residual);
    EXPECT_LT(ck.gram, 0.01);
    EXPECT_LT(ck.r_rel, 1e-5);
    EXPECT_LT(ck.delta_rel, 1e-4);
    EXPECT_LT(ck.residual_rel, 1e-4);
    // A broken entry must fail the Gram check.
    std::vector<float> bad = p.output;
    bad[std::size_t(20) * b.rows + 3] *= 1.001f;
    EXPECT_GT(checkAgainstFp64(b, bad, p.residual).gram, 0.01);
  }
}

}  // namespace
}  // namespace fga::tb
