// fga_bsub: back substitution over a chain of conditionals (docs/arithmetic-order.md,
// "Back substitution"), keyframe j = N-1 down to 0, on one multiply, one add and one divide.
//
// Per inner keyframe (j < N-1) two phases:
//   T phase  the 225 products T_kc * delta_{j+1,c}, one per cycle in row order (row k,
//            c = 0..14, then d_k: 16 reads per row). Products c < 8 are stored as the
//            partials of their row, products c >= 8 go straight into the add with the
//            stored t_{c-8}. An in-order sequencer fills the free add slots with the tree
//            steps and acc_k = d_k - dot_k, interleaved across rows (group g: level 1 of
//            row g, level 2 of row g-1, level 3 of row g-2, the subtraction of row g-3),
//            each step issued when its operands are ready.
//   R phase  a column sweep, c = 14 down to 0: delta_c = acc_c / R_cc (a zero diagonal
//            goes through the divide too, its result and flags replaced by +0 and the
//            zero-diagonal flag), then acc_k -= R_kc * delta_c for k = c-1 down to 0. The
//            sweep's reads start one cycle before the quotient leaves the divide, so the
//            first product takes it from the divide's output; the next divide takes acc
//            from the add's output. Per column: 4 (multiply) + 6 (add) + 14 (divide).
// The last keyframe reads d_k into acc_k and runs the R phase alone.
//
// Hazards are tracked, not assumed: pending_q[k] is set when an operation that writes
// acc_k starts (its read, or its issue into the add) and cleared when acc_k is written;
// nothing reads acc_k while it is set. Immediate asserts check it under --assert.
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
  output logic                  bn_re_o,
  output logic [BnAddrBits-1:0] bn_addr_o,
  input  logic [31:0]           bn_data_i,
  output logic                  dl_we_o,
  output logic [DlAddrBits-1:0] dl_addr_o,
  output logic [31:0]           dl_data_o,
  output logic [4:0]            flags_o,
  output logic                  zero_diag_o,
  output logic [31:0]           cycles_o
);

  if (MaxKeyframes < 1 || KfBits < $clog2(MaxKeyframes + 1) ||
      BnAddrBits < $clog2(MaxKeyframes * fga_pkg::BN_STRIDE) ||
      DlAddrBits < $clog2(MaxKeyframes * fga_pkg::CHAIN_N)) begin : g_param_check
    $error("fga_bsub: MaxKeyframes >= 1 and KfBits, BnAddrBits, DlAddrBits wide enough for it");
  end

  localparam int unsigned N = fga_pkg::CHAIN_N;

  // What a word read from the Bayes-net memory is for.
  localparam logic [1:0] RdT    = 2'd0;  // T_kc: a T-phase product
  localparam logic [1:0] RdD    = 2'd1;  // d_k: acc_k
  localparam logic [1:0] RdR    = 2'd2;  // R_kc: a sweep product
  localparam logic [1:0] RdDiag = 2'd3;  // R_cc: the next divisor

  typedef enum logic [2:0] {
    StIdle,
    StT,       // inner keyframe: T products, partials, tree, acc = d - dot
    StD,       // last keyframe: acc = d
    StRDiv,    // R phase: divide column c_q once acc_c and R_cc are ready
    StRWait,   // R phase: until one cycle before the quotient, then start the sweep
    StREnd,    // R phase: the quotient of column 0
    StFinish   // the last delta on the write port
  } state_e;

  // ---------------------------------------------------------------------------
  // Mutants (benches only)
  // ---------------------------------------------------------------------------
  logic mut_order, mut_stale;
`ifdef FGA_MUTANTS
  int unsigned mutant;
  initial begin
    if (!$value$plusargs("fga_mutant=%d", mutant)) mutant = fga_pkg::MUT_NONE;
  end
  // ORDER: the T part is subtracted after the R part, just before the divide.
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
  state_e                state_q, state_d;
  logic                  last_q, last_d;        // this keyframe is j = N-1
  logic [KfBits-1:0]     j_q, j_d;
  logic [BnAddrBits-1:0] bn_base_q, bn_base_d;
  logic [DlAddrBits-1:0] dl_base_q, dl_base_d;
  logic [3:0]            rk_q, rk_d;            // phase reads: row
  logic [3:0]            rw_q, rw_d;            // phase reads: word in the row (15: d)
  logic                  rd_done_q, rd_done_d;
  logic [4:0]            seq_g_q, seq_g_d;      // tree sequencer: group
  logic [2:0]            seq_o_q, seq_o_d;      // tree sequencer: step in the group
  logic                  seq_done_q, seq_done_d;
  logic [3:0]            c_q, c_d;              // column of the next divide
  logic [3:0]            wait_q, wait_d;
  logic                  presub_q, presub_d;    // mutant ORDER: T part subtracted for c_q
  logic                  sw_act_q, sw_act_d;    // sweep reads
  logic [3:0]            sw_c_q, sw_c_d;
  logic [3:0]            sw_k_q, sw_k_d;
  logic                  rdiag_req_q, rdiag_req_d;
  logic [3:0]            rdiag_col_q, rdiag_col_d;
  logic                  rdiag_vld_q, rdiag_vld_d;
  logic [N-1:0]          pending_q, pending_d;
  logic [N-1:0]          acc_ld_q, acc_ld_d;    // d_k loaded this keyframe
  logic [N*8-1:0]        part_rdy_q, part_rdy_d;
  logic                  rd_vld_q;              // the word on bn_data_i
  logic [1:0]            rd_kind_q;
  logic [3:0]            rd_k_q, rd_c_q;
  logic [4:0]            flags_q, flags_d;
  logic                  zdiag_q, zdiag_d;
  logic [31:0]           cyc_q, cyc_d, cycles_q, cycles_d;
  logic                  done_q, done_d;
  logic                  dl_we_q;
  logic [DlAddrBits-1:0] dl_addr_q;
  logic [31:0]           dl_data_q;

  // Datapath registers (not reset).
  logic [31:0] acc_q [N];
  logic [31:0] part_q [N*8];   // {row, partial}
  logic [31:0] delta_q [N];    // delta_{j+1} during the T phase, delta_j as it forms
  logic [31:0] dcol_q;         // the quotient of the column being swept
  logic [31:0] rdiag_q;

  // ---------------------------------------------------------------------------
  // Units
  // ---------------------------------------------------------------------------
  localparam int unsigned MulTagW = 9;  // widths of the tags below (Yosys: no $bits of a type)
  localparam int unsigned AddTagW = 8;
  localparam int unsigned DivTagW = 5;
  localparam logic MkT = 1'b0;
  localparam logic MkR = 1'b1;
  typedef struct packed {
    logic       kind;
    logic [3:0] k;
    logic [3:0] c;
  } mul_tag_t;
  typedef struct packed {
    logic       to_acc;  // acc_k, else part (k, q)
    logic [3:0] k;
    logic [2:0] q;
  } add_tag_t;
  typedef struct packed {
    logic       zd;      // zero diagonal: result +0, flags dropped
    logic [3:0] c;
  } div_tag_t;

  logic        mul_in_valid, mul_out_valid;
  logic [31:0] mul_a, mul_b, mul_result;
  mul_tag_t    mul_tag_in, mul_tag_out;
  fga_pkg::fp_status_t mul_status;

  logic        add_in_valid, add_sub, add_out_valid;
  logic [31:0] add_a, add_b, add_result;
  add_tag_t    add_tag_in, add_tag_out;
  fga_pkg::fp_status_t add_status;

  logic        div_in_valid, div_out_valid;
  logic [31:0] div_a, div_b, div_result, div_value;
  div_tag_t    div_tag_in, div_tag_out;
  fga_pkg::fp_status_t div_status;

  fga_fp_mul #(
    .Depth   (fga_pkg::QR_MUL_LAT),
    .TagWidth(MulTagW)
  ) u_mul (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (mul_in_valid),
    .a_i        (mul_a),
    .b_i        (mul_b),
    .tag_i      (mul_tag_in),
    .out_valid_o(mul_out_valid),
    .result_o   (mul_result),
    .status_o   (mul_status),
    .tag_o      (mul_tag_out)
  );

  fga_fp_add #(
    .Depth   (fga_pkg::QR_ADD_LAT),
    .TagWidth(AddTagW)
  ) u_add (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (add_in_valid),
    .a_i        (add_a),
    .b_i        (add_b),
    .sub_i      (add_sub),
    .tag_i      (add_tag_in),
    .out_valid_o(add_out_valid),
    .result_o   (add_result),
    .status_o   (add_status),
    .tag_o      (add_tag_out)
  );

  fga_fp_div #(
    .Depth   (fga_pkg::QR_DIV_LAT),
    .TagWidth(DivTagW)
  ) u_div (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (div_in_valid),
    .a_i        (div_a),
    .b_i        (div_b),
    .tag_i      (div_tag_in),
    .out_valid_o(div_out_valid),
    .result_o   (div_result),
    .status_o   (div_status),
    .tag_o      (div_tag_out)
  );

  assign div_value = div_tag_out.zd ? fga_pkg::FP_POS_ZERO : div_result;

  // ---------------------------------------------------------------------------
  // Memory reads: phase reads (T, d) first, then sweep reads, then the next divisor
  // ---------------------------------------------------------------------------
  logic       rd_en;
  logic [1:0] rd_kind;
  logic [3:0] rd_k, rd_c;
  logic       rd_phase, rd_sweep, rd_diag;
  logic [8:0] rd_off;

  always_comb begin
    rd_phase = (state_q == StT && !rd_done_q) || state_q == StD;
    rd_sweep = !rd_phase && sw_act_q;
    rd_diag  = !rd_phase && !sw_act_q && rdiag_req_q;
    rd_en    = rd_phase || rd_sweep || rd_diag;
    if (rd_phase) begin
      rd_kind = (state_q == StD || rw_q == 4'd15) ? RdD : RdT;
      rd_k    = rk_q;
      rd_c    = rw_q;
    end else if (rd_sweep) begin
      rd_kind = RdR;
      rd_k    = sw_k_q;
      rd_c    = sw_c_q;
    end else begin
      rd_kind = RdDiag;
      rd_k    = rdiag_col_q;
      rd_c    = rdiag_col_q;
    end
    unique case (rd_kind)
      RdT:     rd_off = row_base(rd_k, 1'b0) + 9'd15 - {5'd0, rd_k} + {5'd0, rd_c};
      RdD:     rd_off = row_base(rd_k, last_q) + (last_q ? 9'd15 : 9'd30) - {5'd0, rd_k};
      default: rd_off = row_base(rd_k, last_q) + {5'd0, rd_c} - {5'd0, rd_k};
    endcase
  end

  assign bn_re_o   = rd_en;
  assign bn_addr_o = bn_base_q + BnAddrBits'(rd_off);

  // ---------------------------------------------------------------------------
  // Multiply: T products and sweep products, straight from the memory word
  // ---------------------------------------------------------------------------
  always_comb begin
    mul_in_valid  = rd_vld_q && (rd_kind_q == RdT || rd_kind_q == RdR);
    mul_a         = bn_data_i;
    mul_tag_in.k  = rd_k_q;
    mul_tag_in.c  = rd_c_q;
    if (rd_kind_q == RdT) begin
      mul_tag_in.kind = MkT;
      mul_b           = mut_stale ? fga_pkg::FP_POS_ZERO : delta_q[rd_c_q];
    end else begin
      mul_tag_in.kind = MkR;
      // The first product of a sweep meets its quotient at the divide's output.
      mul_b           = div_out_valid ? div_value : dcol_q;
    end
  end

  // ---------------------------------------------------------------------------
  // Add: from the multiply (second term of a partial, sweep subtraction) first, else
  // the tree sequencer or the T-part subtraction
  // ---------------------------------------------------------------------------
  logic       mul_to_add;
  logic [3:0] seq_row;
  logic       seq_row_ok;
  logic [4:0] seq_off;
  logic [5:0] seq_pair;
  logic [2:0] seq_qa, seq_qb;
  logic       seq_adv, seq_issue, tsub_issue, presub_issue;
  logic [4:0] seq_rs;

  always_comb begin
    mul_to_add = mul_out_valid && (mul_tag_out.kind == MkR || mul_tag_out.c >= 4'd8);
    // Which row the sequencer's current step works on.
    seq_off    = (seq_o_q < 3'd4) ? 5'd0 : (seq_o_q < 3'd6) ? 5'd1 :
                 (seq_o_q == 3'd6) ? 5'd2 : 5'd3;
    seq_rs     = seq_g_q - seq_off;
    seq_row_ok = (seq_g_q >= seq_off) && (seq_rs < 5'(N));
    seq_row    = seq_rs[3:0];
    seq_pair   = fga_pkg::tree_step(seq_o_q, 1'b0);
    seq_qa     = seq_pair[5:3];
    seq_qb     = seq_pair[2:0];
    seq_issue  = 1'b0;
    tsub_issue = 1'b0;
    seq_adv    = 1'b0;
    if (state_q == StT && !seq_done_q) begin
      if (!seq_row_ok) begin
        seq_adv = 1'b1;
      end else if (seq_o_q != 3'd7) begin
        seq_issue = !mul_to_add && part_rdy_q[{seq_row, seq_qa}] && part_rdy_q[{seq_row, seq_qb}];
        seq_adv   = seq_issue;
      end else begin
        tsub_issue = !mul_to_add && !mut_order && part_rdy_q[{seq_row, 3'd0}] &&
                     acc_ld_q[seq_row] && !pending_q[seq_row];
        // Mutant ORDER: the T part waits for the R phase (part 0 keeps dot_k).
        seq_adv    = tsub_issue || (mut_order && part_rdy_q[{seq_row, 3'd0}]);
      end
    end
    // Mutant ORDER: acc_c -= dot_c once the R part of column c is in.
    presub_issue = state_q == StRDiv && mut_order && !last_q && !presub_q && !mul_to_add &&
                   !pending_q[c_q] && !(rd_en && rd_kind == RdR && rd_k == c_q);

    add_in_valid = mul_to_add || seq_issue || tsub_issue || presub_issue;
    if (mul_to_add && mul_tag_out.kind == MkR) begin
      add_a             = acc_q[mul_tag_out.k];
      add_b             = mul_result;
      add_sub           = 1'b1;
      add_tag_in.to_acc = 1'b1;
      add_tag_in.k      = mul_tag_out.k;
      add_tag_in.q      = 3'd0;
    end else if (mul_to_add) begin
      add_a             = part_q[{mul_tag_out.k, mul_tag_out.c[2:0]}];
      add_b             = mul_result;
      add_sub           = 1'b0;
      add_tag_in.to_acc = 1'b0;
      add_tag_in.k      = mul_tag_out.k;
      add_tag_in.q      = mul_tag_out.c[2:0];
    end else if (seq_issue) begin
      add_a             = part_q[{seq_row, seq_qa}];
      add_b             = part_q[{seq_row, seq_qb}];
      add_sub           = 1'b0;
      add_tag_in.to_acc = 1'b0;
      add_tag_in.k      = seq_row;
      add_tag_in.q      = seq_qa;
    end else begin
      // acc_k - dot_k (T-part subtraction, or the mutant's late one for column c_q)
      add_a             = acc_q[presub_issue ? c_q : seq_row];
      add_b             = part_q[{presub_issue ? c_q : seq_row, 3'd0}];
      add_sub           = 1'b1;
      add_tag_in.to_acc = 1'b1;
      add_tag_in.k      = presub_issue ? c_q : seq_row;
      add_tag_in.q      = 3'd0;
    end
  end

  // ---------------------------------------------------------------------------
  // Divide: acc_c / R_cc, acc_c taken from the add's output when it lands this cycle
  // ---------------------------------------------------------------------------
  logic acc_land, acc_fin, div_ok;
  always_comb begin
    acc_land   = add_out_valid && add_tag_out.to_acc && add_tag_out.k == c_q;
    acc_fin    = (!pending_q[c_q] || acc_land) && !(rd_en && rd_kind == RdR && rd_k == c_q);
    div_ok     = state_q == StRDiv && acc_fin && rdiag_vld_q &&
                 !(mut_order && !last_q && !presub_q);
    div_in_valid  = div_ok;
    div_a         = acc_land ? add_result : acc_q[c_q];
    div_b         = rdiag_q;
    div_tag_in.zd = (rdiag_q[30:0] == 31'd0);
    div_tag_in.c  = c_q;
  end

  // ---------------------------------------------------------------------------
  // Control
  // ---------------------------------------------------------------------------
  always_comb begin
    state_d     = state_q;
    last_d      = last_q;
    j_d         = j_q;
    bn_base_d   = bn_base_q;
    dl_base_d   = dl_base_q;
    rk_d        = rk_q;
    rw_d        = rw_q;
    rd_done_d   = rd_done_q;
    seq_g_d     = seq_g_q;
    seq_o_d     = seq_o_q;
    seq_done_d  = seq_done_q;
    c_d         = c_q;
    wait_d      = wait_q;
    presub_d    = presub_q;
    sw_act_d    = sw_act_q;
    sw_c_d      = sw_c_q;
    sw_k_d      = sw_k_q;
    rdiag_req_d = rdiag_req_q;
    rdiag_col_d = rdiag_col_q;
    rdiag_vld_d = rdiag_vld_q;
    pending_d   = pending_q;
    acc_ld_d    = acc_ld_q;
    part_rdy_d  = part_rdy_q;
    flags_d     = flags_q;
    zdiag_d     = zdiag_q;
    cyc_d       = cyc_q + 32'd1;
    cycles_d    = cycles_q;
    done_d      = 1'b0;

    // Reads.
    if (rd_phase) begin
      if (state_q == StD || rw_q == 4'd15) begin
        rw_d = 4'd0;
        rk_d = rk_q + 4'd1;
        if (rk_q == 4'(N - 1)) rd_done_d = 1'b1;
      end else begin
        rw_d = rw_q + 4'd1;
      end
    end
    if (rd_sweep) begin
      sw_k_d = sw_k_q - 4'd1;
      if (sw_k_q == 4'd0) sw_act_d = 1'b0;
    end
    if (rd_diag) rdiag_req_d = 1'b0;

    // Landing words and results.
    if (rd_vld_q && rd_kind_q == RdD) begin
      pending_d[rd_k_q] = 1'b0;
      acc_ld_d[rd_k_q]  = 1'b1;
    end
    if (rd_vld_q && rd_kind_q == RdDiag) rdiag_vld_d = 1'b1;
    if (mul_out_valid && mul_tag_out.kind == MkT && mul_tag_out.c == 4'd7)
      part_rdy_d[{mul_tag_out.k, 3'd7}] = 1'b1;
    if (add_out_valid) begin
      if (add_tag_out.to_acc) pending_d[add_tag_out.k] = 1'b0;
      else part_rdy_d[{add_tag_out.k, add_tag_out.q}] = 1'b1;
    end
    if (mul_out_valid) flags_d = flags_d | mul_status;
    if (add_out_valid) flags_d = flags_d | add_status;
    if (div_out_valid && !div_tag_out.zd) flags_d = flags_d | div_status;

    // Starts after landings: an operation that starts sets its accumulator pending.
    if (rd_en && (rd_kind == RdD || rd_kind == RdR)) pending_d[rd_k] = 1'b1;

    // Tree sequencer.
    if (seq_issue) begin
      part_rdy_d[{seq_row, seq_qa}] = 1'b0;
      part_rdy_d[{seq_row, seq_qb}] = 1'b0;
    end
    if (tsub_issue || presub_issue) pending_d[add_tag_in.k] = 1'b1;
    if (presub_issue) presub_d = 1'b1;
    if (seq_adv) begin
      seq_o_d = seq_o_q + 3'd1;
      if (seq_o_q == 3'd7) begin
        seq_g_d = seq_g_q + 5'd1;
        if (seq_g_q == 5'(N + 2)) seq_done_d = 1'b1;
      end
    end

    // Divide.
    if (div_ok) begin
      rdiag_vld_d = 1'b0;
      if (div_tag_in.zd) zdiag_d = 1'b1;
      if (c_q != 4'd0) begin
        rdiag_req_d = 1'b1;
        rdiag_col_d = c_q - 4'd1;
      end
    end

    unique case (state_q)
      StIdle: begin
        cyc_d = cyc_q;
        if (start_i) begin
          cyc_d     = 32'd1;
          flags_d   = 5'd0;
          zdiag_d   = 1'b0;
          last_d    = 1'b1;
          j_d       = keyframes_i - KfBits'(1);
          bn_base_d = BnAddrBits'((32'(keyframes_i) - 32'd1) * fga_pkg::BN_STRIDE);
          dl_base_d = DlAddrBits'((32'(keyframes_i) - 32'd1) * N);
          rk_d      = 4'd0;
          rw_d      = 4'd0;
          acc_ld_d  = '0;
          state_d   = (keyframes_i == '0) ? StFinish : StD;
        end
      end
      StD: begin
        if (rk_q == 4'(N - 1)) begin
          state_d     = StRDiv;
          c_d         = 4'(N - 1);
          presub_d    = 1'b0;
          rdiag_req_d = 1'b1;
          rdiag_col_d = 4'(N - 1);
        end
      end
      StT: begin
        if (rd_done_q && seq_done_q && pending_q == '0) begin
          state_d     = StRDiv;
          c_d         = 4'(N - 1);
          presub_d    = 1'b0;
          rdiag_req_d = 1'b1;
          rdiag_col_d = 4'(N - 1);
        end
      end
      StRDiv: begin
        if (div_ok) begin
          state_d = (c_q == 4'd0) ? StREnd : StRWait;
          // The sweep's first read goes out one cycle before the quotient.
          wait_d  = 4'(fga_pkg::QR_DIV_LAT - 3);
        end
      end
      StRWait: begin
        wait_d = wait_q - 4'd1;
        if (wait_q == 4'd0) begin
          sw_act_d = 1'b1;
          sw_c_d   = c_q;
          sw_k_d   = c_q - 4'd1;
          c_d      = c_q - 4'd1;
          presub_d = 1'b0;
          state_d  = StRDiv;
        end
      end
      StREnd: begin
        if (div_out_valid) begin
          if (j_q == '0) begin
            state_d = StFinish;
          end else begin
            // Next keyframe, an inner one.
            state_d    = StT;
            last_d     = 1'b0;
            j_d        = j_q - KfBits'(1);
            bn_base_d  = bn_base_q - BnAddrBits'(fga_pkg::BN_STRIDE);
            dl_base_d  = dl_base_q - DlAddrBits'(N);
            rk_d       = 4'd0;
            rw_d       = 4'd0;
            rd_done_d  = 1'b0;
            seq_g_d    = 5'd0;
            seq_o_d    = 3'd0;
            seq_done_d = 1'b0;
            acc_ld_d   = '0;
            part_rdy_d = '0;
          end
        end
      end
      StFinish: begin
        state_d  = StIdle;
        done_d   = 1'b1;
        cycles_d = cyc_q + 32'd1;
      end
      default: state_d = StIdle;
    endcase
  end

  // ---------------------------------------------------------------------------
  // Registers
  // ---------------------------------------------------------------------------
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q     <= StIdle;
      last_q      <= 1'b0;
      j_q         <= '0;
      bn_base_q   <= '0;
      dl_base_q   <= '0;
      rk_q        <= '0;
      rw_q        <= '0;
      rd_done_q   <= 1'b0;
      seq_g_q     <= '0;
      seq_o_q     <= '0;
      seq_done_q  <= 1'b0;
      c_q         <= '0;
      wait_q      <= '0;
      presub_q    <= 1'b0;
      sw_act_q    <= 1'b0;
      sw_c_q      <= '0;
      sw_k_q      <= '0;
      rdiag_req_q <= 1'b0;
      rdiag_col_q <= '0;
      rdiag_vld_q <= 1'b0;
      pending_q   <= '0;
      acc_ld_q    <= '0;
      part_rdy_q  <= '0;
      rd_vld_q    <= 1'b0;
      rd_kind_q   <= '0;
      rd_k_q      <= '0;
      rd_c_q      <= '0;
      flags_q     <= '0;
      zdiag_q     <= 1'b0;
      cyc_q       <= '0;
      cycles_q    <= '0;
      done_q      <= 1'b0;
      dl_we_q     <= 1'b0;
      dl_addr_q   <= '0;
    end else begin
      state_q     <= state_d;
      last_q      <= last_d;
      j_q         <= j_d;
      bn_base_q   <= bn_base_d;
      dl_base_q   <= dl_base_d;
      rk_q        <= rk_d;
      rw_q        <= rw_d;
      rd_done_q   <= rd_done_d;
      seq_g_q     <= seq_g_d;
      seq_o_q     <= seq_o_d;
      seq_done_q  <= seq_done_d;
      c_q         <= c_d;
      wait_q      <= wait_d;
      presub_q    <= presub_d;
      sw_act_q    <= sw_act_d;
      sw_c_q      <= sw_c_d;
      sw_k_q      <= sw_k_d;
      rdiag_req_q <= rdiag_req_d;
      rdiag_col_q <= rdiag_col_d;
      rdiag_vld_q <= rdiag_vld_d;
      pending_q   <= pending_d;
      acc_ld_q    <= acc_ld_d;
      part_rdy_q  <= part_rdy_d;
      rd_vld_q    <= rd_en;
      rd_kind_q   <= rd_kind;
      rd_k_q      <= rd_k;
      rd_c_q      <= rd_c;
      flags_q     <= flags_d;
      zdiag_q     <= zdiag_d;
      cyc_q       <= cyc_d;
      cycles_q    <= cycles_d;
      done_q      <= done_d;
      dl_we_q     <= div_out_valid;
      dl_addr_q   <= dl_base_q + DlAddrBits'(div_tag_out.c);
    end
  end

  // Wide datapath registers: not reset (the benches start them random).
  always_ff @(posedge clk_i) begin
    if (rd_vld_q && rd_kind_q == RdD) acc_q[rd_k_q] <= bn_data_i;
    if (rd_vld_q && rd_kind_q == RdDiag) rdiag_q <= bn_data_i;
    if (add_out_valid && add_tag_out.to_acc) acc_q[add_tag_out.k] <= add_result;
    if (add_out_valid && !add_tag_out.to_acc) part_q[{add_tag_out.k, add_tag_out.q}] <= add_result;
    if (mul_out_valid && mul_tag_out.kind == MkT && mul_tag_out.c < 4'd8)
      part_q[{mul_tag_out.k, mul_tag_out.c[2:0]}] <= mul_result;
    if (div_out_valid) begin
      delta_q[div_tag_out.c] <= div_value;
      dcol_q                 <= div_value;
    end
    dl_data_q <= div_value;
  end

  assign busy_o      = (state_q != StIdle);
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
      // One operation at a time writes an accumulator, from its start to its landing.
      if (rd_en && (rd_kind == RdD || rd_kind == RdR)) assert (!pending_q[rd_k]);
      if (tsub_issue || presub_issue) assert (!pending_q[add_tag_in.k]);
      // A sweep subtraction reads acc_k only while its own operation is the pending one.
      if (mul_to_add && mul_tag_out.kind == MkR) assert (pending_q[mul_tag_out.k]);
      // The two ways into the add never meet; acc and a partial never land on one word twice.
      assert (!(mul_to_add && (seq_issue || tsub_issue || presub_issue)));
      assert (!(rd_vld_q && rd_kind_q == RdD && add_out_valid && add_tag_out.to_acc &&
                add_tag_out.k == rd_k_q));
      // The second term of a partial meets a stored first term; tree steps ready operands.
      if (mul_to_add && mul_tag_out.kind == MkT)
        assert (!part_rdy_q[{mul_tag_out.k, mul_tag_out.c[2:0]}]);
      // The first product of a sweep meets its quotient at the divide's output; the
      // later ones find it in dcol_q.
      if (mul_in_valid && rd_kind_q == RdR && rd_k_q == rd_c_q - 4'd1)
        assert (div_out_valid && div_tag_out.c == rd_c_q);
      if (mul_in_valid && rd_kind_q == RdR && rd_k_q != rd_c_q - 4'd1) assert (!div_out_valid);
      // The divisor is read before it is needed and not overwritten before the divide.
      if (rd_vld_q && rd_kind_q == RdDiag) assert (!rdiag_vld_q);
      // The divide result lands where the control expects it.
      if (div_out_valid && state_q == StREnd) assert (div_tag_out.c == 4'd0);
      if (state_q == StT && !rd_done_q) assert (!sw_act_q && !rdiag_req_q);
    end
  end

endmodule
