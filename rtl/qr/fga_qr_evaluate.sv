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
// Norm down-dating (Downdate, docs/arithmetic-order.md "Norm down-dating"): each pivot
// k + 1 < n_elim's thread also forms q_{k+1}, the sum of squares of column k + 1's rows
// k .. that may be non-zero, each row once reflection k - 1 has landed there (q_ready_i
// starts the reads, q_bound_i bounds the rows landed so far), in a second bank of
// partials. A third machine per thread, the q machine, does it from the pass's start,
// beside the stream machine, with a read port of its own per lane (qrd_*): its
// operations take the lane's multiply and add in the cycles the stream machine leaves
// (its copy and its read of y take none). Until those reads are done, the job of
// reflection k holding column k + 1 holds its scale (q_hold_o), so that it writes the
// column only after them.
// Pivot k >= 1 then reads y = R_{k-1,k} first (the
// down-date pipe: d = q_k - y * y and the guard q_k / 2 <= d <= q_k on the bit
// patterns) and copies S into the v buffer without arithmetic; a kept d is s (the scalar
// path starts at once, the announcement follows the copy), a rejected one sends the
// thread over S again with today's sum of squares.
//
// Two lanes (one when Threads = 1): thread t issues on lane lane_i[t] (its block's, which
// the engine alternates from one block loaded to the next), each with its own read port
// and v-buffer write port, so two consecutive blocks' pivot reads go side by side. On
// each lane one operation issues per cycle (the thread prio_i first, then a tree add
// before a read, the lowest-numbered thread first), with the Update units' readiness
// rules (fga_qr_update); the lane's partial banks t (the sums of squares) and
// Threads + t (q) are the thread's. Each thread has a stream machine (reads, trees, the
// announcement), the q machine and a scalar machine (square root to publication), so that a kept d
// starts the scalar path while S is still being copied. The scalar machine has its own
// multiply (x_0 * alpha) and add (v_0, then s - x_0 * alpha) beside the lanes, so it
// never waits for a lane's adder slot. The square root, the divide, the scalar multiply,
// the scalar add and the publication take one thread per cycle each (prio_i first for
// the multiply and the add).
module fga_qr_evaluate #(
  parameter int unsigned Threads  = 4,  // = the engine's Contexts
  parameter int unsigned ColBits  = 5,
  parameter bit          Downdate = fga_pkg::QR_DOWNDATE,
  // Derived; leave at their defaults.
  parameter int unsigned TBits   = (Threads > 1) ? $clog2(Threads) : 1,
  parameter int unsigned ELanes  = (Threads > 1) ? 2 : 1          // lanes
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  // Start thread ctx_i (= its context)
  output logic [Threads-1:0]   idle_o,
  input  logic                 start_i,
  input  logic                 residual_i,
  input  logic [TBits-1:0]     ctx_i,
  input  logic [5:0]           k_i,      // pivot column (pivot mode), n_elim (residual mode)
  input  logic [5:0]           nelim_i,  // the block's n_elim (pivot mode, down-dating)
  input  logic [ColBits-1:0]   col_i,    // column read
  input  logic [63:0]          rows_i,   // rows read: S, or the residual rows
  input  logic [63:0]          pat_i,    // the column's pattern: rows outside read as +0
  input  logic [Threads*64-1:0] pend_i,  // per context: rows whose update has not landed
  input  logic [TBits-1:0]     prio_i,   // the thread that goes first (the oldest block)
  input  logic [Threads-1:0]   lane_i,   // per context: the lane its block issues on
  // Down-dating, per context: column k + 1 (k = its pivot) has reflection k - 1 landed,
  // and its rows k .. that may be non-zero
  output logic [Threads*6-1:0]  q_k_o,      // each thread's pivot k
  input  logic [Threads-1:0]    q_ready_i,
  input  logic [Threads*64-1:0] q_rows_i,
  input  logic [Threads*7-1:0]  q_bound_i,  // rows below it hold reflection k - 1 (64: all)
  // Per reflection slot {context, k mod 2}: column k + 1's rows not yet read for q_{k+1};
  // the Update unit's job holding column k + 1 holds its scale (then its writes) meanwhile
  output logic [Threads*2-1:0]  q_hold_o,
  // Bank read ports, one per lane (lane 0's is shared with the engine's copy and output;
  // this unit has priority)
  output logic [ELanes-1:0]           aux_req_o,
  output logic [ELanes*(TBits+6)-1:0] aux_addr_o,
  output logic [ELanes*ColBits-1:0]   aux_col_o,
  input  logic [ELanes*32-1:0]        aux_data_i,
  // Bank read ports for q_{k+1}'s reads of column k + 1, one per lane, so that they go
  // beside the pivot pass's reads of column k
  output logic [ELanes-1:0]           qrd_req_o,
  output logic [ELanes*(TBits+6)-1:0] qrd_addr_o,
  output logic [ELanes*ColBits-1:0]   qrd_col_o,
  input  logic [ELanes*32-1:0]        qrd_data_i,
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
  localparam int unsigned Banks    = 2 * Threads;  // per lane: sums of squares, then q
  localparam int unsigned LBBits   = (Banks > 1) ? $clog2(Banks) : 1;

  // Stream phases (ph_q: reads, trees, the announcement) and scalar phases (sc_q: square
  // root to publication, EIdle when none) of one thread, in one type for the phase log.
  typedef enum logic [4:0] {
    EIdle, EInit, EDot, ETree, EWaitS, ECheck, EWaitG, EAnn, EQWait, EQInit, EQDot, EQTree,
    EQWaitS, EQLatch, ESqrt, ESqrtWait, EV0, EWaitP, EQ, EWaitQ, EDiv, EDivWait, EPub
  } phase_e;

  // What a read is for (the issue register's rd field).
  localparam logic [1:0] RdSum  = 2'd0;  // a term of the sum of squares (and the copy, pivot)
  localparam logic [1:0] RdCopy = 2'd1;  // the copy into the v buffer only
  localparam logic [1:0] RdY    = 2'd2;  // y = R_{k-1,k}, into the down-date pipe

  // ---------------------------------------------------------------------------
  // Threads
  // ---------------------------------------------------------------------------
  phase_e      ph_q [Threads];
  phase_e      ph_d [Threads];
  phase_e      sc_q [Threads];
  phase_e      sc_d [Threads];
  // The q machine (EQWait to EQLatch, EIdle when none): q_{k+1}'s reads, tree and latch,
  // beside the stream machine, on the lane's second read port; its rows and tree step.
  phase_e      qph_q [Threads];
  phase_e      qph_d [Threads];
  logic [63:0] qrem_q [Threads];
  logic [63:0] qrem_d [Threads];
  logic [2:0]  qstep_q [Threads];
  logic [2:0]  qstep_d [Threads];
  logic        residual_q [Threads];
  logic [5:0]  k_q [Threads];
  logic [ColBits-1:0] col_q [Threads];
  logic [63:0] s_rows_q [Threads];
  logic [63:0] pat_q [Threads];
  logic [63:0] rem_q [Threads];
  logic [63:0] rem_d [Threads];
  logic [2:0]  step_q [Threads];
  logic [2:0]  step_d [Threads];
  logic [3:0]  rdy_q [2*Threads*K];  // {bank (0 sums, 1 q), thread, partial}
  logic [3:0]  rdy_d [2*Threads*K];
  logic [31:0] x0_q [Threads];
  logic [31:0] sum_q [Threads];
  logic [31:0] root_q [Threads];
  logic [31:0] v0_q [Threads];
  logic [31:0] p_q [Threads];
  logic [31:0] q_q [Threads];
  logic [31:0] beta_q [Threads];
  logic [4:0]  unit_flags_q [Threads];  // square root, divide, down-date pipe, q of before
  logic [MulSlack-1:0] addhist_q [ELanes];  // per lane: a multiply-add issued 1..M cycles ago
  logic [MulSlack-1:0] addhist_d [ELanes];
  logic [Threads-1:0]  v0_pend_q, v0_pend_d;       // v_0 known, not yet in the v buffer
  // The scalar machine (EV0): x_0 * alpha and x_0 - alpha issued; x_0 * alpha back.
  logic [Threads-1:0]  p_sent_q, p_sent_d, v0_sent_q, v0_sent_d, p_have_q, p_have_d;
  logic [Threads-1:0]  v0_in_q, v0_in_d;           // v_0 in the v buffer
  logic [Threads-1:0]  x0_have_q, x0_have_d;       // x_0 read
  logic [Threads-1:0]  ann_done_q, ann_done_d;     // this pivot's reflection announced
  // Down-dating, per thread: this pivot down-dates (q_cur_q = q_k); its S is being copied
  // without arithmetic; the guard kept / rejected d; the pivot needs q_{k+1} and has read
  // its rows; q_next_q = q_{k+1} formed (q_nk_q = k + 1), its flags.
  logic [Threads-1:0]  dd_q, dd_d, copy_q, copy_d, keep_q, keep_d, rej_q, rej_d;
  logic [Threads-1:0]  qneed_q, qread_q, qread_d, qv_q, qv_d;
  /* verilator lint_off UNUSEDSIGNAL */  // q_k feeds only the down-date pipe (Downdate = 1)
  logic [31:0] q_cur_q [Threads];
  /* verilator lint_on UNUSEDSIGNAL */
  logic [31:0] q_next_q [Threads];
  logic [5:0]  q_nk_q [Threads];
  logic [4:0]  q_flags_q [Threads];

  /* verilator lint_off UNUSEDSIGNAL */  // the guard's mutant: only with Downdate = 1
  logic guard_mut;
  /* verilator lint_on UNUSEDSIGNAL */
  logic swap, late;
  always_comb begin
    swap = 1'b0;
    late = 1'b0;
    guard_mut = 1'b0;
`ifdef FGA_MUTANTS
    swap = (mutant == fga_pkg::MUT_QR_SWAP_PAIR);
    late = (mutant == fga_pkg::MUT_QR_LATE);
    guard_mut = (mutant == fga_pkg::MUT_QR_GUARD);
`endif
  end

  // Each thread's lane (lane_i: the engine alternates it from one block loaded to the
  // next, so that the two blocks of a chain read side by side whatever their contexts).
  logic ln [Threads];
  always_comb
    for (int t = 0; t < Threads; t++) ln[t] = (ELanes > 1) ? lane_i[t] : 1'b0;

  // Partial 0 of every bank of each lane: thread t's sums in bank t of its lane, its q in
  // bank Threads + t.
  logic [ELanes*Banks*32-1:0] lane_acc0;
  logic [Threads*32-1:0]    acc0, acc0_q;  // by thread: the sum of squares, q

  // Square root, divide and the scalar multiply and add: results, with their thread (the
  // add's tag also says whether it is s - x_0 * alpha or v_0).
  logic              sqrt_out, div_out, smul_out, sadd_out;
  logic [TBits-1:0]  sqrt_tag, div_tag, smul_tag;
  logic [TBits:0]    sadd_tag;
  logic [31:0]       sqrt_result, div_result, smul_result, sadd_result;
  fga_pkg::fp_status_t sqrt_status, div_status, smul_status, sadd_status;

  // The down-date pipes' results (one pipe per lane): d of thread g_t, kept or not.
  logic [ELanes-1:0]  g_valid, g_keep;
  logic [TBits-1:0]   g_t [ELanes];
  logic [31:0]        g_d [ELanes];
  logic [4:0]         g_flags [ELanes];

  // What each thread would issue on the lane this cycle, and whether it may.
  logic              can [Threads];
  logic              rd [Threads];       // the operation is a read (pivot, y, copy or q)
  logic [1:0]        rkind [Threads];
  fga_pkg::lane_op_e op [Threads];
  logic [5:0]        row [Threads];
  logic [KBits-1:0]  part [Threads];
  logic [KBits-1:0]  qa [Threads];
  logic [KBits-1:0]  qb [Threads];
  logic              add_wait [Threads];  // a tree add held by a pivot read's multiply
  // What each thread's q machine would issue (a lane operation on the q bank, its reads on
  // the second port), and whether it may.
  logic              qcan [Threads];
  fga_pkg::lane_op_e qop [Threads];
  logic [5:0]        qrow [Threads];
  logic [KBits-1:0]  qpart [Threads];
  logic [KBits-1:0]  qqa [Threads];
  logic [KBits-1:0]  qqb [Threads];
  logic              want_sqrt [Threads];
  logic              want_smul [Threads];  // x_0 * alpha
  logic              want_sadd [Threads];  // x_0 - alpha, or s - x_0 * alpha
  logic              want_div [Threads];
  logic              want_pub [Threads];
  logic [31:0]       alpha [Threads];

  // alpha = -sigma * sqrt(s): the square root with the sign opposite to x_0's (the sign
  // flip of a NaN is the canonical NaN again).
  function automatic logic [31:0] alpha_of(input logic [31:0] r, input logic x0_neg);
    alpha_of = (x0_neg || r[30:22] == 9'h1FF) ? r : {~r[31], r[30:0]};
  endfunction

  // The guard of down-dating: d kept if q * 2^-G <= d <= q on the bit patterns, with q
  // finite, positive and q * 2^-G normal: {sign, exponent} of q between G + 1 and 254 (so
  // a -0 sum is rejected); a negative d or a NaN fails the upper bound.
  function automatic logic guard_keeps(input logic [31:0] q, input logic [31:0] d,
                                       input logic no_lower);
    logic [31:0] shift;
    shift = 32'(fga_pkg::QR_GUARD_SHIFT) << 23;
    guard_keeps = 32'(q[31:23]) > 32'(fga_pkg::QR_GUARD_SHIFT) && q[31:23] < 9'h0FF &&
                  d <= q && (no_lower || d >= q - shift);
  endfunction

  always_comb begin
    for (int t = 0; t < Threads; t++) begin
      logic [2*KBits-1:0] ab, qab;
      int unsigned        b, bq;  // the trees' banks: the sums of squares, q
      row[t]  = fga_pkg::lowest_set64(rem_q[t]);
      part[t] = KBits'(row[t] - k_q[t]);
      ab      = fga_pkg::tree_step(step_q[t], swap);
      qa[t]   = ab[2*KBits-1:KBits];
      qb[t]   = ab[KBits-1:0];
      alpha[t] = alpha_of(root_q[t], x0_q[t][31]);
      b       = t;
      bq      = Threads + t;
      qrow[t]  = fga_pkg::lowest_set64(qrem_q[t]);
      qpart[t] = KBits'(qrow[t] - k_q[t]);
      qab      = fga_pkg::tree_step(qstep_q[t], swap);
      qqa[t]   = qab[2*KBits-1:KBits];
      qqb[t]   = qab[KBits-1:0];
      can[t]  = 1'b0;
      rd[t]   = 1'b0;
      rkind[t] = RdSum;
      add_wait[t] = 1'b0;
      op[t]   = fga_pkg::LaneNop;
      want_sqrt[t] = sc_q[t] == ESqrt;
      want_smul[t] = sc_q[t] == EV0 && x0_have_q[t] && !p_sent_q[t];
      want_sadd[t] = (sc_q[t] == EV0 && x0_have_q[t] && !v0_sent_q[t]) || sc_q[t] == EQ;
      want_div[t]  = sc_q[t] == EDiv;
      // A reflection is published once its v_0 is in the v buffer (after its
      // announcement).
      want_pub[t]  = sc_q[t] == EPub &&
                     (residual_q[t] || sum_q[t][30:0] == 31'd0 || v0_in_q[t]);
      // The stream's operation.
      unique case (ph_q[t])
        EInit: begin
          op[t]  = fga_pkg::LaneInit;
          can[t] = 1'b1;
        end
        EDot: begin
          // A row still being updated by the pivot's last job waits for its write (the
          // mutant reads it at once).
          rd[t]    = 1'b1;
          rkind[t] = (dd_q[t] && row[t] + 6'd1 == k_q[t]) ? RdY : copy_q[t] ? RdCopy : RdSum;
          op[t]    = (rkind[t] == RdSum) ? fga_pkg::LaneDot : fga_pkg::LaneNop;
          can[t]   = (rkind[t] != RdSum || rdy_q[t*K + 32'(part[t])] <= ReadyAdd) &&
                     (!pend_i[t*64 + 32'(row[t])] || late);
        end
        ETree: begin
          op[t]  = fga_pkg::LaneTree;
          can[t] = rdy_q[b*K + 32'(qa[t])] <= 4'd1 && rdy_q[b*K + 32'(qb[t])] <= 4'd1 &&
                   !addhist_q[ln[t]][MulSlack-1];
          add_wait[t] = rdy_q[b*K + 32'(qa[t])] <= 4'd1 && rdy_q[b*K + 32'(qb[t])] <= 4'd1 &&
                        addhist_q[ln[t]][MulSlack-1];
        end
        default: ;
      endcase
      // The q machine's operation.
      qcan[t] = 1'b0;
      qop[t]  = fga_pkg::LaneNop;
      unique case (qph_q[t])
        EQInit: begin
          qop[t]  = fga_pkg::LaneInit;
          qcan[t] = 1'b1;
        end
        EQDot: begin
          qop[t]  = fga_pkg::LaneDot;
          qcan[t] = rdy_q[bq*K + 32'(qpart[t])] <= ReadyAdd &&
                    q_bound_i[t*7 +: 7] > {1'b0, qrow[t]};
        end
        EQTree: begin
          qop[t]  = fga_pkg::LaneTree;
          qcan[t] = rdy_q[bq*K + 32'(qqa[t])] <= 4'd1 && rdy_q[bq*K + 32'(qqb[t])] <= 4'd1 &&
                    !addhist_q[ln[t]][MulSlack-1];
        end
        default: ;
      endcase
    end
  end

  // Per lane, one operation, and one square root, one divide, one scalar multiply, one
  // scalar add and one publication per cycle. On a lane, the thread prio_i (if it is the
  // lane's) goes first: of two blocks of a chain the younger waits for the older one's
  // rows. Then a tree add of another thread of the lane (one step of its chain), then
  // another thread's read (the reads stream in as rows land), the lowest-numbered thread
  // first. A tree add whose slot a pivot read's multiply takes (decided MulSlack cycles
  // before), and a v_0 waiting for the lane's v-buffer write port, hold the lane's other
  // threads' reads until they have gone, and the first thread's too if they are its own.
  // The scalar multiply and add go to the thread prio_i first, then the lowest-numbered.
  logic [ELanes-1:0] go, v0_go, qgo;
  logic [TBits-1:0]  who [ELanes];
  logic [TBits-1:0]  qwho [ELanes];
  logic [TBits-1:0]  v0_who [ELanes];
  logic              sqrt_go, div_go, pub_go, smul_go, sadd_go;
  logic [TBits-1:0]  sqrt_who, div_who, pub_who, smul_who, sadd_who;
  logic [ELanes-1:0] copy_now;  // the lane's issue register holds a read copied into v
  logic [Threads-1:0] v0_ready;  // v_0 known and its reflection announced

  always_comb begin
    v0_ready = v0_pend_q & ann_done_q;
    sqrt_go = 1'b0;  sqrt_who = '0;
    div_go = 1'b0;   div_who = '0;
    pub_go = 1'b0;   pub_who = '0;
    smul_go = 1'b0;  smul_who = '0;
    sadd_go = 1'b0;  sadd_who = '0;
    for (int l = 0; l < ELanes; l++) begin
      logic hold_all, hold_other, prio_here;
      go[l] = 1'b0;     who[l] = '0;
      v0_go[l] = 1'b0;  v0_who[l] = '0;
      prio_here  = 32'(ln[prio_i]) == l;
      hold_all   = prio_here && (v0_ready[prio_i] || add_wait[prio_i]);
      hold_other = 1'b0;
      for (int t = 0; t < Threads; t++)
        if (32'(ln[t]) == l && (v0_ready[t] || add_wait[t])) hold_other = 1'b1;
      for (int t = Threads - 1; t >= 0; t--) begin
        if (32'(ln[t]) == l && can[t] && rd[t] && !hold_other) begin
          go[l] = 1'b1; who[l] = TBits'(t);
        end
      end
      for (int t = Threads - 1; t >= 0; t--) begin
        if (32'(ln[t]) == l && can[t] && !rd[t]) begin
          go[l] = 1'b1; who[l] = TBits'(t);
        end
      end
      if (prio_here && can[prio_i] && (!rd[prio_i] || !hold_all)) begin
        go[l] = 1'b1; who[l] = prio_i;
      end
      for (int t = Threads - 1; t >= 0; t--)
        if (32'(ln[t]) == l && v0_ready[t]) begin v0_go[l] = 1'b1; v0_who[l] = TBits'(t); end
      // v_0 goes into the v buffer only in a cycle without a copy on its port.
      if (copy_now[l]) v0_go[l] = 1'b0;
      // The q machines' operation: the thread prio_i first, then the lowest-numbered; it
      // takes the lane's multiply and add only in a cycle without a stream operation there.
      qgo[l] = 1'b0;
      qwho[l] = '0;
      for (int t = Threads - 1; t >= 0; t--)
        if (32'(ln[t]) == l && qcan[t]) begin qgo[l] = 1'b1; qwho[l] = TBits'(t); end
      if (prio_here && qcan[prio_i]) qwho[l] = prio_i;
      if (go[l] && op[who[l]] != fga_pkg::LaneNop) qgo[l] = 1'b0;
    end
    for (int t = Threads - 1; t >= 0; t--) begin
      if (want_sqrt[t]) begin sqrt_go = 1'b1; sqrt_who = TBits'(t); end
      if (want_div[t])  begin div_go = 1'b1;  div_who = TBits'(t);  end
      if (want_pub[t])  begin pub_go = 1'b1;  pub_who = TBits'(t);  end
      if (want_smul[t]) begin smul_go = 1'b1; smul_who = TBits'(t); end
      if (want_sadd[t]) begin sadd_go = 1'b1; sadd_who = TBits'(t); end
    end
    if (want_smul[prio_i]) smul_who = prio_i;
    if (want_sadd[prio_i]) sadd_who = prio_i;
  end

  // Issue registers, per lane: the decision of the previous cycle, as the lane sees it.
  logic [ELanes-1:0] iss_valid_q;
  fga_pkg::lane_op_e iss_op_q [ELanes];
  logic [ELanes-1:0] iss_rd_q;
  logic [1:0]        iss_kind_q [ELanes];
  logic [TBits-1:0]  iss_t_q [ELanes];
  logic [5:0]        iss_row_q [ELanes];
  logic [KBits-1:0]  iss_q_q [ELanes];
  logic [KBits-1:0]  iss_qa_q [ELanes];
  logic [KBits-1:0]  iss_qb_q [ELanes];
  // The q machines' issue registers, per lane.
  logic [ELanes-1:0] qiss_valid_q;
  fga_pkg::lane_op_e qiss_op_q [ELanes];
  logic [TBits-1:0]  qiss_t_q [ELanes];
  logic [5:0]        qiss_row_q [ELanes];
  logic [KBits-1:0]  qiss_q_q [ELanes];
  logic [KBits-1:0]  qiss_qa_q [ELanes];
  logic [KBits-1:0]  qiss_qb_q [ELanes];

  // The value read on each lane's port: rows outside the column's pattern as +0; and on
  // its q port (which reads only the rows of column k + 1's pattern).
  logic [31:0] x [ELanes];
  logic [31:0] xq [ELanes];
  logic [ELanes-1:0] y_now;  // the lane's issue register holds the y read
  always_comb begin
    for (int l = 0; l < ELanes; l++) begin
      logic rdv;
      rdv        = iss_valid_q[l] && iss_rd_q[l];
      x[l]       = pat_q[iss_t_q[l]][iss_row_q[l]] ? aux_data_i[l*32 +: 32] :
                                                  fga_pkg::FP_POS_ZERO;
      xq[l]      = qrd_data_i[l*32 +: 32];
      copy_now[l] = rdv && (iss_kind_q[l] == RdCopy ||
                            (iss_kind_q[l] == RdSum && !residual_q[iss_t_q[l]]));
      y_now[l]   = rdv && iss_kind_q[l] == RdY;
    end
  end

  // The scalar multiply's and add's results for thread t in this cycle: x_0 * alpha,
  // v_0 and s - x_0 * alpha.
  logic [Threads-1:0] p_hit, v0_hit, q_hit;
  always_comb begin
    for (int t = 0; t < Threads; t++) begin
      p_hit[t]  = smul_out && smul_tag == TBits'(t);
      v0_hit[t] = sadd_out && sadd_tag == {TBits'(t), 1'b0};
      q_hit[t]  = sadd_out && sadd_tag == {TBits'(t), 1'b1};
    end
  end

  // A pivot started now down-dates: q_k was formed by the thread's pivot before.
  logic [Threads-1:0] start_dd;
  always_comb begin
    for (int t = 0; t < Threads; t++)
      start_dd[t] = Downdate && !residual_i && qv_q[t] && q_nk_q[t] == k_i && k_i != 6'd0;
  end

  // The down-date pipe's result for thread t in this cycle (on the thread's lane).
  logic [Threads-1:0] g_hit;
  always_comb begin
    for (int t = 0; t < Threads; t++)
      g_hit[t] = g_valid[ln[t]] && g_t[ln[t]] == TBits'(t);
  end

  always_comb begin
    v0_pend_d = v0_pend_q;
    v0_in_d   = v0_in_q;
    x0_have_d = x0_have_q;
    ann_done_d = ann_done_q;
    dd_d      = dd_q;
    copy_d    = copy_q;
    keep_d    = keep_q;
    rej_d     = rej_q;
    qread_d   = qread_q;
    qv_d      = qv_q;
    p_sent_d  = p_sent_q;
    v0_sent_d = v0_sent_q;
    p_have_d  = p_have_q;
    for (int l = 0; l < ELanes; l++) begin
      addhist_d[l] = {addhist_q[l][MulSlack-2:0], (go[l] && op[who[l]] == fga_pkg::LaneDot) ||
                                                   (qgo[l] && qop[qwho[l]] == fga_pkg::LaneDot)};
      if (v0_go[l]) begin
        v0_pend_d[v0_who[l]] = 1'b0;
        v0_in_d[v0_who[l]]   = 1'b1;
      end
    end
    for (int i = 0; i < 2 * Threads * K; i++)
      rdy_d[i] = (rdy_q[i] != 4'd0) ? rdy_q[i] - 4'd1 : 4'd0;
    for (int t = 0; t < Threads; t++) begin
      int unsigned bq;
      bq        = (Threads + t) * K;
      ph_d[t]   = ph_q[t];
      sc_d[t]   = sc_q[t];
      rem_d[t]  = rem_q[t];
      step_d[t] = step_q[t];
      qph_d[t]   = qph_q[t];
      qrem_d[t]  = qrem_q[t];
      qstep_d[t] = qstep_q[t];
      if (go[ln[t]] && who[ln[t]] == TBits'(t)) begin
        unique case (ph_q[t])
          EInit: begin
            ph_d[t] = (rem_q[t] == 64'd0) ? ETree : EDot;  // a residual without rows
            step_d[t] = 3'd0;
            for (int q = 0; q < K; q++) rdy_d[t*K + q] = 4'd1;
          end
          EDot: begin
            if (rkind[t] == RdSum) rdy_d[t*K + 32'(part[t])] = ReadyDot;
            rem_d[t] = rem_q[t] & ~(64'd1 << row[t]);
            if (rem_d[t] == 64'd0) begin
              step_d[t] = 3'd0;
              ph_d[t]   = copy_q[t] ? EWaitG : ETree;
            end
          end
          ETree: begin
            rdy_d[t*K + 32'(qa[t])] = ReadyTree;
            step_d[t] = step_q[t] + 3'd1;
            if (step_q[t] == 3'(K - 2)) ph_d[t] = EWaitS;
          end
          default: ;
        endcase
      end
      // The q machine: column k + 1's rows k .. (its reads behind the landing writes of
      // reflection k - 1 there), tree, latch.
      if (qgo[ln[t]] && qwho[ln[t]] == TBits'(t)) begin
        unique case (qph_q[t])
          EQInit: begin
            qph_d[t] = (qrem_q[t] == 64'd0) ? EQTree : EQDot;
            if (qrem_q[t] == 64'd0) qread_d[t] = 1'b1;  // no row of column k + 1 to read
            qstep_d[t] = 3'd0;
            for (int q = 0; q < K; q++) rdy_d[bq + q] = 4'd1;
          end
          EQDot: begin
            rdy_d[bq + 32'(qpart[t])] = ReadyDot;
            qrem_d[t] = qrem_q[t] & ~(64'd1 << qrow[t]);
            if (qrem_d[t] == 64'd0) begin
              qstep_d[t] = 3'd0;
              qph_d[t]   = EQTree;
              qread_d[t] = 1'b1;
            end
          end
          EQTree: begin
            rdy_d[bq + 32'(qqa[t])] = ReadyTree;
            qstep_d[t] = qstep_q[t] + 3'd1;
            if (qstep_q[t] == 3'(K - 2)) qph_d[t] = EQWaitS;
          end
          default: ;
        endcase
      end
      // s is in partial 0 one cycle after a decision could read it (the read is direct).
      if (ph_q[t] == EWaitS && rdy_q[t*K] == 4'd0) ph_d[t] = ECheck;
      if (ph_q[t] == ECheck) begin
        // The direct sum: a null reflection, a residual, or the scalar path.
        sc_d[t] = (residual_q[t] || acc0[t*32 +: 31] == 31'd0) ? EPub : ESqrt;
        if (!residual_q[t] && acc0[t*32 +: 31] != 31'd0) ann_done_d[t] = 1'b1;
        ph_d[t] = EIdle;
      end
      // Down-dating: the guard's decision; the copy done, announce (kept) or sum S.
      if (g_hit[t]) begin
        if (g_keep[ln[t]]) begin
          keep_d[t] = 1'b1;
          sc_d[t]   = ESqrt;
        end else begin
          rej_d[t] = 1'b1;
        end
      end
      if (ph_q[t] == EWaitG && keep_q[t]) ph_d[t] = EAnn;
      if (ph_q[t] == EWaitG && rej_q[t]) begin
        ph_d[t]   = EDot;
        rem_d[t]  = s_rows_q[t];
        copy_d[t] = 1'b0;
      end
      if (ph_q[t] == EAnn) begin
        ann_done_d[t] = 1'b1;
        ph_d[t] = EIdle;
      end
      if (qph_q[t] == EQWait && q_ready_i[t]) begin
        qph_d[t]  = EQInit;
        qrem_d[t] = q_rows_i[t*64 +: 64];
      end
      // q is in the q bank's partial 0 one cycle later (as s above).
      if (qph_q[t] == EQWaitS && rdy_q[bq] == 4'd0) qph_d[t] = EQLatch;
      if (qph_q[t] == EQLatch) begin
        qph_d[t] = EIdle;
        qv_d[t]  = 1'b1;
      end
      if (sqrt_go && sqrt_who == TBits'(t)) sc_d[t] = ESqrtWait;
      if (sqrt_out && sqrt_tag == TBits'(t)) sc_d[t] = EV0;
      // EV0: x_0 * alpha and v_0 = x_0 - alpha issue on the scalar multiply and add, in
      // one cycle when both are free; then s - x_0 * alpha once the product is back.
      if (sc_q[t] == EV0) begin
        p_sent_d[t]  = p_sent_q[t] || (smul_go && smul_who == TBits'(t));
        v0_sent_d[t] = v0_sent_q[t] || (sadd_go && sadd_who == TBits'(t));
        if (p_sent_d[t] && v0_sent_d[t]) sc_d[t] = (p_have_q[t] || p_hit[t]) ? EQ : EWaitP;
      end
      if (p_hit[t]) p_have_d[t] = 1'b1;
      if (sc_q[t] == EWaitP && (p_have_q[t] || p_hit[t])) sc_d[t] = EQ;
      if (sc_q[t] == EQ && sadd_go && sadd_who == TBits'(t)) sc_d[t] = EWaitQ;
      if (q_hit[t]) sc_d[t] = EDiv;
      if (div_go && div_who == TBits'(t)) sc_d[t] = EDivWait;
      if (div_out && div_tag == TBits'(t)) sc_d[t] = EPub;
      if (pub_go && pub_who == TBits'(t)) sc_d[t] = EIdle;
      if (v0_hit[t]) v0_pend_d[t] = 1'b1;
      if (iss_valid_q[ln[t]] && iss_rd_q[ln[t]] && iss_t_q[ln[t]] == TBits'(t) &&
          iss_row_q[ln[t]] == k_q[t])
        x0_have_d[t] = 1'b1;
      if (start_i && ctx_i == TBits'(t)) begin
        ph_d[t]      = EInit;
        sc_d[t]      = EIdle;
        rem_d[t]     = start_dd[t] ? (rows_i | (64'd1 << (k_i - 6'd1))) : rows_i;
        v0_pend_d[t] = 1'b0;
        v0_in_d[t]   = 1'b0;
        p_sent_d[t]  = 1'b0;
        v0_sent_d[t] = 1'b0;
        p_have_d[t]  = 1'b0;
        x0_have_d[t] = 1'b0;
        ann_done_d[t] = 1'b0;
        dd_d[t]      = start_dd[t];
        copy_d[t]    = start_dd[t];
        keep_d[t]    = 1'b0;
        rej_d[t]     = 1'b0;
        qv_d[t]      = 1'b0;
        qread_d[t]   = !(Downdate && !residual_i && k_i + 6'd1 < nelim_i);
        qph_d[t]     = (Downdate && !residual_i && k_i + 6'd1 < nelim_i) ? EQWait : EIdle;
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      for (int t = 0; t < Threads; t++) begin
        ph_q[t]   <= EIdle;
        sc_q[t]   <= EIdle;
        rem_q[t]  <= '0;
        step_q[t] <= '0;
        qph_q[t]   <= EIdle;
        qrem_q[t]  <= '0;
        qstep_q[t] <= '0;
      end
      for (int i = 0; i < 2 * Threads * K; i++) rdy_q[i] <= '0;
      for (int l = 0; l < ELanes; l++) begin
        addhist_q[l] <= '0;
        iss_op_q[l]  <= fga_pkg::LaneNop;
        qiss_op_q[l] <= fga_pkg::LaneNop;
      end
      v0_pend_q   <= '0;
      p_sent_q    <= '0;
      v0_sent_q   <= '0;
      p_have_q    <= '0;
      v0_in_q     <= '0;
      x0_have_q   <= '0;
      ann_done_q  <= '0;
      dd_q        <= '0;
      copy_q      <= '0;
      keep_q      <= '0;
      rej_q       <= '0;
      qread_q     <= '0;
      qv_q        <= '0;
      iss_valid_q <= '0;
      qiss_valid_q <= '0;
    end else begin
      for (int t = 0; t < Threads; t++) begin
        ph_q[t]   <= ph_d[t];
        sc_q[t]   <= sc_d[t];
        rem_q[t]  <= rem_d[t];
        step_q[t] <= step_d[t];
        qph_q[t]   <= qph_d[t];
        qrem_q[t]  <= qrem_d[t];
        qstep_q[t] <= qstep_d[t];
      end
      for (int i = 0; i < 2 * Threads * K; i++) rdy_q[i] <= rdy_d[i];
      for (int l = 0; l < ELanes; l++) begin
        addhist_q[l] <= addhist_d[l];
        iss_op_q[l]  <= op[who[l]];
        qiss_op_q[l] <= qop[qwho[l]];
      end
      v0_pend_q   <= v0_pend_d;
      p_sent_q    <= p_sent_d;
      v0_sent_q   <= v0_sent_d;
      p_have_q    <= p_have_d;
      v0_in_q     <= v0_in_d;
      x0_have_q   <= x0_have_d;
      ann_done_q  <= ann_done_d;
      dd_q        <= dd_d;
      copy_q      <= copy_d;
      keep_q      <= keep_d;
      rej_q       <= rej_d;
      qread_q     <= qread_d;
      qv_q        <= qv_d;
      iss_valid_q <= go;
      qiss_valid_q <= qgo;
    end
  end

  // Thread flags gathered at events below: the lane's (bank t, q bank).
  logic [Threads*5-1:0] thr_flags, thr_qflags;

  // Datapath and thread registers: not reset.
  always_ff @(posedge clk_i) begin
    for (int l = 0; l < ELanes; l++) begin
      iss_t_q[l]    <= who[l];
      iss_rd_q[l]   <= rd[who[l]];
      iss_kind_q[l] <= rkind[who[l]];
      iss_row_q[l]  <= row[who[l]];
      iss_q_q[l]    <= (op[who[l]] == fga_pkg::LaneTree) ? qa[who[l]] : part[who[l]];
      iss_qa_q[l]   <= qa[who[l]];
      iss_qb_q[l]   <= qb[who[l]];
      qiss_t_q[l]   <= qwho[l];
      qiss_row_q[l] <= qrow[qwho[l]];
      qiss_q_q[l]   <= (qop[qwho[l]] == fga_pkg::LaneTree) ? qqa[qwho[l]] : qpart[qwho[l]];
      qiss_qa_q[l]  <= qqa[qwho[l]];
      qiss_qb_q[l]  <= qqb[qwho[l]];
    end
    for (int t = 0; t < Threads; t++) begin
      if (start_i && ctx_i == TBits'(t)) begin
        residual_q[t]   <= residual_i;
        k_q[t]          <= k_i;
        col_q[t]        <= col_i;
        s_rows_q[t]     <= rows_i;
        pat_q[t]        <= pat_i;
        x0_q[t]         <= fga_pkg::FP_POS_ZERO;
        q_cur_q[t]      <= q_next_q[t];
        qneed_q[t]      <= Downdate && !residual_i && k_i + 6'd1 < nelim_i;
        // The flags of the q this pivot down-dates with are the block's from now on.
        unit_flags_q[t] <= start_dd[t] ? q_flags_q[t] : '0;
      end
      if (iss_valid_q[ln[t]] && iss_rd_q[ln[t]] && iss_t_q[ln[t]] == TBits'(t) &&
          iss_row_q[ln[t]] == k_q[t])
        x0_q[t] <= x[ln[t]];
      if (ph_q[t] == ECheck) sum_q[t] <= acc0[t*32 +: 32];
      if (g_hit[t] && g_keep[ln[t]]) sum_q[t] <= g_d[ln[t]];
      if (qph_q[t] == EQLatch) begin
        q_next_q[t]  <= acc0_q[t*32 +: 32];
        q_nk_q[t]    <= k_q[t] + 6'd1;
        q_flags_q[t] <= thr_qflags[t*5 +: 5];
      end
      if (sqrt_out && sqrt_tag == TBits'(t)) root_q[t] <= sqrt_result;
      if (v0_hit[t]) v0_q[t] <= sadd_result;
      if (p_hit[t]) p_q[t] <= smul_result;
      if (q_hit[t]) q_q[t] <= sadd_result;
      if (div_out && div_tag == TBits'(t)) beta_q[t] <= div_result;
      // The flags of the down-date pipe, the square root, the scalar multiply and add and
      // the divide, whichever of them come back this cycle (two may).
      if (!(start_i && ctx_i == TBits'(t)))
        unit_flags_q[t] <= unit_flags_q[t] |
            (g_hit[t] ? g_flags[ln[t]] : 5'd0) |
            ((sqrt_out && sqrt_tag == TBits'(t)) ? sqrt_status : 5'd0) |
            (p_hit[t] ? smul_status : 5'd0) |
            ((v0_hit[t] || q_hit[t]) ? sadd_status : 5'd0) |
            ((div_out && div_tag == TBits'(t)) ? div_status : 5'd0);
    end
  end

  // ---------------------------------------------------------------------------
  // Datapath
  // ---------------------------------------------------------------------------
  // x goes to the lane's v-buffer port as it is read; v_0 replaces row k as soon as it is
  // known (and announced), in a cycle without a copy on that port.
  logic [ELanes*5*Banks-1:0] lane_flags;
  for (genvar l = 0; l < ELanes; l++) begin : g_lane
    logic              unused_wr_valid;
    logic [LBBits-1:0] unused_wr_bank;
    logic [5:0]        unused_wr_row;
    logic [31:0]       unused_wr_data;
    logic              lane_idle;
    logic              lane_a;  // the stream machine's operation takes the multiply-add

    assign aux_req_o[l] = iss_valid_q[l] && iss_rd_q[l];
    assign aux_addr_o[l*(TBits+6) +: TBits+6] = {iss_t_q[l], iss_row_q[l]};
    assign aux_col_o[l*ColBits +: ColBits]    = col_q[iss_t_q[l]];
    assign qrd_req_o[l] = qiss_valid_q[l] && qiss_op_q[l] == fga_pkg::LaneDot;
    assign qrd_addr_o[l*(TBits+6) +: TBits+6] = {qiss_t_q[l], qiss_row_q[l]};
    assign qrd_col_o[l*ColBits +: ColBits]    = col_q[qiss_t_q[l]] + ColBits'(1);
    assign v_we_o[l] = copy_now[l] || v0_go[l];
    assign v_addr_o[l*(TBits+7) +: TBits+7] =
        copy_now[l] ? {iss_t_q[l], k_q[iss_t_q[l]][0], iss_row_q[l]}
                    : {v0_who[l], k_q[v0_who[l]][0], k_q[v0_who[l]]};
    assign v_data_o[l*32 +: 32] = copy_now[l] ? x[l] : v0_q[v0_who[l]];
    assign lane_a = iss_valid_q[l] && iss_op_q[l] != fga_pkg::LaneNop;

    fga_qr_lane #(
      .Banks     (Banks)
    ) u_lane (
      .clk_i      (clk_i),
      .rst_ni     (rst_ni),
      .op_valid_i (lane_a || qiss_valid_q[l]),
      .op_i       (lane_a ? iss_op_q[l] : qiss_op_q[l]),
      .a_i        (lane_a ? x[l] : xq[l]),
      .b_i        (lane_a ? x[l] : xq[l]),
      .present_i  (1'b1),
      .q_i        (lane_a ? iss_q_q[l] : qiss_q_q[l]),
      .qa_i       (lane_a ? iss_qa_q[l] : qiss_qa_q[l]),
      .qb_i       (lane_a ? iss_qb_q[l] : qiss_qb_q[l]),
      .row_i      (lane_a ? iss_row_q[l] : qiss_row_q[l]),
      .bank_i     (lane_a ? LBBits'(iss_t_q[l]) : LBBits'(32'(qiss_t_q[l]) + Threads)),
      .wr_valid_o (unused_wr_valid),
      .wr_bank_o  (unused_wr_bank),
      .wr_row_o   (unused_wr_row),
      .wr_data_o  (unused_wr_data),
      .acc0_o     (lane_acc0[l*Banks*32 +: Banks*32]),
      .flags_o    (lane_flags[l*5*Banks +: 5*Banks]),
      .idle_o     (lane_idle)
    );
`ifndef YOSYS
    logic unused_idle;
    assign unused_idle = lane_idle;
    // The two machines never take the lane's multiply-add in one cycle.
    assert property (@(posedge clk_i) disable iff (!rst_ni) !(lane_a && qiss_valid_q[l]));
`endif

    // The down-date pipe: d = q_k - y * y, then the guard.
    if (Downdate) begin : g_dd
      logic                mul_out, add_out;
      logic [31:0]         yy, d;
      logic [TBits-1:0]    mul_t;
      logic [TBits+4:0]    add_tag;
      fga_pkg::fp_status_t mul_st, add_st;
      fga_fp_mul #(.Depth(fga_pkg::QR_MUL_LAT), .TagWidth(TBits)) u_yy (
        .clk_i      (clk_i),
        .rst_ni     (rst_ni),
        .en_i       (1'b1),
        .in_valid_i (y_now[l]),
        .a_i        (x[l]),
        .b_i        (x[l]),
        .tag_i      (iss_t_q[l]),
        .out_valid_o(mul_out),
        .result_o   (yy),
        .status_o   (mul_st),
        .tag_o      (mul_t)
      );
      fga_fp_add #(.Depth(fga_pkg::QR_ADD_LAT), .TagWidth(TBits + 5)) u_d (
        .clk_i      (clk_i),
        .rst_ni     (rst_ni),
        .en_i       (1'b1),
        .in_valid_i (mul_out),
        .a_i        (q_cur_q[mul_t]),
        .b_i        (yy),
        .sub_i      (1'b1),
        .tag_i      ({mul_t, mul_st}),
        .out_valid_o(add_out),
        .result_o   (d),
        .status_o   (add_st),
        .tag_o      (add_tag)
      );
      assign g_valid[l] = add_out;
      assign g_t[l]     = add_tag[TBits+4:5];
      assign g_d[l]     = d;
      assign g_flags[l] = add_tag[4:0] | add_st;
      assign g_keep[l]  = guard_keeps(q_cur_q[add_tag[TBits+4:5]], d, guard_mut);
    end else begin : g_no_dd
      assign g_valid[l] = 1'b0;
      assign g_t[l]     = '0;
      assign g_d[l]     = '0;
      assign g_flags[l] = '0;
      assign g_keep[l]  = 1'b0;
`ifndef YOSYS
      logic unused_y;
      assign unused_y = y_now[l];
`endif
    end
  end

  // Thread t's partial 0 and lane flags: its lane's bank t; q bank Threads + t.
  always_comb begin
    for (int t = 0; t < Threads; t++) begin
      acc0[t*32 +: 32]     = '0;
      acc0_q[t*32 +: 32]   = '0;
      thr_flags[t*5 +: 5]  = '0;
      thr_qflags[t*5 +: 5] = '0;
      for (int l = 0; l < ELanes; l++) begin
        if (32'(ln[t]) == l) begin
          acc0[t*32 +: 32]     = lane_acc0[(l*Banks + t)*32 +: 32];
          acc0_q[t*32 +: 32]   = lane_acc0[(l*Banks + Threads + t)*32 +: 32];
          thr_flags[t*5 +: 5]  = lane_flags[(l*Banks + t)*5 +: 5];
          thr_qflags[t*5 +: 5] = lane_flags[(l*Banks + Threads + t)*5 +: 5];
        end
      end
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

  // The scalar path's multiply (x_0 * alpha) and add (v_0 = x_0 - alpha, then
  // s - x_0 * alpha), one thread a cycle each, beside the lanes: the scalar path never
  // waits for a lane's adder slot.
  logic sadd_is_q;  // the scalar add issued is s - x_0 * alpha
  assign sadd_is_q = sc_q[sadd_who] == EQ;
  fga_fp_mul #(.Depth(fga_pkg::QR_MUL_LAT), .TagWidth(TBits)) u_smul (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (smul_go),
    .a_i        (x0_q[smul_who]),
    .b_i        (alpha[smul_who]),
    .tag_i      (smul_who),
    .out_valid_o(smul_out),
    .result_o   (smul_result),
    .status_o   (smul_status),
    .tag_o      (smul_tag)
  );
  fga_fp_add #(.Depth(fga_pkg::QR_ADD_LAT), .TagWidth(TBits + 1)) u_sadd (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (sadd_go),
    .a_i        (sadd_is_q ? sum_q[sadd_who] : x0_q[sadd_who]),
    .b_i        (sadd_is_q ? p_q[sadd_who] : alpha[sadd_who]),
    .sub_i      (1'b1),
    .tag_i      ({sadd_who, sadd_is_q}),
    .out_valid_o(sadd_out),
    .result_o   (sadd_result),
    .status_o   (sadd_status),
    .tag_o      (sadd_tag)
  );

  // ---------------------------------------------------------------------------
  // Results
  // ---------------------------------------------------------------------------
  always_comb begin
    idle_o = '0;
    for (int t = 0; t < Threads; t++)
      idle_o[t] = (ph_q[t] == EIdle) && (sc_q[t] == EIdle) && (qph_q[t] == EIdle);
  end

  always_comb begin
    q_hold_o = '0;
    for (int t = 0; t < Threads; t++) begin
      q_k_o[t*6 +: 6] = k_q[t];
      q_hold_o[t*2 + 32'(k_q[t][0])] = qneed_q[t] && !qread_q[t];
    end
  end

  always_comb begin
    for (int t = 0; t < Threads; t++) begin
      ann_o[t] = (ph_q[t] == ECheck && !residual_q[t] && acc0[t*32 +: 31] != 31'd0) ||
                 ph_q[t] == EAnn;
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
                       out_null_o ? x0_q[pub_who] : alpha[pub_who];
  assign out_flags_o = unit_flags_q[pub_who] | thr_flags[pub_who*5 +: 5];

`ifdef FGA_MUTANTS
  int unsigned mutant;
  initial begin
    if (!$value$plusargs("fga_mutant=%d", mutant)) mutant = fga_pkg::MUT_NONE;
  end
`endif

`ifndef YOSYS
  logic start_ok;  // (array elements inside SVA stop Verilator 5.006)
  assign start_ok = (ph_q[ctx_i] == EIdle) && (sc_q[ctx_i] == EIdle) && (qph_q[ctx_i] == EIdle) &&
                    (residual_i || rows_i[k_i]);
  assert property (@(posedge clk_i) disable iff (!rst_ni) start_i |-> start_ok);
  // The guard decides before the direct sum's check would: ECheck of a down-dating pivot
  // comes only after a rejected d; a kept d starts the square root once.
  logic [Threads-1:0] check_dd, g_late;
  always_comb begin
    for (int t = 0; t < Threads; t++) begin
      check_dd[t] = ph_q[t] == ECheck && dd_q[t] && !rej_q[t];
      g_late[t]   = g_hit[t] && (keep_q[t] || rej_q[t] || !dd_q[t]);
    end
  end
  assert property (@(posedge clk_i) disable iff (!rst_ni) check_dd == '0);
  assert property (@(posedge clk_i) disable iff (!rst_ni) g_late == '0);
`endif

`ifndef YOSYS
  // Phase log (simulation only, +fga_phase_log; scripts/column_timeline.py reads it): one
  // line per thread phase change of either machine, "PH time E thread k residual phase".
  bit          plog_on;
  phase_e      plog_ph_q [Threads];
  phase_e      plog_sc_q [Threads];
  phase_e      plog_qph_q [Threads];
  initial plog_on = $test$plusargs("fga_phase_log");
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      for (int t = 0; t < Threads; t++) begin
        plog_ph_q[t] <= EIdle;
        plog_sc_q[t] <= EIdle;
        plog_qph_q[t] <= EIdle;
      end
    end else begin
      for (int t = 0; t < Threads; t++) begin
        plog_ph_q[t] <= ph_q[t];
        plog_sc_q[t] <= sc_q[t];
        plog_qph_q[t] <= qph_q[t];
        if (plog_on && qph_q[t] != plog_qph_q[t] && qph_q[t] != EIdle)
          $display("PH %0d E %0d %0d %0d %s", $time, t, k_q[t], residual_q[t], qph_q[t].name());
        if (plog_on && ph_q[t] != plog_ph_q[t] && ph_q[t] != EIdle)
          $display("PH %0d E %0d %0d %0d %s", $time, t, k_q[t], residual_q[t], ph_q[t].name());
        if (plog_on && sc_q[t] != plog_sc_q[t] && sc_q[t] != EIdle)
          $display("PH %0d E %0d %0d %0d %s", $time, t, k_q[t], residual_q[t], sc_q[t].name());
        if (plog_on && idle_o[t] &&
            !(plog_ph_q[t] == EIdle && plog_sc_q[t] == EIdle && plog_qph_q[t] == EIdle))
          $display("PH %0d E %0d %0d %0d %s", $time, t, k_q[t], residual_q[t], "EIdle");
      end
    end
  end
`endif

endmodule
