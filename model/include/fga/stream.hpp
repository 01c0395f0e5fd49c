#pragma once
// The accelerator's input stream (draft, docs/stream-format.md): one problem as a
// sequence of 32-bit AXI4-Stream words, TLAST on its last word. A header, then the
// factor records in chain order, each a header word and only the structural
// non-zeros of its whitened block, row by row, as FP32 words.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fga/fp32_solver.hpp"
#include "fga/linear_system.hpp"

namespace fga {

constexpr std::uint32_t kStreamMagic = 0x464741u;  // "FGA", header word 0 bits 31..8
constexpr std::uint32_t kStreamVersion = 1u;       // header word 0 bits 7..0
constexpr int kStreamHeaderWords = 5;

enum class StreamMode : std::uint32_t {
  kSerial = 0,
  kParallel = 1,
  kIncremental = 2,
};

struct StreamHeader {
  std::uint32_t version = kStreamVersion;
  int keyframes = 0;
  StreamMode mode = StreamMode::kSerial;
  bool debug = false;   // also stream R_j, T_j, d_j out
  float lambda = 0.0f;  // damping the damping records were formed with (0: none allowed)
  int records = 0;      // factor records that follow (filled in by the writer)
};

struct AxisWord {
  std::uint32_t data = 0;
  bool last = false;  // TLAST
};

enum class StreamError {
  kOk = 0,
  kEmpty,               // no word at all
  kBadMagic,            // header word 0 is not "FGA"
  kBadVersion,          // a format version this reader does not know
  kUnsupportedMode,     // unknown mode value or reserved mode bits set
  kBadKeyframes,        // 0 or more keyframes than the memory holds
  kUnknownRecordType,   // record type not in FactorType
  kBadRowCount,         // row count not the type's (or 0 / > 15 for a linear prior)
  kVariableOutOfRange,  // var (or var+1 for a binary factor) >= keyframes
  kOutOfOrder,          // a record whose variable is below the previous record's
  kEarlyTlast,          // TLAST before the problem's last word
  kMissingTlast,        // the problem's last word without TLAST
  kShortStream,         // the words ran out before the problem ended
  kBadDamping,          // a damping record while lambda == 0, or lambda not finite / < 0
  kOutsidePattern,      // writer: a non-zero outside the record type's pattern
  kBadFactor,           // writer: the factor's A / b shape does not match its type
  kCapacity,            // more than the core holds: rows or records of one keyframe, memory words
};

// What one accelerator build holds (docs/stream-format.md, "Capacity"); 0: no limit.
struct StreamLimits {
  int max_keyframes = 65535;
  // Rows of one elimination block: the rows of the records at variable v, plus 15 for
  // the tau of every v > 0, must not exceed this.
  int max_block_rows = 0;
  int max_records_per_keyframe = 0;
  long max_words = 0;  // value words of all records (record headers not counted)
  std::uint32_t supported_modes = 0x7u;  // bit m: mode m taken; others are kUnsupportedMode
};

const char* streamErrorName(StreamError error);

// Rows of a record type (15 for kPrior and kDamping, 3 GPS, 6 LiDAR, 9 IMU, 6 bias);
// 0 for kLinearPrior, whose row count (1..15) is free. (Inline: the FP32 solver's
// structural-zero mode uses the same patterns.)
inline int recordRows(FactorType type) {
  switch (type) {
    case FactorType::kPrior: return 15;
    case FactorType::kGps: return 3;
    case FactorType::kLidar: return 6;
    case FactorType::kImu: return 9;
    case FactorType::kBias: return 6;
    case FactorType::kDamping: return 15;
    case FactorType::kLinearPrior: return 0;
  }
  return -1;
}

// Columns of row `row` that the record carries (its structural non-zero pattern),
// increasing, in the factor's own columns: 0..14 on x_var, 15..29 on x_var+1.
inline std::vector<int> patternColumns(FactorType type, int row) {
  constexpr int n = kStateDim;
  std::vector<int> cols;
  auto range = [&cols](int first, int count) {
    for (int c = first; c < first + count; ++c) cols.push_back(c);
  };
  switch (type) {
    case FactorType::kPrior:  // pose 6x6, velocity 3x3, bias 6x6 blocks on the diagonal
      if (row < 6) range(0, 6);
      else if (row < 9) range(6, 3);
      else range(9, 6);
      break;
    case FactorType::kGps: range(3, 3); break;                    // position of x_var
    case FactorType::kLidar: range(0, 6); range(n, 6); break;      // both poses
    case FactorType::kImu: range(0, 15); range(n, 9); break;       // R,p,v,b of x_var; R,p,v of x_var+1
    case FactorType::kBias: cols = {9 + row, n + 9 + row}; break;  // diagonal, both biases
    case FactorType::kDamping: cols = {row}; break;                // diagonal
    case FactorType::kLinearPrior: range(row, n - row); break;     // upper triangle
  }
  return cols;
}

// Whether a record carries b (every type but kDamping, whose b is zero).
inline bool carriesRhs(FactorType type) { return type != FactorType::kDamping; }

// Words of one record of `rows` rows, header word included.
int recordWords(FactorType type, int rows);
// True iff every entry of A outside the pattern (and b, if not carried) is exactly 0.
bool outsidePatternIsZero(const FactorBlock& factor);

// Writes one problem. header.records is set from the window. The FP32 words are the
// double values rounded to nearest. Refuses (and writes nothing) on a bad factor,
// chain-order violation or a non-zero outside a pattern.
StreamError writeStream(const LinearWindow& window, StreamHeader header, std::vector<AxisWord>* out);

// Reads one problem starting at in[*pos]. On success and on error alike, *pos ends
// just after the problem's TLAST word (the core drains a bad problem and takes the
// next one), or at in.size() when no TLAST follows.
StreamError readStream(const std::vector<AxisWord>& in, std::size_t* pos, LinearWindow* window,
                       StreamHeader* header, int maxKeyframes = 65535);

StreamError readStream(const std::vector<AxisWord>& in, std::size_t* pos, LinearWindow* window,
                       StreamHeader* header, const StreamLimits& limits);
// Words a window takes in the stream (header included).
std::size_t streamWords(const LinearWindow& window);

// ---------------------------------------------------------------- output stream
// Draft (docs/stream-format.md, "Output stream"): in debug mode R_j (upper
// triangle, row-major), T_j (not for the last keyframe), d_j per keyframe; then
// delta_{N-1} .. delta_0 (back substitution's order), the residual norm and a status word with TLAST.

// Error code in status bits 7..0; stream errors are 16 + StreamError.
enum class SolveError : std::uint8_t {
  kOk = 0,
  kNonFiniteInput = 1,
  kRankDeficient = 2,
  kZeroDiagonal = 3,
  kNonFiniteResult = 4,
  kStreamErrorBase = 16,
};

// Status word: bits 7..0 error code, 12..8 sticky IEEE flags (invalid, divide-by-zero,
// overflow, underflow, inexact), 13 rank-deficient column seen, 31..16 first
// rank-deficient variable (0xFFFF: none).
std::uint32_t resultStatusWord(const Fp32Solution& solution);
std::uint32_t streamErrorStatusWord(StreamError error);

std::vector<AxisWord> writeResultStream(const Fp32Solution& solution, bool debug);

struct ResultStream {
  std::vector<Fp32Conditional> conditionals;  // debug only
  std::vector<std::array<float, kStateDim>> delta;
  float residual_norm = 0.0f;
  std::uint32_t status = 0;
};
// Whether the accelerator down-dates its sums of squares (fga_pkg::QR_DOWNDATE; every
// bench compares against this order, so a mismatch of the two fails them all).
constexpr bool kAcceleratorDowndate = true;
// The FP32 order of the accelerator's chain solve: K = 4, structural zeros skipped,
// norm down-dating as kAcceleratorDowndate.
Fp32Order acceleratorOrder();
// The accelerator's answer to the problem at in[*pos] as the FP32 model gives it:
// readStream with the build's limits (its supported modes included); a stream error
// gives the status word alone; else solveChainFp32 in acceleratorOrder() and
// writeResultStream.
// *pos ends after the problem. Empty when no word is left. solution / header, when
// given, get the solve and the header (solution untouched on an error).
std::vector<AxisWord> expectedResultStream(const std::vector<AxisWord>& in, std::size_t* pos,
                                           const StreamLimits& limits,
                                           Fp32Solution* solution = nullptr,
                                           StreamHeader* header = nullptr,
                                           StreamError* error = nullptr);
// Reads one result of `keyframes` keyframes; false on a short stream or TLAST misplaced.
bool readResultStream(const std::vector<AxisWord>& in, int keyframes, bool debug, ResultStream* out);

}  // namespace fga
