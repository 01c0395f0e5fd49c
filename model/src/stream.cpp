// Input stream writer and reader (docs/stream-format.md).

#include "fga/stream.hpp"

#include <cmath>
#include <cstring>

namespace fga {

namespace {

constexpr int kN = kStateDim;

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

bool knownType(std::uint32_t t) { return t >= 1 && t <= 7; }

bool isBinary(FactorType t) {
  return t == FactorType::kLidar || t == FactorType::kImu || t == FactorType::kBias;
}

std::uint32_t recordHeader(FactorType type, int rows, int var) {
  return (std::uint32_t(type) << 24) | (std::uint32_t(rows) << 16) | std::uint32_t(var);
}

}  // namespace

const char* streamErrorName(StreamError e) {
  switch (e) {
    case StreamError::kOk: return "ok";
    case StreamError::kEmpty: return "empty";
    case StreamError::kBadMagic: return "bad magic";
    case StreamError::kBadVersion: return "bad version";
    case StreamError::kUnsupportedMode: return "unsupported mode";
    case StreamError::kBadKeyframes: return "bad keyframe count";
    case StreamError::kUnknownRecordType: return "unknown record type";
    case StreamError::kBadRowCount: return "bad row count";
    case StreamError::kVariableOutOfRange: return "variable out of range";
    case StreamError::kOutOfOrder: return "record out of chain order";
    case StreamError::kEarlyTlast: return "early TLAST";
    case StreamError::kMissingTlast: return "missing TLAST";
    case StreamError::kShortStream: return "short stream";
    case StreamError::kBadDamping: return "bad damping";
    case StreamError::kOutsidePattern: return "non-zero outside the record pattern";
    case StreamError::kBadFactor: return "bad factor shape";
    case StreamError::kCapacity: return "more than the core holds";
  }
  return "?";
}

int recordWords(FactorType type, int rows) {
  int words = 1;
  for (int r = 0; r < rows; ++r) words += int(patternColumns(type, r).size()) + (carriesRhs(type) ? 1 : 0);
  return words;
}

bool outsidePatternIsZero(const FactorBlock& f) {
  for (int r = 0; r < f.A.rows(); ++r) {
    const std::vector<int> cols = patternColumns(f.type, r);
    std::size_t next = 0;
    for (int c = 0; c < f.A.cols(); ++c) {
      if (next < cols.size() && cols[next] == c) {
        ++next;
        continue;
      }
      if (f.A(r, c) != 0.0) return false;
    }
    if (!carriesRhs(f.type) && f.b(r) != 0.0) return false;
  }
  return true;
}

std::size_t streamWords(const LinearWindow& w) {
  std::size_t words = kStreamHeaderWords;
  for (const FactorBlock& f : w.factors) words += std::size_t(recordWords(f.type, int(f.A.rows())));
  return words;
}

StreamError writeStream(const LinearWindow& w, StreamHeader h, std::vector<AxisWord>* out) {
  if (w.keyframes < 1 || w.keyframes > 0xFFFF) return StreamError::kBadKeyframes;
  if (!(h.lambda >= 0.0f) || !std::isfinite(h.lambda)) return StreamError::kBadDamping;
  int prevVar = 0;
  for (const FactorBlock& f : w.factors) {
    if (!knownType(std::uint32_t(f.type))) return StreamError::kUnknownRecordType;
    const int rows = int(f.A.rows());
    const int fixed = recordRows(f.type);
    if ((fixed > 0 && rows != fixed) || (fixed == 0 && (rows < 1 || rows > kN)) || f.b.size() != rows ||
        f.A.cols() != (isBinary(f.type) ? 2 * kN : kN) || f.binary() != isBinary(f.type))
      return StreamError::kBadFactor;
    if (f.var < 0 || f.var >= w.keyframes || (isBinary(f.type) && f.var + 1 >= w.keyframes))
      return StreamError::kVariableOutOfRange;
    if (f.var < prevVar) return StreamError::kOutOfOrder;
    prevVar = f.var;
    if (f.type == FactorType::kDamping && h.lambda == 0.0f) return StreamError::kBadDamping;
    if (!outsidePatternIsZero(f)) return StreamError::kOutsidePattern;
  }
  h.records = int(w.factors.size());
  std::vector<std::uint32_t> words;
  words.reserve(streamWords(w));
  words.push_back((kStreamMagic << 8) | (h.version & 0xFFu));
  words.push_back(std::uint32_t(w.keyframes));
  words.push_back(std::uint32_t(h.mode) | (h.debug ? 0x100u : 0u));
  words.push_back(floatBits(h.lambda));
  words.push_back(std::uint32_t(h.records));
  for (const FactorBlock& f : w.factors) {
    const int rows = int(f.A.rows());
    words.push_back(recordHeader(f.type, rows, f.var));
    for (int r = 0; r < rows; ++r) {
      for (int c : patternColumns(f.type, r)) words.push_back(floatBits(static_cast<float>(f.A(r, c))));
      if (carriesRhs(f.type)) words.push_back(floatBits(static_cast<float>(f.b(r))));
    }
  }
  for (std::size_t i = 0; i < words.size(); ++i) out->push_back(AxisWord{words[i], i + 1 == words.size()});
  return StreamError::kOk;
}

StreamError readStream(const std::vector<AxisWord>& in, std::size_t* pos, LinearWindow* window,
                       StreamHeader* header, int maxKeyframes) {
  StreamLimits limits;
  limits.max_keyframes = maxKeyframes;
  return readStream(in, pos, window, header, limits);
}

StreamError readStream(const std::vector<AxisWord>& in, std::size_t* pos, LinearWindow* window,
                       StreamHeader* header, const StreamLimits& limits) {
  const int maxKeyframes = limits.max_keyframes;
  std::size_t p = *pos;
  // On error: drain through the next TLAST (or to the end).
  auto fail = [&in, &p, pos](StreamError e, bool lastSeen) {
    if (!lastSeen) {
      while (p < in.size() && !in[p].last) ++p;
      if (p < in.size()) ++p;
    }
    *pos = p;
    return e;
  };
  // Takes one word that must not be the problem's last (expectLast false) or must be.
  bool lastSeen = false;
  auto take = [&in, &p, &lastSeen](std::uint32_t* word) {
    if (p >= in.size()) return false;
    *word = in[p].data;
    lastSeen = in[p].last;
    ++p;
    return true;
  };
  if (p >= in.size()) return StreamError::kEmpty;
  std::uint32_t hw[kStreamHeaderWords];
  for (int i = 0; i < kStreamHeaderWords; ++i) {
    if (!take(&hw[i])) return fail(StreamError::kShortStream, true);
    if (lastSeen && i + 1 < kStreamHeaderWords) return fail(StreamError::kEarlyTlast, true);
  }
  StreamHeader h;
  if ((hw[0] >> 8) != kStreamMagic) return fail(StreamError::kBadMagic, lastSeen);
  h.version = hw[0] & 0xFFu;
  if (h.version != kStreamVersion) return fail(StreamError::kBadVersion, lastSeen);
  h.keyframes = int(hw[1]);
  if (hw[1] < 1 || hw[1] > std::uint32_t(maxKeyframes)) return fail(StreamError::kBadKeyframes, lastSeen);
  if ((hw[2] & ~0x10Fu) != 0 || (hw[2] & 0xFu) > 2u || ((limits.supported_modes >> (hw[2] & 0xFu)) & 1u) == 0)
    return fail(StreamError::kUnsupportedMode, lastSeen);
  h.mode = StreamMode(hw[2] & 0xFu);
  h.debug = (hw[2] & 0x100u) != 0;
  h.lambda = bitsFloat(hw[3]);
  if (!(h.lambda >= 0.0f) || !std::isfinite(h.lambda)) return fail(StreamError::kBadDamping, lastSeen);
  h.records = int(hw[4]);
  LinearWindow w;
  w.keyframes = h.keyframes;
  if (h.records == 0) {
    if (!lastSeen) return fail(StreamError::kMissingTlast, false);
  } else if (lastSeen) {
    return fail(StreamError::kEarlyTlast, true);
  }
  int prevVar = 0;
  int varRows = 0, varRecords = 0;  // of the records at prevVar so far
  long words = 0;
  for (int rec = 0; rec < h.records; ++rec) {
    std::uint32_t rh = 0;
    if (!take(&rh)) return fail(StreamError::kShortStream, true);
    if (lastSeen) return fail(StreamError::kEarlyTlast, true);
    const std::uint32_t type = rh >> 24;
    const int rows = int((rh >> 16) & 0xFFu);
    const int var = int(rh & 0xFFFFu);
    if (!knownType(type)) return fail(StreamError::kUnknownRecordType, false);
    FactorBlock f;
    f.type = FactorType(type);
    const int fixed = recordRows(f.type);
    if ((fixed > 0 && rows != fixed) || (fixed == 0 && (rows < 1 || rows > kN)))
      return fail(StreamError::kBadRowCount, false);
    if (var >= h.keyframes || (isBinary(f.type) && var + 1 >= h.keyframes))
      return fail(StreamError::kVariableOutOfRange, false);
    if (var < prevVar) return fail(StreamError::kOutOfOrder, false);
    if (f.type == FactorType::kDamping && h.lambda == 0.0f) return fail(StreamError::kBadDamping, false);
    if (rec == 0 || var != prevVar) varRows = varRecords = 0;
    varRows += rows;
    ++varRecords;
    words += recordWords(f.type, rows) - 1;
    if ((limits.max_block_rows > 0 && varRows + (var > 0 ? kN : 0) > limits.max_block_rows) ||
        (limits.max_records_per_keyframe > 0 && varRecords > limits.max_records_per_keyframe) ||
        (limits.max_words > 0 && words > limits.max_words))
      return fail(StreamError::kCapacity, false);
    prevVar = var;
    f.var = var;
    f.A = Eigen::MatrixXd::Zero(rows, isBinary(f.type) ? 2 * kN : kN);
    f.b = Eigen::VectorXd::Zero(rows);
    const int payload = recordWords(f.type, rows) - 1;
    int seen = 0;
    const bool finalRecord = rec + 1 == h.records;
    for (int r = 0; r < rows; ++r) {
      std::vector<int> cols = patternColumns(f.type, r);
      if (carriesRhs(f.type)) cols.push_back(-1);
      for (int c : cols) {
        std::uint32_t word = 0;
        if (!take(&word)) return fail(StreamError::kShortStream, true);
        ++seen;
        const bool problemEnd = finalRecord && seen == payload;
        if (lastSeen && !problemEnd) return fail(StreamError::kEarlyTlast, true);
        if (problemEnd && !lastSeen) return fail(StreamError::kMissingTlast, false);
        const double v = double(bitsFloat(word));
        if (c < 0) f.b(r) = v;
        else f.A(r, c) = v;
      }
    }
    w.factors.push_back(f);
  }
  *window = w;
  *header = h;
  *pos = p;
  return StreamError::kOk;
}

std::uint32_t resultStatusWord(const Fp32Solution& sol) {
  SolveError e = SolveError::kOk;
  if (sol.status & kFp32NonFiniteInput) e = SolveError::kNonFiniteInput;
  else if (sol.status & kFp32RankDeficient) e = SolveError::kRankDeficient;
  else if (sol.status & kFp32ZeroDiagonal) e = SolveError::kZeroDiagonal;
  else if (sol.status & kFp32NonFiniteResult) e = SolveError::kNonFiniteResult;
  std::uint32_t ieee = 0;
  if (sol.flags & kFlagInvalid) ieee |= 1u;
  if (sol.flags & kFlagDivideByZero) ieee |= 2u;
  if (sol.flags & kFlagOverflow) ieee |= 4u;
  if (sol.flags & kFlagUnderflow) ieee |= 8u;
  if (sol.flags & kFlagInexact) ieee |= 16u;
  const std::uint32_t var = sol.first_deficient_var < 0 ? 0xFFFFu : std::uint32_t(sol.first_deficient_var);
  return std::uint32_t(e) | (ieee << 8) | ((sol.status & kFp32RankDeficient) ? (1u << 13) : 0u) | (var << 16);
}

std::uint32_t streamErrorStatusWord(StreamError error) {
  return (std::uint32_t(SolveError::kStreamErrorBase) + std::uint32_t(error)) | (0xFFFFu << 16);
}

std::vector<AxisWord> writeResultStream(const Fp32Solution& sol, bool debug) {
  std::vector<std::uint32_t> words;
  const int n = int(sol.delta.size());
  if (debug) {
    for (int j = 0; j < n; ++j) {
      const Fp32Conditional& c = sol.conditionals[j];
      for (int r = 0; r < kN; ++r)
        for (int col = r; col < kN; ++col) words.push_back(floatBits(c.R[r * kN + col]));
      if (j + 1 < n)
        for (float v : c.T) words.push_back(floatBits(v));
      for (float v : c.d) words.push_back(floatBits(v));
    }
  }
  // Delta_{N-1} first: the order back substitution finds them, so the core streams each
  // delta_j as it is written (docs/stream-format.md).
  for (int j = n - 1; j >= 0; --j)
    for (float v : sol.delta[j]) words.push_back(floatBits(v));
  words.push_back(floatBits(sol.residual_norm));
  words.push_back(resultStatusWord(sol));
  std::vector<AxisWord> out;
  out.reserve(words.size());
  for (std::size_t i = 0; i < words.size(); ++i) out.push_back(AxisWord{words[i], i + 1 == words.size()});
  return out;
}

Fp32Order acceleratorOrder() {
  Fp32Order order;
  order.reduction_width = 4;  // fga_pkg::QR_K
  order.skip_structural_zeros = true;
  order.downdate_norms = kAcceleratorDowndate;
  return order;
}

std::vector<AxisWord> expectedResultStream(const std::vector<AxisWord>& in, std::size_t* pos,
                                           const StreamLimits& limits,
                                           Fp32Solution* solution, StreamHeader* header,
                                           StreamError* error) {
  if (*pos >= in.size()) return {};
  LinearWindow window;
  StreamHeader h;
  const StreamError e = readStream(in, pos, &window, &h, limits);
  if (header) *header = h;
  if (error) *error = e;
  if (e != StreamError::kOk) return {AxisWord{streamErrorStatusWord(e), true}};
  const Fp32Solution sol = solveChainFp32(window, acceleratorOrder());
  if (solution) *solution = sol;
  return writeResultStream(sol, h.debug);
}

bool readResultStream(const std::vector<AxisWord>& in, int keyframes, bool debug, ResultStream* out) {
  std::size_t p = 0;
  bool ok = true;
  auto next = [&in, &p, &ok](bool last) {
    if (p >= in.size() || in[p].last != last) {
      ok = false;
      return 0u;
    }
    return in[p++].data;
  };
  ResultStream r;
  if (debug) {
    r.conditionals.assign(keyframes, Fp32Conditional());
    for (int j = 0; j < keyframes && ok; ++j) {
      Fp32Conditional& c = r.conditionals[j];
      for (int row = 0; row < kN; ++row)
        for (int col = row; col < kN; ++col) c.R[row * kN + col] = bitsFloat(next(false));
      if (j + 1 < keyframes)
        for (float& v : c.T) v = bitsFloat(next(false));
      for (float& v : c.d) v = bitsFloat(next(false));
    }
  }
  r.delta.assign(keyframes, std::array<float, kN>{});
  for (int j = keyframes - 1; j >= 0 && ok; --j)
    for (float& v : r.delta[j]) v = bitsFloat(next(false));
  r.residual_norm = bitsFloat(next(false));
  r.status = next(true);
  if (!ok || p != in.size()) return false;
  *out = r;
  return true;
}

}  // namespace fga
