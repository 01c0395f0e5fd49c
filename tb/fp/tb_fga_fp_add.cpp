// Bench of fga_fp_add (add and subtract): RTL, Yosys proc netlist, synth_xilinx netlist.
#include "Vfga_fp_add.h"
#include "Vfga_fp_add_proc.h"
#include "Vfga_fp_add_xc7.h"
#include "fp_unit_tests.hpp"

namespace {

struct AddPorts {
  template <class M>
  static void drive(M& m, const fga::tb::FpVector& v, bool sub) {
    m.a_i = v.a;
    m.b_i = v.b;
    m.sub_i = sub;
  }
};

// Tininess before rounding (2) cannot show: a tiny sum or difference is exact.
const fga::tb::FpUnitInfo kAdd{"fga_fp_add", fga::tb::FpOp::kAdd, FGA_UNIT_DEPTH, {1, 3, 4}};

}  // namespace

FGA_FP_UNIT_TESTS(FpAdd, kAdd, AddPorts, Vfga_fp_add, Vfga_fp_add_proc, Vfga_fp_add_xc7)
