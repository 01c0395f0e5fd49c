// fga_lzc: leading-zero count of a vector (in_i[Width-1] is looked at first).
//
// cnt_o is the number of zeros above the most significant one of in_i; empty_o is set
// when in_i is all zeros, and cnt_o is then all ones. Purely combinational: the FP
// units place their own pipeline cuts.
//
// Written as a priority scan with a found flag: Yosys 0.23's proc builds wrong logic
// (a count stuck at zero) for a heap-indexed tree written with variable part-select
// writes (node[n*W +: W] = ...) in loops, with only a warning; the synthesized LUT
// network of this scan is a balanced tree all the same (ABC maps for depth).
module fga_lzc #(
  parameter int unsigned Width    = 32,
  // Derived; leave at its default.
  parameter int unsigned CntWidth = (Width > 1) ? $clog2(Width) : 1
) (
  input  logic [Width-1:0]    in_i,
  output logic [CntWidth-1:0] cnt_o,
  output logic                empty_o
);

  if (Width < 1 || CntWidth != ((Width > 1) ? $clog2(Width) : 1)) begin : g_param_error
    $error("%m: Width = %0d needs CntWidth = $clog2(Width); do not override CntWidth",
           Width);
  end

  logic found;

  always_comb begin
    cnt_o = '1;
    found = 1'b0;
    for (int i = Width - 1; i >= 0; i--) begin
      if (!found && in_i[i]) begin
        cnt_o = CntWidth'(Width - 1 - i);
        found = 1'b1;
      end
    end
    empty_o = !found;
  end

endmodule
