// fga_fp_sqrt: IEEE-754 binary32 square root, round to nearest even, fully pipelined.
//
// The operand is normalized to x * 4^k with x in [1/4, 1) (a subnormal one by shifting
// whole bit pairs, so that the exponent stays even), and the root is sqrt(x) * 2^k with
// sqrt(x) in [1/2, 1). A radix-2 SRT digit recurrence on a carry-save remainder
// (fga_sqrt_step, one digit per iteration) gives 25 root bits, 24 kept and a guard bit;
// the remainder's sign corrects the last digit and its zero test gives the sticky bit.
// The result is never subnormal (exponent field 52..190), never overflows, and exact
// ties cannot occur (a 25-bit root with a one in its last bit squares to 50 bits).
//
// Latency Depth cycles (default 15), initiation interval 1. At the default depth no
// register-to-register path has more than 7 LUT/CARRY4 levels (Yosys 0.23 synth_xilinx
// -nowidelut, as synth/synth.sh measures).
//
// Results as x86 SSE sqrtss with exceptions masked: sqrt(-0) = -0, sqrt(+inf) = +inf,
// a negative non-zero operand (-inf included) is invalid, a signaling NaN raises
// invalid and a quiet NaN does not; every NaN result is 0x7FC00000; inexact when the
// remainder is not zero.
//
// Cut points, filled by Depth in this priority order (fga_pkg::cut_present):
//   cut  0: the output register, after rounding and the special values
//   cut  1: after the recurrence (digit 25), before the remainder's sign and zero test
//   cut  2: after the rounding decision, before the 31-bit increment
//   cut  3: after digit 13
//   cut  4: after input normalization and digit 1
//   cuts 5..6: after digits 7 and 19
//   cuts 7..10: after digits 5, 11, 17, 23
//   cuts 11..14: after digits 3, 9, 15, 21
// At Depth 15 every cut holds a register: normalization with the first digit, twelve
// stages of two digits, the remainder test with the rounding decision, and the increment
// with the special values. The default Depth of 12 drops cuts 12..14 (after digits 9, 15
// and 21): its longest path between registers is 10 logic levels (Yosys, xc7; 7 at 15).
// The operand is not registered on entry; the result leaves from the output register.
module fga_fp_sqrt #(
  parameter int unsigned Depth    = 12,
  parameter int unsigned TagWidth = 1
) (
  input  logic                clk_i,
  input  logic                rst_ni,
  input  logic                en_i,
  input  logic                in_valid_i,
  input  logic [31:0]         a_i,
  input  logic [TagWidth-1:0] tag_i,
  output logic                out_valid_o,
  output logic [31:0]         result_o,
  output fga_pkg::fp_status_t status_o,
  output logic [TagWidth-1:0] tag_o
);

  localparam int unsigned NumCuts   = 15;
  localparam int unsigned NumIter   = 25;  // root bits: 24 kept and a guard bit
  localparam int unsigned FracBits  = 25;  // fraction bits of radicand, remainder and root
  localparam int unsigned RemWidth  = FracBits + 3;
  localparam int unsigned RootWidth = FracBits + 1;

  if (Depth < 1 || Depth > NumCuts) begin : g_depth_check
    $error("fga_fp_sqrt supports Depth 1..%0d, got %0d", NumCuts, Depth);
  end
  // sum_is_negative's tree has 32 leaves.
  if (RemWidth > 33) begin : g_width_check
    $error("RemWidth %0d too wide for the sign tree", RemWidth);
  end

  // Priority of the register after iteration j (digit j+1); only every other iteration
  // ends at a cut point, the others return NumCuts, which no Depth reaches.
  function automatic int unsigned iter_cut(input int unsigned j);
    unique case (j)
      24:      iter_cut = 1;
      12:      iter_cut = 3;
      0:       iter_cut = 4;
      6:       iter_cut = 5;
      18:      iter_cut = 6;
      4:       iter_cut = 7;
      10:      iter_cut = 8;
      16:      iter_cut = 9;
      22:      iter_cut = 10;
      2:       iter_cut = 11;
      8:       iter_cut = 12;
      14:      iter_cut = 13;
      20:      iter_cut = 14;
      default: iter_cut = NumCuts;
    endcase
  endfunction

  // a + b == 0 modulo 2^RemWidth without a carry chain: in a zero sum the carry into each
  // bit equals a ^ b there, and the carry out of each bit is then a | b.
  function automatic logic sum_is_zero(input logic [RemWidth-1:0] a,
                                       input logic [RemWidth-1:0] b);
    logic [RemWidth-1:0] carries;
    carries     = {(a[RemWidth-2:0] | b[RemWidth-2:0]), 1'b0};
    sum_is_zero = ((a ^ b) == carries);
  endfunction

  // Sign of a + b modulo 2^RemWidth: a balanced carry-lookahead tree in plain gates, so
  // that synthesis maps it onto a few LUT levels instead of a seven-CARRY4 chain. Each
  // level has its own vector (no in-place updates, which both tools get wrong in trees).
  // The propagate of the lowest group is never needed: synthesis drops it.
  /* verilator lint_off UNUSEDSIGNAL */
  function automatic logic sum_is_negative(input logic [RemWidth-1:0] a,
                                           input logic [RemWidth-1:0] b);
    logic [31:0] gen0, prop0;
    logic [15:0] gen1, prop1;
    logic [7:0]  gen2, prop2;
    logic [3:0]  gen3, prop3;
    logic [1:0]  gen4, prop4;
    // Leaves: the bits below the sign; the padding above them propagates.
    gen0  = '0;
    prop0 = '1;
    for (int i = 0; i < RemWidth - 1; i++) begin
      gen0[i]  = a[i] & b[i];
      prop0[i] = a[i] ^ b[i];
    end
    // Pairwise merges of (generate, propagate): entry k of a level covers entries 2k
    // (lower) and 2k+1 (upper) of the level below.
    for (int k = 0; k < 16; k++) begin
      gen1[k]  = gen0[2*k+1] | (prop0[2*k+1] & gen0[2*k]);
      prop1[k] = prop0[2*k+1] & prop0[2*k];
    end
    for (int k = 0; k < 8; k++) begin
      gen2[k]  = gen1[2*k+1] | (prop1[2*k+1] & gen1[2*k]);
      prop2[k] = prop1[2*k+1] & prop1[2*k];
    end
    for (int k = 0; k < 4; k++) begin
      gen3[k]  = gen2[2*k+1] | (prop2[2*k+1] & gen2[2*k]);
      prop3[k] = prop2[2*k+1] & prop2[2*k];
    end
    for (int k = 0; k < 2; k++) begin
      gen4[k]  = gen3[2*k+1] | (prop3[2*k+1] & gen3[2*k]);
      prop4[k] = prop3[2*k+1] & prop3[2*k];
    end
    // The carry into the sign bit.
    sum_is_negative = a[RemWidth-1] ^ b[RemWidth-1] ^ (gen4[1] | (prop4[1] & gen4[0]));
  endfunction
  /* verilator lint_on UNUSEDSIGNAL */


  // What travels beside the recurrence.
  typedef struct packed {
    logic [1:0]          cls;  // fga_pkg::fp_class_e
    logic                invalid;
    logic                sign;      // of a zero result
    logic [7:0]          exp;       // biased exponent of the result, 52..190
    logic [TagWidth-1:0] tag;
  } side_t;

  // One recurrence stage's data.
  typedef struct packed {
    logic [RemWidth-1:0]  rem_sum;
    logic [RemWidth-1:0]  rem_carry;
    logic [RootWidth-1:0] root;
    logic [RootWidth-1:0] root_m1;
    side_t                side;
  } rec_t;

  // The rounding decision with the class, before the increment.
  typedef struct packed {
    logic [1:0]           cls;  // fga_pkg::fp_class_e
    logic                 invalid;
    logic                 sign;
    logic [fga_pkg::ROUND_PREP_BITS-1:0] prep;  // fga_pkg::round_prep_t (Yosys 0.23)
    logic [TagWidth-1:0]  tag;
  } stage_r_t;

  // The packed result.
  typedef struct packed {
    logic [31:0]         result;
    logic [fga_pkg::FP_STATUS_BITS-1:0] status;  // fga_pkg::fp_status_t (Yosys 0.23)
    logic [TagWidth-1:0] tag;
  } stage_o_t;

  // Written out: Yosys 0.23 takes $bits of a signal, not of a type.
  localparam int unsigned SideWidth = 2 + 1 + 1 + 8 + TagWidth;
  localparam int unsigned RecWidth  = 2 * RemWidth + 2 * RootWidth + SideWidth;

  // ---------------------------------------------------------------------------
  // Input: classify, normalize, make the exponent even
  // ---------------------------------------------------------------------------
  logic        a_sign, a_exp_zero, a_exp_max, a_frac_zero;
  logic [23:0] a_man;
  logic        a_exp_odd;
  logic [8:0]  exp_norm;
  logic [FracBits-1:0] radicand_raw, radicand;
  logic [12:0] pair_nz;     // bit pairs of radicand_raw, the top pair at index 12
  // Whether pair m is the first non-zero one. A scalar reused in the loop, not a vector:
  // Yosys merges the top entry with pair_nz[12], and the vector that then feeds itself
  // is mis-evaluated by Verilator 5.006 in the netlist simulation.
  logic        pair_first;
  logic [7:0]  exp_sub;
  rec_t        rec_in;
  logic        unused_exp_lsb;

  assign a_sign      = a_i[31];
  assign a_exp_zero  = (a_i[30:23] == 8'd0);
  assign a_exp_max   = (a_i[30:23] == 8'hFF);
  assign a_frac_zero = (a_i[22:0] == 23'd0);
  assign a_man       = {!a_exp_zero, a_i[22:0]};
  assign a_exp_odd   = a_exp_zero || a_i[23];  // of e below

  // The operand is a_man * 2^(e - 150) with e = max(exponent field, 1), that is
  // (radicand_raw / 2^25) * 2^(2k) with k = floor((e - 125) / 2): an odd e puts a_man
  // at bits 23..0, an even e at bits 24..1. A normal operand then has x = radicand / 2^25
  // in [1/4, 1) already (a one in the top bit pair); a subnormal one is shifted left by
  // pairs of bits, 2t, which keeps the exponent even and lowers k by t.
  assign radicand_raw = a_exp_odd ? {1'b0, a_man} : {a_man, 1'b0};

  always_comb begin
    for (int k = 0; k < 12; k++) begin
      pair_nz[12-k] = radicand_raw[24-2*k] | radicand_raw[23-2*k];
    end
    pair_nz[0] = radicand_raw[0];
  end

  always_comb begin
    rec_in.side.tag     = tag_i;
    rec_in.side.sign    = a_sign;
    rec_in.side.invalid = 1'b0;
    if (a_exp_max && !a_frac_zero) begin
      rec_in.side.cls     = fga_pkg::ClsNan;
      rec_in.side.invalid = !a_i[22];  // signaling NaN
    end else if (a_exp_zero && a_frac_zero) begin
      rec_in.side.cls     = fga_pkg::ClsZero;
    end else if (a_sign) begin
      rec_in.side.cls     = fga_pkg::ClsNan;
      rec_in.side.invalid = 1'b1;
    end else if (a_exp_max) begin
      rec_in.side.cls     = fga_pkg::ClsInf;
    end else begin
      rec_in.side.cls     = fga_pkg::ClsFinite;
    end

    // Normalization by a one-hot select of the first non-zero pair m (t = 12 - m): each
    // radicand bit and each exponent bit is an AND-OR over 13 pairs. A leading-zero
    // count (fga_lzc) followed by a shifter and an adder would be twice as deep.
    radicand = '0;
    exp_sub  = '0;
    for (int m = 0; m < 13; m++) begin
      pair_first = pair_nz[m] && !(|(pair_nz >> (m + 1)));
      radicand = radicand | ({FracBits{pair_first}} & (radicand_raw << (24 - 2 * m)));
      exp_sub  = exp_sub | ({8{pair_first}} & 8'(52 + m));
    end

    // The root is sqrt(x) * 2^(k - t) with sqrt(x) in [1/2, 1): as a significand in [1, 2)
    // its biased exponent is k - t - 1 + 127 = floor((e + 127) / 2) - t, which is
    // floor((e + 127) / 2) for a normal operand (t = 0) and 64 - t = 52 + m (52..63)
    // for a subnormal one (e = 1).
    exp_norm = {1'b0, a_i[30:23]} + 9'd127;
    if (a_exp_zero) rec_in.side.exp = exp_sub;
    else            rec_in.side.exp = exp_norm[8:1];

    // w0 = x - 1 (x < 1, so the integer bits are all ones); S0 = 1, S0 - 1 = 0.
    rec_in.rem_sum   = {3'b111, radicand};
    rec_in.rem_carry = '0;
    rec_in.root      = RootWidth'(1) << FracBits;
    rec_in.root_m1   = '0;
  end

  // The halving drops the sum's LSB.
  assign unused_exp_lsb = exp_norm[0];

  // ---------------------------------------------------------------------------
  // Digit recurrence: one digit per iteration, a cut point after every other one
  // ---------------------------------------------------------------------------
  logic [RecWidth-1:0] rec [NumIter+1];
  logic                rec_valid [NumIter+1];

  assign rec[0]       = rec_in;
  assign rec_valid[0] = in_valid_i;

  // Field offsets in a rec_t vector: Yosys 0.23 mis-resolves struct fields of signals
  // declared inside a generate block, so the loop slices plain vectors.
  localparam int unsigned RootM1Lo = SideWidth;
  localparam int unsigned RootLo   = RootM1Lo + RootWidth;
  localparam int unsigned CarryLo  = RootLo + RootWidth;
  localparam int unsigned SumLo    = CarryLo + RemWidth;

  for (genvar j = 0; j < NumIter; j++) begin : g_iter
    logic [RecWidth-1:0]  cur, nxt;
    logic [RemWidth-1:0]  rem_sum, rem_carry;
    logic [RootWidth-1:0] root, root_m1;

    assign cur = rec[j];

    fga_sqrt_step #(
      .Iter    (j),
      .FracBits(FracBits)
    ) u_step (
      .rem_sum_i  (cur[SumLo +: RemWidth]),
      .rem_carry_i(cur[CarryLo +: RemWidth]),
      .root_i     (cur[RootLo +: RootWidth]),
      .root_m1_i  (cur[RootM1Lo +: RootWidth]),
      .rem_sum_o  (rem_sum),
      .rem_carry_o(rem_carry),
      .root_o     (root),
      .root_m1_o  (root_m1)
    );

    assign nxt = {rem_sum, rem_carry, root, root_m1, cur[SideWidth-1:0]};

    fga_pipe_stage #(
      .Width  (RecWidth),
      .Present(fga_pkg::cut_present(Depth, iter_cut(j)))
    ) u_cut (
      .clk_i  (clk_i),
      .rst_ni (rst_ni),
      .en_i   (en_i),
      .valid_i(rec_valid[j]),
      .data_i (nxt),
      .valid_o(rec_valid[j+1]),
      .data_o (rec[j+1])
    );
  end

  // ---------------------------------------------------------------------------
  // Remainder sign and zero test, last-digit correction, rounding decision
  // ---------------------------------------------------------------------------
  rec_t                 fin;
  side_t                fin_side;
  logic                 rem_neg, rem_zero, fixed_zero;
  logic [RemWidth-1:0]  fix_term, fix_sum, fix_carry;
  logic [FracBits-1:0]  root_trunc;
  logic                 sticky;
  fga_pkg::round_prep_t prep, prep_exp;
  stage_r_t             sr_d, sr_q;
  logic                 sr_valid;
  logic                 unused_root;

  assign fin      = rec[NumIter];
  assign fin_side = fin.side;

  always_comb begin
    rem_neg = sum_is_negative(fin.rem_sum, fin.rem_carry);
    // Non-negative w: S is the root truncated to 25 bits and w the scaled remainder.
    // Negative w: S is one ulp too big; S - u is the truncated root and the remainder of
    // S - u is w + 2(S - u) + u (scaled), zero when the root is exact.
    rem_zero   = sum_is_zero(fin.rem_sum, fin.rem_carry);
    fix_term   = {1'b0, fin.root_m1, 1'b1};
    fix_sum    = fin.rem_sum ^ fin.rem_carry ^ fix_term;
    fix_carry  = {((fin.rem_sum[RemWidth-2:0] & fin.rem_carry[RemWidth-2:0]) |
                   (fin.rem_sum[RemWidth-2:0] & fix_term[RemWidth-2:0]) |
                   (fin.rem_carry[RemWidth-2:0] & fix_term[RemWidth-2:0])), 1'b0};
    fixed_zero = sum_is_zero(fix_sum, fix_carry);

    root_trunc = rem_neg ? fin.root_m1[FracBits-1:0] : fin.root[FracBits-1:0];
    sticky     = rem_neg ? !fixed_zero : !rem_zero;
  end

  // The truncated root is below 1: the integer bit of root and root_m1 is not needed.
  assign unused_root = fin.root[FracBits] ^ fin.root_m1[FracBits];

  // The result exponent is always 52..190: for every such exponent round_prep shifts
  // nothing, flags neither overflow nor tininess and passes the exponent on as exp_field.
  // So it is handed a fixed in-range exponent, which lets synthesis drop its subnormal
  // shifter and sticky logic (they would sit behind the remainder's sign), and the real
  // exponent field goes into its result.
  fga_fp_round_prep u_round_prep (
    .sign_i  (1'b0),
    .exp_i   (10'sd127),
    .mant_i  ({root_trunc, 2'b00}),
    .sticky_i(sticky),
    .prep_o  (prep)
  );

  always_comb begin
    prep_exp           = prep;
    prep_exp.exp_field = fin_side.exp;

    sr_d.cls     = fin_side.cls;
    sr_d.invalid = fin_side.invalid;
    sr_d.sign    = fin_side.sign;
    sr_d.prep    = prep_exp;
    sr_d.tag     = fin_side.tag;

    // Checked out of reset only: before the first reset the valid bits are random.
    if (rst_ni && rec_valid[NumIter] && fin_side.cls == fga_pkg::ClsFinite) begin
      assert (fin_side.exp >= 8'd52 && fin_side.exp <= 8'd190);
    end
  end

  fga_pipe_stage #(.Width($bits(sr_d)), .Present(fga_pkg::cut_present(Depth, 2))) u_cut_round (
    .clk_i(clk_i), .rst_ni(rst_ni), .en_i(en_i),
    .valid_i(rec_valid[NumIter]), .data_i(sr_d), .valid_o(sr_valid), .data_o(sr_q)
  );

  // ---------------------------------------------------------------------------
  // Output: apply the rounding, special values, output register
  // ---------------------------------------------------------------------------
  stage_o_t            so_d, so_q;
  logic [31:0]         rounded;
  fga_pkg::fp_status_t rounded_status;
  fga_pkg::fp_status_t special_status;
  fga_pkg::round_prep_t prep_q;

  assign prep_q = sr_q.prep;

  always_comb begin
    special_status    = '0;
    special_status.nv = sr_q.invalid;
  end

  // Only +inf has class ClsInf (the root of -inf is a NaN), so the operand's sign
  // serves both the zero (sqrt(-0) = -0) and the infinity.
  fga_fp_round_pack u_round_pack (
    .prep_i   (prep_q),
    .cls_i    (sr_q.cls),
    .sign_i   (sr_q.sign),
    .special_i(special_status),
    .result_o (rounded),
    .status_o (rounded_status)
  );

  always_comb begin
    so_d.result = rounded;
    so_d.status = rounded_status;
    so_d.tag    = sr_q.tag;
  end

  fga_pipe_stage #(.Width($bits(so_d)), .Present(fga_pkg::cut_present(Depth, 0))) u_cut_out (
    .clk_i(clk_i), .rst_ni(rst_ni), .en_i(en_i),
    .valid_i(sr_valid), .data_i(so_d), .valid_o(out_valid_o), .data_o(so_q)
  );

  assign result_o = so_q.result;
  assign status_o = so_q.status;
  assign tag_o    = so_q.tag;

endmodule
