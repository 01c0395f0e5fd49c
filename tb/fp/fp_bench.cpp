#include "fp_bench.hpp"

#include <cstdio>

namespace fga::tb {

const char* eventName(int ev) {
  static const char* names[kEvCount] = {"ties", "invalid", "divide_by_zero", "overflow",
                                        "underflow", "inexact", "subnormal_in", "subnormal_out"};
  return names[ev];
}

bool eventReachable(FpOp op, int ev) {
  switch (ev) {
    case kEvTie: return op != FpOp::kSqrt;                        // a root is never a tie
    case kEvDz: return op == FpOp::kDiv;                          // only x/0
    case kEvOf: return op != FpOp::kSqrt;                         // sqrt shrinks the exponent
    case kEvUf:                                                    // tiny sums are exact
      return op == FpOp::kMul || op == FpOp::kDiv;
    case kEvSubOut: return op != FpOp::kSqrt;                     // sqrt(2^-149) is normal
    default: return true;
  }
}

bool resultMatches(const FpResult& host, std::uint32_t bits, std::uint8_t flags) {
  if (flags != host.flags) return false;
  if (isNan(host.bits)) return bits == 0x7FC00000u;  // canonical NaN from the RTL
  return bits == host.bits;
}

std::string describeMismatch(const FpExpected& e, std::uint32_t bits, std::uint8_t flags,
                             std::uint8_t tag) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%s a=0x%08X b=0x%08X: host 0x%08X flags 0x%02X, rtl 0x%08X flags 0x%02X, "
                "tag %u (expected %u)",
                opName(e.op), e.v.a, e.v.b, e.host.bits, e.host.flags, bits, flags, tag, e.tag);
  return buf;
}

void countEvents(const FpExpected& e, FpRunStats& stats) {
  const std::uint8_t f = e.host.flags;
  if (exactTie(e.op, e.v.a, e.v.b, e.host.bits)) stats.events[kEvTie]++;
  if (f & kFlagNv) stats.events[kEvNv]++;
  if (f & kFlagDz) stats.events[kEvDz]++;
  if (f & kFlagOf) stats.events[kEvOf]++;
  if (f & kFlagUf) stats.events[kEvUf]++;
  if (f & kFlagNx) stats.events[kEvNx]++;
  if (isSubnormal(e.v.a) || (e.op != FpOp::kSqrt && isSubnormal(e.v.b))) stats.events[kEvSubIn]++;
  if (isSubnormal(e.host.bits)) stats.events[kEvSubOut]++;
}

}  // namespace fga::tb
