// Bench of fga_fp_mul: RTL, Yosys proc netlist, synth_xilinx netlist.
#include "Vfga_fp_mul.h"
#include "Vfga_fp_mul_proc.h"
#include "Vfga_fp_mul_xc7.h"
#include "fp_unit_tests.hpp"

namespace {

struct MulPorts {
  template <class M>
  static void drive(M& m, const fga::tb::FpVector& v, bool /*sub*/) {
    m.a_i = v.a;
    m.b_i = v.b;
  }
};

const fga::tb::FpUnitInfo kMul{"fga_fp_mul", fga::tb::FpOp::kMul, FGA_UNIT_DEPTH, {1, 2, 3, 4}};

}  // namespace

FGA_FP_UNIT_TESTS(FpMul, kMul, MulPorts, Vfga_fp_mul, Vfga_fp_mul_proc, Vfga_fp_mul_xc7)
