// fga_fp_div: IEEE-754 binary32 divide a / b, round to nearest even, fully pipelined.
//
// Datapath: both significands are normalized (subnormals by a leading-zero count), then
// a radix-2 SRT recurrence with a carry-save partial remainder produces 26 quotient
// digits in {-1, 0, 1}, converted on the fly into Q and Q - 1. The final remainder's sign
// picks one of them (the truncated quotient) and its zero test gives the sticky bit. The
// shared rounding (fga_fp_round_prep, fga_fp_round_pack) finishes. Zeros, infinities and
// NaNs are classified at the input and muxed over the rounded result at the output.
//
// Fixed point (26 bits, two's complement, modulo 4): bit 25 weighs -2, bit 24 weighs 1,
// bits 23..0 weigh 2^-1 .. 2^-24. With x = a_sig / 2^24 and d = b_sig / 2^24, both in
// [1/2, 1), the recurrence is w[j] = 2 w[j-1] - q[j] d with w[0] = x / 2 and |w[j]| <= d,
// so x / d = sum q[j] 2^(1-j) + w[26] 2^-25 / d, a value in (1/2, 2). w[26] = d never
// happens (by induction from w[1] < d); w[26] = -d does (exact quotients) and counts as a
// zero remainder after the correction.
//
// Digit selection (Ercegovac and Lang, radix 2, carry-save): y = the sum of the top four
// bits of 2 ws and 2 wc (units of 1/2); q = 1 if y >= 0, 0 if y = -1/2, -1 if y <= -1.
// The carry word's top bit is kept at 0 (folded into the sum word, which changes nothing
// modulo 4), so the selection is a function of 7 bits. The first digit is always 1
// (2 w[0] = x >= 1/2), so step 1 needs no selection and is folded into the input.
//
// Each of the 25 other steps is a selection then a carry-save subtraction (sub-steps 2k
// and 2k+1 for step k+2); a register may follow either. Cut points, filled by Depth in
// this priority order (see fga_pkg::cut_present):
//   cut 0:       after rounding (the unit's output register)
//   cut 1:       after the final remainder's sign and zero tests
//   cut 2:       after the rounding decision, before the 31-bit increment
//   cut 3:       after input normalization (and step 1)
//   cuts 4..13:  inside the recurrence after sub-steps 49, 24, 39, 14, 29, 4, 44, 19, 34, 9:
//                one every five sub-steps (two and a half steps)
//   cut 14:      between the leading-zero counts and the normalizing shifts
//   cuts 15..54: after every other sub-step, in order
// The default Depth of 12 takes cuts 0..11: latency 12 cycles, initiation interval 1; its
// longest path between registers is 12 logic levels (Yosys, xc7; 9 at Depth 14).
module fga_fp_div #(
  parameter int unsigned Depth    = 12,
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

  localparam int unsigned NumSteps = 26;                  // quotient digits
  localparam int unsigned NumSub   = 2 * (NumSteps - 1);  // sub-steps after the first digit
  localparam int unsigned NumCuts  = 5 + NumSub;
  // The exponent's last two corrections ride along with the recurrence, one adder each in
  // sub-steps that are register-to-register apart at the default depth.
  localparam int unsigned ExpLzSub = 5;   // adds the divisor's leading-zero count
  localparam int unsigned ExpGeSub = 10;  // subtracts 1 when x < d
  localparam int unsigned WW = 26;        // remainder width

  if (Depth < 1 || Depth > NumCuts) begin : g_depth_check
    $error("fga_fp_div supports Depth 1..%0d, got %0d", NumCuts, Depth);
  end

  // Cut number (priority) of the register after recurrence sub-step s.
  function automatic int unsigned rec_cut(input int unsigned s);
    if (s % 5 == 4) begin
      unique case (s / 5)
        9:       rec_cut = 4;
        4:       rec_cut = 5;
        7:       rec_cut = 6;
        2:       rec_cut = 7;
        5:       rec_cut = 8;
        0:       rec_cut = 9;
        8:       rec_cut = 10;
        3:       rec_cut = 11;
        6:       rec_cut = 12;
        default: rec_cut = 13;
      endcase
    end else begin
      rec_cut = 15 + s - s / 5;
    end
  endfunction


  // What passes through the recurrence unchanged.
  typedef struct packed {
    logic                sign;
    logic [1:0]          cls;  // fga_pkg::fp_class_e
    logic                invalid;
    logic                div_zero;
    logic [TagWidth-1:0] tag;
  } ctl_t;

  // The operands classified, with their leading-zero counts.
  typedef struct packed {
    ctl_t                ctl;
    logic signed [9:0]   exp;   // biased exponent of x / d before the leading-zero counts
    logic [23:0]         a_man;
    logic [23:0]         b_man;
    logic [4:0]          a_lz;
    logic [4:0]          b_lz;
  } lz_t;

  // The operands normalized, and the first digit.
  typedef struct packed {
    ctl_t                ctl;
    logic signed [9:0]   exp;
    logic [4:0]          a_lz;  // still to be applied to exp (off the critical path)
    logic [4:0]          b_lz;
    logic [23:0]         x;     // dividend significand, leading one at bit 23
    logic [23:0]         d;     // divisor significand, leading one at bit 23
    logic [WW-1:0]       ws;    // partial remainder w[1], sum word
    logic [WW-1:0]       wc;    // partial remainder w[1], carry word
  } in_t;

  // ---------------------------------------------------------------------------
  // Inputs: classify, count leading zeros
  // ---------------------------------------------------------------------------
  logic        a_zero, b_zero, a_inf, b_inf, a_nan, b_nan, a_snan, b_snan;
  logic [23:0] a_man, b_man;
  logic [4:0]  a_lz, b_lz;
  ctl_t        in_ctl;
  lz_t         lz_d, lz_q;
  logic        lz_valid;

  // A zero significand is a zero operand (a special case, whatever its count).
  fga_lzc #(.Width(24)) u_lzc_a (.in_i(a_man), .cnt_o(a_lz), .empty_o(a_zero));
  fga_lzc #(.Width(24)) u_lzc_b (.in_i(b_man), .cnt_o(b_lz), .empty_o(b_zero));

  assign a_man = {|a_i[30:23], a_i[22:0]};
  assign b_man = {|b_i[30:23], b_i[22:0]};

  always_comb begin
    a_inf  = (a_i[30:23] == 8'hFF) && (a_i[22:0] == 23'd0);
    b_inf  = (b_i[30:23] == 8'hFF) && (b_i[22:0] == 23'd0);
    a_nan  = (a_i[30:23] == 8'hFF) && (a_i[22:0] != 23'd0);
    b_nan  = (b_i[30:23] == 8'hFF) && (b_i[22:0] != 23'd0);
    a_snan = a_nan && !a_i[22];
    b_snan = b_nan && !b_i[22];

    in_ctl          = '0;
    in_ctl.sign     = a_i[31] ^ b_i[31];
    in_ctl.invalid  = a_snan || b_snan || (a_zero && b_zero) || (a_inf && b_inf);
    in_ctl.div_zero = b_zero && !a_zero && !a_inf && !a_nan;
    if (a_nan || b_nan || (a_zero && b_zero) || (a_inf && b_inf)) in_ctl.cls = fga_pkg::ClsNan;
    else if (a_inf || b_zero)                                     in_ctl.cls = fga_pkg::ClsInf;
    else if (a_zero || b_inf)                                     in_ctl.cls = fga_pkg::ClsZero;
    else                                                          in_ctl.cls = fga_pkg::ClsFinite;
    in_ctl.tag      = tag_i;

    // A subnormal's exponent is 1 - (leading zeros of its 24-bit significand); a normal
    // operand's count is 0. The counts are subtracted later, beside the recurrence.
    lz_d.ctl   = in_ctl;
    lz_d.exp   = $signed({2'd0, a_i[30:23] | {7'd0, ~|a_i[30:23]}})
               - $signed({2'd0, b_i[30:23] | {7'd0, ~|b_i[30:23]}}) + 10'sd127;
    lz_d.a_man = a_man;
    lz_d.b_man = b_man;
    lz_d.a_lz  = a_lz;
    lz_d.b_lz  = b_lz;
  end

  fga_pipe_stage #(.Width($bits(lz_d)), .Present(fga_pkg::cut_present(Depth, 14))) u_cut14 (
    .clk_i, .rst_ni, .en_i,
    .valid_i(in_valid_i), .data_i(lz_d), .valid_o(lz_valid), .data_o(lz_q)
  );

  // ---------------------------------------------------------------------------
  // Normalize, first digit
  // ---------------------------------------------------------------------------
  logic [23:0] a_norm, b_norm;
  in_t         in_d, in_q;
  logic        in_valid;

  always_comb begin
    a_norm = lz_q.a_man << lz_q.a_lz;
    b_norm = lz_q.b_man << lz_q.b_lz;

    in_d.ctl  = lz_q.ctl;
    in_d.exp  = lz_q.exp;
    in_d.a_lz = lz_q.a_lz;
    in_d.b_lz = lz_q.b_lz;
    in_d.x    = a_norm;
    in_d.d    = b_norm;
    // Step 1, digit 1: w[1] = x - d = x + ~d + 1 as a carry-save pair, the +1 in the carry
    // word's free least significant bit.
    in_d.ws   = {2'b11, a_norm ^ ~b_norm};
    in_d.wc   = {1'b0, a_norm & ~b_norm, 1'b1};
  end

  fga_pipe_stage #(.Width($bits(in_d)), .Present(fga_pkg::cut_present(Depth, 3))) u_cut3 (
    .clk_i, .rst_ni, .en_i,
    .valid_i(lz_valid), .data_i(in_d), .valid_o(in_valid), .data_o(in_q)
  );

  // ---------------------------------------------------------------------------
  // Recurrence
  // ---------------------------------------------------------------------------
  // One array per field, indexed by sub-step (entry s feeds sub-step s): Yosys 0.23 cannot
  // select a field of a struct declared inside a generate block. split_var: each element
  // is its own signal, so Verilator sees no loop through an array when the cuts are wires.
  // Yosys 0.23 also drops the unpacked dimension of an array of structs: ctl is a vector.
  localparam int unsigned CtlW = 5 + TagWidth;
  localparam int unsigned RecW = CtlW + 10 + 5 + 1 + 24 + 2 * WW + 2 * NumSteps + 2;

  logic [CtlW-1:0]     rec_ctl   [NumSub+1] /* verilator split_var */;
  logic signed [9:0]   rec_exp   [NumSub+1] /* verilator split_var */;
  logic [4:0]          rec_b_lz  [NumSub+1] /* verilator split_var */;  // divisor's count
  logic                rec_ge    [NumSub+1] /* verilator split_var */;  // x >= d
  logic [23:0]         rec_d     [NumSub+1] /* verilator split_var */;
  logic [WW-1:0]       rec_ws    [NumSub+1] /* verilator split_var */;
  logic [WW-1:0]       rec_wc    [NumSub+1] /* verilator split_var */;
  logic [NumSteps-1:0] rec_q     [NumSub+1] /* verilator split_var */;  // digits, converted
  logic [NumSteps-1:0] rec_qm    [NumSub+1] /* verilator split_var */;  // the same minus 1 ulp
  logic                rec_q_nz  [NumSub+1] /* verilator split_var */;  // selected digit != 0
  logic                rec_q_neg [NumSub+1] /* verilator split_var */;  // selected digit < 0
  logic                rec_valid [NumSub+1] /* verilator split_var */;

  // x >= d only picks the exponent and the final normalization, so this 24-bit compare runs
  // beside the first recurrence steps (on x and d rather than on w[1], whose bits the
  // selection logic uses: ABC would otherwise share gates between the two and lengthen
  // the recurrence).
  assign rec_ctl[0]   = in_q.ctl;
  assign rec_exp[0]   = in_q.exp - $signed({5'd0, in_q.a_lz});
  assign rec_b_lz[0]  = in_q.b_lz;
  assign rec_ge[0]    = (in_q.x >= in_q.d);
  assign rec_d[0]     = in_q.d;
  assign rec_ws[0]    = in_q.ws;
  assign rec_wc[0]    = in_q.wc;
  assign rec_q[0]     = NumSteps'(1);  // digit 1 is 1: Q = 1, QM = 0
  assign rec_qm[0]    = '0;
  assign rec_q_nz[0]  = 1'b0;
  assign rec_q_neg[0] = 1'b0;
  assign rec_valid[0] = in_valid;

  for (genvar s = 0; s < NumSub; s++) begin : g_sub
    logic signed [9:0]   exp_d;
    logic [WW-1:0]       ws_d, wc_d, two_ws, two_wc, mult;
    logic [WW-2:0]       maj;  // carries; the one out of the top bit falls off (modulo 4)
    logic [NumSteps-1:0] q_d, qm_d;
    logic                q_nz_d, q_neg_d;
    logic [3:0]          est_s;
    logic [2:0]          est_c;
    logic                est_cy3, est_x3, sel_nz, sel_neg;

    // The estimate y (units of 1/2) is the 4-bit sum of the top bits of 2 ws and 2 wc; the
    // carry word's top bit is always 0 (see the subtraction), so y depends on 7 bits.
    // y < 0 when s3 ^ cy3 is set, where cy3 is the carry into bit 3; y = -1/2 exactly when
    // the words are complements (no carries). Digit: 1 for y >= 0, 0 for y = -1/2, else -1.
    always_comb begin
      est_s   = rec_ws[s][WW-1 -: 4];
      est_c   = rec_wc[s][WW-2 -: 3];
      est_cy3 = (est_s[2] & est_c[2])
              | ((est_s[2] | est_c[2]) & est_s[1] & est_c[1])
              | ((est_s[2] | est_c[2]) & (est_s[1] | est_c[1]) & est_s[0] & est_c[0]);
      est_x3  = &(est_s[2:0] ^ est_c[2:0]);
      sel_nz  = !(est_x3 && est_s[3]);
      sel_neg = (est_s[3] ^ est_cy3) && sel_nz;
    end

    always_comb begin
      exp_d   = rec_exp[s];
      ws_d    = rec_ws[s];
      wc_d    = rec_wc[s];
      q_d     = rec_q[s];
      qm_d    = rec_qm[s];
      q_nz_d  = rec_q_nz[s];
      q_neg_d = rec_q_neg[s];
      two_ws  = '0;
      two_wc  = '0;
      mult    = '0;
      maj     = '0;
      if (s % 2 == 0) begin
        // Selection from the top four bits of 2w in carry-save form.
        q_nz_d  = sel_nz;
        q_neg_d = sel_neg;
      end else begin
        // w' = 2w - q d; for q = 1 that is 2w + ~d + 1, the +1 in the carry word's lsb.
        two_ws = {rec_ws[s][WW-2:0], 1'b0};
        two_wc = {rec_wc[s][WW-2:0], 1'b0};
        if (rec_q_nz[s]) mult = rec_q_neg[s] ? {2'b00, rec_d[s]} : ~{2'b00, rec_d[s]};
        maj  = (two_ws[WW-2:0] & two_wc[WW-2:0]) | (two_ws[WW-2:0] & mult[WW-2:0])
             | (two_wc[WW-2:0] & mult[WW-2:0]);
        // Only the sum of the top bits matters modulo 4: fold the carry word's top bit into
        // the sum word, so the selection sees one top bit instead of two.
        ws_d = two_ws ^ two_wc ^ mult ^ {maj[WW-2], {(WW-1){1'b0}}};
        wc_d = {1'b0, maj[WW-3:0], rec_q_nz[s] & !rec_q_neg[s]};
        // On-the-fly conversion: Q' = 2Q + q and QM' = Q' - 1, without a carry.
        q_d  = {(rec_q_neg[s] ? rec_qm[s][NumSteps-2:0] : rec_q[s][NumSteps-2:0]), rec_q_nz[s]};
        qm_d = {(rec_q_nz[s] && !rec_q_neg[s] ? rec_q[s][NumSteps-2:0]
                                              : rec_qm[s][NumSteps-2:0]),
                !rec_q_nz[s]};
      end
      if (s == ExpLzSub) begin
        exp_d = rec_exp[s] + $signed({5'd0, rec_b_lz[s]});
      end
      if (s == ExpGeSub) begin
        // The quotient of x < d lies in (1/2, 1): one below the exponent of a_exp - b_exp.
        exp_d = rec_exp[s] - $signed({9'd0, !rec_ge[s]});
      end
    end

    fga_pipe_stage #(.Width(RecW), .Present(fga_pkg::cut_present(Depth, rec_cut(s)))) u_cut (
      .clk_i, .rst_ni, .en_i,
      .valid_i(rec_valid[s]),
      .data_i ({rec_ctl[s], exp_d, rec_b_lz[s], rec_ge[s], rec_d[s], ws_d, wc_d, q_d, qm_d,
                q_nz_d, q_neg_d}),
      .valid_o(rec_valid[s+1]),
      .data_o ({rec_ctl[s+1], rec_exp[s+1], rec_b_lz[s+1], rec_ge[s+1], rec_d[s+1], rec_ws[s+1],
                rec_wc[s+1], rec_q[s+1], rec_qm[s+1], rec_q_nz[s+1], rec_q_neg[s+1]})
    );
  end

  // ---------------------------------------------------------------------------
  // Final remainder: sign and zero tests
  // ---------------------------------------------------------------------------
  typedef struct packed {
    ctl_t                ctl;
    logic signed [9:0]   exp;
    logic                ge;
    logic                neg;      // w[26] < 0: the truncated quotient is Q - 1
    logic                rem_zero; // w[26] = 0
    logic                rem_negd; // w[26] = -d: remainder zero after the correction
    logic [NumSteps-1:0] q;
    logic [NumSteps-1:0] qm;
  } fin_t;

  ctl_t          last_ctl;
  logic [WW-1:0] last_ws, last_wc;
  fin_t          fin_d, fin_q;
  logic          fin_valid;
  logic [WW-1:0] rem, dw, ds, dc;
  logic [WW-2:0] dmaj;
  logic          unused_digit;

  always_comb begin
    last_ctl = rec_ctl[NumSub];
    last_ws  = rec_ws[NumSub];
    last_wc  = rec_wc[NumSub];
    rem      = last_ws + last_wc;
    dw       = {2'b00, rec_d[NumSub]};
    // ws + wc + d as a carry-save pair for the -d test.
    ds   = last_ws ^ last_wc ^ dw;
    dmaj = (last_ws[WW-2:0] & last_wc[WW-2:0]) | (last_ws[WW-2:0] & dw[WW-2:0])
         | (last_wc[WW-2:0] & dw[WW-2:0]);
    dc   = {dmaj, 1'b0};

    fin_d.ctl      = last_ctl;
    fin_d.exp      = rec_exp[NumSub];
    fin_d.ge       = rec_ge[NumSub];
    fin_d.neg      = rem[WW-1];
    // u + v = 0 (mod 2^n) exactly when u ^ v = (u | v) << 1: every position then carries.
    fin_d.rem_zero = ((last_ws ^ last_wc) == {(last_ws[WW-2:0] | last_wc[WW-2:0]), 1'b0});
    fin_d.rem_negd = ((ds ^ dc) == {(ds[WW-2:0] | dc[WW-2:0]), 1'b0});
    fin_d.q        = rec_q[NumSub];
    fin_d.qm       = rec_qm[NumSub];
  end
  // The last sub-step is a subtraction: the digit it leaves behind is not a new one.
  assign unused_digit = rec_q_nz[NumSub] ^ rec_q_neg[NumSub];

  fga_pipe_stage #(.Width($bits(fin_d)), .Present(fga_pkg::cut_present(Depth, 1))) u_cut1 (
    .clk_i, .rst_ni, .en_i,
    .valid_i(rec_valid[NumSub]), .data_i(fin_d), .valid_o(fin_valid), .data_o(fin_q)
  );

  // ---------------------------------------------------------------------------
  // Truncated quotient, normalization and the rounding decision
  // ---------------------------------------------------------------------------
  ctl_t                 fin_ctl, pr_q;
  logic                 pr_valid;
  logic [NumSteps-1:0]  quot;
  logic [26:0]          round_man;
  logic                 round_sticky;
  fga_pkg::round_prep_t prep_d, prep_q;

  always_comb begin
    fin_ctl      = fin_q.ctl;
    quot         = fin_q.neg ? fin_q.qm : fin_q.q;
    round_sticky = fin_q.neg ? !fin_q.rem_negd : !fin_q.rem_zero;
    // x >= d: quot in [2^25, 2^26); otherwise in [2^24, 2^25).
    round_man    = fin_q.ge ? {quot, 1'b0} : {quot[NumSteps-2:0], 2'b00};
  end

  fga_fp_round_prep u_round_prep (
    .sign_i  (fin_ctl.sign),
    .exp_i   (fin_q.exp),
    .mant_i  (round_man),
    .sticky_i(round_sticky),
    .prep_o  (prep_d)
  );

  fga_pipe_stage #(
    .Width  ($bits(fin_ctl) + $bits(prep_d)),
    .Present(fga_pkg::cut_present(Depth, 2))
  ) u_cut2 (
    .clk_i, .rst_ni, .en_i,
    .valid_i(fin_valid), .data_i({fin_ctl, prep_d}), .valid_o(pr_valid), .data_o({pr_q, prep_q})
  );

  // ---------------------------------------------------------------------------
  // Output: apply the rounding, special values, output register
  // ---------------------------------------------------------------------------
  // Status as a plain vector in the struct: Yosys 0.23 does not take a package type as a
  // struct member.
  typedef struct packed {
    logic [31:0]         result;
    logic [4:0]          status;
    logic [TagWidth-1:0] tag;
  } out_t;

  out_t                out_d, out_q;
  logic [31:0]         rounded;
  fga_pkg::fp_status_t rounded_status, status;

  always_comb begin
    status    = '0;
    status.nv = pr_q.invalid;
    status.dz = pr_q.div_zero;
  end

  fga_fp_round_pack u_round_pack (
    .prep_i   (prep_q),
    .cls_i    (pr_q.cls),
    .sign_i   (pr_q.sign),
    .special_i(status),
    .result_o (rounded),
    .status_o (rounded_status)
  );

  always_comb begin
    out_d.result = rounded;
    out_d.status = rounded_status;
    out_d.tag    = pr_q.tag;
  end

  fga_pipe_stage #(.Width($bits(out_d)), .Present(fga_pkg::cut_present(Depth, 0))) u_cut0 (
    .clk_i, .rst_ni, .en_i,
    .valid_i(pr_valid), .data_i(out_d), .valid_o(out_valid_o), .data_o(out_q)
  );

  assign result_o = out_q.result;
  assign status_o = out_q.status;
  assign tag_o    = out_q.tag;

endmodule
