// Bench of fga_fp_sqrt: RTL, Yosys proc netlist, synth_xilinx netlist.
#include "Vfga_fp_sqrt.h"
#include "Vfga_fp_sqrt_proc.h"
#include "Vfga_fp_sqrt_xc7.h"
#include "fp_unit_tests.hpp"

namespace {

struct SqrtPorts {
  template <class M>
  static void drive(M& m, const fga::tb::FpVector& v, bool /*sub*/) {
    m.a_i = v.a;
  }
};

// A root is never a tie, never tiny and never subnormal: only the dropped sticky (3) shows.
const fga::tb::FpUnitInfo kSqrt{"fga_fp_sqrt", fga::tb::FpOp::kSqrt, FGA_UNIT_DEPTH, {3}};

}  // namespace

FGA_FP_UNIT_TESTS(FpSqrt, kSqrt, SqrtPorts, Vfga_fp_sqrt, Vfga_fp_sqrt_proc, Vfga_fp_sqrt_xc7)
