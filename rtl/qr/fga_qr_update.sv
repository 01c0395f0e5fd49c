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
// With one issue pipe (Pipes = 1) one operation issues per cycle, from the thread holding
// the chain's next pivot if it can go, else from the older thread, else from the younger:
// one job's reduction and waits are the other job's issue cycles. With two, each thread
// has a pipe of its own (its own lanes, bank read port and v-buffer read port) and both
// issue in a cycle, except two U-phase rows that would write one column's bank in one
// cycle (the same local column of two contexts): then the first as above goes alone.
// Every operation waits for its operands
// (per-partial ready counters) and a tree add, which enters the adder directly, for an
// adder slot not taken by a multiply issued QR_MUL_LAT cycles before.
//
// Entries outside a column's pattern are structural zeros (rd_present_i, read with the
// data): read as +0, and a D-phase term there is absent. Decisions go through the pipe's
// issue register; the banks and the v buffer are read asynchronously in the cycle after
// the decision.
module fga_qr_update #(
  parameter int unsigned Lanes   = 4,
  parameter int unsigned NCols   = 8,  // columns (banks) of this unit
  parameter int unsigned CtxBits = 2,
  parameter int unsigned Pipes   = fga_pkg::QR_PIPES,  // issue pipes: 1 or 2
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
  // v buffer, one read per pipe
  output logic [Pipes*(CtxBits+7)-1:0] v_addr_o,    // {context, slot, row}
  input  logic [Pipes*32-1:0]      v_data_i,
  // Column banks, one read port per pipe
  output logic [Pipes*(CtxBits+6)-1:0] rd_addr_o,   // {context, row}
  input  logic [Pipes*NCols*32-1:0] rd_data_i,
  input  logic [Pipes*NCols-1:0]   rd_present_i,    // the entry may be non-zero (pattern bit)
  output logic [NCols-1:0]         wr_en_o,
  output logic [NCols-1:0]         wr_sel_o,        // the pipe whose address the write takes
  output logic [Pipes*(CtxBits+6)-1:0] wr_addr_o,
  output logic [NCols*32-1:0]      wr_data_o,
  // Completion
  output logic                     done_o,
  output logic [CtxBits-1:0]       done_ctx_o,
  output logic [63:0]              done_s_o,
  output logic [NCols-1:0]         done_cols_o,     // local columns that took the reflection
  output fga_pkg::fp_status_t      done_flags_o,
  output logic [4:0]               busy_lanes_o,    // lanes issuing a multiply-add this cycle
  // Each thread's job and the rows of its columns whose writes have landed (all rows
  // below th_bound_o; 64: every row), for the Evaluate unit's q reads behind it
  output logic [1:0]               th_act_o,
  output logic [2*CtxBits-1:0]     th_ctx_o,
  output logic [11:0]              th_k_o,
  output logic [2*NCols-1:0]       th_cols_o,
  output logic [13:0]              th_bound_o
);

  if (Lanes < 1 || Lanes > 8 || NCols < 1 || NCols > 32 || Pipes < 1 || Pipes > 2)
  begin : g_param_check
    $error("fga_qr_update: Lanes 1..8, NCols 1..32 and Pipes 1..2, got %0d, %0d and %0d",
           Lanes, NCols, Pipes);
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
  logic [MulSlack-1:0]      addhist_q [2];  // per pipe: a multiply-add issued 1..M cycles ago
  logic [MulSlack-1:0]      addhist_d [2];
  logic [Lanes-1:0]         lane_en_q [2];
  logic [Lanes*LocBits-1:0] lane_col_q [2];
  logic [NCols-1:0]         cols_of_thread [2];

  // Thread t's pipe.
  function automatic logic pipe_of(input logic t);
    pipe_of = (Pipes == 2) ? t : 1'b0;
  endfunction

  logic       take;
  logic       take_thread;
  logic [1:0] dready;  // the thread's last write lands in this cycle's bank write (or later)
  logic       dt;      // the thread whose done pulse this is (one at a time: thread 1 first)
  for (genvar t = 0; t < 2; t++) begin : g_dready
    assign dready[t] = ph_q[t] == TDrain && wait_q[t] == 4'd0 && !pred_q[t];
  end
  assign dt = dready[1];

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
                   !addhist_q[pipe_of(t[0])][MulSlack-1];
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

  always_comb begin
    for (int t = 0; t < 2; t++) begin
      cols_of_thread[t] = '0;
      for (int l = 0; l < Lanes; l++)
        if (lane_en_q[t][l]) cols_of_thread[t][lane_col_q[t][l*LocBits +: LocBits]] = 1'b1;
    end
  end

  // The thread that issues on each pipe. One pipe: the pivot's, else the older, else the
  // younger. Two: each thread on its own, but of two U-phase rows whose writes would meet
  // in a column's bank the first (as with one pipe) goes alone.
  logic go [2];
  logic who [2];
  always_comb begin
    logic first;
    first = older_q;
    if (pivot_q[0] && !pivot_q[1] && ph_q[0] != TIdle) first = 1'b0;
    if (pivot_q[1] && !pivot_q[0] && ph_q[1] != TIdle) first = 1'b1;
    // An early job's predecessor goes first: its writes are what the early job reads.
    if (pred_q[0]) first = 1'b1;
    if (pred_q[1]) first = 1'b0;
    if (Pipes == 1) begin
      go[0]  = can[first] || can[!first];
      who[0] = can[first] ? first : !first;
      go[1]  = 1'b0;
      who[1] = 1'b1;
    end else begin
      go[0]  = can[0];
      who[0] = 1'b0;
      go[1]  = can[1];
      who[1] = 1'b1;
      if (can[0] && can[1] && op[0] == fga_pkg::LaneUpd && op[1] == fga_pkg::LaneUpd &&
          (cols_of_thread[0] & cols_of_thread[1]) != '0) begin
        if (first) go[0] = 1'b0;
        else go[1] = 1'b0;
      end
    end
  end

  // Issue registers, per pipe: the decision of the previous cycle, as the lanes see it.
  logic [1:0]        iss_valid_q;
  fga_pkg::lane_op_e iss_op_q [2];
  logic              iss_t_q [2];
  logic [5:0]        iss_row_q [2];
  logic [KBits-1:0]  iss_q_q [2];
  logic [KBits-1:0]  iss_qa_q [2];
  logic [KBits-1:0]  iss_qb_q [2];
  // An early job's row in its predecessor's rows: the predecessor's columns hold it (a
  // fill the pattern takes only at that job's completion); the early job's other columns
  // (already past that reflection, without a term in it) do not.
  logic [NCols-1:0]  iss_pcols_q [2];

  // ---------------------------------------------------------------------------
  // Thread state
  // ---------------------------------------------------------------------------
  always_comb begin
    older_d   = older_q;
    for (int p = 0; p < 2; p++)
      addhist_d[p] = {addhist_q[p][MulSlack-2:0],
                      go[p] && (op[who[p]] == fga_pkg::LaneDot || op[who[p]] == fga_pkg::LaneUpd)};
    done_o    = 1'b0;
    for (int i = 0; i < 2 * K; i++) rdy_d[i] = (rdy_q[i] != 4'd0) ? rdy_q[i] - 4'd1 : 4'd0;
    for (int t = 0; t < 2; t++) begin
      ph_d[t]   = ph_q[t];
      rem_d[t]  = rem_q[t];
      step_d[t] = step_q[t];
      trdy_d[t] = (trdy_q[t] != 4'd0) ? trdy_q[t] - 4'd1 : 4'd0;
      wait_d[t] = (wait_q[t] != 4'd0) ? wait_q[t] - 4'd1 : 4'd0;
      if (dready[t] && dt == t[0]) begin
        // The last write lands in this cycle's bank write (or landed: the other thread's
        // done pulse went first).
        done_o  = 1'b1;
        ph_d[t] = TIdle;
        older_d = !t[0];
      end
      if (go[pipe_of(t[0])] && who[pipe_of(t[0])] == t[0]) begin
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
      iss_valid_q <= '0;
      for (int p = 0; p < 2; p++) begin
        addhist_q[p] <= '0;
        iss_op_q[p]  <= fga_pkg::LaneNop;
      end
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
      for (int p = 0; p < 2; p++) begin
        addhist_q[p]   <= addhist_d[p];
        iss_valid_q[p] <= go[p];
        iss_op_q[p]    <= op[who[p]];
      end
    end
  end

  // Datapath and job registers: not reset.
  always_ff @(posedge clk_i) begin
    for (int p = 0; p < 2; p++) begin
      iss_t_q[p]     <= who[p];
      iss_row_q[p]   <= row[who[p]];
      iss_q_q[p]     <= (op[who[p]] == fga_pkg::LaneTree) ? qa[who[p]] : part[who[p]];
      iss_qa_q[p]    <= qa[who[p]];
      iss_qb_q[p]    <= qb[who[p]];
      iss_pcols_q[p] <= (pred_q[who[p]] && s_q[!who[p]][row[who[p]]]) ? cols_of_thread[!who[p]] :
                                                                        '0;
    end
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
  // Lanes: Lanes per pipe (with one pipe, a bank of partials per thread in each lane)
  // ---------------------------------------------------------------------------
  localparam int unsigned LBanks = 3 - Pipes;
  logic [Lanes-1:0]    lane_wr_valid [2];
  logic [Lanes-1:0]    lane_wr_bank [2];
  logic [Lanes*6-1:0]  lane_wr_row [2];
  logic [Lanes*32-1:0] lane_wr_data [2];
  logic [Lanes*5-1:0]  thr_flags [2];  // per thread, each lane's flags of the thread's bank
  logic [Lanes-1:0]    lane_idle [2];
  logic                unused_lane;  // only lane 0's bank tag is needed; idle is for asserts
  assign unused_lane = ^{lane_wr_bank[0], lane_wr_bank[1], lane_idle[0], lane_idle[1]};

  for (genvar p = 0; p < 2; p++) begin : g_pipe
    if (p < Pipes) begin : g_on
      logic [CtxBits-1:0]       ictx;
      logic [Lanes-1:0]         ilane_en;
      logic [Lanes*LocBits-1:0] ilane_col;
      logic [31:0]              ibeta;  // the scale's beta, from the job's (published) slot
      assign ictx      = ctx_q[iss_t_q[p]];
      assign ilane_en  = lane_en_q[iss_t_q[p]];
      assign ilane_col = lane_col_q[iss_t_q[p]];
      assign ibeta     = slot_beta_i[{ictx, slot_q[iss_t_q[p]]}*32 +: 32];
      assign rd_addr_o[p*(CtxBits+6) +: CtxBits+6] = {ictx, iss_row_q[p]};
      assign v_addr_o[p*(CtxBits+7) +: CtxBits+7]  = {ictx, slot_q[iss_t_q[p]], iss_row_q[p]};

      for (genvar l = 0; l < Lanes; l++) begin : g_lane
        logic [LocBits-1:0]  col;
        logic                present;
        logic [31:0]         y;
        logic [LBanks*5-1:0] flags;
        logic [LBanks*32-1:0] unused_acc0;  // the scale reads partial 0 inside the lane
        assign col  = ilane_col[l*LocBits +: LocBits];
        // A structural zero reads as +0, whatever the bank holds there.
        // (Before its predecessor is done, an early job's columns hold that reflection's
        // rows too, which the pattern takes at the predecessor's completion.)
        assign present = rd_present_i[p*NCols + 32'(col)] || iss_pcols_q[p][col];
        // The column's word by an AND-OR over the columns lane l can hold (l and above).
        always_comb begin
          y = '0;
          for (int c = l; c < NCols; c++)
            if (32'(col) == c) y = y | rd_data_i[(p*NCols + c)*32 +: 32];
          if (!present) y = fga_pkg::FP_POS_ZERO;
        end

        fga_qr_lane #(.Banks(LBanks)) u_lane (
          .clk_i      (clk_i),
          .rst_ni     (rst_ni),
          .op_valid_i (iss_valid_q[p] && ilane_en[l]),
          .op_i       (iss_op_q[p]),
          .a_i        ((iss_op_q[p] == fga_pkg::LaneMul) ? ibeta : v_data_i[p*32 +: 32]),
          .b_i        (y),
          .present_i  (present),
          .q_i        (iss_q_q[p]),
          .qa_i       (iss_qa_q[p]),
          .qb_i       (iss_qb_q[p]),
          .row_i      (iss_row_q[p]),
          .bank_i     ((Pipes == 1) ? iss_t_q[p] : 1'b0),
          .wr_valid_o (lane_wr_valid[p][l]),
          .wr_bank_o  (lane_wr_bank[p][l]),
          .wr_row_o   (lane_wr_row[p][l*6 +: 6]),
          .wr_data_o  (lane_wr_data[p][l*32 +: 32]),
          .acc0_o     (unused_acc0),
          .flags_o    (flags),
          .idle_o     (lane_idle[p][l])
        );
        if (Pipes == 1) begin : g_banks
          assign thr_flags[0][l*5 +: 5] = flags[4:0];
          assign thr_flags[1][l*5 +: 5] = flags[LBanks*5-1 -: 5];
        end else begin : g_bank
          assign thr_flags[p][l*5 +: 5] = flags[4:0];
        end
      end
    end else begin : g_off
      assign lane_wr_valid[p] = '0;
      assign lane_wr_bank[p]  = '0;
      assign lane_wr_row[p]   = '0;
      assign lane_wr_data[p]  = '0;
      assign lane_idle[p]     = '1;
    end
  end

  // Lane results to the banks of their columns. A pipe's writes of a cycle are one
  // thread's (its lane 0's bank), one row; two pipes never write one column in a cycle.
  logic                     wt [2];
  logic [Lanes-1:0]         wr_lane_en [2];
  logic [Lanes*LocBits-1:0] wr_lane_col [2];
  always_comb begin
    for (int p = 0; p < 2; p++) begin
      wt[p]          = (Pipes == 1) ? lane_wr_bank[0][0] : p[0];
      wr_lane_en[p]  = lane_en_q[wt[p]];
      wr_lane_col[p] = lane_col_q[wt[p]];
    end
  end
  for (genvar p = 0; p < Pipes; p++) begin : g_wr_addr
    assign wr_addr_o[p*(CtxBits+6) +: CtxBits+6] = {ctx_q[wt[p]], lane_wr_row[p][5:0]};
  end

  // Per column, an AND-OR over the lanes that hold it (at most one a pipe: a job's lanes'
  // columns are distinct), not a part-select at a run-time offset, which Yosys maps to a
  // shifter of all NCols x 32 bits per lane.
  always_comb begin
    wr_en_o   = '0;
    wr_sel_o  = '0;
    wr_data_o = '0;
    for (int c = 0; c < NCols; c++) begin
      for (int p = 0; p < Pipes; p++) begin
        for (int l = 0; l < Lanes; l++) begin
          // (A job's lane l holds a local column at or above l: its candidates by rank.)
          if (l <= c && wr_lane_en[p][l] && lane_wr_valid[p][l] &&
              32'(wr_lane_col[p][l*LocBits +: LocBits]) == c) begin
            wr_en_o[c]            = 1'b1;
            wr_sel_o[c]           = p[0];
            wr_data_o[c*32 +: 32] = wr_data_o[c*32 +: 32] | lane_wr_data[p][l*32 +: 32];
          end
        end
      end
    end
  end

  // Completion of the thread dt (one at a time: of two whose last writes landed in one
  // cycle, thread 1 first).
  always_comb begin
    done_flags_o = '0;
    done_cols_o  = '0;
    busy_lanes_o = 5'd0;
    for (int l = 0; l < Lanes; l++) begin
      if (lane_en_q[dt][l]) begin
        if (!kill_q[dt]) done_flags_o = done_flags_o | thr_flags[dt][l*5 +: 5];
        done_cols_o[lane_col_q[dt][l*LocBits +: LocBits]] = 1'b1;
      end
      for (int p = 0; p < 2; p++)
        if (iss_valid_q[p] && lane_en_q[iss_t_q[p]][l] &&
            (iss_op_q[p] == fga_pkg::LaneDot || iss_op_q[p] == fga_pkg::LaneUpd))
          busy_lanes_o = busy_lanes_o + 5'd1;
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
  // (With one pipe, two threads never finish in one cycle.)
  logic both_done;  // (array elements inside SVA stop Verilator 5.006)
  assign both_done = Pipes == 1 && dready == 2'b11;
  assert property (@(posedge clk_i) disable iff (!rst_ni) !both_done);
  for (genvar p = 0; p < Pipes; p++) begin : g_pipe_checks
    // The pivot row's term is read only once v_0 is in the v buffer (the mutant reads x_0).
    logic row_early, wr0;
    logic [5:0] row0;
    assign row_early = go[p] && ph_q[who[p]] == TRow && !slot_v0_i[{ctx_q[who[p]], slot_q[who[p]]}];
    assert property (@(posedge clk_i) disable iff (!rst_ni) !row_early || early);
    // A pipe's lanes write the same row.
    assign wr0  = lane_wr_valid[p][0];
    assign row0 = lane_wr_row[p][5:0];
    for (genvar l = 1; l < Lanes; l++) begin : g_lockstep
      logic wr;
      logic [5:0] r;
      assign wr = wr_lane_en[p][l] && lane_wr_valid[p][l];
      assign r  = lane_wr_row[p][l*6 +: 6];
      assert property (@(posedge clk_i) disable iff (!rst_ni) wr |-> (wr0 && r == row0));
    end
  end
  // Two pipes never write one column in a cycle.
  if (Pipes == 2) begin : g_wr_apart
    logic [NCols-1:0] wcols [2];
    always_comb begin
      for (int p = 0; p < 2; p++) begin
        wcols[p] = '0;
        for (int l = 0; l < Lanes; l++)
          if (wr_lane_en[p][l] && lane_wr_valid[p][l])
            wcols[p][wr_lane_col[p][l*LocBits +: LocBits]] = 1'b1;
      end
    end
    logic meet;
    assign meet = (wcols[0] & wcols[1]) != '0;
    assert property (@(posedge clk_i) disable iff (!rst_ni) !meet);
  end
  // A job's lane l holds a local column at or above l (the engine gives the columns by
  // rank), which the lanes' operand selects and the write-back rely on.
  for (genvar l = 1; l < Lanes; l++) begin : g_lane_rank
    assert property (@(posedge clk_i) disable iff (!rst_ni)
                     (take && job_lane_en_i[l]) |-> 32'(job_lane_col_i[l*LocBits +: LocBits]) >= l);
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
