// Bench of fga_fp_div: RTL, Yosys proc netlist, synth_xilinx netlist.
#include "Vfga_fp_div.h"
#include "Vfga_fp_div_proc.h"
#include "Vfga_fp_div_xc7.h"
#include "fp_unit_tests.hpp"

namespace {

struct DivPorts {
  template <class M>
  static void drive(M& m, const fga::tb::FpVector& v, bool /*sub*/) {
    m.a_i = v.a;
    m.b_i = v.b;
  }
};

// Tininess before rounding (2) cannot show: a quotient of two floats is never within
// 2^-25 below a power of two (its distance is at least 2^-24 relative), so a tiny
// quotient never rounds up to 2^-126.
const fga::tb::FpUnitInfo kDiv{"fga_fp_div", fga::tb::FpOp::kDiv, FGA_UNIT_DEPTH, {1, 3, 4}};

}  // namespace

FGA_FP_UNIT_TESTS(FpDiv, kDiv, DivPorts, Vfga_fp_div, Vfga_fp_div_proc, Vfga_fp_div_xc7)
