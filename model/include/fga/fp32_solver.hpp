#pragma once
// FP32 chain solver in the RTL's exact operation order (SPEC sections 4 and 5).
// The order is written down in docs/arithmetic-order.md and depends on one
// parameter, the reduction width K. Arithmetic is native `float` only; Eigen only
// converts the window in and the results out. Every operation's NaN result is the
// canonical quiet NaN 0x7FC00000. No scaling: overflow and underflow are reported
// through the host's sticky MXCSR flags and the status bits, not avoided.

#include <array>
#include <cstdint>
#include <vector>

#include "fga/linear_system.hpp"
#include "fga/solvers.hpp"

namespace fga {

constexpr std::uint32_t kCanonicalNan = 0x7FC00000u;
constexpr int kMaxReductionWidth = 64;

// The parameters the operation order depends on.
struct Fp32Order {
  int reduction_width = 8;  // K: interleaved partial sums of every dot product, 1..64
  // Skip structural zeros (docs/arithmetic-order.md, "Structural zeros"): terms and
  // updates on entries the block's pattern declares zero are absent. Off: every
  // stored entry takes part (the dense order). Results differ only in the sign of
  // zero results and in NaN/Inf reaching skipped entries.
  bool skip_structural_zeros = false;
  // Norm down-dating (docs/arithmetic-order.md, "Norm down-dating"): column k's sum of
  // squares (k >= 1) is its sum over rows k - 1 .. before reflection k - 1 less the
  // square of its new row k - 1 entry, unless the guard (kDowndateGuardShift) sends it
  // back to the direct sum. Off: every sum of squares is the direct one.
  bool downdate_norms = false;
};

// The guard of norm down-dating: the down-dated s is kept only if q * 2^-shift <= s <= q,
// compared on the bit patterns, with q finite and q * 2^-shift normal: at most `shift`
// bits cancelled.
constexpr int kDowndateGuardShift = 1;

// Status bits (a block's and a solve's).
enum Fp32StatusBit : std::uint32_t {
  kFp32RankDeficient = 1u << 0,     // a column's sum of squares was +0: no reflection
  kFp32NonFiniteInput = 1u << 1,    // NaN or Inf among the input values
  kFp32NonFiniteResult = 1u << 2,   // NaN or Inf among the output values
  kFp32ZeroDiagonal = 1u << 3,      // back substitution met R_kk = +-0 (no divide, delta_k = +0)
  kFp32BadShape = 1u << 4,          // bad arguments; nothing computed
  kFp32PatternViolation = 1u << 5,  // skip mode: a non-zero outside the declared pattern (dropped)
};

// x86 MXCSR sticky exception flags, same bit positions as MXCSR.
enum Fp32Flag : std::uint32_t {
  kFlagInvalid = 1u << 0,
  kFlagDenormalOperand = 1u << 1,  // not an IEEE flag; reported, not part of the contract
  kFlagDivideByZero = 1u << 2,
  kFlagOverflow = 1u << 3,
  kFlagUnderflow = 1u << 4,
  kFlagInexact = 1u << 5,
};

struct QrBlockStatus {
  std::uint32_t status = 0;         // Fp32StatusBit
  std::uint32_t flags = 0;          // Fp32Flag, sticky over the block
  int first_deficient_column = -1;  // first column with zero sum of squares
  int deficient_columns = 0;
  long long update_macs = 0;        // multiply-adds actually done (MacCount's convention)
  long long evaluate_macs = 0;      // terms of the sums of squares (down-dating's included)
  int downdated_columns = 0;        // columns whose s the guard kept
  int guarded_columns = 0;          // columns whose down-dated s the guard rejected
};

// Householder QR of the first nElim columns of one block, in place. The block is
// column-major: entry (r, c) at block[c * rows + r]; rows in stacking order.
// Inputs are canonicalized (NaN -> 0x7FC00000) on entry. On return the upper
// triangle of the first nElim columns holds R (R_kk = alpha), every entry below it
// is +0.0, and the later columns hold the reflected values. Requires
// 0 <= nElim <= min(rows, cols). Returns the status bits (also in *st).
// With order.skip_structural_zeros, pattern (column-major like block, 1 = may be
// non-zero) declares the structure; entries outside it are loaded as +0, and on
// return pattern holds the structure after elimination. Without a pattern every
// entry counts as non-zero (then the result equals the dense order's).
std::uint32_t qrBlockFp32(float* block, int rows, int cols, int nElim,
                          const Fp32Order& order = Fp32Order(), QrBlockStatus* st = nullptr,
                          std::uint8_t* pattern = nullptr);

// Residual sum of squares of an eliminated block (column-major as qrBlockFp32): the
// last column's rows nElim .. rows-1 that pattern marks may-be-non-zero (pattern
// null: all rows), partials by the relative row index r - nElim; +0 when no term.
// The reduction the chain solvers use for residual_sumsq. Flags go to the caller's
// MXCSR (no scope of its own).
float residualSumsqFp32(const float* block, const std::uint8_t* pattern, int rows, int cols, int nElim,
                        const Fp32Order& order = Fp32Order());

// What the QR engine computes for one block (docs/qr-engine.md): qrBlockFp32, then
// residualSumsqFp32 of the result (pattern used only with skip_structural_zeros),
// into *residual. st->flags covers both (one flag scope); the status bits are
// qrBlockFp32's (kFp32NonFiniteResult looks at the block, not at the residual).
// Returns the status bits (also in *st).
std::uint32_t qrBlockEngineFp32(float* block, int rows, int cols, int nElim, const Fp32Order& order,
                                QrBlockStatus* st, std::uint8_t* pattern, float* residual);

// The reductions, exposed for unit tests of the RTL's reduction tree.
float dotFp32(const float* a, const float* b, int n, const Fp32Order& order = Fp32Order());
float sumSquaresFp32(const float* x, int n, const Fp32Order& order = Fp32Order());

// a*b+c written as a plain expression in the FP32 translation unit: with the
// project's flags it is two roundings (multiply, then add), never a fused multiply-add.
float fp32Canary(float a, float b, float c);

// One conditional, row-major: R[r * 15 + c].
struct Fp32Conditional {
  std::array<float, kStateDim * kStateDim> R{};
  std::array<float, kStateDim * kStateDim> T{};  // +0 for the last keyframe
  std::array<float, kStateDim> d{};
};

// Back substitution of one conditional in the order of docs/arithmetic-order.md:
// delta = R^-1 (d - T other), other = delta of the next keyframe (null for the last
// keyframe). Returns the status bits (kFp32ZeroDiagonal); *flags, when given, gets the
// sticky flags of these operations alone (their own scope).
std::uint32_t backSubstituteFp32(const Fp32Conditional& conditional, const float* other, float* delta,
                                 const Fp32Order& order = Fp32Order(), std::uint32_t* flags = nullptr);
struct Fp32Solution {
  std::vector<std::array<float, kStateDim>> delta;
  std::vector<Fp32Conditional> conditionals;
  // tau[j]: the factor passed into step j, tau_rows[j] x 16 row-major (15 columns on
  // x_j, then rhs); empty for j = 0.
  std::vector<std::vector<float>> tau;
  std::vector<int> tau_rows;
  std::vector<std::vector<std::uint8_t>> tau_pattern;  // skip mode: tau's structure, as tau
  // Parallel mode only: the tau the right engine passes to the middle x_m (tau[m] is
  // the left engine's; for j > m, tau[j] is the tau passed from x_{j+1}).
  std::vector<float> tau_right_middle;
  int tau_right_middle_rows = 0;
  std::vector<std::uint8_t> tau_right_middle_pattern;
  std::vector<float> residual_sumsq;       // per block; +0 for a block without residual rows
  std::vector<int> residual_rows;          // per block
  std::vector<int> block_rows;             // rows of each elimination block
  long long update_macs = 0;               // counted as MacCount (dense)
  long long evaluate_macs = 0;
  int downdated_columns = 0;               // summed QrBlockStatus counters (downdate_norms)
  int guarded_columns = 0;
  float residual_norm = 0.0f;
  std::uint32_t status = 0;                // Fp32StatusBit, OR over blocks and back substitution
  std::uint32_t flags = 0;                 // Fp32Flag, sticky over the whole solve
  int first_deficient_var = -1;
  int first_deficient_column = -1;
};

// One elimination block as the QR engine sees it (for block-by-block benches):
// column-major input and output of qrBlockFp32 and its status.
struct Fp32BlockTrace {
  int var = 0;    // the variable the block eliminates
  int rows = 0;
  int cols = 0;
  int n_elim = 0;
  std::vector<float> input;
  std::vector<float> output;
  std::vector<std::uint8_t> pattern;  // skip mode: the input pattern (else empty)
  std::uint32_t status = 0;
};

// Serial tau-compressed chain solve: each window value is cast to float (round to
// nearest), blocks are assembled as in solveChainSerial, eliminated with
// qrBlockFp32, back-substituted and the residual norm formed in the documented order.
// With trace, every block's input and output is appended to *trace in elimination order.
Fp32Solution solveChainFp32(const LinearWindow& window, const Fp32Order& order = Fp32Order(),
                            std::vector<Fp32BlockTrace>* trace = nullptr);

// Incremental step (paper Alg. 2) on a previous serial FP32 solution: re-eliminates
// x_s .. x_{N-1}, s = max(0, N - newest), from previous.tau[s]; conditionals, tau,
// residual sums and delta of x_0 .. x_{s-1} are copied from previous (frozen).
// Falls back to solveChainFp32 when previous holds no tau[s].
Fp32Solution solveChainIncrementalFp32(const LinearWindow& window, const Fp32Solution& previous,
                                       int newest = 3, const Fp32Order& order = Fp32Order());

// Two ends toward the middle, as solveChainParallel (m = N/2; for j > m the
// conditional's T multiplies x_{j-1}); the middle block stacks the left tau, the
// right tau, then x_m's unary factors. Same per-block order as the serial solve.
Fp32Solution solveChainParallelFp32(const LinearWindow& window, const Fp32Order& order = Fp32Order(),
                                    std::vector<Fp32BlockTrace>* trace = nullptr);

// Widens an FP32 solution to doubles (exactly) for comparison with the FP64 solvers.
LinearSolution toLinearSolution(const Fp32Solution& solution);

// FNV-1a (64 bit) over every output word in a fixed order: per keyframe R, T, d
// (row-major), then tau[1..N-1], tau_right_middle, then delta, then residual_sumsq per block,
// residual_norm, status.
std::uint64_t hashFp32Solution(const Fp32Solution& solution);

}  // namespace fga
