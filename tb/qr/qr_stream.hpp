#pragma once
// The QR engine's block formats (docs/qr-engine.md) on the host side: a block
// (column-major values and pattern) -> input stream words, and the FP32 model's
// prediction of the output words. No Verilator here: the encoder and the predicted
// words are tested against the model alone (test_qr_stream).

#include <cstdint>
#include <string>
#include <vector>

#include "fga/fp32_solver.hpp"
#include "fga/stream.hpp"

namespace fga::tb {

constexpr int kQrMaxRows = 54;  // fga_qr_engine's MaxRows / MaxCols defaults
constexpr int kQrMaxCols = 31;
constexpr int kQrK = 4;         // fga_pkg::QR_K

// Output header bit 18: the block was rejected; status word framing bits.
constexpr std::uint32_t kQrRejected = 1u << 18;
constexpr std::uint32_t kQrShortFrame = 1u << 12;
constexpr std::uint32_t kQrLongFrame = 1u << 13;
constexpr std::uint32_t kQrBadPattern = 1u << 14;

// The engine's order: K = 4, structural zeros skipped.
Fp32Order qrEngineOrder();

// One input block. values and pattern are column-major (entry (r, c) at c*rows + r);
// an empty pattern means dense (every entry may be non-zero).
struct QrBlock {
  int rows = 0;
  int cols = 0;
  int n_elim = 0;
  std::vector<float> values;
  std::vector<std::uint8_t> pattern;
  std::string name;  // for messages: where the block came from
  // Forwarding (header [23:20] and [19]): the first fwd_rows rows come from the block
  // sent before (their values are not sent; the pattern still declares them), and
  // hold keeps this block's rows for the next one.
  int fwd_rows = 0;
  bool hold = false;
};

// Fills an empty pattern with ones and sets every entry outside the pattern to +0
// (the stream does not carry them; the model would flag a non-zero there).
void normalizeQrBlock(QrBlock& block);

struct QrWord {
  std::uint32_t data = 0;
  bool last = false;
};

std::uint32_t qrHeader(int rows, int cols, int nElim, std::uint8_t tag, int fwdRows = 0, bool hold = false);
// Input stream: header, per column two pattern words and the set values, TLAST on the last.
std::vector<QrWord> encodeQrBlock(const QrBlock& block, std::uint8_t tag);
// 1 + 2*cols + non-zeros (less those of the forwarded rows).
std::size_t qrInputWords(const QrBlock& block);
// 1 + sum_{i<nElim}(cols - i) + (cols - nElim)(rows - nElim) + 3 (cycles word included).
std::size_t qrOutputWords(int rows, int cols, int nElim);

// The model's prediction for one block: every output word but the cycles word.
struct QrPrediction {
  std::vector<std::uint32_t> words;  // header echo .. status word
  QrBlockStatus status;
  float residual = 0.0f;
  std::vector<float> output;         // the eliminated block, column-major
  bool rejected = false;
};

// Status word from the model's block status (+ framing bits).
std::uint32_t qrStatusWord(const QrBlockStatus& st, std::uint32_t framing = 0);
QrPrediction predictQrBlock(const QrBlock& block, std::uint8_t tag);

// Faulty frames and what the engine must answer (header echo | bit 18, status).
enum class QrFault { kBadHeader, kBadPattern, kShortFrame, kLongFrame };
const char* faultName(QrFault fault);
struct QrFaultyFrame {
  std::vector<QrWord> words;
  QrPrediction prediction;
};
// block must be normalized; variant picks which header field or position is broken.
QrFaultyFrame makeFaultyFrame(const QrBlock& block, QrFault fault, std::uint8_t tag, int variant);

// Output words (header .. status) back to a rows x cols column-major block
// (entries the stream does not carry are +0) and the residual; false if the
// count does not fit the header.
bool decodeQrOutput(const std::vector<std::uint32_t>& words, std::vector<float>* block, int* rows,
                    int* cols, int* nElim, float* residual);

std::uint32_t floatBits(float x);
float bitsFloat(std::uint32_t u);

}  // namespace fga::tb
