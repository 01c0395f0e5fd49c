// fga_fp_add: IEEE-754 binary32 addition and subtraction (a + b, or a - b with sub_i),
// round to nearest even, fully pipelined (initiation interval 1, latency Depth cycles).
//
// Datapath: decode and order the operands by magnitude -> align the smaller one (sticky
// for what falls off) -> add or subtract -> count leading zeros and normalize -> round
// (shared fga_fp_round_prep / fga_fp_round_pack) -> special values muxed over the result.
//
// Scale: an operand is m * 2^(e-150) with m = {hidden, frac} and e = max(exp field, 1),
// so a subnormal operand is an unnormalized one at exponent 1.
//
// The operands are ordered by magnitude before the alignment (exponents first, fractions
// at equal exponents), so the difference of the significands is never negative and needs
// no second adder or negation. Subnormal results of an addition are always exact; they
// leave normalization with an exponent below 1 and fga_fp_round_prep shifts them back.
module fga_fp_add #(
  parameter int unsigned Depth    = 4,  // register stages = latency in cycles, 1 .. 6
  parameter int unsigned TagWidth = 1
) (
  input  logic                clk_i,
  input  logic                rst_ni,
  input  logic                en_i,        // pipeline advances when high; low holds everything
  input  logic                in_valid_i,  // taken when in_valid_i && en_i
  input  logic [31:0]         a_i,
  input  logic [31:0]         b_i,
  input  logic                sub_i,       // result = a - b
  input  logic [TagWidth-1:0] tag_i,
  output logic                out_valid_o,
  output logic [31:0]         result_o,
  output fga_pkg::fp_status_t status_o,
  output logic [TagWidth-1:0] tag_o
);

  // ---------------------------------------------------------------------------
  // Pipeline cut points
  // ---------------------------------------------------------------------------
  // Priority of each cut (cut k holds a register when k < Depth), in datapath order:
  // decode | align | add | normalize | round decision | round apply | output.
  localparam int unsigned NUM_CUTS   = 6;
  // Longest path between registers (Yosys, xc7): 13 logic levels at the default Depth of 4,
  // 11 at 5, 8 at 6. Of the ten ways to place four cuts, {OUT, SUM, NORM, ALIGN} (or DEC
  // for ALIGN) is the shortest; the previous order's {OUT, SUM, PREP, ALIGN} had 16.
  localparam int unsigned CUT_DEC    = 5;  // after decode and the operand swap
  localparam int unsigned CUT_ALIGN  = 3;  // after the alignment shift
  localparam int unsigned CUT_SUM    = 1;  // after the adder: keeps the carry chain and the
                                           // normalize shift in different stages
  localparam int unsigned CUT_NORM   = 2;  // after the normalize shift
  localparam int unsigned CUT_PREP   = 4;  // after the rounding decision (before the +1 ulp)
  localparam int unsigned CUT_OUT    = 0;  // result register: outputs leave flip-flops

  // No %m: Verilator 5.006 rejects it at elaboration and drops the message; it names the
  // instance itself. Yosys 0.23 prints the text without substituting the numbers.
  if (Depth < 1 || Depth > NUM_CUTS) begin : g_depth_error
    $error("fga_fp_add: Depth = %0d is outside the supported range 1 .. %0d", Depth, NUM_CUTS);
  end

`ifdef FGA_MUTANTS
  // Bench-only fault injection (the rounding modules read the same plusarg).
  int unsigned mutant;
  initial begin
    if (!$value$plusargs("fga_mutant=%d", mutant)) mutant = fga_pkg::MUT_NONE;
  end
`endif

  // Special results, decided from the operands alone and carried to the output mux.
  typedef struct packed {
    logic nan;        // NaN result (canonical)
    logic nv;         // invalid: a signaling NaN operand or inf - inf
    logic inf;        // infinite result (when not NaN)
    logic inf_sign;
    logic zero_sign;  // sign of an exact zero sum: -0 only for (-0) + (-0) in RNE
  } special_t;

  typedef struct packed {
    logic        sign;        // sign of a non-zero result: that of the larger magnitude
    logic        eff_sub;     // the signs differ (after sub_i)
    logic [7:0]  exp_big;
    logic [23:0] man_big;
    logic [23:0] man_small;   // not yet aligned
    logic [7:0]  shift;       // exponent difference, >= 0
    special_t    spec;
  } dec_t;

  typedef struct packed {
    logic        sign;
    logic        eff_sub;
    logic [7:0]  exp_big;
    logic [23:0] man_big;
    logic [26:0] man_small;   // aligned: 24 bits, guard, round, one more
    logic        sticky;      // bits shifted out below man_small
    special_t    spec;
  } aln_t;

  typedef struct packed {
    logic        sign;
    logic [8:0]  exp_p1;      // exp_big + 1: exponent when the sum's bit 27 is set
    logic [27:0] sum;         // 2^(exp_big-153) * {sum, sticky/2}
    logic        sticky;
    special_t    spec;
  } sum_t;

  typedef struct packed {
    logic        sign;
    logic        zero;        // exact zero sum
    logic [9:0]  exp;         // biased, two's complement, -27 .. 256
    logic [26:0] mant;
    logic        sticky;
    special_t    spec;
  } nrm_t;

  // Package types are kept out of these structs (Yosys 0.23 does not resolve them there).
  typedef struct packed {
    logic                                zero;
    logic [fga_pkg::ROUND_PREP_BITS-1:0] prep;  // fga_pkg::round_prep_t
    special_t                            spec;
  } rnd_t;

  typedef struct packed {
    logic [31:0] result;
    logic [4:0]  status;  // fga_pkg::fp_status_t
  } out_t;

  // Stage signals: <stage>_d feeds a cut, <stage>_q leaves it (a wire when the cut is absent).
  dec_t dec_d, dec_q;
  aln_t aln_d, aln_q;
  sum_t sum_d, sum_q;
  nrm_t nrm_d, nrm_q;
  rnd_t rnd_d, rnd_q;
  out_t out_d, out_q;

  logic                dec_valid, aln_valid, sum_valid, nrm_valid, rnd_valid;
  logic [TagWidth-1:0] dec_tag, aln_tag, sum_tag, nrm_tag, rnd_tag;

  // ---------------------------------------------------------------------------
  // Decode: classify, significands, order by magnitude
  // ---------------------------------------------------------------------------
  logic [7:0]  exp_a, exp_b;
  logic [22:0] frac_a, frac_b;
  logic        a_exp_zero, b_exp_zero, a_exp_max, b_exp_max;
  logic        a_frac_zero, b_frac_zero;
  logic        a_nan, b_nan, a_snan, b_snan, a_inf, b_inf, inf_minus_inf;
  logic [7:0]  exp_a_eff, exp_b_eff, diff_ab, diff_ba;
  logic [23:0] man_a, man_b;
  logic        sign_a, sign_b;
  logic        exp_lt, exp_eq, frac_lt, swap;

  always_comb begin
    exp_a  = a_i[30:23];
    exp_b  = b_i[30:23];
    frac_a = a_i[22:0];
    frac_b = b_i[22:0];

    a_exp_zero  = (exp_a == 8'd0);
    b_exp_zero  = (exp_b == 8'd0);
    a_exp_max   = (exp_a == 8'hFF);
    b_exp_max   = (exp_b == 8'hFF);
    a_frac_zero = (frac_a == 23'd0);
    b_frac_zero = (frac_b == 23'd0);
    a_nan       = a_exp_max & !a_frac_zero;
    b_nan       = b_exp_max & !b_frac_zero;
    a_snan      = a_nan & !frac_a[22];
    b_snan      = b_nan & !frac_b[22];
    a_inf       = a_exp_max & a_frac_zero;
    b_inf       = b_exp_max & b_frac_zero;

    sign_a    = a_i[31];
    sign_b    = b_i[31] ^ sub_i;
    exp_a_eff = {exp_a[7:1], exp_a[0] | a_exp_zero};
    exp_b_eff = {exp_b[7:1], exp_b[0] | b_exp_zero};
    man_a     = {!a_exp_zero, frac_a};
    man_b     = {!b_exp_zero, frac_b};
    diff_ab   = exp_a_eff - exp_b_eff;
    diff_ba   = exp_b_eff - exp_a_eff;

    // |a| < |b| from the encodings, in pieces that run in parallel with the differences
    // (shorter carry chains than one 31-bit compare).
    exp_lt  = (exp_a < exp_b);
    exp_eq  = (exp_a == exp_b);
    frac_lt = (frac_a < frac_b);
    swap    = exp_lt | (exp_eq & frac_lt);

    dec_d.sign      = swap ? sign_b : sign_a;
    dec_d.eff_sub   = sign_a ^ sign_b;
    dec_d.exp_big   = swap ? exp_b_eff : exp_a_eff;
    dec_d.man_big   = swap ? man_b : man_a;
    dec_d.man_small = swap ? man_a : man_b;
    dec_d.shift     = swap ? diff_ba : diff_ab;

    inf_minus_inf        = a_inf & b_inf & (sign_a ^ sign_b);
    dec_d.spec.nan       = a_nan | b_nan | inf_minus_inf;
    dec_d.spec.nv        = a_snan | b_snan | inf_minus_inf;
    dec_d.spec.inf       = a_inf | b_inf;
    dec_d.spec.inf_sign  = a_inf ? sign_a : sign_b;
    dec_d.spec.zero_sign = sign_a & sign_b;
  end

  fga_pipe_stage #(
    .Width   (TagWidth + $bits(dec_d)),
    .Present (fga_pkg::cut_present(Depth, CUT_DEC))
  ) u_cut_dec (
    .clk_i   (clk_i),
    .rst_ni  (rst_ni),
    .en_i    (en_i),
    .valid_i (in_valid_i),
    .data_i  ({tag_i, dec_d}),
    .valid_o (dec_valid),
    .data_o  ({dec_tag, dec_q})
  );

  // ---------------------------------------------------------------------------
  // Align: the smaller magnitude shifts right by the exponent difference
  // ---------------------------------------------------------------------------
  // The sticky bit ORs what each power-of-two step of the shift drops (cheaper and
  // shallower than masking all 27 bits); 32 or more drops everything.
  logic [26:0] small_ext;
  logic [14:0] step16;  // low bits of small_ext after the 16 step (if taken)
  logic [6:0]  step8;   // ... after the 8 step
  logic [2:0]  step4;   // ... after the 4 step
  logic [4:0]  dropped;
  logic        shift_far;

  always_comb begin
    small_ext = {dec_q.man_small, 3'b000};
    shift_far = (dec_q.shift[7:5] != 3'd0);

    aln_d.man_small = shift_far ? 27'd0 : (small_ext >> dec_q.shift[4:0]);

    step16     = 15'(dec_q.shift[4] ? (small_ext >> 16) : small_ext);
    step8      = 7'(dec_q.shift[3] ? (step16 >> 8) : step16);
    step4      = 3'(dec_q.shift[2] ? (step8 >> 4) : step8);
    dropped[4] = dec_q.shift[4] & (|small_ext[15:0]);
    dropped[3] = dec_q.shift[3] & (|step16[7:0]);
    dropped[2] = dec_q.shift[2] & (|step8[3:0]);
    dropped[1] = dec_q.shift[1] & (|step4[1:0]);
    dropped[0] = dec_q.shift[0] & (dec_q.shift[1] ? step4[2] : step4[0]);
    aln_d.sticky = shift_far ? (|small_ext) : (|dropped);
`ifdef FGA_MUTANTS
    if (mutant == fga_pkg::MUT_DROP_STICKY) aln_d.sticky = 1'b0;
`endif

    aln_d.sign    = dec_q.sign;
    aln_d.eff_sub = dec_q.eff_sub;
    aln_d.exp_big = dec_q.exp_big;
    aln_d.man_big = dec_q.man_big;
    aln_d.spec    = dec_q.spec;
  end

  fga_pipe_stage #(
    .Width   (TagWidth + $bits(aln_d)),
    .Present (fga_pkg::cut_present(Depth, CUT_ALIGN))
  ) u_cut_align (
    .clk_i   (clk_i),
    .rst_ni  (rst_ni),
    .en_i    (en_i),
    .valid_i (dec_valid),
    .data_i  ({dec_tag, aln_d}),
    .valid_o (aln_valid),
    .data_o  ({aln_tag, aln_q})
  );

  // ---------------------------------------------------------------------------
  // Add or subtract the significands
  // ---------------------------------------------------------------------------
  // The sticky bit sits half a position below man_small[0]. Adding, it passes through.
  // Subtracting, x - (y + tail) = x + ~y + 1 - tail: bit -1 of the result is the sticky
  // bit, and the +1 carry into bit 0 only survives when nothing was shifted out. The
  // result is never negative: x = man_big is the larger magnitude.
  logic [27:0] op_y_ext;
  logic        carry_in;

  always_comb begin
    // Subtracting, {1, ~y} makes bit 27 of the sum 0 (x - y < 2^27).
    op_y_ext = aln_q.eff_sub ? {1'b1, ~aln_q.man_small} : {1'b0, aln_q.man_small};
    carry_in = aln_q.eff_sub & !aln_q.sticky;

    sum_d.sum    = {1'b0, aln_q.man_big, 3'b000} + op_y_ext + {27'd0, carry_in};
    sum_d.sticky = aln_q.sticky;
    sum_d.exp_p1 = {1'b0, aln_q.exp_big} + 9'd1;
    sum_d.sign   = aln_q.sign;
    sum_d.spec   = aln_q.spec;
  end

  fga_pipe_stage #(
    .Width   (TagWidth + $bits(sum_d)),
    .Present (fga_pkg::cut_present(Depth, CUT_SUM))
  ) u_cut_sum (
    .clk_i   (clk_i),
    .rst_ni  (rst_ni),
    .en_i    (en_i),
    .valid_i (aln_valid),
    .data_i  ({aln_tag, sum_d}),
    .valid_o (sum_valid),
    .data_o  ({sum_tag, sum_q})
  );

  // ---------------------------------------------------------------------------
  // Normalize: leading one of {sum, sticky} to bit 28 (mant's bit 26)
  // ---------------------------------------------------------------------------
  // Only a subtraction at exponent distance 0 or 1 cancels more than one bit, and then
  // nothing was shifted out, so the zeros shifted in are exact.
  logic [28:0] wide;
  logic [28:0] wide_norm;
  logic [4:0]  lead_zeros;
  logic        wide_zero;

  assign wide = {sum_q.sum, sum_q.sticky};

  fga_lzc #(
    .Width (29)
  ) u_lzc (
    .in_i    (wide),
    .cnt_o   (lead_zeros),
    .empty_o (wide_zero)
  );

  always_comb begin
    wide_norm = wide << lead_zeros;

    nrm_d.sign   = sum_q.sign;
    nrm_d.zero   = wide_zero;
    nrm_d.exp    = {1'b0, sum_q.exp_p1} - {5'd0, lead_zeros};
    nrm_d.mant   = wide_norm[28:2];
    nrm_d.sticky = |wide_norm[1:0];
    nrm_d.spec   = sum_q.spec;
  end

  fga_pipe_stage #(
    .Width   (TagWidth + $bits(nrm_d)),
    .Present (fga_pkg::cut_present(Depth, CUT_NORM))
  ) u_cut_norm (
    .clk_i   (clk_i),
    .rst_ni  (rst_ni),
    .en_i    (en_i),
    .valid_i (sum_valid),
    .data_i  ({sum_tag, nrm_d}),
    .valid_o (nrm_valid),
    .data_o  ({nrm_tag, nrm_q})
  );

  // ---------------------------------------------------------------------------
  // Round: decide
  // ---------------------------------------------------------------------------
  fga_pkg::round_prep_t prep_d, prep_q;

  fga_fp_round_prep u_round_prep (
    .sign_i   (nrm_q.sign),
    .exp_i    ($signed(nrm_q.exp)),
    .mant_i   (nrm_q.mant),
    .sticky_i (nrm_q.sticky),
    .prep_o   (prep_d)
  );

  assign rnd_d.prep = prep_d;
  assign rnd_d.zero = nrm_q.zero;
  assign rnd_d.spec = nrm_q.spec;

  fga_pipe_stage #(
    .Width   (TagWidth + $bits(rnd_d)),
    .Present (fga_pkg::cut_present(Depth, CUT_PREP))
  ) u_cut_prep (
    .clk_i   (clk_i),
    .rst_ni  (rst_ni),
    .en_i    (en_i),
    .valid_i (nrm_valid),
    .data_i  ({nrm_tag, rnd_d}),
    .valid_o (rnd_valid),
    .data_o  ({rnd_tag, rnd_q})
  );

  // ---------------------------------------------------------------------------
  // Round: apply, then special values over the rounded result
  // ---------------------------------------------------------------------------
  assign prep_q = rnd_q.prep;

  // Priority NaN, infinity, exact zero; the shared stage puts the special result over
  // the rounded one.
  logic [1:0]          cls;
  logic                special_sign;
  fga_pkg::fp_status_t special_status;
  logic [31:0]         result_d;
  fga_pkg::fp_status_t status_d;

  always_comb begin
    cls               = fga_pkg::ClsFinite;
    special_sign      = rnd_q.spec.zero_sign;
    special_status    = '0;
    special_status.nv = rnd_q.spec.nv;
    if (rnd_q.zero) cls = fga_pkg::ClsZero;
    if (rnd_q.spec.inf) begin
      cls          = fga_pkg::ClsInf;
      special_sign = rnd_q.spec.inf_sign;
    end
    if (rnd_q.spec.nan) cls = fga_pkg::ClsNan;
  end

  fga_fp_round_pack u_round_pack (
    .prep_i   (prep_q),
    .cls_i    (cls),
    .sign_i   (special_sign),
    .special_i(special_status),
    .result_o (result_d),
    .status_o (status_d)
  );

  always_comb begin
    out_d.result = result_d;
    out_d.status = status_d;
  end

  // ---------------------------------------------------------------------------
  // Output stage
  // ---------------------------------------------------------------------------
  fga_pipe_stage #(
    .Width   (TagWidth + $bits(out_d)),
    .Present (fga_pkg::cut_present(Depth, CUT_OUT))
  ) u_cut_out (
    .clk_i   (clk_i),
    .rst_ni  (rst_ni),
    .en_i    (en_i),
    .valid_i (rnd_valid),
    .data_i  ({rnd_tag, out_d}),
    .valid_o (out_valid_o),
    .data_o  ({tag_o, out_q})
  );

  assign result_o = out_q.result;
  assign status_o = out_q.status;

endmodule
