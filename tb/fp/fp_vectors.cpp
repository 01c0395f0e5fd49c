#include "fp_vectors.hpp"

#include <cmath>
#include <cstring>

namespace fga::tb {
namespace {

std::uint32_t pack(std::uint32_t sign, std::uint32_t exp, std::uint32_t frac) {
  return (sign << 31) | ((exp & 0xFFu) << 23) | (frac & 0x7FFFFFu);
}

const std::uint32_t kSpecials[] = {
    0x00000000u, 0x80000000u,  // +-0
    0x00000001u, 0x80000001u,  // smallest subnormal
    0x007FFFFFu, 0x807FFFFFu,  // largest subnormal
    0x00400000u,               // a subnormal power of two
    0x00800000u, 0x80800000u,  // smallest normal
    0x00800001u,
    0x3F800000u, 0xBF800000u,  // +-1
    0x3F7FFFFFu, 0x3F800001u,  // 1 -+ ulp
    0x40000000u, 0x3F000000u,  // 2, 0.5
    0x7F7FFFFFu, 0xFF7FFFFFu,  // largest finite
    0x7F000000u,
    0x7F800000u, 0xFF800000u,  // +-inf
    0x7FC00000u, 0xFFC00000u,  // quiet NaNs
    0x7FC00001u, 0x7FFFFFFFu,  // quiet NaN with payload
    0x7F800001u, 0xFF800001u,  // signaling NaNs
    0x7FBFFFFFu,
};

class Gen {
 public:
  Gen(FpOp op, std::mt19937_64& rng) : op_(op), rng_(rng) {}

  std::uint32_t bits32() { return static_cast<std::uint32_t>(rng_()); }
  std::uint32_t range(std::uint32_t lo, std::uint32_t hi) {  // inclusive
    return lo + static_cast<std::uint32_t>(rng_() % (hi - lo + 1));
  }
  std::uint32_t sign() { return static_cast<std::uint32_t>(rng_() & 1u); }
  std::uint32_t frac() {
    switch (rng_() % 6) {
      case 0: return 0;
      case 1: return 0x7FFFFFu;
      case 2: return range(0, 15);
      case 3: return 0x7FFFFFu - range(0, 15);
      default: return bits32() & 0x7FFFFFu;
    }
  }
  std::uint32_t special() { return kSpecials[rng_() % (sizeof kSpecials / sizeof kSpecials[0])]; }
  std::uint32_t boundaryExp() {
    static const std::uint32_t exps[] = {0, 1, 2, 23, 24, 25, 103, 104, 126, 127, 128,
                                         150, 151, 152, 229, 253, 254};
    return exps[rng_() % (sizeof exps / sizeof exps[0])];
  }
  std::uint32_t subnormal() { return pack(sign(), 0, range(1, 0x7FFFFFu)); }
  std::uint32_t normalWithExp(std::uint32_t e) { return pack(sign(), e, frac()); }

  FpVector next() {
    const std::uint32_t kind = static_cast<std::uint32_t>(rng_() % 10);
    switch (kind) {
      case 0:
      case 1: return {bits32(), bits32()};
      case 2: return {normalWithExp(boundaryExp()), normalWithExp(boundaryExp())};
      case 3: return {rng_() & 1 ? subnormal() : bits32(), rng_() & 1 ? subnormal() : bits32()};
      case 4: return rng_() & 1 ? FpVector{special(), bits32()} : FpVector{bits32(), special()};
      case 5: return tinyResult();
      case 6: return hugeResult();
      default: return opSpecific();
    }
  }

 private:
  // Operands whose result is subnormal or near 2^-126.
  FpVector tinyResult() {
    const int target = static_cast<int>(range(0, 26));  // biased result exponent 1 - target
    const std::uint32_t ea = range(1, 254);
    int eb = 0;
    switch (op_) {
      case FpOp::kMul: eb = 1 - target - static_cast<int>(ea) + 127; break;
      case FpOp::kDiv: eb = static_cast<int>(ea) - (1 - target) + 127; break;
      case FpOp::kSqrt: return {subnormal(), 0};
      default:  // add/sub of two small numbers, or near-cancellation of small ones
        return {normalWithExp(range(0, 3)), normalWithExp(range(0, 3))};
    }
    if (eb < 1 || eb > 254) return {subnormal(), normalWithExp(range(100, 150))};
    return {normalWithExp(ea), normalWithExp(static_cast<std::uint32_t>(eb))};
  }

  // Operands whose result is near or beyond the largest finite value.
  FpVector hugeResult() {
    const std::uint32_t ea = range(128, 254);
    int eb = 0;
    switch (op_) {
      case FpOp::kMul: eb = 254 + 127 - static_cast<int>(ea) + static_cast<int>(range(0, 2)) - 1;
        break;
      case FpOp::kDiv: eb = static_cast<int>(ea) + 127 - 254 - static_cast<int>(range(0, 2)) + 1;
        break;
      case FpOp::kSqrt: return {normalWithExp(range(250, 254)), 0};
      default: return {normalWithExp(range(253, 254)), normalWithExp(range(250, 254))};
    }
    if (eb < 0) eb = 0;
    if (eb > 254) eb = 254;
    return {normalWithExp(ea), normalWithExp(static_cast<std::uint32_t>(eb))};
  }

  FpVector opSpecific() {
    switch (op_) {
      case FpOp::kAdd:
      case FpOp::kSub: return rng_() & 1 ? addTie() : cancellation();
      case FpOp::kMul: return mulTie();
      case FpOp::kDiv: return rng_() & 3 ? divNearMid() : divSubnormalTie();
      default: return sqrtNearMid();
    }
  }

  // b is exactly half an ulp of a (times an odd factor at a lower scale): a tie.
  FpVector addTie() {
    const std::uint32_t ea = range(25, 254);
    const std::uint32_t a = pack(sign(), ea, frac());
    const std::uint32_t shift = range(24, 25);
    std::uint32_t b = pack(sign(), ea - shift, rng_() & 1 ? 0 : range(0, 0x7FFFFFu) & ~0x3FFFFFu);
    if (op_ == FpOp::kSub) b ^= 0x80000000u;
    return rng_() & 1 ? FpVector{a, b} : FpVector{b, a};
  }

  // a and -b agree in the leading bits: the sum cancels massively.
  FpVector cancellation() {
    const std::uint32_t a = rng_() & 7 ? pack(sign(), range(1, 254), frac()) : subnormal();
    std::uint32_t b = a ^ (bits32() & ((1u << range(0, 23)) - 1u));
    if (rng_() & 1) b += (rng_() & 1) ? 0x00800000u : 0xFF800000u;  // exponent one apart
    if (op_ == FpOp::kAdd) b ^= 0x80000000u;
    return {a, b};
  }

  // Products with exactly 25 significant bits round halfway.
  FpVector mulTie() {
    const std::uint32_t p = static_cast<std::uint32_t>(range(1u << 12, (1u << 13) - 1)) | 1u;
    const std::uint32_t q = static_cast<std::uint32_t>(range(1u << 11, (1u << 13) - 1)) | 1u;
    const float fa = std::ldexp(static_cast<float>(p), static_cast<int>(range(0, 40)) - 20);
    float fb = std::ldexp(static_cast<float>(q), static_cast<int>(range(0, 40)) - 20);
    if (rng_() % 4 == 0) fb = std::ldexp(fb, -140);  // tie in the subnormal range
    return {bitsOf(fa) ^ (sign() << 31), bitsOf(fb) ^ (sign() << 31)};
  }

  // a = m*b rounded, for a midpoint m between two floats: the quotient is near m.
  FpVector divNearMid() {
    const std::uint32_t b = pack(sign(), range(64, 190), frac());
    const double m = std::ldexp(static_cast<double>((range(1u << 23, (1u << 24) - 1) << 1) | 1u),
                                static_cast<int>(range(0, 60)) - 54);
    const float a = static_cast<float>(m * static_cast<double>(floatOf(b)));
    std::uint32_t ab = bitsOf(a);
    ab += static_cast<std::uint32_t>(static_cast<int>(range(0, 2)) - 1);
    return {ab, b};
  }

  // Odd subnormal (or small normal) over a power of two: exact ties below 2^-126.
  FpVector divSubnormalTie() {
    const std::uint32_t a = rng_() & 1 ? pack(sign(), 0, range(1, 0x7FFFFFu) | 1u)
                                       : pack(sign(), range(1, 24), frac() | 1u);
    const std::uint32_t b = pack(sign(), 127 + range(1, 24), 0);
    return {a, b};
  }

  // a = r*r for a midpoint r: the root is near a midpoint.
  FpVector sqrtNearMid() {
    const double m = std::ldexp(static_cast<double>((range(1u << 23, (1u << 24) - 1) << 1) | 1u),
                                static_cast<int>(range(0, 200)) - 124);
    std::uint32_t a = bitsOf(static_cast<float>(m * m));
    a += static_cast<std::uint32_t>(static_cast<int>(range(0, 2)) - 1);
    if ((a & 0x7F800000u) == 0x7F800000u) a = 0x7F000000u;
    return {a & 0x7FFFFFFFu, 0};
  }

  FpOp op_;
  std::mt19937_64& rng_;
};

}  // namespace

std::vector<FpVector> directedVectors(FpOp op) {
  std::vector<FpVector> v;
  for (std::uint32_t a : kSpecials) {
    if (op == FpOp::kSqrt) {
      v.push_back({a, 0});
      continue;
    }
    for (std::uint32_t b : kSpecials) v.push_back({a, b});
  }
  switch (op) {
    case FpOp::kMul:
      v.push_back({0x3F7FFFFFu, 0x00800000u});  // lands on 2^-126 from below: uf + nx
      v.push_back({0x3F7FFFFEu, 0x00800001u});  // rounds up to 2^-126: nx only (after rounding)
      v.push_back({0x3F000000u, 0x00800000u});  // exact subnormal result: no underflow
      v.push_back({0x3F000000u, 0x00000002u});
      v.push_back({0x34000000u, 0x00000001u});  // far below the smallest subnormal
      break;
    case FpOp::kDiv:
      v.push_back({0x00000005u, 0x40000000u});  // exact tie, subnormal result
      v.push_back({0x00800000u, 0x40000000u});  // exact subnormal result
      v.push_back({0x00800000u, 0x3F800001u});  // just below 2^-126
      v.push_back({0x7F7FFFFFu, 0x3F7FFFFFu});  // overflow
      break;
    case FpOp::kAdd:
    case FpOp::kSub:
      v.push_back({0x00800000u, 0x80000001u});  // exact subnormal result
      v.push_back({0x7F7FFFFFu, 0x73800000u});  // half an ulp of the largest: overflow on tie
      v.push_back({0x3F800000u, 0x33800000u});  // 1 + half ulp: tie to even
      break;
    default:
      v.push_back({0x00000001u, 0});
      v.push_back({0x3F800001u, 0});
      break;
  }
  return v;
}

std::vector<FpVector> randomVectors(FpOp op, std::mt19937_64& rng, std::size_t count) {
  Gen gen(op, rng);
  std::vector<FpVector> v;
  v.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    FpVector x = gen.next();
    if (op == FpOp::kSqrt) x.b = 0;
    v.push_back(x);
  }
  return v;
}

}  // namespace fga::tb
