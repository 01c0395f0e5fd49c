// fga_bsub: back substitution over a chain of conditionals (docs/arithmetic-order.md,
// "Back substitution"), keyframe j = N-1 down to 0, on three read ports of the Bayes-net
// memory, four multiply-subtract pipes, a multiply for the deltas and the g factors and a
// divide for the reciprocals of the diagonals.
//
// Every term is one operation: a word read from the Bayes-net memory (T_kc or R_kc), a
// multiply by the delta it belongs to, a subtraction from acc_k. The deltas form one
// stream, delta_{N-1,14} ... delta_{N-1,0}, delta_{N-2,14} ... delta_{0,0}; each new delta
// is subtracted from every accumulator that uses it, in the order the stream gives:
//   reciprocals  keyframe j's 1 / R_cc, c = 14 down to 0: the divisors read on port A
//              when the R program leaves it free (keyframe N-1's at the start, keyframe
//              j-1's while keyframe j is swept), one divide a cycle, into a bank per
//              keyframe parity. A zero diagonal goes through the divide too, its result and
//              flags dropped (1.0 kept instead).
//   g factors  g_c = R_{c-1,c} * (1 / R_cc), c = 14 down to 1: R_{c-1,c} read on port A
//              once 1 / R_cc has landed (before the divisors, after the R program), and
//              multiplied as it arrives on the delta multiply when the sweep leaves it free
//              (else the next cycle). A zero diagonal's is R_{c-1,c} * 1.0, its flags
//              dropped and a signalling NaN kept as one: its term R_{c-1,c} * +0 (delta_c
//              is +0) is the same word with the same flags.
//   sweep      keyframe j's column sweep, c = 14 down to 0: delta_c = acc_c * (1 / R_cc)
//              (a zero diagonal: +0 and the zero-diagonal flag, no flags) and, in the same
//              cycle on pipe 3, acc_{c-1} -= g_c * acc_c (acc_c +0 for a zero diagonal),
//              then the R program acc_k -= R_kc * delta_c, k = c-2 down to 0. Its first
//              read goes out one cycle before delta_c leaves its multiply (the R product
//              takes it from there); the next delta's multiply takes acc_{c-1} from pipe
//              3's add output. Per column: 3 (g product) + 4 (subtract).
//   T programs keyframe j-1's accumulators, formed while keyframe j is swept, program h
//              (0, 1) on the rows k = h mod 2: acc_k = d_k (k = 14 - h down to h), then
//              acc_k -= T_kc * delta_{j,c} for c = 14 down to 0 (as the deltas appear),
//              k = 14 - h down to h in steps of 2 within each c.
// Two accumulator banks (keyframe parity) hold the swept keyframe's and the next one's.
// Port A (bn_*) serves the R program, then R_{c-1,c}, then the divisors, and pipe 0 takes
// its products; ports B and C (tp_*[0], tp_*[1]) serve the T programs of the even and the
// odd rows, pipes 1 and 2 their products. So a keyframe costs max(15 columns of 7 cycles
// (a column c waits for the c + 1 words of the R program two columns up, the programs
// one at a time), 128 words on port B, 120 on port A). An R product for row k waits until row k's T program
// has read its last T word, the g term of row c - 1 until its T and R parts are in, and
// the delta of column c for every term of acc_c, 1 / R_cc and g_c: the order per
// accumulator is d, the T part in decreasing c, the R part in decreasing c, the g term.
//
// Hazards are tracked, not assumed: mul_q[{bank, k}] is set while an operation that
// writes that accumulator is read or in its multiply, sub_q[{bank, k}] while it is in its
// subtract. An operation starts only on an accumulator with nothing in a multiply, so
// that what is in the subtract has landed by the cycle its own subtract takes the
// accumulator (pipes 0-2: a read cycle and the multiply, 4 cycles; the g term, 3, takes
// a landing word forwarded). A d word is read onto an idle accumulator only, and the delta
// takes acc_c once nothing is in flight on it (a landing word forwarded). Immediate
// asserts check it under --assert.
module fga_bsub #(
  parameter int unsigned MaxKeyframes = 64,
  // Derived; leave at their defaults.
  parameter int unsigned KfBits       = $clog2(MaxKeyframes + 1),
  parameter int unsigned BnAddrBits   = $clog2(MaxKeyframes * fga_pkg::BN_STRIDE),
  parameter int unsigned DlAddrBits   = $clog2(MaxKeyframes * fga_pkg::CHAIN_N)
) (
  input  logic                  clk_i,
  input  logic                  rst_ni,
  input  logic                  start_i,
  input  logic [KfBits-1:0]     keyframes_i,
  output logic                  busy_o,
  output logic                  done_o,
  // Port A: the R program's words and the divisors
  output logic                  bn_re_o,
  output logic [BnAddrBits-1:0] bn_addr_o,
  input  logic [31:0]           bn_data_i,
  // Ports B and C ([0], [1]): the T programs' words (d and T) of the even and odd rows
  output logic [1:0]              tp_re_o,
  output logic [2*BnAddrBits-1:0] tp_addr_o,
  input  logic [63:0]             tp_data_i,
  output logic                  dl_we_o,
  output logic [DlAddrBits-1:0] dl_addr_o,
  output logic [31:0]           dl_data_o,
  output logic [4:0]            flags_o,
  output logic                  zero_diag_o,
  output logic [31:0]           cycles_o
);

  if (fga_pkg::QR_MUL_LAT < 3) begin : g_lat_check
    $error("fga_bsub: the R program's first read needs QR_MUL_LAT >= 3");
  end
  if (MaxKeyframes < 1 || KfBits < $clog2(MaxKeyframes + 1) ||
      BnAddrBits < $clog2(MaxKeyframes * fga_pkg::BN_STRIDE) ||
      DlAddrBits < $clog2(MaxKeyframes * fga_pkg::CHAIN_N)) begin : g_param_check
    $error("fga_bsub: MaxKeyframes >= 1 and KfBits, BnAddrBits, DlAddrBits wide enough for it");
  end

  localparam int unsigned N    = fga_pkg::CHAIN_N;
  localparam logic [31:0] SNan = 32'h7FA0_0000;  // a signalling NaN

  // What a word read from the Bayes-net memory is for.
  localparam logic [1:0] RdT    = 2'd0;  // T_kc: a T-program product
  localparam logic [1:0] RdD    = 2'd1;  // d_k: acc_k of the T program's keyframe
  localparam logic [1:0] RdR    = 2'd2;  // R_kc: a sweep product
  localparam logic [1:0] RdDiag = 2'd3;  // R_cc: a divisor

  typedef enum logic [2:0] {
    SwIdle,
    SwDelta,   // delta of column c_q once acc_c (every term in) and 1 / R_cc are ready
    SwWait,    // until one cycle before the delta, then start the R program
    SwEnd,     // the delta of column 0
    SwFinish   // the last delta on the write port
  } sweep_e;

  typedef enum logic [1:0] {
    TpD,       // d_k reads, k = 14 - h down to h (program h, steps of 2)
    TpT,       // T_kc reads, c = 14 down to 0 (mutant ORDER: 0 up to 14), k as for d
    TpDone     // no keyframe left
  } tprog_e;

  // ---------------------------------------------------------------------------
  // Mutants (benches only)
  // ---------------------------------------------------------------------------
  logic mut_order, mut_stale;
`ifdef FGA_MUTANTS
  int unsigned mutant;
  initial begin
    if (!$value$plusargs("fga_mutant=%d", mutant)) mutant = fga_pkg::MUT_NONE;
  end
  // ORDER: the T part in increasing c, once the whole of delta_{j+1} is known.
  // STALE: the T products use +0 instead of delta_{j+1}.
  assign mut_order = (mutant == fga_pkg::MUT_BSUB_ORDER);
  assign mut_stale = (mutant == fga_pkg::MUT_BSUB_STALE);
`else
  assign mut_order = 1'b0;
  assign mut_stale = 1'b0;
`endif

  // Offset of row k in a keyframe's block: inner rows hold 31 - k words, the last
  // keyframe's rows 16 - k.
  function automatic logic [8:0] row_base(input logic [3:0] k, input logic last);
    logic [8:0] kk, tri_k;
    kk    = {5'd0, k};
    tri_k = 9'((kk * (kk - 9'd1)) >> 1);
    row_base = (last ? (kk << 4) : ((kk << 5) - kk)) - tri_k;
  endfunction

  // ---------------------------------------------------------------------------
  // State
  // ---------------------------------------------------------------------------
  // Sweep (keyframe j_q, column c_q of the next divide).
  sweep_e                sw_q, sw_d;
  logic                  last_q, last_d;        // j_q = N-1
  logic [KfBits-1:0]     j_q, j_d;
  logic [BnAddrBits-1:0] bn_base_q, bn_base_d;
  logic [DlAddrBits-1:0] dl_base_q, dl_base_d;
  logic [3:0]            c_q, c_d;
  logic [3:0]            wait_q, wait_d;
  logic [N-1:0]          prod_q, prod_d;        // delta_{j,c} known (in dl_q)
  // R program (column rp_c_q of the sweep, next row rp_k_q).
  logic                  rp_act_q, rp_act_d;
  logic [3:0]            rp_c_q, rp_c_d;
  logic [3:0]            rp_k_q, rp_k_d;
  // Reciprocal program (keyframe rc_j_q, next divisor column rc_c_q).
  logic                  rc_act_q, rc_act_d;
  logic [KfBits-1:0]     rc_j_q, rc_j_d;
  logic [BnAddrBits-1:0] rc_base_q, rc_base_d;
  logic                  rc_last_q, rc_last_d;
  logic [3:0]            rc_c_q, rc_c_d;
  logic [31:0]           rinv_vld_q, rinv_vld_d;  // {keyframe parity, c}: 1 / R_cc in rinv_q
  logic [31:0]           g_vld_q, g_vld_d;        // {keyframe parity, c}: g_c in gq_q
  logic                  gh_vld_q, gh_vld_d;      // R_{c-1,c} (gh_e) waits for the delta multiply
  logic [4:0]            gh_e_q, gh_e_d;
  logic [31:0]           gh_word_q, gh_word_d;
  // g-factor reads (keyframe ro_j_q, next column ro_c_q, 14 down to 1).
  logic                  ro_act_q, ro_act_d;
  logic [KfBits-1:0]     ro_j_q, ro_j_d;
  logic [BnAddrBits-1:0] ro_base_q, ro_base_d;
  logic                  ro_last_q, ro_last_d;
  logic [3:0]            ro_c_q, ro_c_d;
  // T programs h = 0, 1 (keyframe tp_j_q[h]).
  tprog_e                tp_q [2];
  tprog_e                tp_d [2];
  logic                  tp_last_q [2];  // tp_j_q = N-1: d reads only
  logic                  tp_last_d [2];
  logic [KfBits-1:0]     tp_j_q [2];
  logic [KfBits-1:0]     tp_j_d [2];
  logic [BnAddrBits-1:0] tp_base_q [2];
  logic [BnAddrBits-1:0] tp_base_d [2];
  logic [3:0]            tp_c_q [2];
  logic [3:0]            tp_c_d [2];
  logic [3:0]            tp_k_q [2];
  logic [3:0]            tp_k_d [2];
  // Accumulators: {bank = keyframe parity, row} (row 15 unused).
  logic [31:0]           mul_q, mul_d;            // an operation read or in its multiply
  logic [31:0]           sub_q, sub_d;            // an operation in its subtract
  // The words on bn_data_i (ra_*: an R word or a divisor) and tp_data_i (rb_*[h]: d or T).
  logic                  ra_vld_q, ra_diag_q, ra_off_q, ra_bank_q, ra_rc_bank_q;
  logic [3:0]            ra_k_q, ra_c_q;
  logic [1:0]            rb_vld_q, rb_d_q, rb_bank_q;
  logic [3:0]            rb_k_q [2];
  logic [3:0]            rb_c_q [2];
  logic [4:0]            flags_q, flags_d;
  logic                  zdiag_q, zdiag_d;
  logic [31:0]           cyc_q, cyc_d, cycles_q, cycles_d;
  logic                  done_q, done_d;
  logic                  dl_we_q;
  logic [DlAddrBits-1:0] dl_addr_q;
  logic [31:0]           dl_data_q;

  // Datapath registers (not reset).
  logic [31:0] acc_q [32];
  logic [31:0] dl_q [N];       // delta_j as it forms (delta_{j+1} until overwritten)
  logic [31:0] rinv_q [32];    // 1 / R_cc, {keyframe parity, c}
  logic [31:0] rzd_q;          // R_cc = +-0, {keyframe parity, c}
  logic [31:0] gq_q [32];      // g_c, {keyframe parity, c}

  // ---------------------------------------------------------------------------
  // Units
  // ---------------------------------------------------------------------------
  localparam int unsigned DivTagW = 6;  // width of div_tag_t (Yosys: no $bits of a type)
  typedef struct packed {
    logic       zd;      // zero diagonal: flags dropped
    logic       bank;    // keyframe parity
    logic [3:0] c;
  } div_tag_t;
  localparam int unsigned DmTagW = 8;   // width of dm_tag_t
  typedef struct packed {
    logic       g;       // g_c (into gq_q), else delta_c
    logic       snan;    // g_c of a zero diagonal: R_{c-1,c} was a signalling NaN
    logic       zd;      // zero diagonal: delta +0, flags dropped
    logic       bank;    // keyframe parity (g_c)
    logic [3:0] c;
  } dm_tag_t;

  // Pipe p (0: the R program's products, 1 + h: T program h's): the word read times its
  // delta, subtracted from its accumulator as it leaves the multiply; pipe 3 (GPipe): the
  // g term g_c * acc_c. Tags {bank, k}.
  localparam int unsigned Pipes = 4;
  localparam int unsigned GPipe = 3;
  logic [Pipes-1:0] mul_in_valid, mul_out_valid, add_out_valid;
  logic [31:0] mul_a [Pipes];
  logic [31:0] add_a [Pipes];
  logic [31:0] mul_b [Pipes];
  logic [31:0] mul_result [Pipes];
  logic [31:0] add_result [Pipes];
  logic [4:0]  mul_tag_in [Pipes];
  logic [4:0]  mul_tag_out [Pipes];
  logic [4:0]  add_tag_out [Pipes];
  logic [4:0]  mul_flags [Pipes];
  logic [4:0]  add_flags [Pipes];

  for (genvar p = 0; p < Pipes; p++) begin : g_pipe
    fga_pkg::fp_status_t mul_status, add_status;

    fga_fp_mul #(
      .Depth   (fga_pkg::QR_MUL_LAT),
      .TagWidth(5)
    ) u_mul (
      .clk_i      (clk_i),
      .rst_ni     (rst_ni),
      .en_i       (1'b1),
      .in_valid_i (mul_in_valid[p]),
      .a_i        (mul_a[p]),
      .b_i        (mul_b[p]),
      .tag_i      (mul_tag_in[p]),
      .out_valid_o(mul_out_valid[p]),
      .result_o   (mul_result[p]),
      .status_o   (mul_status),
      .tag_o      (mul_tag_out[p])
    );

    fga_fp_add #(
      .Depth   (fga_pkg::QR_ADD_LAT),
      .TagWidth(5)
    ) u_add (
      .clk_i      (clk_i),
      .rst_ni     (rst_ni),
      .en_i       (1'b1),
      .in_valid_i (mul_out_valid[p]),
      .a_i        (add_a[p]),
      .b_i        (mul_result[p]),
      .sub_i      (1'b1),
      .tag_i      (mul_tag_out[p]),
      .out_valid_o(add_out_valid[p]),
      .result_o   (add_result[p]),
      .status_o   (add_status),
      .tag_o      (add_tag_out[p])
    );

    assign mul_flags[p] = mul_status;
    assign add_flags[p] = add_status;
  end

  logic        div_in_valid, div_out_valid;
  logic [31:0] div_b, div_result;
  div_tag_t    div_tag_in, div_tag_out;
  fga_pkg::fp_status_t div_status;

  fga_fp_div #(
    .Depth   (fga_pkg::QR_DIV_LAT),
    .TagWidth(DivTagW)
  ) u_div (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (div_in_valid),
    .a_i        (fga_pkg::FP_ONE),
    .b_i        (div_b),
    .tag_i      (div_tag_in),
    .out_valid_o(div_out_valid),
    .result_o   (div_result),
    .status_o   (div_status),
    .tag_o      (div_tag_out)
  );

  // The delta multiply: acc_c * (1 / R_cc).
  logic        dm_in_valid, dm_out_valid;
  logic [31:0] dm_a, dm_b, dm_result, dm_value;
  dm_tag_t     dm_tag_in, dm_tag_out;
  fga_pkg::fp_status_t dm_status;

  fga_fp_mul #(
    .Depth   (fga_pkg::QR_MUL_LAT),
    .TagWidth(DmTagW)
  ) u_dmul (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (dm_in_valid),
    .a_i        (dm_a),
    .b_i        (dm_b),
    .tag_i      (dm_tag_in),
    .out_valid_o(dm_out_valid),
    .result_o   (dm_result),
    .status_o   (dm_status),
    .tag_o      (dm_tag_out)
  );

  assign dm_value = dm_tag_out.zd ? fga_pkg::FP_POS_ZERO : dm_result;

  // ---------------------------------------------------------------------------
  // Order: has row `row`'s T program (h = row mod 2) read every word of that row of the
  // swept keyframe?
  // ---------------------------------------------------------------------------
  logic [3:0] tp_c_first, tp_c_final;
  assign tp_c_first = mut_order ? 4'd0 : 4'(N - 1);
  assign tp_c_final = mut_order ? 4'(N - 1) : 4'd0;

  function automatic logic tp_past(input logic [3:0] row, input tprog_e tp,
                                   input logic [KfBits-1:0] tp_j, input logic [3:0] tp_c,
                                   input logic [3:0] tp_k, input logic [KfBits-1:0] j,
                                   input logic last, input logic [3:0] c_final);
    logic final_pass;
    final_pass = last ? (tp == TpD) : (tp == TpT && tp_c == c_final);
    tp_past = tp == TpDone || tp_j < j || (tp_j == j && final_pass && tp_k < row);
  endfunction

  // ---------------------------------------------------------------------------
  // Memory reads: port A the R program, then the next divisor; ports B and C the T
  // programs
  // ---------------------------------------------------------------------------
  // Offset in keyframe j's block of the word a read of `kind` names: row k, column c
  // (R_kc, T_kc) or d_k.
  function automatic logic [8:0] word_off(input logic [1:0] kind, input logic [3:0] k,
                                          input logic [3:0] c, input logic last);
    unique case (kind)
      RdT:     word_off = row_base(k, 1'b0) + 9'd15 - {5'd0, k} + {5'd0, c};
      RdD:     word_off = row_base(k, last) + (last ? 9'd15 : 9'd30) - {5'd0, k};
      default: word_off = row_base(k, last) + {5'd0, c} - {5'd0, k};
    endcase
  endfunction

  logic       rd_r, rd_off, rd_diag, r_ok, ro_ready;
  logic [1:0] rd_tp;
  logic [3:0] ra_k;

  always_comb begin
    // R_kc * delta_c goes after row k's T part.
    r_ok = tp_past(rp_k_q, tp_q[rp_k_q[0]], tp_j_q[rp_k_q[0]], tp_c_q[rp_k_q[0]],
                   tp_k_q[rp_k_q[0]], j_q, last_q, tp_c_final);
    for (int h = 0; h < 2; h++) begin
      unique case (tp_q[h])
        // d_k into a bank the sweep has left.
        TpD:     rd_tp[h] = (j_q <= tp_j_q[h] + KfBits'(1)) && !mul_q[{tp_j_q[h][0], tp_k_q[h]}] &&
                            !sub_q[{tp_j_q[h][0], tp_k_q[h]}];
        // T_kc once delta_{j+1,c} is known (mutant ORDER: all of delta_{j+1}).
        TpT:     rd_tp[h] = ((j_q == tp_j_q[h] + KfBits'(1) && prod_q[tp_c_q[h]] && !mut_order) ||
                             j_q == tp_j_q[h]) && !mul_q[{tp_j_q[h][0], tp_k_q[h]}];
        default: rd_tp[h] = 1'b0;
      endcase
    end
    rd_r    = rp_act_q && r_ok && !mul_q[{j_q[0], rp_k_q}];
    // R_{c-1,c} once 1 / R_cc of its keyframe has landed (its divisor read, then the
    // divide); one at a time on its way to the delta multiply.
    ro_ready = ro_act_q && rinv_vld_q[{ro_j_q[0], ro_c_q}] &&
               (!rc_act_q || rc_j_q < ro_j_q || (rc_j_q == ro_j_q && rc_c_q < ro_c_q));
    rd_off  = !rd_r && ro_ready && !gh_vld_q && !(ra_vld_q && ra_diag_q && ra_off_q);
    // Keyframe rc_j's divisors once its bank is free: keyframe rc_j + 2 is swept.
    rd_diag = !rd_r && !rd_off && rc_act_q && (j_q <= rc_j_q + KfBits'(1));
    ra_k    = rd_r ? rp_k_q : rd_off ? ro_c_q - 4'd1 : rc_c_q;
  end

  assign bn_re_o   = rd_r || rd_off || rd_diag;
  assign bn_addr_o = (rd_r ? bn_base_q : rd_off ? ro_base_q : rc_base_q) +
                     BnAddrBits'(word_off(rd_diag ? RdDiag : RdR, ra_k,
                                          rd_r ? rp_c_q : rd_off ? ro_c_q : rc_c_q,
                                          rd_r ? last_q : rd_off ? ro_last_q : rc_last_q));
  assign tp_re_o = rd_tp;
  for (genvar h = 0; h < 2; h++) begin : g_tp_addr
    assign tp_addr_o[h*BnAddrBits +: BnAddrBits] =
        tp_base_q[h] + BnAddrBits'(word_off((tp_q[h] == TpT) ? RdT : RdD, tp_k_q[h],
                                            tp_c_q[h], tp_last_q[h]));
  end

  // ---------------------------------------------------------------------------
  // Multiplies: the word read times its delta. The first product of a sweep meets its
  // delta at the delta multiply's output.
  // ---------------------------------------------------------------------------
  logic r_bypass;
  logic dm_ok;
  logic [31:0] acc_c;  // acc_{c_q}, from an add's output when it lands this cycle
  always_comb begin
    r_bypass        = ra_vld_q && !ra_diag_q && dm_out_valid && !dm_tag_out.g &&
                      dm_tag_out.c == ra_c_q;
    mul_in_valid[0] = ra_vld_q && !ra_diag_q;
    mul_a[0]        = bn_data_i;
    mul_b[0]        = r_bypass ? dm_value : dl_q[ra_c_q];
    mul_tag_in[0]   = {ra_bank_q, ra_k_q};
    for (int h = 0; h < 2; h++) begin
      mul_in_valid[1+h] = rb_vld_q[h] && !rb_d_q[h];
      mul_a[1+h]        = tp_data_i[h*32 +: 32];
      mul_b[1+h]        = mut_stale ? fga_pkg::FP_POS_ZERO : dl_q[rb_c_q[h]];
      mul_tag_in[1+h]   = {rb_bank_q[h], rb_k_q[h]};
    end
    // The g term, with the delta of column c_q (its factor g_c times acc_c, a zero diagonal's
    // R_{c-1,c} times +0).
    mul_in_valid[GPipe] = dm_ok && c_q != 4'd0;
    mul_a[GPipe]        = gq_q[{j_q[0], c_q}];
    mul_b[GPipe]        = rzd_q[{j_q[0], c_q}] ? fga_pkg::FP_POS_ZERO : acc_c;
    mul_tag_in[GPipe]   = {j_q[0], c_q - 4'd1};
    // Subtrahends: the accumulator; the g term's takes a word landing on it this cycle.
    for (int p = 0; p < Pipes; p++) add_a[p] = acc_q[mul_tag_out[p]];
    for (int p = 0; p < GPipe; p++)
      if (add_out_valid[p] && add_tag_out[p] == mul_tag_out[GPipe]) add_a[GPipe] = add_result[p];
  end

  // ---------------------------------------------------------------------------
  // Reciprocals: 1 / R_cc as each divisor arrives on port A. Delta: acc_c * (1 / R_cc)
  // once every term of acc_c is in; acc_c from an add's output when it lands this cycle
  // ---------------------------------------------------------------------------
  logic [Pipes-1:0] acc_land;
  logic       acc_fin, g_ok, gm_issue, off_arr;
  logic [4:0]  gm_e;    // {keyframe parity, c} of the g factor on the delta multiply
  logic [31:0] gm_a;
  logic [3:0] g_row;   // the g term's row, c_q - 1
  logic [4:0] sw_e;    // {keyframe parity, c_q}
  always_comb begin
    div_in_valid    = ra_vld_q && ra_diag_q && !ra_off_q;
    div_b           = bn_data_i;
    div_tag_in.zd   = (bn_data_i[30:0] == 31'd0);
    div_tag_in.bank = ra_rc_bank_q;
    div_tag_in.c    = ra_c_q;
    for (int p = 0; p < Pipes; p++)
      acc_land[p] = add_out_valid[p] && add_tag_out[p] == {j_q[0], c_q};
    sw_e  = {j_q[0], c_q};
    g_row = c_q - 4'd1;
    // Every term in: the T program's (d, T), the R programs' of columns c + 2 and up, the g
    // term of column c + 1 (landing this cycle at the latest).
    acc_fin  = tp_past(c_q, tp_q[c_q[0]], tp_j_q[c_q[0]], tp_c_q[c_q[0]], tp_k_q[c_q[0]], j_q,
                       last_q, tp_c_final) &&
               !(rp_act_q && rp_k_q >= c_q) &&
               !mul_q[sw_e] && (!sub_q[sw_e] || acc_land != '0);
    // The g term of row c - 1 goes with the delta: g_c is in, and row c - 1's T part and
    // R part (columns c + 1 and up) are read, their products in the subtract.
    g_ok  = c_q == 4'd0 ||
            (g_vld_q[sw_e] &&
             tp_past(g_row, tp_q[g_row[0]], tp_j_q[g_row[0]], tp_c_q[g_row[0]], tp_k_q[g_row[0]],
                     j_q, last_q, tp_c_final) &&
             !mul_q[{j_q[0], g_row}] && !(rp_act_q && rp_k_q >= g_row));
    acc_c = acc_land[0] ? add_result[0] :
            acc_land[1] ? add_result[1] :
            acc_land[2] ? add_result[2] :
            acc_land[3] ? add_result[3] : acc_q[sw_e];
    dm_ok    = sw_q == SwDelta && acc_fin && rinv_vld_q[sw_e] && g_ok;
    // g_c on the delta multiply as R_{c-1,c} arrives, or the next cycle if the sweep
    // takes the multiply.
    off_arr  = ra_vld_q && ra_diag_q && ra_off_q;
    gm_issue = !dm_ok && (gh_vld_q || off_arr);
    gm_e     = gh_vld_q ? gh_e_q : {ra_rc_bank_q, ra_c_q};
    gm_a     = gh_vld_q ? gh_word_q : bn_data_i;
    dm_in_valid    = dm_ok || gm_issue;
    dm_a           = dm_ok ? acc_c : gm_a;
    dm_b           = rinv_q[dm_ok ? sw_e : gm_e];
    dm_tag_in.g    = !dm_ok;
    dm_tag_in.zd   = rzd_q[dm_ok ? sw_e : gm_e];
    dm_tag_in.snan = !dm_ok && rzd_q[gm_e] && gm_a[30:23] == 8'hFF && !gm_a[22] &&
                     gm_a[21:0] != 22'd0;
    dm_tag_in.bank = dm_ok ? j_q[0] : gm_e[4];
    dm_tag_in.c    = dm_ok ? c_q : gm_e[3:0];
  end

  // A per-keyframe read program's next column: c down to c_end, then column 14 of the
  // next keyframe down (an inner one), or done after keyframe 0:
  // {active, keyframe, its base address, last keyframe, column}.
  localparam int unsigned StepW = 1 + KfBits + BnAddrBits + 1 + 4;
  function automatic logic [StepW-1:0] col_step(input logic [KfBits-1:0] j,
                                                input logic [BnAddrBits-1:0] base,
                                                input logic last, input logic [3:0] c,
                                                input logic [3:0] c_end);
    if (c != c_end) col_step = {1'b1, j, base, last, c - 4'd1};
    else if (j == '0) col_step = {1'b0, j, base, last, 4'(N - 1)};
    else col_step = {1'b1, j - KfBits'(1), base - BnAddrBits'(fga_pkg::BN_STRIDE), 1'b0, 4'(N - 1)};
  endfunction

  // ---------------------------------------------------------------------------
  // Control
  // ---------------------------------------------------------------------------
  always_comb begin
    sw_d        = sw_q;
    last_d      = last_q;
    j_d         = j_q;
    bn_base_d   = bn_base_q;
    dl_base_d   = dl_base_q;
    c_d         = c_q;
    wait_d      = wait_q;
    prod_d      = prod_q;
    rp_act_d    = rp_act_q;
    rp_c_d      = rp_c_q;
    rp_k_d      = rp_k_q;
    rc_act_d    = rc_act_q;
    rc_j_d      = rc_j_q;
    rc_base_d   = rc_base_q;
    rc_last_d   = rc_last_q;
    rc_c_d      = rc_c_q;
    rinv_vld_d  = rinv_vld_q;
    g_vld_d     = g_vld_q;
    gh_vld_d    = gh_vld_q;
    gh_e_d      = gh_e_q;
    gh_word_d   = gh_word_q;
    ro_act_d    = ro_act_q;
    ro_j_d      = ro_j_q;
    ro_base_d   = ro_base_q;
    ro_last_d   = ro_last_q;
    ro_c_d      = ro_c_q;
    for (int h = 0; h < 2; h++) begin
      tp_d[h]      = tp_q[h];
      tp_last_d[h] = tp_last_q[h];
      tp_j_d[h]    = tp_j_q[h];
      tp_base_d[h] = tp_base_q[h];
      tp_c_d[h]    = tp_c_q[h];
      tp_k_d[h]    = tp_k_q[h];
    end
    mul_d       = mul_q;
    sub_d       = sub_q;
    flags_d     = flags_q;
    zdiag_d     = zdiag_q;
    cyc_d       = cyc_q + 32'd1;
    cycles_d    = cycles_q;
    done_d      = 1'b0;

    // Landings first, then starts: an operation that starts sets its accumulator pending.
    for (int h = 0; h < 2; h++)
      if (rb_vld_q[h] && rb_d_q[h]) begin
        mul_d[{rb_bank_q[h], rb_k_q[h]}] = 1'b0;
      end
    for (int p = 0; p < Pipes; p++) begin
      if (mul_out_valid[p]) flags_d = flags_d | mul_flags[p];
      if (add_out_valid[p]) flags_d = flags_d | add_flags[p];
    end
    // A word lands, then one enters the subtract (the g term's in the cycle another lands).
    for (int p = 0; p < Pipes; p++) if (add_out_valid[p]) sub_d[add_tag_out[p]] = 1'b0;
    for (int p = 0; p < Pipes; p++)
      if (mul_out_valid[p]) begin
        mul_d[mul_tag_out[p]] = 1'b0;
        sub_d[mul_tag_out[p]] = 1'b1;
      end
    if (mul_in_valid[GPipe]) mul_d[mul_tag_in[GPipe]] = 1'b1;
    if (div_out_valid && !div_tag_out.zd) flags_d = flags_d | div_status;
    if (div_out_valid) rinv_vld_d[{div_tag_out.bank, div_tag_out.c}] = 1'b1;
    if (gm_issue) gh_vld_d = 1'b0;
    if (off_arr && dm_ok) begin
      gh_vld_d  = 1'b1;
      gh_e_d    = {ra_rc_bank_q, ra_c_q};
      gh_word_d = bn_data_i;
    end
    if (dm_out_valid && !dm_tag_out.zd) flags_d = flags_d | dm_status;
    if (dm_out_valid && !dm_tag_out.g) prod_d[dm_tag_out.c] = 1'b1;
    if (dm_out_valid && dm_tag_out.g) g_vld_d[{dm_tag_out.bank, dm_tag_out.c}] = 1'b1;
    if (rd_r) begin
      mul_d[{j_q[0], rp_k_q}] = 1'b1;
    end
    for (int h = 0; h < 2; h++)
      if (rd_tp[h]) begin
        mul_d[{tp_j_q[h][0], tp_k_q[h]}] = 1'b1;
      end

    // Reads.
    if (rd_r) begin
      rp_k_d = rp_k_q - 4'd1;
      if (rp_k_q == 4'd0) rp_act_d = 1'b0;
    end
    if (rd_off)
      {ro_act_d, ro_j_d, ro_base_d, ro_last_d, ro_c_d} =
          col_step(ro_j_q, ro_base_q, ro_last_q, ro_c_q, 4'd1);
    if (rd_diag) begin
      rinv_vld_d[{rc_j_q[0], rc_c_q}] = 1'b0;
      {rc_act_d, rc_j_d, rc_base_d, rc_last_d, rc_c_d} =
          col_step(rc_j_q, rc_base_q, rc_last_q, rc_c_q, 4'd0);
    end
    for (int h = 0; h < 2; h++) begin
      if (rd_tp[h]) begin
        tp_k_d[h] = tp_k_q[h] - 4'd2;
        if (tp_k_q[h] == 4'(h)) begin
          // The program's last row: the next pass.
          tp_k_d[h] = 4'(N - 1 - h);
          if (tp_q[h] == TpD && !tp_last_q[h]) begin
            tp_d[h]   = TpT;
            tp_c_d[h] = tp_c_first;
          end else if (tp_q[h] == TpT && tp_c_q[h] != tp_c_final) begin
            tp_c_d[h] = mut_order ? tp_c_q[h] + 4'd1 : tp_c_q[h] - 4'd1;
          end else if (tp_j_q[h] == '0) begin
            tp_d[h] = TpDone;
          end else begin
            // The next keyframe down, an inner one.
            tp_d[h]      = TpD;
            tp_last_d[h] = 1'b0;
            tp_j_d[h]    = tp_j_q[h] - KfBits'(1);
            tp_base_d[h] = tp_base_q[h] - BnAddrBits'(fga_pkg::BN_STRIDE);
          end
        end
      end
    end

    // Delta: the reciprocal and g_c are used once (a later keyframe of this parity reads
    // its own).
    if (dm_ok) begin
      rinv_vld_d[sw_e] = 1'b0;
      g_vld_d[sw_e]    = 1'b0;
      if (dm_tag_in.zd) zdiag_d = 1'b1;
    end

    unique case (sw_q)
      SwIdle: begin
        cyc_d = cyc_q;
        if (start_i) begin
          cyc_d       = 32'd1;
          flags_d     = 5'd0;
          zdiag_d     = 1'b0;
          last_d      = 1'b1;
          j_d         = keyframes_i - KfBits'(1);
          bn_base_d   = BnAddrBits'((32'(keyframes_i) - 32'd1) * fga_pkg::BN_STRIDE);
          dl_base_d   = DlAddrBits'((32'(keyframes_i) - 32'd1) * N);
          c_d         = 4'(N - 1);
          prod_d      = '0;
          rc_act_d    = 1'b1;
          rc_j_d      = keyframes_i - KfBits'(1);
          rc_base_d   = BnAddrBits'((32'(keyframes_i) - 32'd1) * fga_pkg::BN_STRIDE);
          rc_last_d   = 1'b1;
          rc_c_d      = 4'(N - 1);
          ro_act_d    = 1'b1;
          ro_j_d      = keyframes_i - KfBits'(1);
          ro_base_d   = BnAddrBits'((32'(keyframes_i) - 32'd1) * fga_pkg::BN_STRIDE);
          ro_last_d   = 1'b1;
          ro_c_d      = 4'(N - 1);
          rinv_vld_d  = '0;
          g_vld_d     = '0;
          for (int h = 0; h < 2; h++) begin
            tp_d[h]      = (keyframes_i == '0) ? TpDone : TpD;
            tp_last_d[h] = 1'b1;
            tp_j_d[h]    = keyframes_i - KfBits'(1);
            tp_base_d[h] = BnAddrBits'((32'(keyframes_i) - 32'd1) * fga_pkg::BN_STRIDE);
            tp_k_d[h]    = 4'(N - 1 - h);
          end
          if (keyframes_i == '0) begin
            sw_d        = SwFinish;
            rc_act_d    = 1'b0;
            ro_act_d    = 1'b0;
          end else begin
            sw_d = SwDelta;
          end
        end
      end
      SwDelta: begin
        if (dm_ok) begin
          sw_d   = (c_q == 4'd0) ? SwEnd : SwWait;
          // The R program's first read goes out one cycle before the delta.
          wait_d = 4'(fga_pkg::QR_MUL_LAT - 3);
        end
      end
      SwWait: begin
        // And until the previous column's R program has read its last word (it may have
        // waited for the T program).
        if (wait_q != 4'd0) wait_d = wait_q - 4'd1;
        else if (!rp_act_q) begin
          // Rows c - 2 down to 0 (row c - 1 took the g term).
          rp_act_d = (c_q >= 4'd2);
          rp_c_d   = c_q;
          rp_k_d   = c_q - 4'd2;
          c_d      = c_q - 4'd1;
          sw_d     = SwDelta;
        end
      end
      SwEnd: begin
        if (dm_out_valid && !dm_tag_out.g) begin
          if (j_q == '0) begin
            sw_d = SwFinish;
          end else begin
            // Next keyframe, an inner one.
            sw_d        = SwDelta;
            last_d      = 1'b0;
            j_d         = j_q - KfBits'(1);
            bn_base_d   = bn_base_q - BnAddrBits'(fga_pkg::BN_STRIDE);
            dl_base_d   = dl_base_q - DlAddrBits'(N);
            c_d         = 4'(N - 1);
            prod_d      = '0;
          end
        end
      end
      SwFinish: begin
        sw_d     = SwIdle;
        done_d   = 1'b1;
        cycles_d = cyc_q + 32'd1;
      end
      default: sw_d = SwIdle;
    endcase
  end

  // ---------------------------------------------------------------------------
  // Registers
  // ---------------------------------------------------------------------------
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      sw_q        <= SwIdle;
      last_q      <= 1'b0;
      j_q         <= '0;
      bn_base_q   <= '0;
      dl_base_q   <= '0;
      c_q         <= '0;
      wait_q      <= '0;
      prod_q      <= '0;
      rp_act_q    <= 1'b0;
      rp_c_q      <= '0;
      rp_k_q      <= '0;
      rc_act_q    <= 1'b0;
      rc_j_q      <= '0;
      rc_base_q   <= '0;
      rc_last_q   <= 1'b0;
      rc_c_q      <= '0;
      rinv_vld_q  <= '0;
      g_vld_q     <= '0;
      gh_vld_q    <= 1'b0;
      gh_e_q      <= '0;
      ro_act_q    <= 1'b0;
      ro_j_q      <= '0;
      ro_base_q   <= '0;
      ro_last_q   <= 1'b0;
      ro_c_q      <= '0;
      for (int h = 0; h < 2; h++) begin
        tp_q[h]      <= TpDone;
        tp_last_q[h] <= 1'b0;
        tp_j_q[h]    <= '0;
        tp_base_q[h] <= '0;
        tp_c_q[h]    <= '0;
        tp_k_q[h]    <= '0;
        rb_k_q[h]    <= '0;
        rb_c_q[h]    <= '0;
      end
      mul_q       <= '0;
      sub_q       <= '0;
      ra_vld_q    <= 1'b0;
      ra_diag_q   <= 1'b0;
      ra_off_q    <= 1'b0;
      ra_bank_q   <= 1'b0;
      ra_rc_bank_q <= 1'b0;
      ra_k_q      <= '0;
      ra_c_q      <= '0;
      rb_vld_q    <= '0;
      rb_d_q      <= '0;
      rb_bank_q   <= '0;
      flags_q     <= '0;
      zdiag_q     <= 1'b0;
      cyc_q       <= '0;
      cycles_q    <= '0;
      done_q      <= 1'b0;
      dl_we_q     <= 1'b0;
      dl_addr_q   <= '0;
    end else begin
      sw_q        <= sw_d;
      last_q      <= last_d;
      j_q         <= j_d;
      bn_base_q   <= bn_base_d;
      dl_base_q   <= dl_base_d;
      c_q         <= c_d;
      wait_q      <= wait_d;
      prod_q      <= prod_d;
      rp_act_q    <= rp_act_d;
      rp_c_q      <= rp_c_d;
      rp_k_q      <= rp_k_d;
      rc_act_q    <= rc_act_d;
      rc_j_q      <= rc_j_d;
      rc_base_q   <= rc_base_d;
      rc_last_q   <= rc_last_d;
      rc_c_q      <= rc_c_d;
      rinv_vld_q  <= rinv_vld_d;
      g_vld_q     <= g_vld_d;
      gh_vld_q    <= gh_vld_d;
      gh_e_q      <= gh_e_d;
      ro_act_q    <= ro_act_d;
      ro_j_q      <= ro_j_d;
      ro_base_q   <= ro_base_d;
      ro_last_q   <= ro_last_d;
      ro_c_q      <= ro_c_d;
      for (int h = 0; h < 2; h++) begin
        tp_q[h]      <= tp_d[h];
        tp_last_q[h] <= tp_last_d[h];
        tp_j_q[h]    <= tp_j_d[h];
        tp_base_q[h] <= tp_base_d[h];
        tp_c_q[h]    <= tp_c_d[h];
        tp_k_q[h]    <= tp_k_d[h];
        rb_d_q[h]    <= tp_q[h] != TpT;
        rb_bank_q[h] <= tp_j_q[h][0];
        rb_k_q[h]    <= tp_k_q[h];
        rb_c_q[h]    <= tp_c_q[h];
      end
      mul_q       <= mul_d;
      sub_q       <= sub_d;
      ra_vld_q    <= rd_r || rd_off || rd_diag;
      ra_diag_q   <= !rd_r;
      ra_off_q    <= rd_off;
      ra_bank_q   <= j_q[0];
      ra_rc_bank_q <= rd_off ? ro_j_q[0] : rc_j_q[0];
      ra_k_q      <= ra_k;
      ra_c_q      <= rd_r ? rp_c_q : rd_off ? ro_c_q : rc_c_q;
      rb_vld_q    <= rd_tp;
      flags_q     <= flags_d;
      zdiag_q     <= zdiag_d;
      cyc_q       <= cyc_d;
      cycles_q    <= cycles_d;
      done_q      <= done_d;
      dl_we_q     <= dm_out_valid && !dm_tag_out.g;
      dl_addr_q   <= dl_base_q + DlAddrBits'(dm_tag_out.c);
    end
  end

  // Wide datapath registers: not reset (the benches start them random).
  always_ff @(posedge clk_i) begin
    for (int h = 0; h < 2; h++)
      if (rb_vld_q[h] && rb_d_q[h]) acc_q[{rb_bank_q[h], rb_k_q[h]}] <= tp_data_i[h*32 +: 32];
    for (int p = 0; p < Pipes; p++)
      if (add_out_valid[p]) acc_q[add_tag_out[p]] <= add_result[p];
    if (div_out_valid) begin
      rinv_q[{div_tag_out.bank, div_tag_out.c}] <= div_tag_out.zd ? fga_pkg::FP_ONE : div_result;
      rzd_q[{div_tag_out.bank, div_tag_out.c}]  <= div_tag_out.zd;
    end
    if (dm_out_valid && !dm_tag_out.g) dl_q[dm_tag_out.c] <= dm_value;
    // R_{c-1,c} as it arrives; g_c over it as it leaves the multiply.
    if (dm_out_valid && dm_tag_out.g)
      gq_q[{dm_tag_out.bank, dm_tag_out.c}] <= dm_tag_out.snan ? SNan : dm_result;
    gh_word_q <= gh_word_d;
    dl_data_q <= dm_value;
  end

  assign busy_o      = (sw_q != SwIdle);
  assign done_o      = done_q;
  assign dl_we_o     = dl_we_q;
  assign dl_addr_o   = dl_addr_q;
  assign dl_data_o   = dl_data_q;
  assign flags_o     = flags_q;
  assign zero_diag_o = zdiag_q;
  assign cycles_o    = cycles_q;

  // ---------------------------------------------------------------------------
  // Hazard checks (immediate asserts: they index the arrays)
  // ---------------------------------------------------------------------------
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
    end else begin
      // An operation starts only on an accumulator with nothing read or in a multiply; a d
      // word only on an idle one.
      if (rd_r) assert (!mul_q[{j_q[0], rp_k_q}]);
      if (mul_in_valid[GPipe]) assert (!mul_q[mul_tag_in[GPipe]]);
      for (int h = 0; h < 2; h++) begin
        if (rd_tp[h]) assert (!mul_q[{tp_j_q[h][0], tp_k_q[h]}]);
        if (rd_tp[h] && tp_q[h] == TpD) assert (!sub_q[{tp_j_q[h][0], tp_k_q[h]}]);
        // Program h reads the rows k = h mod 2 only.
        if (rd_tp[h]) assert (tp_k_q[h][0] == 1'(h));
        if (rd_r && rd_tp[h]) assert ({j_q[0], rp_k_q} != {tp_j_q[h][0], tp_k_q[h]});
        if (rd_tp[h] && mul_in_valid[GPipe]) assert (mul_tag_in[GPipe] != {tp_j_q[h][0], tp_k_q[h]});
        // The T programs write the next keyframe's bank, the R program the swept one's.
        if (rd_tp[h] && tp_j_q[h] != j_q) assert (tp_j_q[h][0] != j_q[0]);
        for (int p = 0; p < Pipes; p++)
          if (rb_vld_q[h] && rb_d_q[h] && add_out_valid[p])
            assert (add_tag_out[p] != {rb_bank_q[h], rb_k_q[h]});
      end
      if (rd_r && mul_in_valid[GPipe]) assert (mul_tag_in[GPipe] != {j_q[0], rp_k_q});
      // A product enters its subtract with the accumulator's earlier word landed: before
      // this cycle (pipes 0-2), or in it and forwarded (the g term).
      for (int p = 0; p < Pipes; p++) if (mul_out_valid[p]) assert (mul_q[mul_tag_out[p]]);
      for (int p = 0; p < GPipe; p++) if (mul_out_valid[p]) assert (!sub_q[mul_tag_out[p]]);
      if (mul_out_valid[GPipe] && sub_q[mul_tag_out[GPipe]])
        assert ((add_out_valid[0] && add_tag_out[0] == mul_tag_out[GPipe]) ||
                (add_out_valid[1] && add_tag_out[1] == mul_tag_out[GPipe]) ||
                (add_out_valid[2] && add_tag_out[2] == mul_tag_out[GPipe]));
      // Two products never enter the subtract on one accumulator together.
      for (int p = 0; p < Pipes; p++)
        for (int q = p + 1; q < Pipes; q++)
          if (mul_out_valid[p] && mul_out_valid[q]) assert (mul_tag_out[p] != mul_tag_out[q]);
      // An R_{c-1,c} never arrives while another waits for the delta multiply, and
      // reaches it with its reciprocal in.
      if (off_arr) assert (!gh_vld_q && rinv_vld_q[{ra_rc_bank_q, ra_c_q}]);
      if (gm_issue) assert (!g_vld_q[gm_e]);
      // Two words never land on one accumulator together.
      for (int p = 0; p < Pipes; p++)
        for (int q = p + 1; q < Pipes; q++)
          if (add_out_valid[p] && add_out_valid[q]) assert (add_tag_out[p] != add_tag_out[q]);
      // Only the first product of a column can meet its delta at the multiply's output;
      // the later ones find it in dl_q.
      if (r_bypass) assert (ra_k_q == ra_c_q - 4'd2);
      // An R product that does not meet its delta at the multiply's output finds it in
      // dl_q (its R program started late: the previous one was still reading).
      if (ra_vld_q && !ra_diag_q && !r_bypass) assert (prod_q[ra_c_q]);
      // A divisor read never takes the bank of the keyframe being swept, but at its start.
      if (rd_diag) assert (rc_j_q == j_q || rc_j_q[0] != j_q[0]);
      // A reciprocal is read by the delta multiply only once it has landed.
      if (dm_ok) assert (!(div_out_valid && {div_tag_out.bank, div_tag_out.c} == {j_q[0], c_q}));
      // The delta lands where the control expects it.
      if (dm_out_valid && !dm_tag_out.g && sw_q == SwEnd) assert (dm_tag_out.c == 4'd0);
    end
  end

endmodule
