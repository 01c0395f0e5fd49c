// fga_qr_evaluate: the Evaluate unit of the QR engine (docs/architecture.md, "QR engine").
//
// One thread per context, so that the chains of several blocks overlap on one lane,
// one square root and one divide. Pivot mode, for column k of a context
// (docs/arithmetic-order.md, "Householder elimination of one block"):
//   read the rows of S (k and the rows below k that may be non-zero) through the
//   engine's shared read port, copying each into the v buffer, and form
//   s = sumsq(x) with the thread's K = QR_K partials and the tree
//   s == +-0: publish a null reflection (rank-deficient column, R_kk = x_0)
//   else: announce the reflection (S is known and the v buffer holds x, so the Update
//         units may form the dot products' rows below k); root = sqrt(s);
//         alpha = sign(x_0) ? root : -root; v_0 = x_0 - alpha, written into the v buffer
//         as soon as it is known (the Update units' pivot-row terms may go);
//         beta = 1 / (s - x_0 * alpha); publish
// Residual mode: s = sumsq of the given rows of the given column, relative row index
// r - k (k = n_elim), +0 when there is no row.
//
// Two lanes (one when Threads = 1): thread t issues on lane t mod 2, each with its own
// read port and v-buffer write port, so two threads' pivot reads go side by side. On
// each lane one operation issues per cycle (the thread prio_i first, then a tree or
// scalar op before a pivot read, the lowest-numbered thread first), with the Update
// units' readiness rules (fga_qr_update); the lane's partial bank t / 2 is the thread's.
// The square root, the divide and the publication take one thread per cycle each.
module fga_qr_evaluate #(
  parameter int unsigned Threads = 4,  // = the engine's Contexts
  parameter int unsigned ColBits = 5,
  // Derived; leave at their defaults.
  parameter int unsigned TBits   = (Threads > 1) ? $clog2(Threads) : 1,
  parameter int unsigned ELanes  = (Threads > 1) ? 2 : 1,         // lanes
  parameter int unsigned TpL     = (Threads + ELanes - 1) / ELanes  // threads per lane
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  // Start thread ctx_i (= its context)
  output logic [Threads-1:0]   idle_o,
  input  logic                 start_i,
  input  logic                 residual_i,
  input  logic [TBits-1:0]     ctx_i,
  input  logic [5:0]           k_i,      // pivot column (pivot mode), n_elim (residual mode)
  input  logic [ColBits-1:0]   col_i,    // column read
  input  logic [63:0]          rows_i,   // rows read: S, or the residual rows
  input  logic [63:0]          pat_i,    // the column's pattern: rows outside read as +0
  input  logic [Threads*64-1:0] pend_i,  // per context: rows whose update has not landed
  input  logic [TBits-1:0]     prio_i,   // the thread that goes first (the oldest block)
  // Bank read ports, one per lane (lane 0's is shared with the engine's copy and output;
  // this unit has priority)
  output logic [ELanes-1:0]           aux_req_o,
  output logic [ELanes*(TBits+6)-1:0] aux_addr_o,
  output logic [ELanes*ColBits-1:0]   aux_col_o,
  input  logic [ELanes*32-1:0]        aux_data_i,
  // v buffer write ports, one per lane
  output logic [ELanes-1:0]           v_we_o,
  output logic [ELanes*(TBits+7)-1:0] v_addr_o,  // {context, slot, row}
  output logic [ELanes*32-1:0]        v_data_o,
  // A reflection announced (per thread = context): s is not zero, the v buffer holds
  // x for the rows of S (v_0 comes with the publication)
  output logic [Threads-1:0]   ann_o,
  output logic [Threads*64-1:0] ann_s_o,
  // v_0 of the thread's reflection written into the v buffer this cycle
  output logic [Threads-1:0]   v0_o,
  // Results: a reflection published, or a residual
  output logic                 pub_o,
  output logic                 res_o,
  output logic [TBits-1:0]     out_ctx_o,
  output logic                 out_slot_o,
  output logic [5:0]           out_k_o,
  output logic [63:0]          out_s_o,
  output logic [31:0]          out_beta_o,
  output logic [31:0]          out_alpha_o,  // R_kk; the residual in residual mode
  output logic                 out_null_o,
  output fga_pkg::fp_status_t  out_flags_o
);

  localparam logic [3:0] ReadyDot  = 4'(fga_pkg::QR_MUL_LAT + fga_pkg::QR_ADD_LAT);
  localparam logic [3:0] ReadyTree = 4'(fga_pkg::QR_ADD_LAT);
  localparam int unsigned MulSlack = fga_pkg::QR_MUL_LAT;
  // A D-phase term's add may read its partial in the cycle the partial's last add lands
  // (the lane forwards it), QR_MUL_LAT + 1 cycles after a decision; so may a tree add.
  localparam logic [3:0] ReadyAdd  = 4'(fga_pkg::QR_MUL_LAT + 1);
  localparam int unsigned K        = fga_pkg::QR_K;
  localparam int unsigned KBits    = fga_pkg::QR_KBITS;
  // A multiply's result leaves with that of an add issued ResGap cycles before it.
  localparam int unsigned ResGap   = fga_pkg::QR_ADD_LAT - fga_pkg::QR_MUL_LAT;
  if (fga_pkg::QR_ADD_LAT <= fga_pkg::QR_MUL_LAT) begin : g_lat_check
    $error("fga_qr_evaluate: the scalar schedule needs QR_ADD_LAT > QR_MUL_LAT");
  end

  typedef enum logic [3:0] {
    EIdle, EInit, EDot, ETree, EWaitS, ECheck, ESqrt, ESqrtWait, EV0, EMulP, EWaitP, EQ, EWaitQ,
    EDiv, EDivWait, EPub
  } phase_e;

  // Scalar results, by kind (with the thread in the lane's result id).
  localparam logic [1:0] IdV0 = 2'd0;  // x_0 - alpha
  localparam logic [1:0] IdP  = 2'd1;  // x_0 * alpha
  localparam logic [1:0] IdQ  = 2'd2;  // s - x_0 * alpha

  // ---------------------------------------------------------------------------
  // Threads
  // ---------------------------------------------------------------------------
  phase_e      ph_q [Threads];
  phase_e      ph_d [Threads];
  logic        residual_q [Threads];
  logic [5:0]  k_q [Threads];
  logic [ColBits-1:0] col_q [Threads];
  logic [63:0] s_rows_q [Threads];
  logic [63:0] pat_q [Threads];
  logic [63:0] rem_q [Threads];
  logic [63:0] rem_d [Threads];
  logic [2:0]  step_q [Threads];
  logic [2:0]  step_d [Threads];
  logic [3:0]  rdy_q [Threads*K];
  logic [3:0]  rdy_d [Threads*K];
  logic [31:0] x0_q [Threads];
  logic [31:0] sum_q [Threads];
  logic [31:0] alpha_q [Threads];
  logic [31:0] v0_q [Threads];
  logic [31:0] p_q [Threads];
  logic [31:0] q_q [Threads];
  logic [31:0] beta_q [Threads];
  logic [4:0]  unit_flags_q [Threads];  // square root and divide (no package struct in an array)
  logic [MulSlack-1:0] addhist_q [ELanes];  // per lane: a multiply-add issued 1..M cycles ago
  logic [MulSlack-1:0] addhist_d [ELanes];
  logic [ResGap-1:0]   reshist_q [ELanes];  // per lane: a scalar add issued 1..ResGap cycles ago
  logic [ResGap-1:0]   reshist_d [ELanes];
  logic [Threads-1:0]  v0_pend_q, v0_pend_d;       // v_0 known, not yet in the v buffer
  logic [Threads-1:0]  v0_in_q, v0_in_d;           // v_0 in the v buffer

  logic swap, late;
  always_comb begin
    swap = 1'b0;
    late = 1'b0;
`ifdef FGA_MUTANTS
    swap = (mutant == fga_pkg::MUT_QR_SWAP_PAIR);
    late = (mutant == fga_pkg::MUT_QR_LATE);
`endif
  end

  // Partial 0 of every bank of each lane (ECheck reads its sum there): thread t's in lane
  // t mod ELanes, bank t / ELanes.
  logic [ELanes*TpL*32-1:0] lane_acc0;
  logic [Threads*32-1:0]    acc0;  // by thread

  // Lane (per lane), square root and divide results, with their thread.
  logic [ELanes-1:0]            lane_res_valid;
  logic [ELanes*(TBits+2)-1:0]  lane_res_id;
  logic [ELanes*32-1:0]         lane_res;
  logic              sqrt_out, div_out;
  logic [TBits-1:0]  sqrt_tag, div_tag;
  logic [31:0]       sqrt_result, div_result;
  fga_pkg::fp_status_t sqrt_status, div_status;

  // What each thread would issue on the lane this cycle, and whether it may.
  logic              can [Threads];
  fga_pkg::lane_op_e op [Threads];
  logic [5:0]        row [Threads];
  logic [KBits-1:0]  part [Threads];
  logic [KBits-1:0]  qa [Threads];
  logic [KBits-1:0]  qb [Threads];
  logic [31:0]       opa [Threads];
  logic [31:0]       opb [Threads];
  logic [1:0]        rid [Threads];
  logic              add_wait [Threads];  // an adder op held by a pivot read's multiply
  logic              want_sqrt [Threads];
  logic              want_div [Threads];
  logic              want_pub [Threads];

  // alpha = -sigma * sqrt(s): the square root with the sign opposite to x_0's (the sign
  // flip of a NaN is the canonical NaN again).
  function automatic logic [31:0] alpha_of(input logic [31:0] root, input logic x0_neg);
    alpha_of = (x0_neg || root[30:22] == 9'h1FF) ? root : {~root[31], root[30:0]};
  endfunction

  always_comb begin
    for (int t = 0; t < Threads; t++) begin
      logic [2*KBits-1:0] ab;
      row[t]  = fga_pkg::lowest_set64(rem_q[t]);
      part[t] = KBits'(row[t] - k_q[t]);
      ab      = fga_pkg::tree_step(step_q[t], swap);
      qa[t]   = ab[2*KBits-1:KBits];
      qb[t]   = ab[KBits-1:0];
      can[t]  = 1'b0;
      add_wait[t] = 1'b0;
      op[t]   = fga_pkg::LaneNop;
      opa[t]  = x0_q[t];
      opb[t]  = alpha_q[t];
      rid[t]  = IdV0;
      want_sqrt[t] = ph_q[t] == ESqrt;
      want_div[t]  = ph_q[t] == EDiv;
      // A reflection is published once its v_0 is in the v buffer.
      want_pub[t]  = ph_q[t] == EPub && (residual_q[t] || sum_q[t][30:0] == 31'd0 || v0_in_q[t]);
      unique case (ph_q[t])
        EInit: begin
          op[t]  = fga_pkg::LaneInit;
          can[t] = 1'b1;
        end
        EDot: begin
          // A row still being updated by the pivot's last job waits for its write (the
          // mutant reads it at once).
          op[t]  = fga_pkg::LaneDot;
          can[t] = rdy_q[t*K + 32'(part[t])] <= ReadyAdd &&
                   (!pend_i[t*64 + 32'(row[t])] || late);
        end
        ETree: begin
          op[t]  = fga_pkg::LaneTree;
          can[t] = rdy_q[t*K + 32'(qa[t])] <= 4'd1 && rdy_q[t*K + 32'(qb[t])] <= 4'd1 &&
                   !addhist_q[t % ELanes][MulSlack-1];
          add_wait[t] = rdy_q[t*K + 32'(qa[t])] <= 4'd1 && rdy_q[t*K + 32'(qb[t])] <= 4'd1 &&
                        addhist_q[t % ELanes][MulSlack-1];
        end
        EV0: begin
          op[t]  = fga_pkg::LaneAdd;
          can[t] = !addhist_q[t % ELanes][MulSlack-1];
          add_wait[t] = addhist_q[t % ELanes][MulSlack-1];
        end
        EMulP: begin
          // Its result would leave with that of an add issued ResGap cycles before.
          op[t]  = fga_pkg::LaneMul;
          rid[t] = IdP;
          can[t] = !reshist_q[t % ELanes][ResGap-1];
        end
        EQ: begin
          op[t]  = fga_pkg::LaneAdd;
          opa[t] = sum_q[t];
          opb[t] = p_q[t];
          rid[t] = IdQ;
          can[t] = !addhist_q[t % ELanes][MulSlack-1];
          add_wait[t] = addhist_q[t % ELanes][MulSlack-1];
        end
        default: ;
      endcase
    end
  end

  // Per lane, one operation, and one square root, one divide and one publication per
  // cycle. On a lane, the thread prio_i (if it is the lane's) goes first: of two blocks of
  // a chain the younger waits for the older one's rows. Then a tree or scalar op of
  // another thread of the lane (one step of its chain), then another thread's pivot read
  // (the reads stream in as rows land), the lowest-numbered thread first. An adder op
  // whose slot a pivot read's multiply takes (decided MulSlack cycles before), and a v_0
  // waiting for the lane's v-buffer write port, hold the lane's other threads' pivot reads
  // until they have gone, and the first thread's too if they are its own.
  logic [ELanes-1:0] go, v0_go;
  logic [TBits-1:0]  who [ELanes];
  logic [TBits-1:0]  v0_who [ELanes];
  logic              sqrt_go, div_go, pub_go;
  logic [TBits-1:0]  sqrt_who, div_who, pub_who;
  logic [ELanes-1:0] dot_now;  // the lane's issue register holds a pivot read (v buffer write)

  always_comb begin
    sqrt_go = 1'b0;  sqrt_who = '0;
    div_go = 1'b0;   div_who = '0;
    pub_go = 1'b0;   pub_who = '0;
    for (int l = 0; l < ELanes; l++) begin
      logic hold_all, hold_other, prio_here;
      go[l] = 1'b0;     who[l] = '0;
      v0_go[l] = 1'b0;  v0_who[l] = '0;
      prio_here  = 32'(prio_i) % ELanes == l;
      hold_all   = prio_here && (v0_pend_q[prio_i] || add_wait[prio_i]);
      hold_other = 1'b0;
      for (int t = 0; t < Threads; t++)
        if (t % ELanes == l && (v0_pend_q[t] || add_wait[t])) hold_other = 1'b1;
      for (int t = Threads - 1; t >= 0; t--) begin
        if (t % ELanes == l && can[t] && op[t] == fga_pkg::LaneDot && !hold_other) begin
          go[l] = 1'b1; who[l] = TBits'(t);
        end
      end
      for (int t = Threads - 1; t >= 0; t--) begin
        if (t % ELanes == l && can[t] && op[t] != fga_pkg::LaneDot) begin
          go[l] = 1'b1; who[l] = TBits'(t);
        end
      end
      if (prio_here && can[prio_i] && (op[prio_i] != fga_pkg::LaneDot || !hold_all)) begin
        go[l] = 1'b1; who[l] = prio_i;
      end
      for (int t = Threads - 1; t >= 0; t--)
        if (t % ELanes == l && v0_pend_q[t]) begin v0_go[l] = 1'b1; v0_who[l] = TBits'(t); end
      // v_0 goes into the v buffer only in a cycle without a pivot read's copy on its port.
      if (dot_now[l]) v0_go[l] = 1'b0;
    end
    for (int t = Threads - 1; t >= 0; t--) begin
      if (want_sqrt[t]) begin sqrt_go = 1'b1; sqrt_who = TBits'(t); end
      if (want_div[t])  begin div_go = 1'b1;  div_who = TBits'(t);  end
      if (want_pub[t])  begin pub_go = 1'b1;  pub_who = TBits'(t);  end
    end
  end

  // Issue registers, per lane: the decision of the previous cycle, as the lane sees it.
  logic [ELanes-1:0] iss_valid_q;
  fga_pkg::lane_op_e iss_op_q [ELanes];
  logic [TBits-1:0]  iss_t_q [ELanes];
  logic [5:0]        iss_row_q [ELanes];
  logic [KBits-1:0]  iss_q_q [ELanes];
  logic [KBits-1:0]  iss_qa_q [ELanes];
  logic [KBits-1:0]  iss_qb_q [ELanes];
  logic [31:0]       iss_a_q [ELanes];
  logic [31:0]       iss_b_q [ELanes];
  logic [1:0]        iss_id_q [ELanes];

  logic [31:0] x [ELanes];  // the value read on each lane's port, structural zeros as +0
  always_comb begin
    for (int l = 0; l < ELanes; l++) begin
      x[l]       = pat_q[iss_t_q[l]][iss_row_q[l]] ? aux_data_i[l*32 +: 32] : fga_pkg::FP_POS_ZERO;
      dot_now[l] = iss_valid_q[l] && iss_op_q[l] == fga_pkg::LaneDot && !residual_q[iss_t_q[l]];
    end
  end

  // A lane result of kind id for thread t in this cycle (on the thread's lane).
  logic [2:0] res_hit [Threads];
  always_comb begin
    for (int t = 0; t < Threads; t++)
      for (int id = 0; id < 3; id++)
        res_hit[t][id] = lane_res_valid[t % ELanes] &&
                         lane_res_id[(t % ELanes)*(TBits+2) +: TBits+2] == {TBits'(t), 2'(id)};
  end

  always_comb begin
    v0_pend_d = v0_pend_q;
    v0_in_d   = v0_in_q;
    for (int l = 0; l < ELanes; l++) begin
      addhist_d[l] = {addhist_q[l][MulSlack-2:0], go[l] && op[who[l]] == fga_pkg::LaneDot};
      reshist_d[l] = ResGap'({reshist_q[l], go[l] && op[who[l]] == fga_pkg::LaneAdd});
      if (v0_go[l]) begin
        v0_pend_d[v0_who[l]] = 1'b0;
        v0_in_d[v0_who[l]]   = 1'b1;
      end
    end
    for (int i = 0; i < Threads * K; i++) rdy_d[i] = (rdy_q[i] != 4'd0) ? rdy_q[i] - 4'd1 : 4'd0;
    for (int t = 0; t < Threads; t++) begin
      ph_d[t]   = ph_q[t];
      rem_d[t]  = rem_q[t];
      step_d[t] = step_q[t];
      if (go[t % ELanes] && who[t % ELanes] == TBits'(t)) begin
        unique case (ph_q[t])
          EInit: begin
            ph_d[t] = (rem_q[t] == 64'd0) ? ETree : EDot;  // a residual without rows
            step_d[t] = 3'd0;
            for (int q = 0; q < K; q++) rdy_d[t*K + q] = 4'd1;
          end
          EDot: begin
            rdy_d[t*K + 32'(part[t])] = ReadyDot;
            rem_d[t] = rem_q[t] & ~(64'd1 << row[t]);
            if (rem_d[t] == 64'd0) begin
              ph_d[t]   = ETree;
              step_d[t] = 3'd0;
            end
          end
          ETree: begin
            rdy_d[t*K + 32'(qa[t])] = ReadyTree;
            step_d[t] = step_q[t] + 3'd1;
            if (step_q[t] == 3'(K - 2)) ph_d[t] = EWaitS;
          end
          EV0:   ph_d[t] = EMulP;
          EMulP: ph_d[t] = EWaitP;
          EQ:    ph_d[t] = EWaitQ;
          default: ;
        endcase
      end
      // s is in partial 0 one cycle after a decision could read it (the read is direct).
      if (ph_q[t] == EWaitS && rdy_q[t*K] == 4'd0) ph_d[t] = ECheck;
      if (ph_q[t] == ECheck) begin
        if (residual_q[t] || acc0[t*32 +: 31] == 31'd0) ph_d[t] = EPub;
        else ph_d[t] = ESqrt;
      end
      if (sqrt_go && sqrt_who == TBits'(t)) ph_d[t] = ESqrtWait;
      if (sqrt_out && sqrt_tag == TBits'(t)) ph_d[t] = EV0;
      if (res_hit[t][IdP]) ph_d[t] = EQ;
      if (res_hit[t][IdQ]) ph_d[t] = EDiv;
      if (div_go && div_who == TBits'(t)) ph_d[t] = EDivWait;
      if (div_out && div_tag == TBits'(t)) ph_d[t] = EPub;
      if (pub_go && pub_who == TBits'(t)) ph_d[t] = EIdle;
      if (res_hit[t][IdV0]) v0_pend_d[t] = 1'b1;
      if (start_i && ctx_i == TBits'(t)) begin
        ph_d[t]      = EInit;
        rem_d[t]     = rows_i;
        v0_pend_d[t] = 1'b0;
        v0_in_d[t]   = 1'b0;
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      for (int t = 0; t < Threads; t++) begin
        ph_q[t]   <= EIdle;
        rem_q[t]  <= '0;
        step_q[t] <= '0;
      end
      for (int i = 0; i < Threads * K; i++) rdy_q[i] <= '0;
      for (int l = 0; l < ELanes; l++) begin
        addhist_q[l] <= '0;
        reshist_q[l] <= '0;
        iss_op_q[l]  <= fga_pkg::LaneNop;
      end
      v0_pend_q   <= '0;
      v0_in_q     <= '0;
      iss_valid_q <= '0;
    end else begin
      for (int t = 0; t < Threads; t++) begin
        ph_q[t]   <= ph_d[t];
        rem_q[t]  <= rem_d[t];
        step_q[t] <= step_d[t];
      end
      for (int i = 0; i < Threads * K; i++) rdy_q[i] <= rdy_d[i];
      for (int l = 0; l < ELanes; l++) begin
        addhist_q[l] <= addhist_d[l];
        reshist_q[l] <= reshist_d[l];
        iss_op_q[l]  <= op[who[l]];
      end
      v0_pend_q   <= v0_pend_d;
      v0_in_q     <= v0_in_d;
      iss_valid_q <= go;
    end
  end

  // Datapath and thread registers: not reset.
  always_ff @(posedge clk_i) begin
    for (int l = 0; l < ELanes; l++) begin
      iss_t_q[l]   <= who[l];
      iss_row_q[l] <= row[who[l]];
      iss_q_q[l]   <= (op[who[l]] == fga_pkg::LaneTree) ? qa[who[l]] : part[who[l]];
      iss_qa_q[l]  <= qa[who[l]];
      iss_qb_q[l]  <= qb[who[l]];
      iss_a_q[l]   <= opa[who[l]];
      iss_b_q[l]   <= opb[who[l]];
      iss_id_q[l]  <= rid[who[l]];
    end
    for (int t = 0; t < Threads; t++) begin
      if (start_i && ctx_i == TBits'(t)) begin
        residual_q[t]   <= residual_i;
        k_q[t]          <= k_i;
        col_q[t]        <= col_i;
        s_rows_q[t]     <= rows_i;
        pat_q[t]        <= pat_i;
        x0_q[t]         <= fga_pkg::FP_POS_ZERO;
        unit_flags_q[t] <= '0;
      end
      if (iss_valid_q[t % ELanes] && iss_op_q[t % ELanes] == fga_pkg::LaneDot &&
          iss_t_q[t % ELanes] == TBits'(t) && iss_row_q[t % ELanes] == k_q[t])
        x0_q[t] <= x[t % ELanes];
      if (ph_q[t] == ECheck) sum_q[t] <= acc0[t*32 +: 32];
      if (sqrt_out && sqrt_tag == TBits'(t)) begin
        alpha_q[t]      <= alpha_of(sqrt_result, x0_q[t][31]);
        unit_flags_q[t] <= unit_flags_q[t] | sqrt_status;
      end
      if (res_hit[t][IdV0]) v0_q[t] <= lane_res[(t % ELanes)*32 +: 32];
      if (res_hit[t][IdP]) p_q[t] <= lane_res[(t % ELanes)*32 +: 32];
      if (res_hit[t][IdQ]) q_q[t] <= lane_res[(t % ELanes)*32 +: 32];
      if (div_out && div_tag == TBits'(t)) begin
        beta_q[t]       <= div_result;
        unit_flags_q[t] <= unit_flags_q[t] | div_status;
      end
    end
  end

  // ---------------------------------------------------------------------------
  // Datapath
  // ---------------------------------------------------------------------------
  // x goes to the lane's v-buffer port as it is read; v_0 replaces row k as soon as it is
  // known, in a cycle without a copy on that port.
  logic [ELanes*5*TpL-1:0] lane_flags;
  localparam int unsigned LBBits = (TpL > 1) ? $clog2(TpL) : 1;
  for (genvar l = 0; l < ELanes; l++) begin : g_lane
    logic              unused_wr_valid;
    logic [LBBits-1:0] unused_wr_bank;
    logic [5:0]        unused_wr_row;
    logic [31:0]       unused_wr_data;
    logic              lane_idle;
    logic [LBBits-1:0] bank;  // the thread's bank in this lane

    assign aux_req_o[l] = iss_valid_q[l] && iss_op_q[l] == fga_pkg::LaneDot;
    assign aux_addr_o[l*(TBits+6) +: TBits+6] = {iss_t_q[l], iss_row_q[l]};
    assign aux_col_o[l*ColBits +: ColBits]    = col_q[iss_t_q[l]];
    assign v_we_o[l] = dot_now[l] || v0_go[l];
    assign v_addr_o[l*(TBits+7) +: TBits+7] =
        dot_now[l] ? {iss_t_q[l], k_q[iss_t_q[l]][0], iss_row_q[l]}
                   : {v0_who[l], k_q[v0_who[l]][0], k_q[v0_who[l]]};
    assign v_data_o[l*32 +: 32] = dot_now[l] ? x[l] : v0_q[v0_who[l]];
    assign bank = LBBits'(32'(iss_t_q[l]) / ELanes);

    fga_qr_lane #(
      .ResIdWidth(TBits + 2),
      .Banks     (TpL)
    ) u_lane (
      .clk_i      (clk_i),
      .rst_ni     (rst_ni),
      .op_valid_i (iss_valid_q[l]),
      .op_i       (iss_op_q[l]),
      .a_i        ((iss_op_q[l] == fga_pkg::LaneDot) ? x[l] : iss_a_q[l]),
      .b_i        ((iss_op_q[l] == fga_pkg::LaneDot) ? x[l] : iss_b_q[l]),
      .present_i  (1'b1),
      .sub_i      (1'b1),
      .to_t_i     (1'b0),
      .q_i        (iss_q_q[l]),
      .qa_i       (iss_qa_q[l]),
      .qb_i       (iss_qb_q[l]),
      .row_i      (iss_row_q[l]),
      .res_id_i   ({iss_t_q[l], iss_id_q[l]}),
      .bank_i     (bank),
      .res_valid_o(lane_res_valid[l]),
      .res_id_o   (lane_res_id[l*(TBits+2) +: TBits+2]),
      .res_o      (lane_res[l*32 +: 32]),
      .wr_valid_o (unused_wr_valid),
      .wr_bank_o  (unused_wr_bank),
      .wr_row_o   (unused_wr_row),
      .wr_data_o  (unused_wr_data),
      .acc0_o     (lane_acc0[l*TpL*32 +: TpL*32]),
      .flags_o    (lane_flags[l*5*TpL +: 5*TpL]),
      .idle_o     (lane_idle)
    );
`ifndef YOSYS
    logic unused_idle;
    assign unused_idle = lane_idle;
`endif
  end

  // Thread t's partial 0 and lane flags: lane t mod ELanes, bank t / ELanes.
  logic [Threads*5-1:0] thr_flags;
  always_comb begin
    for (int t = 0; t < Threads; t++) begin
      acc0[t*32 +: 32]   = lane_acc0[((t % ELanes)*TpL + t / ELanes)*32 +: 32];
      thr_flags[t*5 +: 5] = lane_flags[((t % ELanes)*TpL + t / ELanes)*5 +: 5];
    end
  end
  always_comb begin
    v0_o = '0;
    for (int l = 0; l < ELanes; l++) if (v0_go[l]) v0_o[v0_who[l]] = 1'b1;
  end

  fga_fp_sqrt #(.Depth(fga_pkg::QR_SQRT_LAT), .TagWidth(TBits)) u_sqrt (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (sqrt_go),
    .a_i        (sum_q[sqrt_who]),
    .tag_i      (sqrt_who),
    .out_valid_o(sqrt_out),
    .result_o   (sqrt_result),
    .status_o   (sqrt_status),
    .tag_o      (sqrt_tag)
  );

  fga_fp_div #(.Depth(fga_pkg::QR_DIV_LAT), .TagWidth(TBits)) u_div (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (div_go),
    .a_i        (fga_pkg::FP_ONE),
    .b_i        (q_q[div_who]),
    .tag_i      (div_who),
    .out_valid_o(div_out),
    .result_o   (div_result),
    .status_o   (div_status),
    .tag_o      (div_tag)
  );

  // ---------------------------------------------------------------------------
  // Results
  // ---------------------------------------------------------------------------
  always_comb begin
    idle_o = '0;
    for (int t = 0; t < Threads; t++) idle_o[t] = (ph_q[t] == EIdle);
  end

  always_comb begin
    for (int t = 0; t < Threads; t++) begin
      ann_o[t]               = ph_q[t] == ECheck && !residual_q[t] && acc0[t*32 +: 31] != 31'd0;
      ann_s_o[t*64 +: 64] = s_rows_q[t];
    end
  end

  assign pub_o       = pub_go && !residual_q[pub_who];
  assign res_o       = pub_go && residual_q[pub_who];
  assign out_ctx_o   = pub_who;
  assign out_slot_o  = k_q[pub_who][0];
  assign out_k_o     = k_q[pub_who];
  assign out_s_o     = s_rows_q[pub_who];
  assign out_beta_o  = beta_q[pub_who];
  // A null reflection (s = +-0) is published straight from ECheck's decision: its sum is
  // in sum_q, its R_kk is x_0. The residual is the sum itself (+0 without rows).
  assign out_null_o  = !residual_q[pub_who] && sum_q[pub_who][30:0] == 31'd0;
  assign out_alpha_o = residual_q[pub_who] ?
                       ((s_rows_q[pub_who] == 64'd0) ? fga_pkg::FP_POS_ZERO : sum_q[pub_who]) :
                       out_null_o ? x0_q[pub_who] : alpha_q[pub_who];
  assign out_flags_o = unit_flags_q[pub_who] | thr_flags[pub_who*5 +: 5];

`ifdef FGA_MUTANTS
  int unsigned mutant;
  initial begin
    if (!$value$plusargs("fga_mutant=%d", mutant)) mutant = fga_pkg::MUT_NONE;
  end
`endif

`ifndef YOSYS
  logic start_ok;  // (array elements inside SVA stop Verilator 5.006)
  assign start_ok = (ph_q[ctx_i] == EIdle) && (residual_i || rows_i[k_i]);
  assert property (@(posedge clk_i) disable iff (!rst_ni) start_i |-> start_ok);
`endif

`ifndef YOSYS
  // Phase log (simulation only, +fga_phase_log; scripts/column_timeline.py reads it): one
  // line per thread phase change, "PH time E thread k residual phase".
  bit          plog_on;
  phase_e      plog_ph_q [Threads];
  initial plog_on = $test$plusargs("fga_phase_log");
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      for (int t = 0; t < Threads; t++) plog_ph_q[t] <= EIdle;
    end else begin
      for (int t = 0; t < Threads; t++) begin
        plog_ph_q[t] <= ph_q[t];
        if (plog_on && ph_q[t] != plog_ph_q[t])
          $display("PH %0d E %0d %0d %0d %s", $time, t, k_q[t], residual_q[t], ph_q[t].name());
      end
    end
  end
`endif

endmodule
