// Compiled with -frounding-math -O2 (tb/CMakeLists.txt): the operands come from
// memory through _mm_load_ss, so the compiler cannot fold an operation and its flags.
#include "fp_oracle.hpp"

#include <xmmintrin.h>

#include <cmath>
#include <cstring>

namespace fga::tb {

const char* opName(FpOp op) {
  switch (op) {
    case FpOp::kAdd: return "add";
    case FpOp::kSub: return "sub";
    case FpOp::kMul: return "mul";
    case FpOp::kDiv: return "div";
    case FpOp::kSqrt: return "sqrt";
  }
  return "?";
}

bool mxcsrIsDefault() { return (_mm_getcsr() & ~0x3Fu) == kMxcsrDefault; }

namespace {

// MXCSR flag bits: IE 0, DE 1 (denormal operand, not IEEE: masked out), ZE 2, OE 3, UE 4, PE 5.
std::uint8_t ieeeFlags(std::uint32_t csr) {
  std::uint8_t f = 0;
  if (csr & 0x01u) f |= kFlagNv;
  if (csr & 0x04u) f |= kFlagDz;
  if (csr & 0x08u) f |= kFlagOf;
  if (csr & 0x10u) f |= kFlagUf;
  if (csr & 0x20u) f |= kFlagNx;
  return f;
}

}  // namespace

FpResult hostCompute(FpOp op, std::uint32_t a, std::uint32_t b) {
  volatile float va = floatOf(a);
  volatile float vb = floatOf(b);
  float fa = va;
  float fb = vb;
  __m128 xa = _mm_load_ss(&fa);
  __m128 xb = _mm_load_ss(&fb);
  __m128 xr;
  _mm_setcsr(kMxcsrDefault);
  switch (op) {
    case FpOp::kAdd: xr = _mm_add_ss(xa, xb); break;
    case FpOp::kSub: xr = _mm_sub_ss(xa, xb); break;
    case FpOp::kMul: xr = _mm_mul_ss(xa, xb); break;
    case FpOp::kDiv: xr = _mm_div_ss(xa, xb); break;
    default: xr = _mm_sqrt_ss(xa); break;
  }
  std::uint32_t csr = _mm_getcsr();
  _mm_setcsr(kMxcsrDefault);
  float r;
  _mm_store_ss(&r, xr);
  return FpResult{bitsOf(r), ieeeFlags(csr)};
}

bool isNan(std::uint32_t bits) { return (bits & 0x7F800000u) == 0x7F800000u && (bits & 0x7FFFFFu); }

bool isSubnormal(std::uint32_t bits) { return (bits & 0x7F800000u) == 0 && (bits & 0x7FFFFFu); }

bool exactTie(FpOp op, std::uint32_t a, std::uint32_t b, std::uint32_t rounded) {
  if (isNan(rounded) || (rounded & 0x7F800000u) == 0x7F800000u) return false;
  const float r = floatOf(rounded);
  const double da = floatOf(a);
  const double db = floatOf(b);
  // Both neighbours' midpoints are exact in double (25 significant bits).
  const double lo = 0.5 * (static_cast<double>(r) + std::nextafter(r, -INFINITY));
  const double hi = 0.5 * (static_cast<double>(r) + std::nextafter(r, INFINITY));
  switch (op) {
    case FpOp::kMul: {
      const double x = da * db;  // 48 significant bits: exact
      return x == lo || x == hi;
    }
    case FpOp::kAdd:
    case FpOp::kSub: {
      const double bb = op == FpOp::kSub ? -db : db;
      // A tie needs the exact sum to span 25 bits; then the double sum is exact.
      const double x = da + bb;
      if (x - da != bb || x - bb != da) return false;
      return x == lo || x == hi;
    }
    case FpOp::kDiv:
      // a/b == m  <=>  m*b == a, and m*b (25 x 24 bits) is exact in double.
      return db != 0.0 && (lo * db == da || hi * db == da);
    default:
      return false;  // a square root is never exactly halfway
  }
}

}  // namespace fga::tb
