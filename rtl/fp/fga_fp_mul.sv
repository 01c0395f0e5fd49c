// fga_fp_mul: IEEE-754 binary32 multiply, round to nearest even, fully pipelined.
//
// Cut points (filled by Depth in this priority order, see fga_pkg::cut_present):
//   cut 0: after the 24x24 product (the DSP48E1 pair's output register)
//   cut 1: after rounding (the unit's output register)
//   cut 2: after input normalization (the DSP48E1 input registers)
//   cut 3: after the rounding decision, before the 31-bit increment
// At the default Depth of 3 the longest path between registers is 11 logic levels (Yosys,
// xc7; 8 at Depth 4, 14 at Depth 3 with cut 3 before cut 2).
// A subnormal input is normalized before the multiplier, so the product's leading
// one is at bit 47 or 46 and only a one-bit normalization follows.
module fga_fp_mul #(
  parameter int unsigned Depth    = 3,
  parameter int unsigned TagWidth = 1
) (
  input  logic                clk_i,
  input  logic                rst_ni,
  input  logic                en_i,
  input  logic                in_valid_i,
  input  logic [31:0]         a_i,
  input  logic [31:0]         b_i,
  input  logic [TagWidth-1:0] tag_i,
  output logic                out_valid_o,
  output logic [31:0]         result_o,
  output fga_pkg::fp_status_t status_o,
  output logic [TagWidth-1:0] tag_o
);

  localparam int unsigned NumCuts = 4;

  if (Depth < 1 || Depth > NumCuts) begin : g_depth_check
    $error("fga_fp_mul supports Depth 1..%0d, got %0d", NumCuts, Depth);
  end


  // ---------------------------------------------------------------------------
  // Stage A: classify, and count the leading zeros of the operand that may be subnormal
  // ---------------------------------------------------------------------------
  // When both operands are subnormal the product is below 2^-252: it rounds to a
  // signed zero with underflow and inexact, whatever its bits, so only one operand
  // ever needs normalizing: x is the subnormal one (if any), y the other.
  logic        a_zero, b_zero, a_inf, b_inf, a_nan, b_nan, a_snan, b_snan;
  logic        a_sub, b_sub;
  logic [23:0] x_man;
  logic [4:0]  x_lz;

  typedef struct packed {
    logic                sign;
    logic [1:0]          cls;  // fga_pkg::fp_class_e
    logic                invalid;
    logic                both_sub;
    logic [7:0]          x_exp;   // effective biased exponents (1 for subnormals)
    logic [7:0]          y_exp;
    logic [4:0]          x_lz;
    logic [23:0]         x_man;   // shifted by x_lz in stage B, in front of the DSPs
    logic [23:0]         y_man;
    logic [TagWidth-1:0] tag;
  } stage_a_t;

  stage_a_t sa_d, sa_q;
  logic     sa_valid;

  assign a_sub = (a_i[30:23] == 8'd0) && (a_i[22:0] != 23'd0);
  assign b_sub = (b_i[30:23] == 8'd0) && (b_i[22:0] != 23'd0);
  // The significand with its hidden bit (zero for subnormals).
  assign x_man = b_sub ? {1'b0, b_i[22:0]} : {|a_i[30:23], a_i[22:0]};

  // A zero significand is classified from the encoding, so empty_o is not needed.
  /* verilator lint_off PINCONNECTEMPTY */
  fga_lzc #(.Width(24)) u_lzc (.in_i(x_man), .cnt_o(x_lz), .empty_o());
  /* verilator lint_on PINCONNECTEMPTY */

  always_comb begin
    a_zero = (a_i[30:0] == 31'd0);
    b_zero = (b_i[30:0] == 31'd0);
    a_inf  = (a_i[30:23] == 8'hFF) && (a_i[22:0] == 23'd0);
    b_inf  = (b_i[30:23] == 8'hFF) && (b_i[22:0] == 23'd0);
    a_nan  = (a_i[30:23] == 8'hFF) && (a_i[22:0] != 23'd0);
    b_nan  = (b_i[30:23] == 8'hFF) && (b_i[22:0] != 23'd0);
    a_snan = a_nan && !a_i[22];
    b_snan = b_nan && !b_i[22];

    sa_d.sign    = a_i[31] ^ b_i[31];
    sa_d.invalid = a_snan || b_snan || (a_inf && b_zero) || (a_zero && b_inf);
    if (a_nan || b_nan || (a_inf && b_zero) || (a_zero && b_inf)) sa_d.cls = fga_pkg::ClsNan;
    else if (a_inf || b_inf)                                       sa_d.cls = fga_pkg::ClsInf;
    else if (a_zero || b_zero)                                     sa_d.cls = fga_pkg::ClsZero;
    else                                                           sa_d.cls = fga_pkg::ClsFinite;
    sa_d.both_sub = a_sub && b_sub;
    sa_d.x_lz     = x_lz;
    sa_d.x_man    = x_man;
    if (b_sub) begin
      sa_d.x_exp = 8'd1;
      sa_d.y_exp = a_sub ? 8'd1 : a_i[30:23];
      sa_d.y_man = {|a_i[30:23], a_i[22:0]};
    end else begin
      sa_d.x_exp = a_sub ? 8'd1 : a_i[30:23];
      sa_d.y_exp = b_i[30:23];
      sa_d.y_man = {1'b1, b_i[22:0]};
    end
    sa_d.tag = tag_i;
  end

  fga_pipe_stage #(.Width($bits(sa_d)), .Present(fga_pkg::cut_present(Depth, 2))) u_cut2 (
    .clk_i(clk_i), .rst_ni(rst_ni), .en_i(en_i),
    .valid_i(in_valid_i), .data_i(sa_d), .valid_o(sa_valid), .data_o(sa_q)
  );

  // ---------------------------------------------------------------------------
  // Stage B: normalize, the 24x24 product (two DSP48E1 slices), the result exponent
  // ---------------------------------------------------------------------------
  typedef struct packed {
    logic                sign;
    logic [1:0]          cls;  // fga_pkg::fp_class_e
    logic                invalid;
    logic signed [9:0]   exp;    // biased exponent of product/2^46
    logic signed [9:0]   exp1;   // exp + 1, for a product in [2, 4)
    logic [47:0]         product;
    logic [TagWidth-1:0] tag;
  } stage_b_t;

  stage_b_t    sb_d, sb_q;
  logic        sb_valid;
  logic [23:0] x_norm;  // leading one at bit 23

  assign x_norm = sa_q.x_man << sa_q.x_lz;

  always_comb begin
    sb_d.sign    = sa_q.sign;
    sb_d.cls     = sa_q.cls;
    sb_d.invalid = sa_q.invalid;
    // Operands widened by hand: the product of two struct fields is not context-sized
    // by Verilator 5.006 when the target is a struct field.
    sb_d.product = {24'd0, x_norm} * {24'd0, sa_q.y_man};
    sb_d.exp     = $signed({2'd0, sa_q.x_exp}) + $signed({2'd0, sa_q.y_exp})
                 - $signed({5'd0, sa_q.x_lz}) - 10'sd127;
    sb_d.exp1    = $signed({2'd0, sa_q.x_exp}) + $signed({2'd0, sa_q.y_exp})
                 - $signed({5'd0, sa_q.x_lz}) - 10'sd126;
    if (sa_q.both_sub) begin
      // Far below the smallest subnormal: rounding gives zero, underflow, inexact.
      sb_d.exp  = -10'sd200;
      sb_d.exp1 = -10'sd200;
    end
    sb_d.tag = sa_q.tag;
  end

  fga_pipe_stage #(.Width($bits(sb_d)), .Present(fga_pkg::cut_present(Depth, 0))) u_cut0 (
    .clk_i(clk_i), .rst_ni(rst_ni), .en_i(en_i),
    .valid_i(sa_valid), .data_i(sb_d), .valid_o(sb_valid), .data_o(sb_q)
  );

  // ---------------------------------------------------------------------------
  // Stage C: one-bit normalization and the rounding decision
  // ---------------------------------------------------------------------------
  typedef struct packed {
    logic [1:0]           cls;  // fga_pkg::fp_class_e
    logic                 sign;
    logic                 invalid;
    logic [fga_pkg::ROUND_PREP_BITS-1:0] prep;
    logic [TagWidth-1:0]  tag;
  } stage_c_t;

  stage_c_t sc_d, sc_q;
  logic     sc_valid;
  logic signed [9:0] round_exp;
  logic [26:0] round_man;
  logic        round_sticky;
  fga_pkg::round_prep_t prep;

  always_comb begin
    // Both significands are in [1, 2): the product is in [1, 4) (unless both operands
    // were subnormal, where the exponent alone decides).
    if (sb_q.product[47]) begin
      round_exp    = sb_q.exp1;
      round_man    = sb_q.product[47:21];
      round_sticky = |sb_q.product[20:0];
    end else begin
      round_exp    = sb_q.exp;
      round_man    = sb_q.product[46:20];
      round_sticky = |sb_q.product[19:0];
    end
  end

  fga_fp_round_prep u_round_prep (
    .sign_i  (sb_q.sign),
    .exp_i   (round_exp),
    .mant_i  (round_man),
    .sticky_i(round_sticky),
    .prep_o  (prep)
  );

  always_comb begin
    sc_d.prep    = prep;
    sc_d.cls     = sb_q.cls;
    sc_d.sign    = sb_q.sign;
    sc_d.invalid = sb_q.invalid;
    sc_d.tag     = sb_q.tag;
  end

  fga_pipe_stage #(.Width($bits(sc_d)), .Present(fga_pkg::cut_present(Depth, 3))) u_cut3 (
    .clk_i(clk_i), .rst_ni(rst_ni), .en_i(en_i),
    .valid_i(sb_valid), .data_i(sc_d), .valid_o(sc_valid), .data_o(sc_q)
  );

  // ---------------------------------------------------------------------------
  // Stage D: apply the rounding and the special values, output register
  // ---------------------------------------------------------------------------
  typedef struct packed {
    logic [31:0]         result;
    logic [fga_pkg::FP_STATUS_BITS-1:0] status;
    logic [TagWidth-1:0] tag;
  } stage_d_t;

  stage_d_t            sd_d, sd_q;
  logic [31:0]         rounded;
  fga_pkg::fp_status_t rounded_status;
  fga_pkg::fp_status_t special_status;
  fga_pkg::round_prep_t prep_q;

  assign prep_q = sc_q.prep;

  always_comb begin
    special_status    = '0;
    special_status.nv = sc_q.invalid;
  end

  fga_fp_round_pack u_round_pack (
    .prep_i   (prep_q),
    .cls_i    (sc_q.cls),
    .sign_i   (sc_q.sign),
    .special_i(special_status),
    .result_o (rounded),
    .status_o (rounded_status)
  );

  always_comb begin
    sd_d.result = rounded;
    sd_d.status = rounded_status;
    sd_d.tag    = sc_q.tag;
  end

  fga_pipe_stage #(.Width($bits(sd_d)), .Present(fga_pkg::cut_present(Depth, 1))) u_cut1 (
    .clk_i(clk_i), .rst_ni(rst_ni), .en_i(en_i),
    .valid_i(sc_valid), .data_i(sd_d), .valid_o(out_valid_o), .data_o(sd_q)
  );

  assign result_o = sd_q.result;
  assign status_o = sd_q.status;
  assign tag_o    = sd_q.tag;

endmodule
