// FP32 chain solver in the RTL's operation order: docs/arithmetic-order.md is the
// contract, this file its executable form. Native float scalars only; every
// arithmetic result goes through canon(). Compiled into fga_model_fp32 with
// -ffp-contract=off -fno-fast-math -mfpmath=sse (model/CMakeLists.txt).

#include "fga/fp32_solver.hpp"

#include <algorithm>
#include <cfloat>
#include <cstring>
#include <stdexcept>

#include "fga/stream.hpp"  // record patterns (inline) for the structural-zero mode

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

static_assert(FLT_EVAL_METHOD == 0, "FP32 model needs SSE float evaluation (-mfpmath=sse)");

namespace fga {

namespace {

constexpr int kN = kStateDim;

std::uint32_t bitsOf(float x) {
  std::uint32_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

float fromBits(std::uint32_t u) {
  float x = 0.0f;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

bool isNanBits(std::uint32_t u) { return (u & 0x7F800000u) == 0x7F800000u && (u & 0x007FFFFFu) != 0; }
bool isNonFinite(float x) { return (bitsOf(x) & 0x7F800000u) == 0x7F800000u; }
bool isZero(float x) { return (bitsOf(x) & 0x7FFFFFFFu) == 0; }
bool signBit(float x) { return (bitsOf(x) >> 31) != 0; }

float canon(float x) { return isNanBits(bitsOf(x)) ? fromBits(kCanonicalNan) : x; }

// The five operations of the datapath, each rounded once and canonicalized.
float add(float a, float b) { return canon(a + b); }
float sub(float a, float b) { return canon(a - b); }
float mul(float a, float b) { return canon(a * b); }
float dvd(float a, float b) { return canon(a / b); }
float sqrtF(float a) {
#if defined(__SSE__)
  return canon(_mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(a))));
#else
  return canon(__builtin_sqrtf(a));
#endif
}
// Sign flip: exact, no flags; the NaN case is canonicalized like any other result.
float neg(float a) { return canon(fromBits(bitsOf(a) ^ 0x80000000u)); }

int checkedWidth(const Fp32Order& order) {
  const int k = order.reduction_width;
  if (k < 1 || k > kMaxReductionWidth) throw std::invalid_argument("Fp32Order: reduction_width out of range");
  return k;
}

// K interleaved partial sums (term r into partial r mod K, each partial starts with
// its first term and adds the rest in increasing r), then a pairwise tree over the
// partials padded to a power of two; an absent operand passes the other one through
// unchanged; an all-absent reduction (n == 0) is +0.0.
template <typename Term>
float reduce(int n, int width, Term term) {
  float part[kMaxReductionWidth];
  bool present[kMaxReductionWidth];
  int size = 1;
  while (size < width) size *= 2;
  for (int i = 0; i < size; ++i) present[i] = false;
  // The first K terms start the partials, the rest add to partial r mod K.
  const int first = n < width ? n : width;
  for (int r = 0; r < first; ++r) {
    part[r] = term(r);
    present[r] = true;
  }
  for (int r = first, q = 0; r < n; ++r) {
    part[q] = add(part[q], term(r));
    if (++q == width) q = 0;
  }
  for (; size > 1; size /= 2) {
    for (int i = 0; i < size / 2; ++i) {
      const int a = 2 * i;
      const int b = 2 * i + 1;
      if (present[a] && present[b]) {
        part[i] = add(part[a], part[b]);
        present[i] = true;
      } else if (present[a]) {
        part[i] = part[a];
        present[i] = true;
      } else if (present[b]) {
        part[i] = part[b];
        present[i] = true;
      } else {
        present[i] = false;
      }
    }
  }
  return present[0] ? part[0] : 0.0f;
}

float dotW(const float* a, const float* b, int n, int width) {
  return reduce(n, width, [a, b](int r) { return mul(a[r], b[r]); });
}

// The same reduction with absent terms: term r (if has(r)) goes to partial r mod K
// (the row keeps its partial); absent terms leave their partial unchanged. *any
// tells whether any term was present.
template <typename Has, typename Term>
float reduceSparse(int n, int width, Has has, Term term, bool* any) {
  float part[kMaxReductionWidth];
  bool present[kMaxReductionWidth];
  int size = 1;
  while (size < width) size *= 2;
  for (int i = 0; i < size; ++i) present[i] = false;
  for (int r = 0, q = 0; r < n; ++r) {
    if (has(r)) {
      const float t = term(r);
      if (present[q]) {
        part[q] = add(part[q], t);
      } else {
        part[q] = t;
        present[q] = true;
      }
    }
    if (++q == width) q = 0;
  }
  for (; size > 1; size /= 2) {
    for (int i = 0; i < size / 2; ++i) {
      const int a = 2 * i;
      const int b = 2 * i + 1;
      if (present[a] && present[b]) {
        part[i] = add(part[a], part[b]);
        present[i] = true;
      } else if (present[a] || present[b]) {
        part[i] = present[a] ? part[a] : part[b];
        present[i] = true;
      } else {
        present[i] = false;
      }
    }
  }
  *any = present[0];
  return present[0] ? part[0] : 0.0f;
}

// The Householder dot product w = v . y over the active rows r = 0 .. p-1 with the
// pivot row's term last: the rows r >= 1 that has(r) are reduced as above (row r keeps
// partial r mod K), then w = rest + v_0 * y_0 (rest absent: w = v_0 * y_0). The rows
// r >= 1 hold x, known before the square root, so the engine forms the rest while the
// reflection is still being evaluated. *any tells whether a term was present.
template <typename Has>
float householderDot(const float* v, const float* y, int p, int width, Has has, bool row0,
                     bool* any) {
  bool rest = false;
  const float w = reduceSparse(p, width, [&has](int r) { return r >= 1 && has(r); },
                               [v, y](int r) { return mul(v[r], y[r]); }, &rest);
  *any = rest || row0;
  if (!row0) return w;
  const float t0 = mul(v[0], y[0]);
  return rest ? add(w, t0) : t0;
}

// Norm down-dating (docs/arithmetic-order.md): column k's sum of squares as q, its
// sum over rows k - 1 .. before reflection k - 1, less y * y, y its row k - 1 entry
// after it. The guard keeps d = q - y * y when q * 2^-G <= d <= q on the bit patterns
// (G = kDowndateGuardShift), with q finite and q * 2^-G normal; a sum of squares has
// the sign bit clear, so a negative or NaN d fails the upper bound. Counts the column.
bool downdatedSumsq(float q, float y, float* s, QrBlockStatus& st) {
  const float d = sub(q, mul(y, y));
  const std::uint32_t qb = bitsOf(q);
  const std::uint32_t db = bitsOf(d);
  const std::uint32_t exponent = qb >> 23;
  const std::uint32_t shift = std::uint32_t(kDowndateGuardShift) << 23;
  if (exponent > std::uint32_t(kDowndateGuardShift) && exponent < 0xFFu && db <= qb &&
      db >= qb - shift) {
    *s = d;
    ++st.downdated_columns;
    return true;
  }
  ++st.guarded_columns;
  return false;
}

// Sticky MXCSR flags around a computation: clear, run with round-to-nearest and
// FTZ/DAZ off, read, restore the caller's MXCSR with the new flags OR-ed in.
class FlagScope {
 public:
  FlagScope() {
#if defined(__SSE__)
    saved_ = _mm_getcsr();
    // Exceptions masked (bits 7..12), round to nearest, FTZ (15) and DAZ (6) off.
    _mm_setcsr(0x1F80u);
#endif
  }
  std::uint32_t finish() {
#if defined(__SSE__)
    const std::uint32_t flags = _mm_getcsr() & 0x3Fu;
    _mm_setcsr(saved_ | flags);
    done_ = true;
    return flags;
#else
    done_ = true;
    return 0;
#endif
  }
  ~FlagScope() {
#if defined(__SSE__)
    if (!done_) _mm_setcsr(saved_);
#endif
  }
  FlagScope(const FlagScope&) = delete;
  FlagScope& operator=(const FlagScope&) = delete;

 private:
  std::uint32_t saved_ = 0;
  bool done_ = false;
};

__attribute__((noinline)) std::uint32_t qrBlockCore(float* block, int rows, int cols, int nElim,
                                                     int width, bool downdate, QrBlockStatus& st) {
  std::uint32_t status = 0;
  for (int i = 0; i < rows * cols; ++i) {
    block[i] = canon(block[i]);
    if (isNonFinite(block[i])) status |= kFp32NonFiniteInput;
  }
  float q = 0.0f;  // down-dating: column k's sum over rows k - 1 .. before reflection k - 1
  bool haveQ = false;
  for (int k = 0; k < nElim; ++k) {
    const int p = rows - k;
    st.update_macs += 2LL * p * (cols - k - 1);
    float* x = block + k * rows + k;  // active column, rows k .. rows-1
    float s = 0.0f;
    const bool down = haveQ && downdatedSumsq(q, x[-1], &s, st);
    haveQ = downdate && k + 1 < nElim;
    if (haveQ) {
      const float* y = x + rows;  // column k + 1, rows k ..
      q = reduce(p, width, [y](int r) { return mul(y[r], y[r]); });
      st.evaluate_macs += p;
    }
    if (!down) {
      s = reduce(p, width, [x](int r) { return mul(x[r], x[r]); });
      st.evaluate_macs += p;
    }
    if (isZero(s)) {
      // No reflection: R_kk keeps x_0, the rest of the column reads as +0.
      status |= kFp32RankDeficient;
      if (st.first_deficient_column < 0) st.first_deficient_column = k;
      ++st.deficient_columns;
      for (int r = 1; r < p; ++r) x[r] = 0.0f;
      continue;
    }
    const float x0 = x[0];
    const float root = sqrtF(s);
    const float alpha = signBit(x0) ? root : neg(root);  // alpha = -sigma*sqrt(s)
    const float v0 = sub(x0, alpha);
    const float beta = dvd(1.0f, sub(s, mul(x0, alpha)));
    // v is x with v_0 replaced; x[1..] are read in place.
    x[0] = v0;
    for (int c = k + 1; c < cols; ++c) {
      float* y = block + c * rows + k;
      bool any = false;
      const float w = householderDot(x, y, p, width, [](int) { return true; }, true, &any);
      const float t = mul(beta, w);
      for (int r = 0; r < p; ++r) y[r] = sub(y[r], mul(t, x[r]));
    }
    x[0] = alpha;
    for (int r = 1; r < p; ++r) x[r] = 0.0f;
  }
  for (int i = 0; i < rows * cols; ++i)
    if (isNonFinite(block[i])) status |= kFp32NonFiniteResult;
  return status;
}

// Structural-zero mode: nz (column-major, 1 = may be non-zero) is followed
// symbolically. Column k's reflection involves S = {k} and the rows below with nz;
// the terms of rows outside S (sum of squares) or outside S and nz of column c (dot
// product) are absent; a column with no present dot term is not touched; the rows
// of S of a touched column are updated (and become non-zero).
__attribute__((noinline)) std::uint32_t qrBlockCoreSparse(float* block, int rows, int cols,
                                                           int nElim, int width, bool downdate,
                                                           QrBlockStatus& st, std::uint8_t* nz) {
  std::uint32_t status = 0;
  for (int i = 0; i < rows * cols; ++i) {
    block[i] = canon(block[i]);
    if (!nz[i]) {
      if (bitsOf(block[i]) != 0u) status |= kFp32PatternViolation;
      block[i] = 0.0f;
    }
    if (isNonFinite(block[i])) status |= kFp32NonFiniteInput;
  }
  std::vector<std::uint8_t> inS(rows, 0);
  float q = 0.0f;  // down-dating: column k's sum over rows k - 1 .. before reflection k - 1
  bool haveQ = false;
  for (int k = 0; k < nElim; ++k) {
    const int p = rows - k;
    float* x = block + k * rows + k;
    std::uint8_t* xnz = nz + k * rows + k;
    long long members = 0;
    for (int r = 0; r < p; ++r) {
      inS[r] = (r == 0 || xnz[r]) ? 1 : 0;
      members += inS[r];
    }
    float s = 0.0f;
    const bool down = haveQ && downdatedSumsq(q, x[-1], &s, st);
    haveQ = downdate && k + 1 < nElim;
    if (haveQ) {
      // Column k + 1's rows k .. that may be non-zero now: reflection k keeps their
      // sum (the rows of S it fills held +0).
      const float* y = x + rows;
      const std::uint8_t* ynz = xnz + rows;
      bool anyQ = false;
      q = reduceSparse(p, width, [ynz](int r) { return ynz[r] != 0; },
                       [y](int r) { return mul(y[r], y[r]); }, &anyQ);
      for (int r = 0; r < p; ++r) st.evaluate_macs += ynz[r] ? 1 : 0;
    }
    if (!down) {
      bool any = false;
      s = reduceSparse(p, width, [&inS](int r) { return inS[r] != 0; },
                       [x](int r) { return mul(x[r], x[r]); }, &any);
      st.evaluate_macs += members;
    }
    if (isZero(s)) {
      status |= kFp32RankDeficient;
      if (st.first_deficient_column < 0) st.first_deficient_column = k;
      ++st.deficient_columns;
      for (int r = 1; r < p; ++r) {
        x[r] = 0.0f;
        xnz[r] = 0;
      }
      continue;
    }
    const float x0 = x[0];
    const float root = sqrtF(s);
    const float alpha = signBit(x0) ? root : neg(root);
    const float v0 = sub(x0, alpha);
    const float beta = dvd(1.0f, sub(s, mul(x0, alpha)));
    x[0] = v0;
    for (int c = k + 1; c < cols; ++c) {
      float* y = block + c * rows + k;
      std::uint8_t* ynz = nz + c * rows + k;
      bool touched = false;
      const float w = householderDot(x, y, p, width,
                                     [&inS, ynz](int r) { return inS[r] != 0 && ynz[r] != 0; },
                                     ynz[0] != 0, &touched);
      if (!touched) continue;
      for (int r = 0; r < p; ++r) st.update_macs += (inS[r] && ynz[r]) ? 1 : 0;
      st.update_macs += members;
      const float t = mul(beta, w);
      for (int r = 0; r < p; ++r) {
        if (!inS[r]) continue;
        y[r] = sub(y[r], mul(t, x[r]));
        ynz[r] = 1;
      }
    }
    x[0] = alpha;
    xnz[0] = 1;
    for (int r = 1; r < p; ++r) {
      x[r] = 0.0f;
      xnz[r] = 0;
    }
  }
  for (int i = 0; i < rows * cols; ++i)
    if (isNonFinite(block[i])) status |= kFp32NonFiniteResult;
  return status;
}

// Residual sum of squares of one eliminated block: the last column's rows nElim ..
// rows-1 that nz marks may-be-non-zero (nz null: all), relative row index r - nElim
// for the partials, +0 when no term. *any tells whether a term was present.
float residualSumsqCore(const float* block, const std::uint8_t* nz, int rows, int cols, int nElim,
                        int width, bool* any) {
  *any = false;
  if (!block || cols < 1 || nElim < 0 || nElim >= rows) return 0.0f;
  const int rhs = cols - 1;
  const float* y = block + std::size_t(rhs) * rows + nElim;
  const std::uint8_t* ynz = nz ? nz + std::size_t(rhs) * rows + nElim : nullptr;
  return reduceSparse(rows - nElim, width, [ynz](int r) { return !ynz || ynz[r] != 0; },
                      [y](int r) { return mul(y[r], y[r]); }, any);
}

// Back substitution of one conditional (row-major R, T), order of
// docs/arithmetic-order.md; returns status bits.
// Every term is a multiply, then a subtraction from acc, in the order the deltas appear:
// delta_{j+1} from c = 14 down to 0 (T part), then delta_j from c = 14 down to k + 2; the
// last term, column k + 1's, is g_{k+1} * acc_{k+1} with g_{k+1} = R_{k,k+1} * (1 / R_{k+1,k+1})
// formed ahead (R_{k,k+1} * delta_{k+1} = +-0 when R_{k+1,k+1} is +-0); then
// delta_k = acc * (1 / R_kk) (the reciprocal is formed ahead, off the column chain).
__attribute__((noinline)) std::uint32_t backSubstituteCore(const Fp32Conditional& c, const float* other,
                                                            float* delta) {
  std::uint32_t status = 0;
  float accAbove = 0.0f;  // acc_{k+1}, complete
  for (int k = kN - 1; k >= 0; --k) {
    float acc = c.d[k];
    if (other)
      for (int col = kN - 1; col >= 0; --col) acc = sub(acc, mul(c.T[k * kN + col], other[col]));
    for (int col = kN - 1; col > k + 1; --col) acc = sub(acc, mul(c.R[k * kN + col], delta[col]));
    if (k + 1 < kN) {
      const float below = c.R[(k + 1) * kN + k + 1];
      const float rkc = c.R[k * kN + k + 1];
      acc = isZero(below) ? sub(acc, mul(rkc, delta[k + 1]))
                          : sub(acc, mul(mul(rkc, dvd(1.0f, below)), accAbove));
    }
    const float diag = c.R[k * kN + k];
    if (isZero(diag)) {
      status |= kFp32ZeroDiagonal;
      delta[k] = 0.0f;
    } else {
      delta[k] = mul(acc, dvd(1.0f, diag));
    }
    accAbove = acc;
  }
  return status;
}

}  // namespace

std::uint32_t backSubstituteFp32(const Fp32Conditional& conditional, const float* other, float* delta,
                                 const Fp32Order& order, std::uint32_t* flags) {
  checkedWidth(order);  // the order's K does not enter back substitution; it must still be valid
  FlagScope scope;
  const std::uint32_t status = backSubstituteCore(conditional, other, delta);
  const std::uint32_t f = scope.finish();
  if (flags) *flags = f;
  return status;
}

float fp32Canary(float a, float b, float c) { return a * b + c; }

float dotFp32(const float* a, const float* b, int n, const Fp32Order& order) {
  return dotW(a, b, n, checkedWidth(order));
}

float sumSquaresFp32(const float* x, int n, const Fp32Order& order) {
  return reduce(n, checkedWidth(order), [x](int r) { return mul(x[r], x[r]); });
}

std::uint32_t qrBlockFp32(float* block, int rows, int cols, int nElim, const Fp32Order& order,
                          QrBlockStatus* st, std::uint8_t* pattern) {
  QrBlockStatus local;
  QrBlockStatus& out = st ? *st : local;
  out = QrBlockStatus();
  const int width = checkedWidth(order);
  if (!block || rows < 0 || cols < 0 || nElim < 0 || nElim > rows || nElim > cols) {
    out.status = kFp32BadShape;
    return out.status;
  }
  FlagScope scope;
  if (order.skip_structural_zeros) {
    std::vector<std::uint8_t> all;
    if (!pattern) all.assign(std::size_t(rows) * cols, 1);
    out.status = qrBlockCoreSparse(block, rows, cols, nElim, width, order.downdate_norms, out,
                                   pattern ? pattern : all.data());
  } else {
    out.status = qrBlockCore(block, rows, cols, nElim, width, order.downdate_norms, out);
  }
  out.flags = scope.finish();
  return out.status;
}

float residualSumsqFp32(const float* block, const std::uint8_t* pattern, int rows, int cols, int nElim,
                        const Fp32Order& order) {
  bool any = false;
  return residualSumsqCore(block, pattern, rows, cols, nElim, checkedWidth(order), &any);
}

std::uint32_t qrBlockEngineFp32(float* block, int rows, int cols, int nElim, const Fp32Order& order,
                                QrBlockStatus* st, std::uint8_t* pattern, float* residual) {
  QrBlockStatus local;
  QrBlockStatus& out = st ? *st : local;
  const int width = checkedWidth(order);
  // One flag scope over the elimination and the residual: qrBlockFp32's own scope
  // hands its flags on to this one.
  FlagScope scope;
  qrBlockFp32(block, rows, cols, nElim, order, &out, pattern);
  float res = 0.0f;
  if (!(out.status & kFp32BadShape)) {
    bool any = false;
    res = residualSumsqCore(block, order.skip_structural_zeros ? pattern : nullptr, rows, cols, nElim,
                            width, &any);
  }
  if (residual) *residual = res;
  out.flags = scope.finish();
  return out.status;
}

namespace {

// Rows of one elimination block: a stored FP32 tau, or a factor (cast to float,
// optionally with its two column blocks swapped for the right-hand engine).
struct RowSourceF {
  const std::vector<float>* tau = nullptr;
  int tauRows = 0;
  const FactorBlock* factor = nullptr;
  bool swapped = false;
  const std::vector<std::uint8_t>* tauPattern = nullptr;  // skip mode
};

std::vector<std::vector<const FactorBlock*>> bucketsFp32(const LinearWindow& window) {
  const int n = window.keyframes;
  if (n < 1) throw std::invalid_argument("LinearWindow: keyframes must be >= 1");
  std::vector<std::vector<const FactorBlock*>> buckets(n);
  for (const FactorBlock& f : window.factors) {
    const int fcols = f.binary() ? 2 * kN : kN;
    if (f.var < 0 || f.var >= n || (f.binary() && f.var + 1 >= n) || f.A.cols() != fcols ||
        f.A.rows() != f.b.size())
      throw std::invalid_argument("solveChainFp32: bad factor");
    buckets[f.var].push_back(&f);
  }
  return buckets;
}

Fp32Solution emptySolution(int n) {
  Fp32Solution sol;
  sol.conditionals.assign(n, Fp32Conditional());
  sol.tau.assign(n, std::vector<float>());
  sol.tau_rows.assign(n, 0);
  sol.tau_pattern.assign(n, std::vector<std::uint8_t>());
  sol.residual_sumsq.assign(n, 0.0f);
  sol.residual_rows.assign(n, 0);
  sol.block_rows.assign(n, 0);
  sol.delta.assign(n, std::array<float, kN>{});
  return sol;
}

// The order's parameters as the block steps take them.
struct CoreOrder {
  int width = 8;
  bool skip = false;
  bool downdate = false;
};

CoreOrder coreOrder(const Fp32Order& order) {
  return CoreOrder{checkedWidth(order), order.skip_structural_zeros, order.downdate_norms};
}

// Assembles, eliminates and unpacks the block of variable j into sol; the tau it
// passes on goes to *tauNext (hasOther only).
void stepFp32(const std::vector<RowSourceF>& parts, bool hasOther, const CoreOrder& order, int j,
              std::vector<float>& block, Fp32Solution& sol, std::vector<float>* tauNext,
              int* tauNextRows, std::vector<std::uint8_t>* tauNextPattern,
              std::vector<Fp32BlockTrace>* trace) {
  const bool skip = order.skip;
  const int cols = hasOther ? 2 * kN + 1 : kN + 1;
  const int rhs = cols - 1;
  int rows = 0;
  for (const RowSourceF& p : parts) rows += p.factor ? int(p.factor->A.rows()) : p.tauRows;
  block.assign(std::size_t(rows) * cols, 0.0f);
  std::vector<std::uint8_t> nz;
  if (skip) nz.assign(std::size_t(rows) * cols, 0);
  auto at = [&block, rows](int r, int c) -> float& { return block[std::size_t(c) * rows + r]; };
  auto nzAt = [&nz, rows](int r, int c) -> std::uint8_t& { return nz[std::size_t(c) * rows + r]; };
  int r0 = 0;
  for (const RowSourceF& p : parts) {
    if (!p.factor) {
      for (int r = 0; r < p.tauRows; ++r, ++r0) {
        for (int c = 0; c < kN; ++c) at(r0, c) = (*p.tau)[r * (kN + 1) + c];
        at(r0, rhs) = (*p.tau)[r * (kN + 1) + kN];
        if (skip) {
          for (int c = 0; c < kN; ++c) nzAt(r0, c) = (*p.tauPattern)[r * (kN + 1) + c];
          nzAt(r0, rhs) = (*p.tauPattern)[r * (kN + 1) + kN];
        }
      }
      continue;
    }
    if (skip) {
      const FactorBlock& f = *p.factor;
      const int first = (f.binary() && p.swapped) ? kN : 0;
      for (int r = 0; r < f.A.rows(); ++r) {
        for (int c : patternColumns(f.type, r)) {
          // Factor column c -> block column (swapped for the right-hand engine).
          const int bc = f.binary() ? (c < kN ? (first == 0 ? c : c + kN) : (first == 0 ? c : c - kN)) : c;
          nzAt(r0 + r, bc) = 1;
        }
        if (carriesRhs(f.type)) nzAt(r0 + r, rhs) = 1;
      }
    }
    // The double -> float casts' own inexact flags are not part of the solve's flags.
    std::uint32_t saved = 0;
#if defined(__SSE__)
    saved = _mm_getcsr();
#endif
    const FactorBlock& f = *p.factor;
    const int first = (f.binary() && p.swapped) ? kN : 0;
    for (int r = 0; r < f.A.rows(); ++r, ++r0) {
      for (int c = 0; c < f.A.cols(); ++c) {
        const int src = f.binary() ? (c < kN ? first + c : (kN - first) + (c - kN)) : c;
        at(r0, c) = static_cast<float>(f.A(r, src));
      }
      at(r0, rhs) = static_cast<float>(f.b(r));
    }
#if defined(__SSE__)
    _mm_setcsr(saved);
#endif
    (void)saved;
  }
  const int nElim = std::min(rows, hasOther ? 2 * kN : kN);
  sol.block_rows[j] = rows;
  QrBlockStatus st;
  if (trace) {
    Fp32BlockTrace t;
    t.var = j;
    t.rows = rows;
    t.cols = cols;
    t.n_elim = nElim;
    t.input = block;
    t.pattern = nz;
    trace->push_back(std::move(t));
  }
  const std::uint32_t blockStatus =
      skip ? qrBlockCoreSparse(block.data(), rows, cols, nElim, order.width, order.downdate, st,
                               nz.data())
           : qrBlockCore(block.data(), rows, cols, nElim, order.width, order.downdate, st);
  sol.update_macs += st.update_macs;
  sol.evaluate_macs += st.evaluate_macs;
  sol.downdated_columns += st.downdated_columns;
  sol.guarded_columns += st.guarded_columns;
  sol.status |= blockStatus;
  if (trace) {
    trace->back().output = block;
    trace->back().status = blockStatus;
  }
  if (st.first_deficient_column >= 0 && sol.first_deficient_var < 0) {
    sol.first_deficient_var = j;
    sol.first_deficient_column = st.first_deficient_column;
  }
  if (rows < kN) {
    sol.status |= kFp32RankDeficient;
    if (sol.first_deficient_var < 0) {
      sol.first_deficient_var = j;
      sol.first_deficient_column = rows;
    }
  }
  Fp32Conditional& cond = sol.conditionals[j];
  const int top = std::min(rows, kN);
  for (int r = 0; r < top; ++r) {
    for (int c = r; c < kN; ++c) cond.R[r * kN + c] = at(r, c);
    if (hasOther)
      for (int c = 0; c < kN; ++c) cond.T[r * kN + c] = at(r, kN + c);
    cond.d[r] = at(r, rhs);
  }
  if (hasOther) {
    const int pass = std::max(0, nElim - kN);
    *tauNextRows = pass;
    tauNext->assign(std::size_t(pass) * (kN + 1), 0.0f);
    for (int r = 0; r < pass; ++r) {
      for (int c = r; c < kN; ++c) (*tauNext)[r * (kN + 1) + c] = at(kN + r, kN + c);
      (*tauNext)[r * (kN + 1) + kN] = at(kN + r, rhs);
    }
    if (skip) {
      // tau's declared structure is its whole trapezoid (row r: columns r..14 and the
      // rhs), whatever the block's pattern left: the chain solver's assembly
      // (rtl/mem/fga_chain_assemble.sv) declares it so without tracking the pattern.
      tauNextPattern->assign(std::size_t(pass) * (kN + 1), 0);
      for (int r = 0; r < pass; ++r) {
        for (int c = r; c <= kN; ++c) (*tauNextPattern)[r * (kN + 1) + c] = 1;
      }
    }
  }
  const int resRows = rows - nElim;
  sol.residual_rows[j] = std::max(0, resRows);
  if (resRows > 0) {
    bool any = false;
    sol.residual_sumsq[j] = residualSumsqCore(block.data(), skip ? nz.data() : nullptr, rows, cols, nElim,
                                              order.width, &any);
    if (!any) sol.residual_rows[j] = 0;  // no present residual entry: skipped in the total
  }
}

// Residual norm: running sum of the blocks' sums of squares in variable order
// j = 0 .. N-1 (blocks without residual rows skipped), then one square root.
void residualNormFp32(Fp32Solution& sol) {
  bool any = false;
  float total = 0.0f;
  for (std::size_t j = 0; j < sol.residual_rows.size(); ++j) {
    if (sol.residual_rows[j] == 0) continue;
    total = any ? add(total, sol.residual_sumsq[j]) : sol.residual_sumsq[j];
    any = true;
  }
  sol.residual_norm = any ? sqrtF(total) : 0.0f;
}

void finalChecks(Fp32Solution& sol) {
  for (const auto& dlt : sol.delta)
    for (float v : dlt)
      if (isNonFinite(v)) sol.status |= kFp32NonFiniteResult;
  if (isNonFinite(sol.residual_norm)) sol.status |= kFp32NonFiniteResult;
}

}  // namespace

Fp32Solution solveChainFp32(const LinearWindow& window, const Fp32Order& order,
                            std::vector<Fp32BlockTrace>* trace) {
  const CoreOrder core = coreOrder(order);
  const auto buckets = bucketsFp32(window);
  const int n = window.keyframes;
  Fp32Solution sol = emptySolution(n);
  FlagScope scope;
  std::vector<float> block;
  for (int j = 0; j < n; ++j) {
    std::vector<RowSourceF> parts;
    if (sol.tau_rows[j] > 0)
      parts.push_back(RowSourceF{&sol.tau[j], sol.tau_rows[j], nullptr, false, &sol.tau_pattern[j]});
    for (const FactorBlock* f : buckets[j]) parts.push_back(RowSourceF{nullptr, 0, f, false});
    const bool hasNext = j + 1 < n;
    stepFp32(parts, hasNext, core, j, block, sol, hasNext ? &sol.tau[j + 1] : nullptr,
             hasNext ? &sol.tau_rows[j + 1] : nullptr, hasNext ? &sol.tau_pattern[j + 1] : nullptr, trace);
  }
  residualNormFp32(sol);
  // Back substitution, x_{N-1} first.
  for (int j = n - 1; j >= 0; --j)
    sol.status |= backSubstituteCore(sol.conditionals[j], j + 1 < n ? sol.delta[j + 1].data() : nullptr,
                                     sol.delta[j].data());
  finalChecks(sol);
  sol.flags = scope.finish();
  return sol;
}

Fp32Solution solveChainIncrementalFp32(const LinearWindow& window, const Fp32Solution& previous,
                                       int newest, const Fp32Order& order) {
  const CoreOrder core = coreOrder(order);
  const int n = window.keyframes;
  const int start = std::max(0, n - std::max(1, newest));
  const bool have = start > 0 && int(previous.tau.size()) > start && int(previous.tau_rows.size()) > start &&
                    previous.tau_rows[start] > 0 && int(previous.delta.size()) >= start;
  if (!have) return solveChainFp32(window, order);
  const auto buckets = bucketsFp32(window);
  Fp32Solution sol = emptySolution(n);
  for (int j = 0; j < start; ++j) {
    sol.conditionals[j] = previous.conditionals[j];
    sol.tau[j] = previous.tau[j];
    sol.tau_rows[j] = previous.tau_rows[j];
    if (j < int(previous.tau_pattern.size())) sol.tau_pattern[j] = previous.tau_pattern[j];
    sol.residual_sumsq[j] = previous.residual_sumsq[j];
    sol.residual_rows[j] = previous.residual_rows[j];
    sol.block_rows[j] = previous.block_rows[j];
    sol.delta[j] = previous.delta[j];
  }
  sol.tau[start] = previous.tau[start];
  sol.tau_rows[start] = previous.tau_rows[start];
  if (start < int(previous.tau_pattern.size())) sol.tau_pattern[start] = previous.tau_pattern[start];
  if (order.skip_structural_zeros && sol.tau_pattern[start].size() != sol.tau[start].size())
    return solveChainFp32(window, order);  // the previous solve was dense: no stored structure
  FlagScope scope;
  std::vector<float> block;
  for (int j = start; j < n; ++j) {
    std::vector<RowSourceF> parts;
    if (sol.tau_rows[j] > 0)
      parts.push_back(RowSourceF{&sol.tau[j], sol.tau_rows[j], nullptr, false, &sol.tau_pattern[j]});
    for (const FactorBlock* f : buckets[j]) parts.push_back(RowSourceF{nullptr, 0, f, false});
    const bool hasNext = j + 1 < n;
    stepFp32(parts, hasNext, core, j, block, sol, hasNext ? &sol.tau[j + 1] : nullptr,
             hasNext ? &sol.tau_rows[j + 1] : nullptr, hasNext ? &sol.tau_pattern[j + 1] : nullptr,
             nullptr);
  }
  residualNormFp32(sol);
  for (int j = n - 1; j >= start; --j)
    sol.status |= backSubstituteCore(sol.conditionals[j], j + 1 < n ? sol.delta[j + 1].data() : nullptr,
                                     sol.delta[j].data());
  finalChecks(sol);
  sol.flags = scope.finish();
  return sol;
}

Fp32Solution solveChainParallelFp32(const LinearWindow& window, const Fp32Order& order,
                                    std::vector<Fp32BlockTrace>* trace) {
  const CoreOrder core = coreOrder(order);
  const auto buckets = bucketsFp32(window);
  const int n = window.keyframes;
  const int m = n / 2;
  Fp32Solution sol = emptySolution(n);
  std::vector<std::vector<const FactorBlock*>> unary(n), binaryByHigh(n);
  for (int j = 0; j < n; ++j)
    for (const FactorBlock* f : buckets[j]) (f->binary() ? binaryByHigh[j + 1] : unary[j]).push_back(f);
  FlagScope scope;
  std::vector<float> block;
  // Left engine x_0 .. x_{m-1}; its last tau lands in tau[m].
  for (int j = 0; j < m; ++j) {
    std::vector<RowSourceF> parts;
    if (sol.tau_rows[j] > 0)
      parts.push_back(RowSourceF{&sol.tau[j], sol.tau_rows[j], nullptr, false, &sol.tau_pattern[j]});
    for (const FactorBlock* f : buckets[j]) parts.push_back(RowSourceF{nullptr, 0, f, false});
    stepFp32(parts, true, core, j, block, sol, &sol.tau[j + 1], &sol.tau_rows[j + 1],
             &sol.tau_pattern[j + 1], trace);
  }
  // Right engine x_{N-1} .. x_{m+1}, column blocks swapped; tau[j] is the tau from
  // x_{j+1}; the one for x_m goes to tau_right_middle.
  for (int j = n - 1; j > m; --j) {
    std::vector<RowSourceF> parts;
    if (j < n - 1 && sol.tau_rows[j] > 0)
      parts.push_back(RowSourceF{&sol.tau[j], sol.tau_rows[j], nullptr, false, &sol.tau_pattern[j]});
    for (const FactorBlock* f : unary[j]) parts.push_back(RowSourceF{nullptr, 0, f, false});
    for (const FactorBlock* f : binaryByHigh[j]) parts.push_back(RowSourceF{nullptr, 0, f, true});
    const bool toMiddle = j - 1 == m;
    stepFp32(parts, true, core, j, block, sol, toMiddle ? &sol.tau_right_middle : &sol.tau[j - 1],
             toMiddle ? &sol.tau_right_middle_rows : &sol.tau_rows[j - 1],
             toMiddle ? &sol.tau_right_middle_pattern : &sol.tau_pattern[j - 1], trace);
  }
  // Middle: the left tau, the right tau, x_m's unary factors.
  {
    std::vector<RowSourceF> parts;
    if (sol.tau_rows[m] > 0)
      parts.push_back(RowSourceF{&sol.tau[m], sol.tau_rows[m], nullptr, false, &sol.tau_pattern[m]});
    if (sol.tau_right_middle_rows > 0)
      parts.push_back(RowSourceF{&sol.tau_right_middle, sol.tau_right_middle_rows, nullptr, false,
                                 &sol.tau_right_middle_pattern});
    for (const FactorBlock* f : unary[m]) parts.push_back(RowSourceF{nullptr, 0, f, false});
    stepFp32(parts, false, core, m, block, sol, nullptr, nullptr, nullptr, trace);
  }
  residualNormFp32(sol);
  // Back substitution outward: x_m, then both sides (independent chains).
  sol.status |= backSubstituteCore(sol.conditionals[m], nullptr, sol.delta[m].data());
  for (int j = m - 1; j >= 0; --j)
    sol.status |= backSubstituteCore(sol.conditionals[j], sol.delta[j + 1].data(), sol.delta[j].data());
  for (int j = m + 1; j < n; ++j)
    sol.status |= backSubstituteCore(sol.conditionals[j], sol.delta[j - 1].data(), sol.delta[j].data());
  finalChecks(sol);
  sol.flags = scope.finish();
  return sol;
}

LinearSolution toLinearSolution(const Fp32Solution& s) {
  LinearSolution out;
  const int n = int(s.delta.size());
  out.delta.resize(n);
  out.conditionals.resize(n);
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < kN; ++k) out.delta[j](k) = double(s.delta[j][k]);
    for (int r = 0; r < kN; ++r) {
      for (int c = 0; c < kN; ++c) {
        out.conditionals[j].R(r, c) = double(s.conditionals[j].R[r * kN + c]);
        out.conditionals[j].T(r, c) = double(s.conditionals[j].T[r * kN + c]);
      }
      out.conditionals[j].d(r) = double(s.conditionals[j].d[r]);
    }
  }
  out.residual_norm = double(s.residual_norm);
  out.update_macs = s.update_macs;
  out.evaluate_macs = s.evaluate_macs;
  return out;
}

std::uint64_t hashFp32Solution(const Fp32Solution& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto word = [&h](std::uint32_t w) {
    for (int i = 0; i < 4; ++i) {
      h ^= (w >> (8 * i)) & 0xFFu;
      h *= 0x100000001b3ULL;
    }
  };
  for (const Fp32Conditional& c : s.conditionals) {
    for (float v : c.R) word(bitsOf(v));
    for (float v : c.T) word(bitsOf(v));
    for (float v : c.d) word(bitsOf(v));
  }
  for (std::size_t j = 1; j < s.tau.size(); ++j)
    for (float v : s.tau[j]) word(bitsOf(v));
  for (float v : s.tau_right_middle) word(bitsOf(v));
  for (const auto& d : s.delta)
    for (float v : d) word(bitsOf(v));
  for (float v : s.residual_sumsq) word(bitsOf(v));
  word(bitsOf(s.residual_norm));
  word(s.status);
  return h;
}

}  // namespace fga
