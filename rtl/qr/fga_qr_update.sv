// fga_qr_update: one Update unit of the QR engine (docs/architecture.md, "QR engine").
//
// Holds up to two jobs (threads 0 and 1, each with its own bank of the lanes' partials).
// A job is a context, a reflection k (its row set S and v in the v buffer) and up to
// Lanes of the unit's own columns that have exactly k reflections applied. The job may
// be given as soon as the reflection is announced (S known, v holding x below row k);
// it waits for v_0 (in the v buffer) for the pivot row's term and for the publication
// (beta in the slot) for the scale. Lane l works on the job's column lane_col[l]; all lanes take the same
// operation in the same cycle, so one bank address and one v-buffer address serve them.
// A job's operations, in order:
//
//   init      the bank's partials := -0
//   D phase   for r in S, r > k (increasing): partial (r - k) mod K += v_r * y_r (K = QR_K)
//   tree      fga_pkg::tree_step, (0,1) (2,3) (0,2) for K = 4: P_a := P_a + P_b on the adder
//   row k     once v_0 is known: P_0 += v_0 * y_k (the pivot row's term last)
//   scale     t := beta * P_0
//   U phase   for r in S: y_r := y_r - t * v_r, written back to the bank
//   done      one-cycle pulse when the last write lands; the engine then marks the columns
//
// One operation issues per cycle, from the thread holding the chain's next pivot if it
// can go, else from the older thread, else from the younger: one job's reduction and
// waits are the other job's issue cycles. Every operation waits for its operands
// (per-partial ready counters) and a tree add, which enters the adder directly, for an
// adder slot not taken by a multiply issued QR_MUL_LAT cycles before.
//
// Entries outside a column's pattern are structural zeros (rd_present_i, read with the
// data): read as +0, and a D-phase term there is absent. Decisions go through one issue register; the banks and the v
// buffer are read asynchronously in the cycle after the decision.
module fga_qr_update #(
  parameter int unsigned Lanes   = 4,
  parameter int unsigned NCols   = 8,  // columns (banks) of this unit
  parameter int unsigned CtxBits = 2,
  // Derived; leave at their defaults.
  parameter int unsigned LocBits = (NCols > 1) ? $clog2(NCols) : 1,
  parameter int unsigned Slots   = 2 ** (CtxBits + 1)  // reflection slots {context, k mod 2}
) (
  input  logic                     clk_i,
  input  logic                     rst_ni,
  // Job
  output logic                     job_ready_o,
  input  logic                     job_valid_i,
  input  logic                     job_pivot_i,     // the job holds the next pivot column
  input  logic                     job_early_i,     // given before its reflection is announced
  input  logic [CtxBits-1:0]       job_ctx_i,
  input  logic                     job_slot_i,
  input  logic [5:0]               job_k_i,
  input  logic [63:0]              job_s_i,
  input  logic [Lanes-1:0]         job_lane_en_i,   // lanes 0 .. n-1
  input  logic [Lanes*LocBits-1:0] job_lane_col_i,  // local column of each lane
  // Reflection slots: v_0 in the v buffer, published (beta known), beta
  input  logic [Slots-1:0]         slot_v0_i,
  input  logic [Slots-1:0]         slot_pub_i,
  input  logic [Slots*32-1:0]      slot_beta_i,
  input  logic [Slots-1:0]         slot_null_i,     // published as a null reflection
  input  logic [Slots*64-1:0]      slot_vrow_i,     // rows already in the v buffer
  // Norm down-dating: the job holding the next pivot column (k + 1) holds its scale
  input  logic [Slots-1:0]         slot_hold_i,
  // v buffer
  output logic [CtxBits+6:0]       v_addr_o,        // {context, slot, row}
  input  logic [31:0]              v_data_i,
  // Column banks
  output logic [CtxBits+5:0]       rd_addr_o,       // {context, row}
  input  logic [NCols*32-1:0]      rd_data_i,
  input  logic [NCols-1:0]         rd_present_i,    // the entry may be non-zero (pattern bit)
  output logic [NCols-1:0]         wr_en_o,
  output logic [CtxBits+5:0]       wr_addr_o,
  output logic [NCols*32-1:0]      wr_data_o,
  // Completion
  output logic                     done_o,
  output logic [CtxBits-1:0]       done_ctx_o,
  output logic [63:0]              done_s_o,
  output logic [NCols-1:0]         done_cols_o,     // local columns that took the reflection
  output fga_pkg::fp_status_t      done_flags_o,
  output logic [3:0]               busy_lanes_o,    // lanes issuing a multiply-add this cycle
  // Each thread's job and the rows of its columns whose writes have landed (all rows
  // below th_bound_o; 64: every row), for the Evaluate unit's q reads behind it
  output logic [1:0]               th_act_o,
  output logic [2*CtxBits-1:0]     th_ctx_o,
  output logic [11:0]              th_k_o,
  output logic [2*NCols-1:0]       th_cols_o,
  output logic [13:0]              th_bound_o
);

  if (Lanes < 1 || Lanes > 8 || NCols < 1 || NCols > 32) begin : g_param_check
    $error("fga_qr_update: Lanes 1..8 and NCols 1..32, got %0d and %0d", Lanes, NCols);
  end

  // Ready counters: a value v set by a decision in cycle X reaches 0 in cycle X + 1 + v,
  // the first cycle in which a decision may read the result at the lane input (one
  // cycle after the decision). A partial written through the multiply (D phase, decided
  // at X) lands at the end of X + 1 + M + A (M, A: the multiply and add latencies, 3 and 4):
  // v = M + A; at the adder input, M cycles after the lane input, a D-phase term may follow
  // at v <= M + 1 (the lane forwards a partial to an add in the cycle it lands, so with
  // K = A partials a row issues every cycle). A tree add lands at X + 1 + A: v = A; a tree
  // add, which enters the adder at once, may go at v <= 1 on its operands; so may the
  // scale (the lane forwards partial 0 to its multiply), which lands at X + 1 + M: v = M.
  // The last bank write lands at the end of X + 1 + M + A.
  localparam logic [3:0] ReadyDot  = 4'(fga_pkg::QR_MUL_LAT + fga_pkg::QR_ADD_LAT);
  localparam logic [3:0] ReadyTree = 4'(fga_pkg::QR_ADD_LAT);
  localparam logic [3:0] ReadyMul  = 4'(fga_pkg::QR_MUL_LAT);
  localparam int unsigned MulSlack = fga_pkg::QR_MUL_LAT;
  localparam logic [3:0] ReadyAdd  = 4'(fga_pkg::QR_MUL_LAT + 1);
  localparam int unsigned K        = fga_pkg::QR_K;
  localparam int unsigned KBits    = fga_pkg::QR_KBITS;
  localparam logic [3:0] DoneWait  = 4'(fga_pkg::QR_MUL_LAT + fga_pkg::QR_ADD_LAT);

  typedef enum logic [2:0] {TIdle, TInit, TDot, TTree, TRow, TScale, TUpd, TDrain} phase_e;

  // ---------------------------------------------------------------------------
  // Threads
  // ---------------------------------------------------------------------------
  phase_e                   ph_q [2];
  phase_e                   ph_d [2];
  logic                     pivot_q [2];
  logic [CtxBits-1:0]       ctx_q [2];
  logic                     slot_q [2];
  logic [5:0]               k_q [2];
  logic [63:0]              s_q [2];
  logic [Lanes-1:0]         lane_en_q [2];
  logic [Lanes*LocBits-1:0] lane_col_q [2];
  logic [63:0]              rem_q [2];
  logic [63:0]              rem_d [2];
  logic [2:0]               step_q [2];     // tree step 0 .. K - 2
  logic [2:0]               step_d [2];
  logic [3:0]               rdy_q [2*K];    // {thread, partial}
  logic [3:0]               rdy_d [2*K];
  logic [3:0]               trdy_q [2];     // the scale
  logic [3:0]               trdy_d [2];
  logic [3:0]               wait_q [2];     // TDrain: cycles until the last write lands
  logic [3:0]               wait_d [2];
  logic                     older_q, older_d;  // the thread that took its job first
  // Early jobs (docs/architecture.md, "The early pivot job"): given while the other thread
  // still applies the reflection before to the same columns (its predecessor). Until that
  // job is done (pred_q) each row is read only once the predecessor's write of it has
  // landed: pred_row_q is the predecessor's next U-phase row, delayed by PredLag cycles.
  // v rows are read only once the Evaluate unit has copied them (vgate_q).
  localparam int unsigned PredLag = fga_pkg::QR_MUL_LAT + fga_pkg::QR_ADD_LAT;
  logic                     pred_q [2];
  logic                     vgate_q [2];
  logic                     kill_q [2];     // a null reflection: no write, no flag, no fill
  logic [6:0]               pred_row_q [2*PredLag];  // {thread, age}
  logic [MulSlack-1:0]      addhist_q, addhist_d;  // a multiply-add issued 1..M cycles ago

  logic       take;
  logic       take_thread;
  logic       dt;  // the thread whose done pulse this is (one at a time)
  assign dt = (ph_q[1] == TDrain && wait_q[1] == 4'd0 && !pred_q[1]);

  assign job_ready_o = (ph_q[0] == TIdle) || (ph_q[1] == TIdle);
  assign take        = job_valid_i && job_ready_o;
  assign take_thread = (ph_q[0] == TIdle) ? 1'b0 : 1'b1;

  logic swap, early, lag_mut;
  always_comb begin
    swap    = 1'b0;
    early   = 1'b0;
    lag_mut = 1'b0;
`ifdef FGA_MUTANTS
    swap    = (mutant == fga_pkg::MUT_QR_SWAP_PAIR);
    early   = (mutant == fga_pkg::MUT_QR_EARLY_ROW);
    lag_mut = (mutant == fga_pkg::MUT_QR_PRED_LAG);
`endif
  end

  // Row r of thread t's columns holds the predecessor's result (or it has none).
  function automatic logic row_in(input logic t, input logic [5:0] r);
    // (The mutant reads one cycle too early: the write lands in the cycle after.)
    row_in = !pred_q[t] || (lag_mut ? pred_row_q[32'(!t) * PredLag + PredLag - 2] :
                                      pred_row_q[32'(!t) * PredLag + PredLag - 1]) > {1'b0, r};
  endfunction

  // What each thread would issue this cycle, and whether it may.
  logic              can [2];
  fga_pkg::lane_op_e op [2];
  logic [5:0]        row [2];
  logic [KBits-1:0]  part [2];
  logic [KBits-1:0]  qa [2];
  logic [KBits-1:0]  qb [2];

  always_comb begin
    for (int t = 0; t < 2; t++) begin
      logic [2*KBits-1:0] ab;
      row[t]  = fga_pkg::lowest_set64(rem_q[t]);
      part[t] = KBits'(row[t] - k_q[t]);
      ab      = fga_pkg::tree_step(step_q[t], swap);
      qa[t]   = ab[2*KBits-1:KBits];
      qb[t]   = ab[KBits-1:0];
      can[t]  = 1'b0;
      op[t]   = fga_pkg::LaneNop;
      unique case (ph_q[t])
        TInit: begin
          op[t]  = fga_pkg::LaneInit;
          can[t] = 1'b1;
        end
        TDot: begin
          op[t]  = fga_pkg::LaneDot;
          can[t] = rdy_q[{t[0], part[t]}] <= ReadyAdd && row_in(t[0], row[t]) &&
                   (!vgate_q[t] || slot_vrow_i[{ctx_q[t], slot_q[t], row[t]}]);
        end
        TTree: begin
          op[t]  = fga_pkg::LaneTree;
          can[t] = rdy_q[{t[0], qa[t]}] <= 4'd1 && rdy_q[{t[0], qb[t]}] <= 4'd1 &&
                   !addhist_q[MulSlack-1];
        end
        TRow: begin
          // The pivot row's term, into partial 0 (part[t] = 0), once v_0 is known.
          op[t]  = fga_pkg::LaneDot;
          can[t] = (slot_v0_i[{ctx_q[t], slot_q[t]}] || early) &&
                   rdy_q[{t[0], KBits'(0)}] <= ReadyAdd && row_in(t[0], k_q[t]);
        end
        TScale: begin
          op[t]  = fga_pkg::LaneMul;
          // (Down-dating: the job holding column k + 1 writes it only after the Evaluate
          // unit has read it for q_{k+1}.)
          can[t] = rdy_q[{t[0], KBits'(0)}] <= 4'd1 && slot_pub_i[{ctx_q[t], slot_q[t]}] &&
                   !(pivot_q[t] && slot_hold_i[{ctx_q[t], slot_q[t]}]);
        end
        TUpd: begin
          op[t]  = fga_pkg::LaneUpd;
          can[t] = trdy_q[t] == 4'd0;
        end
        default: ;
      endcase
    end
  end

  // The thread that issues: the pivot's, else the older, else the younger.
  logic go, who;
  always_comb begin
    logic first;
    first = older_q;
    if (pivot_q[0] && !pivot_q[1] && ph_q[0] != TIdle) first = 1'b0;
    if (pivot_q[1] && !pivot_q[0] && ph_q[1] != TIdle) first = 1'b1;
    // An early job's predecessor goes first: its writes are what the early job reads.
    if (pred_q[0]) first = 1'b1;
    if (pred_q[1]) first = 1'b0;
    go  = can[first] || can[!first];
    who = can[first] ? first : !first;
  end

  // Issue register: the decision of the previous cycle, as the lanes see it.
  logic              iss_valid_q;
  fga_pkg::lane_op_e iss_op_q;
  logic              iss_t_q;
  logic [5:0]        iss_row_q;
  logic [KBits-1:0]  iss_q_q, iss_qa_q, iss_qb_q;
  // An early job's row in its predecessor's rows: the predecessor's columns hold it (a
  // fill the pattern takes only at that job's completion); the early job's other columns
  // (already past that reflection, without a term in it) do not.
  logic [NCols-1:0]  iss_pcols_q;
  logic [NCols-1:0]  cols_of_thread [2];
  always_comb begin
    for (int t = 0; t < 2; t++) begin
      cols_of_thread[t] = '0;
      for (int l = 0; l < Lanes; l++)
        if (lane_en_q[t][l]) cols_of_thread[t][lane_col_q[t][l*LocBits +: LocBits]] = 1'b1;
    end
  end

  // ---------------------------------------------------------------------------
  // Thread state
  // ---------------------------------------------------------------------------
  always_comb begin
    older_d   = older_q;
    addhist_d = {addhist_q[MulSlack-2:0], go && (op[who] == fga_pkg::LaneDot ||
                                                 op[who] == fga_pkg::LaneUpd)};
    done_o    = 1'b0;
    for (int i = 0; i < 2 * K; i++) rdy_d[i] = (rdy_q[i] != 4'd0) ? rdy_q[i] - 4'd1 : 4'd0;
    for (int t = 0; t < 2; t++) begin
      ph_d[t]   = ph_q[t];
      rem_d[t]  = rem_q[t];
      step_d[t] = step_q[t];
      trdy_d[t] = (trdy_q[t] != 4'd0) ? trdy_q[t] - 4'd1 : 4'd0;
      wait_d[t] = (wait_q[t] != 4'd0) ? wait_q[t] - 4'd1 : 4'd0;
      if (ph_q[t] == TDrain && wait_q[t] == 4'd0 && !pred_q[t]) begin
        // The last write lands in this cycle's bank write.
        done_o  = 1'b1;
        ph_d[t] = TIdle;
        older_d = !t[0];
      end
      if (go && who == t[0]) begin
        unique case (ph_q[t])
          TInit: begin
            ph_d[t]   = (rem_q[t] == 64'd0) ? TTree : TDot;  // S = {k}
            step_d[t] = 3'd0;
            for (int q = 0; q < K; q++) rdy_d[t*K + q] = 4'd1;
          end
          TDot: begin
            rdy_d[{t[0], part[t]}] = ReadyDot;
            rem_d[t] = rem_q[t] & ~(64'd1 << row[t]);
            if (rem_d[t] == 64'd0) begin
              ph_d[t]   = TTree;
              step_d[t] = 3'd0;
            end
          end
          TTree: begin
            rdy_d[{t[0], qa[t]}] = ReadyTree;
            step_d[t] = step_q[t] + 3'd1;
            if (step_q[t] == 3'(K - 2)) begin
              ph_d[t]  = TRow;
              rem_d[t] = 64'd1 << k_q[t];
            end
          end
          TRow: begin
            rdy_d[{t[0], KBits'(0)}] = ReadyDot;
            ph_d[t] = TScale;
          end
          TScale: begin
            trdy_d[t] = ReadyMul;
            rem_d[t]  = s_q[t];
            ph_d[t]   = TUpd;
          end
          TUpd: begin
            rem_d[t] = rem_q[t] & ~(64'd1 << row[t]);
            if (rem_d[t] == 64'd0) begin
              ph_d[t]   = TDrain;
              wait_d[t] = DoneWait;
            end
          end
          default: ;
        endcase
      end
      // An early job whose reflection is published null: its operations are dropped.
      if (ph_q[t] != TIdle && ph_q[t] != TUpd && ph_q[t] != TDrain &&
          slot_pub_i[{ctx_q[t], slot_q[t]}] && slot_null_i[{ctx_q[t], slot_q[t]}]) begin
        ph_d[t]   = TDrain;
        wait_d[t] = DoneWait;
      end
      if (take && take_thread == t[0]) begin
        ph_d[t]  = TInit;
        rem_d[t] = job_s_i & ~(64'd1 << job_k_i);
        if (ph_q[!t[0]] == TIdle) older_d = t[0];
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      for (int t = 0; t < 2; t++) begin
        ph_q[t]    <= TIdle;
        pivot_q[t] <= 1'b0;
        rem_q[t]   <= '0;
        step_q[t]  <= '0;
        trdy_q[t]  <= '0;
        wait_q[t]  <= '0;
      end
      for (int i = 0; i < 2 * K; i++) rdy_q[i] <= '0;
      for (int t = 0; t < 2; t++) begin
        pred_q[t]  <= 1'b0;
        vgate_q[t] <= 1'b0;
        kill_q[t]  <= 1'b0;
      end
      for (int i = 0; i < 2 * PredLag; i++) pred_row_q[i] <= '0;
      older_q     <= 1'b0;
      addhist_q   <= '0;
      iss_valid_q <= 1'b0;
      iss_op_q    <= fga_pkg::LaneNop;
    end else begin
      for (int t = 0; t < 2; t++) begin
        ph_q[t]   <= ph_d[t];
        rem_q[t]  <= rem_d[t];
        step_q[t] <= step_d[t];
        trdy_q[t] <= trdy_d[t];
        wait_q[t] <= wait_d[t];
      end
      for (int i = 0; i < 2 * K; i++) rdy_q[i] <= rdy_d[i];
      for (int t = 0; t < 2; t++) begin
        // The predecessor's next row to write (64 once all are issued), then its age.
        pred_row_q[t*PredLag] <= (ph_q[t] == TUpd) ? {1'b0, fga_pkg::lowest_set64(rem_q[t])} :
                                 (ph_q[t] == TDrain || ph_q[t] == TIdle) ? 7'd64 : 7'd0;
        for (int a = 1; a < PredLag; a++) pred_row_q[t*PredLag + a] <= pred_row_q[t*PredLag + a - 1];
        // A job taken: none of its rows has landed (the line held the idle thread's 64s).
        if (take && take_thread == t[0])
          for (int a = 0; a < PredLag; a++) pred_row_q[t*PredLag + a] <= 7'd0;
        // Done with the predecessor once it is done (its done pulse: the other thread's).
        if (done_o && dt != t[0]) pred_q[t] <= 1'b0;
        if (ph_q[t] != TDrain && ph_d[t] == TDrain && ph_q[t] != TUpd) kill_q[t] <= 1'b1;
      end
      if (take) begin
        pivot_q[take_thread] <= job_pivot_i;
        pred_q[take_thread]  <= job_early_i && ph_q[!take_thread] != TIdle &&
                                !(done_o && dt != take_thread);
        vgate_q[take_thread] <= job_early_i;
        kill_q[take_thread]  <= 1'b0;
      end
      older_q     <= older_d;
      addhist_q   <= addhist_d;
      iss_valid_q <= go;
      iss_op_q    <= op[who];
    end
  end

  // Datapath and job registers: not reset.
  always_ff @(posedge clk_i) begin
    iss_t_q       <= who;
    iss_row_q     <= row[who];
    iss_q_q       <= (op[who] == fga_pkg::LaneTree) ? qa[who] : part[who];
    iss_qa_q      <= qa[who];
    iss_qb_q      <= qb[who];
    iss_pcols_q   <= (pred_q[who] && s_q[!who][row[who]]) ? cols_of_thread[!who] : '0;
    if (take) begin
      ctx_q[take_thread]      <= job_ctx_i;
      slot_q[take_thread]     <= job_slot_i;
      k_q[take_thread]        <= job_k_i;
      s_q[take_thread]        <= job_s_i;
      lane_en_q[take_thread]  <= job_lane_en_i;
      lane_col_q[take_thread] <= job_lane_col_i;
    end
  end

  // ---------------------------------------------------------------------------
  // Lanes
  // ---------------------------------------------------------------------------
  logic [CtxBits-1:0]       iss_ctx;
  logic [Lanes-1:0]         iss_lane_en;
  logic [Lanes*LocBits-1:0] iss_lane_col;
  assign iss_ctx      = ctx_q[iss_t_q];
  assign iss_lane_en  = lane_en_q[iss_t_q];
  assign iss_lane_col = lane_col_q[iss_t_q];
  logic [31:0] iss_beta;  // the scale's beta, from the job's (published) slot
  assign iss_beta     = slot_beta_i[{iss_ctx, slot_q[iss_t_q]}*32 +: 32];
  assign rd_addr_o    = {iss_ctx, iss_row_q};
  assign v_addr_o     = {iss_ctx, slot_q[iss_t_q], iss_row_q};

  logic [Lanes-1:0]    lane_wr_valid, lane_wr_bank, lane_idle;
  logic [Lanes*6-1:0]  lane_wr_row;
  logic [Lanes*32-1:0] lane_wr_data;
  logic [Lanes*10-1:0] lane_flags;
  logic                unused_lane;  // only lane 0's bank tag is needed; idle is for asserts
  assign unused_lane = ^{lane_wr_bank, lane_idle};

  for (genvar l = 0; l < Lanes; l++) begin : g_lane
    logic [LocBits-1:0] col;
    logic               present;
    logic [31:0]        y;
    logic [63:0]        unused_acc0;  // the scale reads partial 0 inside the lane
    assign col  = iss_lane_col[l*LocBits +: LocBits];
    // A structural zero reads as +0, whatever the bank holds there.
    // (Before its predecessor is done, an early job's columns hold that reflection's rows
    // too, which the pattern takes at the predecessor's completion.)
    assign present = rd_present_i[col] || iss_pcols_q[col];
    assign y       = present ? rd_data_i[col*32 +: 32] : fga_pkg::FP_POS_ZERO;

    fga_qr_lane #(.Banks(2)) u_lane (
      .clk_i      (clk_i),
      .rst_ni     (rst_ni),
      .op_valid_i (iss_valid_q && iss_lane_en[l]),
      .op_i       (iss_op_q),
      .a_i        ((iss_op_q == fga_pkg::LaneMul) ? iss_beta : v_data_i),
      .b_i        (y),
      .present_i  (present),
      .q_i        (iss_q_q),
      .qa_i       (iss_qa_q),
      .qb_i       (iss_qb_q),
      .row_i      (iss_row_q),
      .bank_i     (iss_t_q),
      .wr_valid_o (lane_wr_valid[l]),
      .wr_bank_o  (lane_wr_bank[l]),
      .wr_row_o   (lane_wr_row[l*6 +: 6]),
      .wr_data_o  (lane_wr_data[l*32 +: 32]),
      .acc0_o     (unused_acc0),
      .flags_o    (lane_flags[l*10 +: 10]),
      .idle_o     (lane_idle[l])
    );
  end

  // Lane results to the banks of their columns. One operation issues per cycle, so the
  // writes of a cycle are one thread's (lane 0's bank), one row.
  logic                     wt;
  logic [Lanes-1:0]         wr_lane_en;
  logic [Lanes*LocBits-1:0] wr_lane_col;
  assign wt          = lane_wr_bank[0];
  assign wr_lane_en  = lane_en_q[wt];
  assign wr_lane_col = lane_col_q[wt];

  // Per column, an AND-OR over the lanes that hold it (at most one: the lanes' columns
  // are distinct), not a part-select at a run-time offset, which Yosys maps to a shifter
  // of all NCols x 32 bits per lane.
  always_comb begin
    wr_en_o   = '0;
    wr_data_o = '0;
    for (int c = 0; c < NCols; c++) begin
      for (int l = 0; l < Lanes; l++) begin
        if (wr_lane_en[l] && lane_wr_valid[l] && 32'(wr_lane_col[l*LocBits +: LocBits]) == c) begin
          wr_en_o[c]          = 1'b1;
          wr_data_o[c*32 +: 32] = wr_data_o[c*32 +: 32] | lane_wr_data[l*32 +: 32];
        end
      end
    end
  end
  assign wr_addr_o = {ctx_q[wt], lane_wr_row[5:0]};

  // Completion of the thread in TDrain whose wait ran out (one at a time: their last
  // writes are in different cycles).
  always_comb begin
    done_flags_o = '0;
    done_cols_o  = '0;
    busy_lanes_o = 4'd0;
    for (int l = 0; l < Lanes; l++) begin
      if (lane_en_q[dt][l]) begin
        if (!kill_q[dt])
          done_flags_o = done_flags_o | (dt ? lane_flags[l*10 + 5 +: 5] : lane_flags[l*10 +: 5]);
        done_cols_o[lane_col_q[dt][l*LocBits +: LocBits]] = 1'b1;
      end
      if (iss_valid_q && iss_lane_en[l] &&
          (iss_op_q == fga_pkg::LaneDot || iss_op_q == fga_pkg::LaneUpd))
        busy_lanes_o = busy_lanes_o + 4'd1;
    end
  end
  assign done_ctx_o = ctx_q[dt];

  // (The mutant's bound is a cycle early, as row_in's.)
  for (genvar t = 0; t < 2; t++) begin : g_thread_out
    assign th_act_o[t]                      = ph_q[t] != TIdle;
    assign th_ctx_o[t*CtxBits +: CtxBits]   = ctx_q[t];
    assign th_k_o[t*6 +: 6]                 = k_q[t];
    assign th_cols_o[t*NCols +: NCols]      = cols_of_thread[t];
    assign th_bound_o[t*7 +: 7]             = lag_mut ? pred_row_q[t*PredLag + PredLag - 2] :
                                                        pred_row_q[t*PredLag + PredLag - 1];
  end
  assign done_s_o   = kill_q[dt] ? 64'd0 : s_q[dt];

`ifdef FGA_MUTANTS
  int unsigned mutant;
  initial begin
    if (!$value$plusargs("fga_mutant=%d", mutant)) mutant = fga_pkg::MUT_NONE;
  end
`endif

`ifndef YOSYS
  // A job has lane 0 and the pivot row k; two threads never finish in one cycle.
  assert property (@(posedge clk_i) disable iff (!rst_ni)
                   take |-> (job_lane_en_i[0] && job_s_i[job_k_i]));
  logic both_done;  // (array elements inside SVA stop Verilator 5.006)
  assign both_done = ph_q[0] == TDrain && wait_q[0] == 4'd0 && !pred_q[0] && ph_q[1] == TDrain &&
                     wait_q[1] == 4'd0 && !pred_q[1];
  assert property (@(posedge clk_i) disable iff (!rst_ni) !both_done);
  // The pivot row's term is read only once v_0 is in the v buffer (the mutant reads x_0).
  logic row_early;
  assign row_early = go && ph_q[who] == TRow && !slot_v0_i[{ctx_q[who], slot_q[who]}];
  assert property (@(posedge clk_i) disable iff (!rst_ni) !row_early || early);
  // Lanes write the same row.
  for (genvar l = 1; l < Lanes; l++) begin : g_lockstep
    assert property (@(posedge clk_i) disable iff (!rst_ni)
                     (wr_lane_en[l] && lane_wr_valid[l]) |->
                     (lane_wr_valid[0] && lane_wr_row[l*6 +: 6] == lane_wr_row[5:0]));
  end
  // Two lanes of one job never hold the same column.
  for (genvar a = 0; a < Lanes; a++) begin : g_distinct
    for (genvar b = a + 1; b < Lanes; b++) begin : g_pair
      assert property (@(posedge clk_i) disable iff (!rst_ni)
                       (take && job_lane_en_i[b]) |->
                       job_lane_col_i[a*LocBits +: LocBits] != job_lane_col_i[b*LocBits +: LocBits]);
    end
  end
`endif

`ifndef YOSYS
  // Phase log (simulation only, +fga_phase_log; scripts/column_timeline.py reads it): one
  // line per thread phase change, "PH time U instance thread context k pivot phase".
  bit          plog_on;
  phase_e      plog_ph_q [2];
  initial plog_on = $test$plusargs("fga_phase_log");
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      for (int t = 0; t < 2; t++) plog_ph_q[t] <= TIdle;
    end else begin
      for (int t = 0; t < 2; t++) begin
        plog_ph_q[t] <= ph_q[t];
        if (plog_on && ph_q[t] != plog_ph_q[t])
          $display("PH %0d U %m %0d %0d %0d %0d %s", $time, t, ctx_q[t], k_q[t], pivot_q[t],
                   ph_q[t].name());
      end
    end
  end
`endif

endmodule
