#pragma once
// Host-CPU oracle for the FP32 units: SSE scalar instructions, flags from MXCSR.

#include <cstdint>
#include <cstring>

namespace fga::tb {

enum class FpOp { kAdd, kSub, kMul, kDiv, kSqrt };

const char* opName(FpOp op);

// The five IEEE flags in fga_pkg::fp_status_t order: {nv, dz, of, uf, nx} = bits 4..0.
struct FpResult {
  std::uint32_t bits = 0;
  std::uint8_t flags = 0;
};

constexpr std::uint8_t kFlagNx = 1u << 0;
constexpr std::uint8_t kFlagUf = 1u << 1;
constexpr std::uint8_t kFlagOf = 1u << 2;
constexpr std::uint8_t kFlagDz = 1u << 3;
constexpr std::uint8_t kFlagNv = 1u << 4;

// MXCSR as the contract wants it: all exceptions masked, nearest, FTZ and DAZ off.
constexpr std::uint32_t kMxcsrDefault = 0x1F80;

// True when MXCSR (ignoring the sticky flag bits) is kMxcsrDefault.
bool mxcsrIsDefault();

// One operation on the host with flags cleared before and read after.
FpResult hostCompute(FpOp op, std::uint32_t a, std::uint32_t b);

inline float floatOf(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

inline std::uint32_t bitsOf(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}

bool isNan(std::uint32_t bits);
bool isSubnormal(std::uint32_t bits);

// True when the exact result of a op b lies exactly halfway between two floats.
bool exactTie(FpOp op, std::uint32_t a, std::uint32_t b, std::uint32_t rounded);

}  // namespace fga::tb
