// fga_fp_mul: IEEE-754 binary32 multiply, round to nearest even, fully pipelined.
//
// Cut points (filled by Depth in this priority order, see fga_pkg::cut_present):
//   cut 0: after the 24x24 product (the DSP48E1 pair's output register)
//   cut 1: after rounding (the unit's output register)
//   cut 2: after the rounding decision, before the 31-bit increment
//   cut 3: after input normalization (the DSP48E1 input registers)
// Subnormal inputs are normalized before the multiplier, so the product's leading
// one is at bit 47 or 46 and only a one-bit normalization follows.
module fga_fp_mul #(
  parameter int unsigned Depth    = 4,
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
    $error("%m: fga_fp_mul supports Depth 1..%0d, got %0d", NumCuts, Depth);
  end

  // Result class decided from the operands alone; the rounded value is used for kFinite.
  typedef enum logic [1:0] {
    ClsFinite = 2'd0,
    ClsZero   = 2'd1,
    ClsInf    = 2'd2,
    ClsNan    = 2'd3
  } cls_e;

  // ---------------------------------------------------------------------------
  // Stage A: classify and normalize the operands
  // ---------------------------------------------------------------------------
  logic        a_zero, b_zero, a_inf, b_inf, a_nan, b_nan, a_snan, b_snan;
  logic [23:0] a_man, b_man, a_norm, b_norm;
  logic [4:0]  a_lz, b_lz;
  logic signed [9:0] a_exp, b_exp;

  // A zero significand is classified from the encoding, so empty_o is not needed.
  /* verilator lint_off PINCONNECTEMPTY */
  fga_lzc #(.Width(24)) u_lzc_a (.in_i(a_man), .cnt_o(a_lz), .empty_o());
  fga_lzc #(.Width(24)) u_lzc_b (.in_i(b_man), .cnt_o(b_lz), .empty_o());
  /* verilator lint_on PINCONNECTEMPTY */

  typedef struct packed {
    logic                sign;
    cls_e                cls;
    logic                invalid;
    logic signed [9:0]   exp;   // biased exponent of a_norm*b_norm/2^46
    logic [23:0]         a_norm;
    logic [23:0]         b_norm;
    logic [TagWidth-1:0] tag;
  } stage_a_t;

  stage_a_t sa_d, sa_q;
  logic     sa_valid;

  // The significand with its hidden bit (zero for subnormals).
  assign a_man = {|a_i[30:23], a_i[22:0]};
  assign b_man = {|b_i[30:23], b_i[22:0]};

  always_comb begin
    a_zero = (a_i[30:0] == 31'd0);
    b_zero = (b_i[30:0] == 31'd0);
    a_inf  = (a_i[30:23] == 8'hFF) && (a_i[22:0] == 23'd0);
    b_inf  = (b_i[30:23] == 8'hFF) && (b_i[22:0] == 23'd0);
    a_nan  = (a_i[30:23] == 8'hFF) && (a_i[22:0] != 23'd0);
    b_nan  = (b_i[30:23] == 8'hFF) && (b_i[22:0] != 23'd0);
    a_snan = a_nan && !a_i[22];
    b_snan = b_nan && !b_i[22];

    // A subnormal's exponent is 1 - (leading zeros of its 24-bit significand).
    a_norm = a_man << a_lz;
    b_norm = b_man << b_lz;
    a_exp  = (a_i[30:23] == 8'd0) ? 10'sd1 - $signed({5'd0, a_lz}) : $signed({2'd0, a_i[30:23]});
    b_exp  = (b_i[30:23] == 8'd0) ? 10'sd1 - $signed({5'd0, b_lz}) : $signed({2'd0, b_i[30:23]});

    sa_d.sign    = a_i[31] ^ b_i[31];
    sa_d.invalid = a_snan || b_snan || (a_inf && b_zero) || (a_zero && b_inf);
    if (a_nan || b_nan || (a_inf && b_zero) || (a_zero && b_inf)) sa_d.cls = ClsNan;
    else if (a_inf || b_inf)                                       sa_d.cls = ClsInf;
    else if (a_zero || b_zero)                                     sa_d.cls = ClsZero;
    else                                                           sa_d.cls = ClsFinite;
    sa_d.exp    = a_exp + b_exp - 10'sd127;
    sa_d.a_norm = a_norm;
    sa_d.b_norm = b_norm;
    sa_d.tag    = tag_i;
  end

  fga_pipe_stage #(.Width($bits(sa_d)), .Present(fga_pkg::cut_present(Depth, 3))) u_cut3 (
    .clk_i(clk_i), .rst_ni(rst_ni), .en_i(en_i),
    .valid_i(in_valid_i), .data_i(sa_d), .valid_o(sa_valid), .data_o(sa_q)
  );

  // ---------------------------------------------------------------------------
  // Stage B: the 24x24 product (two DSP48E1 slices)
  // ---------------------------------------------------------------------------
  typedef struct packed {
    logic                sign;
    cls_e                cls;
    logic                invalid;
    logic signed [9:0]   exp;
    logic [47:0]         product;
    logic [TagWidth-1:0] tag;
  } stage_b_t;

  stage_b_t sb_d, sb_q;
  logic     sb_valid;

  always_comb begin
    sb_d.sign    = sa_q.sign;
    sb_d.cls     = sa_q.cls;
    sb_d.invalid = sa_q.invalid;
    sb_d.exp     = sa_q.exp;
    // Operands widened by hand: the product of two struct fields is not context-sized
    // by Verilator 5.006 when the target is a struct field.
    sb_d.product = {24'd0, sa_q.a_norm} * {24'd0, sa_q.b_norm};
    sb_d.tag     = sa_q.tag;
  end

  fga_pipe_stage #(.Width($bits(sb_d)), .Present(fga_pkg::cut_present(Depth, 0))) u_cut0 (
    .clk_i(clk_i), .rst_ni(rst_ni), .en_i(en_i),
    .valid_i(sa_valid), .data_i(sb_d), .valid_o(sb_valid), .data_o(sb_q)
  );

  // ---------------------------------------------------------------------------
  // Stage C: one-bit normalization and the rounding decision
  // ---------------------------------------------------------------------------
  typedef struct packed {
    cls_e                 cls;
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
    // Both significands are in [1, 2): the product is in [1, 4).
    if (sb_q.product[47]) begin
      round_exp    = sb_q.exp + 10'sd1;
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

  fga_pipe_stage #(.Width($bits(sc_d)), .Present(fga_pkg::cut_present(Depth, 2))) u_cut2 (
    .clk_i(clk_i), .rst_ni(rst_ni), .en_i(en_i),
    .valid_i(sb_valid), .data_i(sc_d), .valid_o(sc_valid), .data_o(sc_q)
  );

  // ---------------------------------------------------------------------------
  // Stage D: apply the rounding, special values, output register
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

  fga_fp_round_pack u_round_pack (
    .prep_i  (prep_q),
    .result_o(rounded),
    .status_o(rounded_status)
  );

  always_comb begin
    sd_d.tag          = sc_q.tag;
    special_status    = '0;
    special_status.nv = sc_q.invalid;
    sd_d.status       = special_status;
    unique case (sc_q.cls)
      ClsNan:  sd_d.result = fga_pkg::CANONICAL_NAN;
      ClsInf:  sd_d.result = {sc_q.sign, 8'hFF, 23'd0};
      ClsZero: sd_d.result = {sc_q.sign, 31'd0};
      default: begin
        sd_d.result = rounded;
        sd_d.status = rounded_status;
      end
    endcase
  end

  fga_pipe_stage #(.Width($bits(sd_d)), .Present(fga_pkg::cut_present(Depth, 1))) u_cut1 (
    .clk_i(clk_i), .rst_ni(rst_ni), .en_i(en_i),
    .valid_i(sc_valid), .data_i(sd_d), .valid_o(out_valid_o), .data_o(sd_q)
  );

  assign result_o = sd_q.result;
  assign status_o = sd_q.status;
  assign tag_o    = sd_q.tag;

endmodule
