#include "qr_stream.hpp"

#include <cstring>
#include <stdexcept>

namespace fga::tb {

std::uint32_t floatBits(float x) {
  std::uint32_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

float bitsFloat(std::uint32_t u) {
  float x = 0.0f;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

Fp32Order qrEngineOrder() {
  Fp32Order order;
  order.reduction_width = kQrK;
  order.skip_structural_zeros = true;
  order.downdate_norms = kAcceleratorDowndate;  // fga_pkg::QR_DOWNDATE
  return order;
}

void normalizeQrBlock(QrBlock& b) {
  const std::size_t n = std::size_t(b.rows) * b.cols;
  if (b.values.size() != n) throw std::invalid_argument("QrBlock " + b.name + ": values size");
  if (b.pattern.empty()) b.pattern.assign(n, 1);
  if (b.pattern.size() != n) throw std::invalid_argument("QrBlock " + b.name + ": pattern size");
  for (std::size_t i = 0; i < n; ++i) {
    b.pattern[i] = b.pattern[i] ? 1 : 0;
    if (!b.pattern[i]) b.values[i] = 0.0f;
  }
}

std::uint32_t qrHeader(int rows, int cols, int nElim, std::uint8_t tag, int fwdRows, bool hold) {
  return (std::uint32_t(rows) & 0x3Fu) | ((std::uint32_t(cols) & 0x3Fu) << 6) |
         ((std::uint32_t(nElim) & 0x3Fu) << 12) | (hold ? 1u << 19 : 0u) |
         ((std::uint32_t(fwdRows) & 0xFu) << 20) | (std::uint32_t(tag) << 24);
}

std::vector<QrWord> encodeQrBlock(const QrBlock& b, std::uint8_t tag) {
  std::vector<QrWord> w;
  w.reserve(qrInputWords(b));
  w.push_back({qrHeader(b.rows, b.cols, b.n_elim, tag, b.fwd_rows, b.hold), false});
  for (int c = 0; c < b.cols; ++c) {
    std::uint64_t bitsRow = 0;
    for (int r = 0; r < b.rows; ++r)
      if (b.pattern[std::size_t(c) * b.rows + r]) bitsRow |= std::uint64_t(1) << r;
    w.push_back({std::uint32_t(bitsRow), false});
    w.push_back({std::uint32_t(bitsRow >> 32), false});
    for (int r = b.fwd_rows; r < b.rows; ++r)
      if (b.pattern[std::size_t(c) * b.rows + r])
        w.push_back({floatBits(b.values[std::size_t(c) * b.rows + r]), false});
  }
  w.back().last = true;
  return w;
}

std::size_t qrInputWords(const QrBlock& b) {
  std::size_t nz = 0;
  for (int c = 0; c < b.cols; ++c)
    for (int r = b.fwd_rows; r < b.rows; ++r) nz += b.pattern[std::size_t(c) * b.rows + r] ? 1 : 0;
  return 1 + 2 * std::size_t(b.cols) + nz;
}

std::size_t qrOutputWords(int rows, int cols, int nElim) {
  std::size_t n = 1;
  for (int i = 0; i < nElim; ++i) n += std::size_t(cols - i);
  return n + std::size_t(cols - nElim) * std::size_t(rows - nElim) + 3;
}

std::uint32_t qrStatusWord(const QrBlockStatus& st, std::uint32_t framing) {
  // [5:0] IEEE flags at MXCSR positions (bit 1, denormal operand, masked out);
  // [11:6] status bits without zero-diagonal (bit 3) and pattern violation (bit 5).
  const std::uint32_t flags = st.flags & 0x3Du;
  const std::uint32_t status = st.status & (kFp32RankDeficient | kFp32NonFiniteInput |
                                            kFp32NonFiniteResult | kFp32BadShape);
  const std::uint32_t first = st.first_deficient_column < 0 ? 0xFFu : std::uint32_t(st.first_deficient_column);
  return flags | (status << 6) | framing | ((first & 0xFFu) << 16) |
         ((std::uint32_t(st.deficient_columns) & 0xFFu) << 24);
}

QrPrediction predictQrBlock(const QrBlock& b, std::uint8_t tag) {
  QrPrediction p;
  p.output = b.values;
  std::vector<std::uint8_t> pattern = b.pattern;
  qrBlockEngineFp32(p.output.data(), b.rows, b.cols, b.n_elim, qrEngineOrder(), &p.status,
                    pattern.data(), &p.residual);
  if (p.status.status & kFp32PatternViolation)
    throw std::invalid_argument("QrBlock " + b.name + ": not normalized (value outside its pattern)");
  auto at = [&p, &b](int r, int c) { return floatBits(p.output[std::size_t(c) * b.rows + r]); };
  p.words.reserve(qrOutputWords(b.rows, b.cols, b.n_elim));
  p.words.push_back(qrHeader(b.rows, b.cols, b.n_elim, tag, b.fwd_rows, b.hold));
  for (int i = 0; i < b.n_elim; ++i)  // the upper rows, each once it is final
    for (int c = i; c < b.cols; ++c) p.words.push_back(at(i, c));
  for (int c = b.n_elim; c < b.cols; ++c)
    for (int r = b.n_elim; r < b.rows; ++r) p.words.push_back(at(r, c));
  p.words.push_back(floatBits(p.residual));
  p.words.push_back(qrStatusWord(p.status));
  return p;
}

const char* faultName(QrFault f) {
  switch (f) {
    case QrFault::kBadHeader: return "bad header";
    case QrFault::kBadPattern: return "bad pattern";
    case QrFault::kShortFrame: return "short frame";
    case QrFault::kLongFrame: return "long frame";
  }
  return "?";
}

QrFaultyFrame makeFaultyFrame(const QrBlock& b, QrFault fault, std::uint8_t tag, int variant) {
  QrFaultyFrame f;
  f.words = encodeQrBlock(b, tag);
  std::uint32_t header = f.words[0].data;
  std::uint32_t framing = 0;
  QrBlockStatus st;  // nothing computed: no flags, no deficient column
  switch (fault) {
    case QrFault::kBadHeader:
      // rows 0, rows > MaxRows, cols 0, cols > MaxCols, n_elim > min(rows, cols), reserved
      // bit 18, or forwarded rows (bits 20-23) with no block held before to take them from.
      switch (variant % 6) {
        case 0: header &= ~0x3Fu; break;
        case 1: header = (header & ~0x3Fu) | std::uint32_t(kQrMaxRows + 1 + variant % 9); break;
        case 2: header &= ~(0x3Fu << 6); break;
        case 3: header = (header & ~(0x3Fu << 6)) | (std::uint32_t(kQrMaxCols + 1) << 6); break;
        case 4: header = (header & ~(0x3Fu << 12)) | (std::uint32_t(std::min(b.rows, b.cols) + 1) << 12); break;
        default: header |= 1u << (variant % 5 == 0 ? 18 : 19 + variant % 5); break;
      }
      f.words[0].data = header;
      st.status = kFp32BadShape;
      break;
    case QrFault::kBadPattern: {
      // A bit at a row >= rows in one column's pattern (its value is not sent).
      const int c = variant % b.cols;
      const int row = b.rows + (variant / b.cols) % (64 - b.rows);
      std::size_t at = 1;
      for (int cc = 0; cc < c; ++cc) {
        std::size_t nz = 0;
        for (int r = 0; r < b.rows; ++r) nz += b.pattern[std::size_t(cc) * b.rows + r];
        at += 2 + nz;
      }
      f.words[at + (row >= 32 ? 1 : 0)].data |= 1u << (row % 32);
      framing = kQrBadPattern;
      break;
    }
    case QrFault::kShortFrame: {
      // TLAST on an earlier word, the rest not sent.
      const std::size_t keep = 1 + std::size_t(variant) % (f.words.size() - 1);
      f.words.resize(keep);
      f.words.back().last = true;
      framing = kQrShortFrame;
      break;
    }
    case QrFault::kLongFrame: {
      // No TLAST on the last word; 1 .. 9 more words, the last with TLAST, drained.
      f.words.back().last = false;
      const int extra = 1 + variant % 9;
      for (int i = 0; i < extra; ++i) f.words.push_back({0xDEAD0000u + std::uint32_t(i), i == extra - 1});
      framing = kQrLongFrame;
      break;
    }
  }
  f.prediction.rejected = true;
  f.prediction.status = st;
  f.prediction.words = {header | kQrRejected, qrStatusWord(st, framing)};
  return f;
}

bool decodeQrOutput(const std::vector<std::uint32_t>& w, std::vector<float>* block, int* rows, int* cols,
                    int* nElim, float* residual) {
  if (w.empty()) return false;
  const int m = int(w[0] & 0x3Fu), n = int((w[0] >> 6) & 0x3Fu), e = int((w[0] >> 12) & 0x3Fu);
  if (w[0] & kQrRejected) return false;
  if (w.size() + 1 != qrOutputWords(m, n, e)) return false;
  block->assign(std::size_t(m) * n, 0.0f);
  std::size_t k = 1;
  for (int i = 0; i < e; ++i)
    for (int c = i; c < n; ++c) (*block)[std::size_t(c) * m + i] = bitsFloat(w[k++]);
  for (int c = e; c < n; ++c)
    for (int r = e; r < m; ++r) (*block)[std::size_t(c) * m + r] = bitsFloat(w[k++]);
  *residual = bitsFloat(w[k]);
  *rows = m;
  *cols = n;
  *nElim = e;
  return true;
}

}  // namespace fga::tb
