// fga_lzc: leading-zero count of a vector (in_i[Width-1] is looked at first).
//
// cnt_o is the number of zeros above the most significant one of in_i; empty_o is set
// when in_i is all zeros, and cnt_o is then all ones. Purely combinational: the FP
// units place their own pipeline cuts.
//
// A balanced binary tree over P = 2^CntWidth leaves (in_i padded with zeros below its
// LSB). Node k of level l has children 2k+1 (upper) and 2k (lower) in level l+1; its
// count is {0, upper count} when the upper child holds a one, else {1, lower count}
// (the upper child's width is a power of two).
//
// Each level is its own vector, every node a continuous assignment with constant
// indices. Yosys 0.23 builds wrong logic, with only a warning, for a heap-indexed tree
// written as variable part-select writes in an always_comb loop; Verilator 5.006
// mis-evaluates a tree whose levels share one vector; and a priority scan maps to a
// 12-level LUT/MUXF chain for 24 bits.
module fga_lzc #(
  parameter int unsigned Width    = 32,
  // Derived; leave at its default.
  parameter int unsigned CntWidth = (Width > 1) ? $clog2(Width) : 1
) (
  input  logic [Width-1:0]    in_i,
  output logic [CntWidth-1:0] cnt_o,
  output logic                empty_o
);

  localparam int unsigned P = 2 ** CntWidth;  // leaves

  if (Width < 2 || CntWidth != $clog2(Width)) begin : g_param_error
    $error("Width = %0d must be at least 2, and CntWidth is derived", Width);
  end

  logic [P-1:0] padded;
  assign padded = {in_i, {(P-Width){1'b0}}};

  // Level l has 2^l nodes with counts of CntWidth - l bits; level CntWidth - 1 is
  // built from pairs of input bits, the levels above from the level below.
  for (genvar l = 0; l < CntWidth; l++) begin : g_lvl
    localparam int unsigned W = CntWidth - l;
    logic [2**l-1:0]     v;
    logic [(2**l)*W-1:0] c;

    for (genvar k = 0; k < 2 ** l; k++) begin : g_node
      if (l == CntWidth - 1) begin : g_pair
        assign v[k] = padded[2*k+1] | padded[2*k];
        assign c[k] = !padded[2*k+1];
      end else begin : g_join
        logic upper_v;
        assign upper_v = g_lvl[l+1].v[2*k+1];
        assign v[k] = upper_v | g_lvl[l+1].v[2*k];
        assign c[k*W +: W] = upper_v ? {1'b0, g_lvl[l+1].c[(2*k+1)*(W-1) +: W-1]}
                                     : {1'b1, g_lvl[l+1].c[(2*k)*(W-1) +: W-1]};
      end
    end
  end

  assign cnt_o   = g_lvl[0].c;
  assign empty_o = !g_lvl[0].v[0];

endmodule
