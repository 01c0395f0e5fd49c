// fga_qr_engine: the Householder QR engine (docs/architecture.md "QR engine",
// interface and formats in docs/qr-engine.md).
//
// Holds Contexts working blocks. The loader fills a free context from the input
// stream; the Evaluate unit turns each context's next pivot column into a reflection;
// NU Update units apply its reflections to the later columns in jobs of up to Lanes
// columns (a job may start once the reflection is announced, before it is published);
// the output streams a finished context out and frees it. This module
// holds the contexts' state and decides which work goes where:
//
//   per context   state, header, pattern of every column, per column the number of
//                 reflections applied and a busy bit, two reflection slots (k mod 2;
//                 announced: S known, v holding x; then v_0 in the v buffer; then
//                 published: beta known),
//                 R_kk per column, flags, status, the residual
//   skip          a column with no term in a reflection's rows (or a null reflection)
//                 takes it at once, without a job
//   jobs          an idle unit gets the columns of one (context, reflection); the one
//                 holding the next pivot column (k + 1) goes first
//   Evaluate      the next pivot k of a context once column k has k reflections and
//                 slot k mod 2 is free (and, for k < T, its forwarded row k is in); the
//                 residual once every column is done
//   forwarding    a block may take its first T rows from the block loaded before it
//                 (a chain solver's tau): row r is copied from that block's row h + r
//                 (h = its n_elim - T) once final, column h + c to column c and the
//                 last column to the last; the block before is kept until then
module fga_qr_engine #(
  parameter int unsigned MaxRows  = 54,
  parameter int unsigned MaxCols  = 31,
  parameter int unsigned NU       = 5,
  parameter int unsigned Lanes    = 8,
  parameter int unsigned Contexts = 4,
  // Contexts c with c mod Groups = g use only the NU / Groups units of group g: blocks of
  // different groups run side by side instead of taking turns on every unit.
  parameter int unsigned Groups   = 1
) (
  input  logic          clk_i,
  input  logic          rst_ni,
  input  logic          in_valid_i,
  output logic          in_ready_o,
  input  logic [31:0]   in_data_i,
  input  logic          in_last_i,
  output logic          out_valid_o,
  input  logic          out_ready_i,
  output logic [31:0]   out_data_o,
  output logic          out_last_o,
  output logic          done_o,
  output logic [7:0]    done_tag_o,
  input  logic [3:0]    lane_limit_i,
  output logic [31:0]   cycles_o,
  output logic [31:0]   blocks_o,
  output logic [31:0]   lane_busy_o
);

  if (MaxRows < 1 || MaxRows > 64 || MaxCols < 2 || MaxCols > 32 || NU < 1 || NU > 8 ||
      Lanes < 1 || Lanes > 8 || Contexts < 2 || Contexts > 8 || Groups < 1 ||
      NU % Groups != 0 || Contexts % Groups != 0) begin : g_param_check
    $error("fga_qr_engine: MaxRows 1..64, MaxCols 2..32, NU 1..8, Lanes 1..8, Contexts 2..8, Groups dividing NU and Contexts");
  end

  localparam int unsigned CtxBits  = $clog2(Contexts);
  localparam logic [63:0] RowMask  = (MaxRows >= 64) ? '1 : (64'd1 << MaxRows) - 64'd1;
  localparam bit          Downdate = fga_pkg::QR_DOWNDATE;  // norm down-dating (fga_qr_evaluate)
  localparam bit          EarlyPivot = fga_pkg::QR_EARLY_PIVOT;  // the early pivot job
  localparam bit          EarlyFirst = fga_pkg::QR_EARLY_FIRST;  // ... before a non-pivot job
  localparam bit          EarlyQ     = fga_pkg::QR_EARLY_Q;      // q reads behind reflection k - 1
  localparam bit          EarlyAll   = fga_pkg::QR_EARLY_ALL;    // early jobs without a pivot too
  localparam int unsigned Pipes      = fga_pkg::QR_PIPES;        // issue pipes per Update unit
  localparam int unsigned ColBits  = $clog2(MaxCols);
  localparam int unsigned AddrBits = CtxBits + 6;
  localparam int unsigned UPG      = NU / Groups;                 // units per group
  localparam int unsigned NColsMax = (MaxCols + UPG - 1) / UPG;  // columns of a group's unit 0
  localparam int unsigned LocBits  = (NColsMax > 1) ? $clog2(NColsMax) : 1;
  localparam int unsigned NEntries = Contexts * MaxCols;

  // A block is eliminated while it loads (CtxLoad); a rejected one drains the work it
  // started (CtxDrain) before its status goes out.
  // A block kept for the next one's forwarded rows waits in CtxHeld after its output.
  typedef enum logic [2:0] {CtxFree, CtxLoad, CtxElim, CtxDrain, CtxOut, CtxHeld} ctx_state_e;

  // ---------------------------------------------------------------------------
  // Context state
  // ---------------------------------------------------------------------------
  ctx_state_e  cst_q [Contexts];
  ctx_state_e  cst_d [Contexts];
  logic [31:0] hdr_q [Contexts];
  logic [3:0]  reject_q [Contexts];
  logic [5:0]  kev_q [Contexts];          // next pivot to evaluate
  logic [5:0]  kev_d [Contexts];
  logic        res_done_q [Contexts];
  logic        res_done_d [Contexts];
  logic [31:0] residual_q [Contexts];
  // Sticky flags {nv, dz, of, uf, nx} (fga_pkg::fp_status_t's order; Yosys 0.23 cannot
  // hold a package struct in an array).
  logic [4:0]  flags_q [Contexts];
  logic [4:0]  flags_d [Contexts];
  logic        nonfinite_in_q [Contexts];
  logic        nonfinite_in_d [Contexts];
  logic [7:0]  first_def_q [Contexts];
  logic [7:0]  ndef_q [Contexts];
  logic [31:0] start_q [Contexts];
  logic [31:0] lat_q [Contexts];

  logic [63:0] pat_q [NEntries];
  logic [63:0] pat_d [NEntries];
  logic [5:0]  applied_q [NEntries];
  logic [5:0]  applied_d [NEntries];
  logic        busy_q [NEntries];
  logic        busy_d [NEntries];
  logic        ebusy_q [NEntries];  // in an early job too (beside its job of the reflection before)
  logic        ebusy_d [NEntries];
  logic        epick [NEntries];    // taken by an early pivot job in this cycle
  logic [31:0] alpha_q [NEntries];

  // Reflection slots, index ctx * 2 + (k mod 2).
  logic        sl_valid_q [Contexts*2];    // published (beta and v_0 known)
  logic        sl_valid_d [Contexts*2];
  logic        sl_ann_q [Contexts*2];      // announced, not yet published (S and x known)
  logic        sl_ann_d [Contexts*2];
  logic        sl_v0_q [Contexts*2];       // v_0 in the v buffer (from before publication)
  logic        sl_v0_d [Contexts*2];
  logic [5:0]  sl_k_q [Contexts*2];
  logic [63:0] sl_s_q [Contexts*2];
  logic [31:0] sl_beta_q [Contexts*2];
  logic        sl_null_q [Contexts*2];
  // Started: the Evaluate unit's pass is on (S known, v being copied), not yet announced;
  // the early pivot job may go. vrow: the rows of x already in the v buffer.
  logic        sl_pre_q [Contexts*2];
  logic        sl_pre_d [Contexts*2];
  logic [63:0] sl_vrow_q [Contexts*2];
  logic [63:0] sl_vrow_d [Contexts*2];

  // v buffers, {context, slot, row}, one per Evaluate lane: lane l's is written by lane l
  // alone (a context's thread issues on its block's lane, ev_lane_q), so each has one
  // write port and maps to LUT RAM; a unit reads the one of its job's context's lane.
  // (One buffer written by both lanes was 8,192 flip-flops and their muxes at Contexts 2.)
  logic [NU*2*32-1:0] vbuf_rd [2];  // per Evaluate lane: unit u's pipe p at u * Pipes + p

  logic [31:0] cycles_q, blocks_q, lane_busy_q;

  // Column j of context c is in its bank: every column once the block is in, and while
  // it loads the columns before the one whose pattern came last. Only a working context
  // (loading or eliminating) takes pivots and jobs, and only on columns that are in.
  logic [5:0]         ldcol_q [Contexts];
  logic [MaxCols-1:0] loaded [Contexts];
  logic               working [Contexts];
  always_comb begin
    for (int c = 0; c < Contexts; c++) begin
      working[c] = cst_q[c] == CtxElim || cst_q[c] == CtxLoad;
      for (int j = 0; j < MaxCols; j++)
        loaded[c][j] = cst_q[c] == CtxElim || (cst_q[c] == CtxLoad && 6'(j) < ldcol_q[c]);
    end
  end

  // Header fields of every context (docs/qr-engine.md).
  logic [5:0] cols_of [Contexts];
  logic [5:0] nelim_of [Contexts];
  logic [5:0] fwd_of [Contexts];   // T: rows forwarded from the block before
  always_comb begin
    for (int c = 0; c < Contexts; c++) begin
      cols_of[c]  = hdr_q[c][11:6];
      nelim_of[c] = hdr_q[c][17:12];
      fwd_of[c]   = {2'd0, hdr_q[c][23:20]};
    end
  end

  // Forwarding state. The last block loaded with the hold bit ([19]) is prev_ctx_q until
  // the next header: a block with T > 0 binds to it (src_q, its rows from h = fsh_q), any
  // other releases it. A kept context is freed only once released.
  logic               prev_valid_q;
  logic [CtxBits-1:0] prev_ctx_q;
  logic               keep_q [Contexts];    // not freed yet: a later block may take rows
  logic               bound_q [Contexts];   // succ_q takes rows from this context
  logic [CtxBits-1:0] succ_q [Contexts];
  logic [CtxBits-1:0] src_q [Contexts];     // the context this one's rows come from
  logic               fbound_q [Contexts];  // src_q is bound to this one (else no rows come)
  logic [5:0]         fsh_q [Contexts];     // h: its row and column of forwarded row 0
  logic [5:0]         fdone_q [Contexts];   // forwarded rows written
  logic [5:0]         fpos_q [Contexts];    // next column of the row being written
  logic [5:0]         fdiag [Contexts];     // forwarded rows whose diagonal is written
  // The copy's next word of each context, registered with fdone_q and fpos_q (so that its
  // choice selects registers instead of adding and comparing, docs/architecture.md "Logic
  // levels of the control"): the source row h + r, the destination column (the last
  // column once fpos reaches m = source cols - 1 - h), the source column, and whether it
  // is the row's diagonal (fpos = fdone).
  logic [5:0]         fm_q [Contexts];      // m
  logic [5:0]         farow_q [Contexts];   // h + fdone
  logic               flast_q [Contexts];   // fpos >= m
  logic               fdiagw_q [Contexts];  // fpos = fdone
  logic [5:0]         fbcol_q [Contexts];
  logic [5:0]         facol_q [Contexts];
  always_comb
    for (int c = 0; c < Contexts; c++)
      fdiag[c] = fdone_q[c] + {5'd0, fpos_q[c] != fdone_q[c]};

  // ---------------------------------------------------------------------------
  // Loader
  // ---------------------------------------------------------------------------
  logic               free_valid;
  logic [CtxBits-1:0] free_ctx;
  logic               ld_hdr, ld_pat_we, ld_val_we, ld_nonfinite, ld_end, ld_wr_block;
  logic               ld_val_req;
  logic [CtxBits-1:0] ld_ctx;
  logic [31:0]        ld_hdr_word, ld_val_data;
  logic [63:0]        ld_pat;
  logic [5:0]         ld_col, ld_row;
  logic [3:0]         ld_reject;

  always_comb begin
    free_valid = 1'b0;
    free_ctx   = '0;
    for (int c = Contexts - 1; c >= 0; c--) begin
      if (cst_q[c] == CtxFree) begin
        free_valid = 1'b1;
        free_ctx   = CtxBits'(c);
      end
    end
  end

  fga_qr_loader #(
    .MaxRows(MaxRows),
    .MaxCols(MaxCols),
    .CtxBits(CtxBits)
  ) u_loader (
    .clk_i       (clk_i),
    .rst_ni      (rst_ni),
    .in_valid_i  (in_valid_i),
    .in_ready_o  (in_ready_o),
    .in_data_i   (in_data_i),
    .in_last_i   (in_last_i),
    .free_valid_i(free_valid),
    .free_ctx_i  (free_ctx),
    .wr_block_i  (ld_wr_block),
    .fwd_ok_i    (fwd_ok),
    .hdr_o       (ld_hdr),
    .ctx_o       (ld_ctx),
    .hdr_word_o  (ld_hdr_word),
    .pat_we_o    (ld_pat_we),
    .pat_o       (ld_pat),
    .wr_col_o    (ld_col),
    .val_we_o    (ld_val_we),
    .val_req_o   (ld_val_req),
    .val_row_o   (ld_row),
    .val_data_o  (ld_val_data),
    .nonfinite_o (ld_nonfinite),
    .end_o       (ld_end),
    .end_reject_o(ld_reject)
  );

  // ---------------------------------------------------------------------------
  // Column banks: column j of a context of group g belongs to unit g * UPG + j mod UPG,
  // at its local index j / UPG; that unit's bank holds the column for every context of
  // the group.
  // ---------------------------------------------------------------------------
  // Per unit and pipe (index u * 2 + p): its bank read port and its write address; per
  // unit and local column, the pipe whose address the column's write takes and that
  // address.
  logic [AddrBits-1:0]    unit_rd_addr [NU*2];
  logic [AddrBits-1:0]    unit_wr_addr [NU*2];
  logic [NColsMax*32-1:0] unit_rd_data [NU*2];
  logic [NColsMax-1:0]    unit_wr_sel [NU];
  logic [AddrBits-1:0]    col_waddr [NU*NColsMax];
  always_comb
    for (int u = 0; u < NU; u++)
      for (int i = 0; i < NColsMax; i++)
        col_waddr[u*NColsMax + i] = unit_wr_sel[u][i] ? unit_wr_addr[u*2 + 1] : unit_wr_addr[u*2];
  logic [NColsMax*32-1:0] unit_wr_data [NU];
  logic [NColsMax-1:0]    unit_wr_en [NU];
  // The banks' shared read ports: 1 (the Evaluate unit's lane 0, the copy, the output),
  // 2 (the Evaluate unit's lane 1), 4 and 5 (its lanes' reads for q_{k+1}).
  logic [AddrBits-1:0]    aux_addr, aux2_addr;
  logic [ColBits-1:0]     aux_col, aux2_col;
  logic [31:0]            aux_data, aux2_data;
  logic [31:0]            bank_aux_data [NU*NColsMax];
  logic [31:0]            bank_aux2_data [NU*NColsMax];
  logic [AddrBits-1:0]    qrd_addr [2];
  logic [ColBits-1:0]     qrd_col [2];
  logic [31:0]            qrd_data [2];
  logic [31:0]            bank_qrd_data [2][NU*NColsMax];

  // The unit and local index of column col of context ctx. The column's place in its
  // group comes from constant tables over the 64 column indices: col % UPG and col / UPG
  // on a run-time column synthesize to dividers when UPG is not a power of two.
  function automatic logic [64*6-1:0] col_table(input logic local_index);
    for (int j = 0; j < 64; j++) begin
      col_table[j*6 +: 6] = local_index ? 6'(j / UPG) : 6'(j % UPG);
    end
  endfunction
  localparam logic [64*6-1:0] ColUnit  = col_table(1'b0);
  localparam logic [64*6-1:0] ColLocal = col_table(1'b1);

  function automatic int unsigned unit_of(input int unsigned ctx, input logic [5:0] col);
    unit_of = (ctx % Groups) * UPG + 32'(ColUnit[col*6 +: 6]);
  endfunction

  function automatic int unsigned local_of(input logic [5:0] col);
    local_of = 32'(ColLocal[col*6 +: 6]);
  endfunction

  for (genvar u = 0; u < NU; u++) begin : g_unit_banks
    for (genvar i = 0; i < NColsMax; i++) begin : g_bank
      localparam int unsigned Col = u % UPG + i * UPG;
      localparam int unsigned Grp = u / UPG;
      if (Col < MaxCols) begin : g_col
        logic                we, ld_here, cp_here;
        logic [AddrBits-1:0] waddr;
        logic [31:0]         wdata, rdata0, rdata3;
        // An Update unit's write goes first; the loader waits (ld_wr_block), then the
        // forwarding copy (cp_block).
        assign ld_here = ld_val_we && ld_col == 6'(Col) && 32'(ld_ctx) % Groups == Grp;
        assign cp_here = cp_go && cp_bcol == 6'(Col) && 32'(cp_dst) % Groups == Grp;
        assign we      = unit_wr_en[u][i] || ld_here || cp_here;
        assign waddr   = unit_wr_en[u][i] ? col_waddr[u*NColsMax + i] :
                         ld_here ? {ld_ctx, ld_row} : {cp_dst, cp_brow};
        assign wdata   = unit_wr_en[u][i] ? unit_wr_data[u][i*32 +: 32] :
                         ld_here ? ld_val_data : cp_data;
        fga_qr_bank #(.AddrBits(AddrBits)) u_bank (
          .clk_i   (clk_i),
          .we_i    (we),
          .waddr_i (waddr),
          .wdata_i (wdata),
          .raddr0_i(unit_rd_addr[u*2]),
          .rdata0_o(rdata0),
          .raddr3_i(unit_rd_addr[u*2 + 1]),
          .rdata3_o(rdata3),
          .raddr4_i(qrd_addr[0]),
          .rdata4_o(bank_qrd_data[0][u*NColsMax + i]),
          .raddr5_i(qrd_addr[1]),
          .rdata5_o(bank_qrd_data[1][u*NColsMax + i]),
          .raddr1_i(aux_addr),
          .rdata1_o(bank_aux_data[u*NColsMax + i]),
          .raddr2_i(aux2_addr),
          .rdata2_o(bank_aux2_data[u*NColsMax + i])
        );
        assign unit_rd_data[u*2][i*32 +: 32]     = rdata0;
        assign unit_rd_data[u*2 + 1][i*32 +: 32] = rdata3;
      end else begin : g_none
        // No column here: reads +0, never chosen.
        assign unit_rd_data[u*2][i*32 +: 32]     = 32'd0;
        assign unit_rd_data[u*2 + 1][i*32 +: 32] = 32'd0;
        assign bank_aux_data[u*NColsMax + i] = 32'd0;
        assign bank_aux2_data[u*NColsMax + i] = 32'd0;
        assign bank_qrd_data[0][u*NColsMax + i] = 32'd0;
        assign bank_qrd_data[1][u*NColsMax + i] = 32'd0;
      end
    end
  end

  logic [CtxBits-1:0] aux_ctx, aux2_ctx;
  assign aux_ctx     = aux_addr[AddrBits-1:6];
  assign aux2_ctx    = aux2_addr[AddrBits-1:6];
  // A run-time (context, column) picks its bank by comparing with each bank's constant
  // column and group, an AND-OR: indexing the banks at unit * NColsMax + local built
  // that index with adders, on the engine's longest path (the copy's column through
  // the shared port into the Evaluate unit's multiply).
  always_comb begin
    aux_data    = '0;
    aux2_data   = '0;
    qrd_data[0] = '0;
    qrd_data[1] = '0;
    ld_wr_block = 1'b0;
    for (int u = 0; u < NU; u++) begin
      for (int i = 0; i < NColsMax; i++) begin
        if (u % UPG + i * UPG < MaxCols) begin
          logic at1, at2, atld;
          at1  = 32'(aux_col) == 32'(u % UPG + i * UPG) && 32'(aux_ctx) % Groups == 32'(u / UPG);
          at2  = 32'(aux2_col) == 32'(u % UPG + i * UPG) && 32'(aux2_ctx) % Groups == 32'(u / UPG);
          atld = 32'(ld_col) == 32'(u % UPG + i * UPG) && 32'(ld_ctx) % Groups == 32'(u / UPG);
          aux_data    = aux_data | ({32{at1}} & bank_aux_data[u*NColsMax + i]);
          aux2_data   = aux2_data | ({32{at2}} & bank_aux2_data[u*NColsMax + i]);
          for (int l = 0; l < 2; l++) begin
            logic atq;
            atq = 32'(qrd_col[l]) == 32'(u % UPG + i * UPG) &&
                  32'(qrd_addr[l][AddrBits-1:6]) % Groups == 32'(u / UPG);
            qrd_data[l] = qrd_data[l] | ({32{atq}} & bank_qrd_data[l][u*NColsMax + i]);
          end
          ld_wr_block = ld_wr_block | (atld && unit_wr_en[u][i]);
        end
      end
    end
  end
  // Whether the shared port's entry is in its column's pattern, for the forwarding copy
  // and the output (one lookup for both: they never hold the port in the same cycle).
  // (The pattern picked by compares too, not at ctx * MaxCols + col, then its row bit.)
  logic        aux_present;
  logic [63:0] aux_pat;
  always_comb begin
    aux_pat = '0;
    for (int c = 0; c < Contexts; c++)
      for (int j = 0; j < MaxCols; j++)
        aux_pat = aux_pat | ({64{aux_ctx == CtxBits'(c) && 32'(aux_col) == 32'(j)}} &
                             pat_q[c*MaxCols + j]);
  end
  assign aux_present = aux_pat[aux_addr[5:0]];

  // ---------------------------------------------------------------------------
  // Evaluate unit
  // ---------------------------------------------------------------------------
  logic [Contexts-1:0] ev_idle;
  logic               ev_start, ev_residual;
  logic [CtxBits-1:0] ev_ctx;
  logic [5:0]         ev_k;
  logic [ColBits-1:0] ev_col;
  logic [63:0]        ev_rows, ev_pat;
  // The Evaluate unit's two lanes (threads of even and odd contexts): read ports 1 and 2,
  // and a v-buffer write port each.
  logic [1:0]            ev_aux_req;
  logic [2*AddrBits-1:0] ev_aux_addr;
  logic [2*ColBits-1:0]  ev_aux_col;
  // Its lanes' reads of column k + 1 for down-dating's q_{k+1}: ports 4 and 5.
  logic [1:0]            ev_qrd_req;
  logic [2*AddrBits-1:0] ev_qrd_addr;
  logic [2*ColBits-1:0]  ev_qrd_col;
  logic [1:0]            ev_v_we;
  logic [2*(CtxBits+7)-1:0] ev_v_addr;
  logic [63:0]           ev_v_data;
  logic               ev_pub, ev_res, ev_out_slot, ev_out_null;
  logic [Contexts-1:0] ev_ann, ev_v0;
  logic [Contexts*64-1:0] ev_ann_s;
  logic [CtxBits-1:0] ev_out_ctx;
  logic [5:0]         ev_out_k;
  logic [63:0]        ev_out_s;
  logic [31:0]        ev_out_beta, ev_out_alpha;
  fga_pkg::fp_status_t ev_out_flags;

  // Rows at or below row r: ones shifted up by r (a shifter; ~((1 << r) - 1) is the same
  // word through a 64-bit carry chain, which was on the engine's longest path).
  function automatic logic [63:0] rows_from(input logic [5:0] r);
    rows_from = {64{1'b1}} << r;
  endfunction

  always_comb begin
    logic found, early_sel, pivot_sel;
    logic [5:0] k, last;
    logic [63:0] pk, s_prev;
    found       = 1'b0;
    early_sel   = 1'b0;
    pivot_sel   = 1'b0;
    ev_start    = 1'b0;
    ev_ctx      = '0;
    for (int c = 0; c < Contexts; c++) begin
      logic [5:0] kc, lc, fneed;
      logic       pivot_ready, res_ready, early;
      logic [5:0] kapp, lapp;
      logic       kbusy, lbusy;
      kc    = kev_q[c];
      lc    = cols_of[c] - 6'd1;
      // Column kc's and column lc's state, selected over this context's columns only (an
      // index c * MaxCols + kc would compare against every context's every column).
      kapp  = '0;
      kbusy = 1'b0;
      lapp  = '0;
      lbusy = 1'b0;
      for (int j = 0; j < MaxCols; j++) begin
        if (kc[ColBits-1:0] == ColBits'(j)) begin
          kapp  = applied_q[c*MaxCols + j];
          kbusy = busy_q[c*MaxCols + j];
        end
        if (lc[ColBits-1:0] == ColBits'(j)) begin
          lapp  = applied_q[c*MaxCols + j];
          lbusy = busy_q[c*MaxCols + j];
        end
      end
      // The pivot goes as soon as its last update (reflection k - 1) is under way: the
      // Evaluate unit then reads each row only once its write has landed (pend_q).
      early = kc != 6'd0 && kapp == kc - 6'd1 && kbusy;
      // A forwarded row r is in once fdone_q > r, its diagonal (copied first, from the
      // source's alpha at its publication) once fdiag > r. Down-dating: pivot k's sum
      // q_{k+1} reads column k + 1's rows k .., of the forwarded rows only row k + 1's
      // diagonal, so the pivot waits for that diagonal too (the job of reflection k
      // holding column k + 1 then waits only for the Evaluate unit's reads, never for the
      // block before: two such jobs could hold an Update unit's two threads while that
      // block needs it).
      fneed = (Downdate && kc + 6'd1 < nelim_of[c]) ? kc + 6'd1 : kc;
      pivot_ready = (kc < nelim_of[c]) && loaded[c][kc[ColBits-1:0]] &&
                    (((kc >= fwd_of[c] || fdone_q[c] > kc) &&
                      (fneed == kc || fneed >= fwd_of[c] || fdiag[c] > fneed)) ||
                     (fwd_mut && fdone_q[c] == kc)) &&
                    !sl_valid_q[c*2 + 32'(kc[0])] &&
                    !sl_ann_q[c*2 + 32'(kc[0])] &&
                    (early || (kapp == kc && !kbusy));
      res_ready = cst_q[c] == CtxElim && (kc == nelim_of[c]) && !res_done_q[c] &&
                  (lc < nelim_of[c] ||
                   (lapp == nelim_of[c] && !lbusy));
      if (!found && working[c] && ev_idle[c] && (pivot_ready || res_ready)) begin
        found     = 1'b1;
        ev_start  = 1'b1;
        ev_ctx    = CtxBits'(c);
        pivot_sel = pivot_ready;
        early_sel = early;
      end
    end
    // One pattern read, for the context chosen.
    k      = kev_q[ev_ctx];
    last   = cols_of[ev_ctx] - 6'd1;
    s_prev = !early_sel ? 64'd0 : (k[0] ? sl_s_q[32'(ev_ctx)*2] : sl_s_q[32'(ev_ctx)*2 + 1]);
    ev_k        = k;
    ev_residual = !pivot_sel;
    ev_col      = pivot_sel ? k[ColBits-1:0] : last[ColBits-1:0];
    pk          = pat_q[32'(ev_ctx)*MaxCols + 32'(ev_col)] | s_prev;  // the pattern once done
    ev_pat      = pk;
    ev_rows     = pivot_sel ? ((pk & rows_from(k + 6'd1)) | (64'd1 << k)) :
                  (last < k) ? 64'd0 : (pk & rows_from(k));
  end

  // Down-dating: column k + 1 of each context (k = its pivot) ready for the sum q_{k+1}
  // (reflection k - 1 applied, its last write landed; the column loaded and its forwarded
  // rows in),
  // and its rows k .. that may be non-zero.
  logic [Contexts-1:0]    ev_q_ready;
  logic [Contexts*64-1:0] ev_q_rows;
  logic [Contexts*7-1:0]  ev_q_bound;  // rows of column k + 1 below it have landed
  // Each Update unit thread's job (context, reflection, local columns) and landed rows.
  logic                   th_act [NU*2];
  logic [CtxBits-1:0]     th_ctx [NU*2];
  logic [5:0]             th_k [NU*2];
  logic [NColsMax-1:0]    th_cols [NU*2];
  logic [6:0]             th_bound [NU*2];
  logic [Contexts*6-1:0]  ev_q_k;     // each thread's pivot (kev_q moves on at its publication)
  logic [Contexts*2-1:0]  ev_q_hold;  // per reflection slot: column k + 1 not yet read
  always_comb begin
    for (int c = 0; c < Contexts; c++) begin
      logic [5:0]  kc, j, japp;
      logic [63:0] jpat, fill;
      logic        inpred;
      logic [6:0]  pbound;
      kc = ev_q_k[c*6 +: 6];
      j  = kc + 6'd1;
      japp = '0;
      jpat = '0;
      for (int i = 0; i < MaxCols; i++) begin
        if (j[ColBits-1:0] == ColBits'(i)) begin
          japp = applied_q[c*MaxCols + i];
          jpat = pat_q[c*MaxCols + i];
        end
      end
      // Column k + 1 still in its job of reflection k - 1 (not a null one): the reads go
      // row by row behind that job's landing writes, over the pattern with the fill the
      // column takes at the job's end (S_{k-1}).
      inpred = 1'b0;
      pbound = 7'd0;
      for (int u = 0; u < NU; u++)
        for (int t = 0; t < 2; t++)
          if (EarlyQ && u == unit_of(c, j) && kc != 6'd0 && th_act[u*2+t] &&
              th_ctx[u*2+t] == CtxBits'(c) && th_k[u*2+t] == kc - 6'd1 &&
              th_cols[u*2+t][local_of(j)] && japp == kc - 6'd1 &&
              !sl_null_q[c*2 + 32'(!kc[0])]) begin
            inpred = 1'b1;
            pbound = th_bound[u*2+t];
          end
      fill = inpred ? sl_s_q[c*2 + 32'(!kc[0])] : 64'd0;
      // (Reflection k's job may hold the column already: its writes wait for the
      // publication, and the publication for these reads.)
      ev_q_ready[c] = 32'(j) < MaxCols && loaded[c][j[ColBits-1:0]] &&
                      (japp == kc || inpred) &&
                      (j >= fwd_of[c] || fdiag[c] > j || fwd_mut) ||
                      cst_q[c] == CtxDrain;  // a block rejected late: its reads are moot
      ev_q_rows[c*64 +: 64] = (jpat | fill) & rows_from(kc);
      // (A null reflection k's jobs may end while these reads go on: they write nothing.)
      ev_q_bound[c*7 +: 7]  = (japp >= kc || cst_q[c] == CtxDrain) ? 7'd64 : pbound;
    end
  end

  // Of the last two blocks loaded, the older one's Evaluate thread goes first while it
  // is eliminated (in a chain the younger block waits for the older one's rows).
  // Each block's Evaluate lane alternates from one block loaded to the next (whatever
  // context it takes), so that the two blocks of a chain read their pivots side by side.
  // A block loaded into an otherwise idle engine (no other block eliminated or drained:
  // a new problem) starts the sequence again on lane 0, so that a problem's cycles do
  // not depend on the problems before it.
  logic [CtxBits-1:0] ld_last_q, ld_prev_q, ev_prio;
  logic [Contexts-1:0] ev_lane_q;
  logic                lane_next_q, ld_alone;
  always_comb begin
    ld_alone = 1'b1;
    for (int c = 0; c < Contexts; c++)
      if (ld_ctx != CtxBits'(c) && (working[c] || cst_q[c] == CtxDrain)) ld_alone = 1'b0;
`ifdef FGA_MUTANTS
    if (mutant == fga_pkg::MUT_QR_LANE_RUN) ld_alone = 1'b0;
`endif
  end
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      ld_last_q   <= '0;
      ld_prev_q   <= '0;
      ev_lane_q   <= '0;
      lane_next_q <= 1'b0;
    end else if (ld_hdr) begin
      ld_last_q   <= ld_ctx;
      ld_prev_q   <= ld_last_q;
      lane_next_q <= ld_alone ? 1'b1 : ~lane_next_q;
      for (int c = 0; c < Contexts; c++)
        if (ld_ctx == CtxBits'(c)) ev_lane_q[c] <= ld_alone ? 1'b0 : lane_next_q;
    end
  end
  assign ev_prio = working[ld_prev_q] ? ld_prev_q : ld_last_q;

  fga_qr_evaluate #(
    .Threads (Contexts),
    .ColBits (ColBits),
    .Downdate(Downdate)
  ) u_evaluate (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .idle_o     (ev_idle),
    .start_i    (ev_start),
    .residual_i (ev_residual),
    .ctx_i      (ev_ctx),
    .k_i        (ev_k),
    .nelim_i    (nelim_of[ev_ctx]),
    .col_i      (ev_col),
    .rows_i     (ev_rows),
    .pat_i      (ev_pat),
    .pend_i     (pend_flat),
    .prio_i     (ev_prio),
    .lane_i     (ev_lane_q),
    .q_k_o      (ev_q_k),
    .q_ready_i  (ev_q_ready),
    .q_rows_i   (ev_q_rows),
    .q_bound_i  (ev_q_bound),
    .q_hold_o   (ev_q_hold),
    .aux_req_o  (ev_aux_req),
    .aux_addr_o (ev_aux_addr),
    .aux_col_o  (ev_aux_col),
    .aux_data_i ({aux2_data, aux_data}),
    .qrd_req_o  (ev_qrd_req),
    .qrd_addr_o (ev_qrd_addr),
    .qrd_col_o  (ev_qrd_col),
    .qrd_data_i ({qrd_data[1], qrd_data[0]}),
    .v_we_o     (ev_v_we),
    .v_addr_o   (ev_v_addr),
    .v_data_o   (ev_v_data),
    .ann_o      (ev_ann),
    .ann_s_o    (ev_ann_s),
    .v0_o       (ev_v0),
    .pub_o      (ev_pub),
    .res_o      (ev_res),
    .out_ctx_o  (ev_out_ctx),
    .out_slot_o (ev_out_slot),
    .out_k_o    (ev_out_k),
    .out_s_o    (ev_out_s),
    .out_beta_o (ev_out_beta),
    .out_alpha_o(ev_out_alpha),
    .out_null_o (ev_out_null),
    .out_flags_o(ev_out_flags)
  );

  for (genvar l = 0; l < 2; l++) begin : g_vbuf
    logic [31:0] mem_q [2**(CtxBits+7)];
    always_ff @(posedge clk_i) begin
      if (ev_v_we[l]) mem_q[ev_v_addr[l*(CtxBits+7) +: CtxBits+7]] <= ev_v_data[l*32 +: 32];
    end
    for (genvar u = 0; u < NU * Pipes; u++) begin : g_read
      assign vbuf_rd[l][u*32 +: 32] = mem_q[u_v_addr[u]];
    end
  end

  // ---------------------------------------------------------------------------
  // Update units and their jobs
  // ---------------------------------------------------------------------------
  logic                     job_ready [NU];
  logic                     job_valid [NU];
  logic [CtxBits-1:0]       job_ctx [NU];
  logic                     job_slot [NU];
  logic                     job_early [NU];
  logic                     job_epiv [NU];   // an early job holding the next pivot column
  logic [Lanes-1:0]         job_lane_en [NU];
  logic [Lanes*LocBits-1:0] job_lane_col [NU];
  logic                     u_done [NU];
  logic [CtxBits-1:0]       u_done_ctx [NU];
  logic [63:0]              u_done_s [NU];
  logic [NColsMax-1:0]      u_done_cols [NU];
  logic [4:0]               u_done_flags [NU];
  logic [4:0]               u_busy_lanes [NU];
  logic [CtxBits+6:0]       u_v_addr [NU*2];  // unit u's pipe p at u * Pipes + p
  logic [NColsMax-1:0]      u_pick [NU];      // local columns given lanes in this cycle's job
  logic [63:0]              job_s_of [NU];    // the rows of the job given out

  // cand(c, s, j): column j of context c can take the reflection in slot s in a job.
  function automatic logic has_term(input logic [63:0] s, input logic [63:0] p);
    has_term = (s & p) != 64'd0;
  endfunction

  // term[c*2+s][j]: column j of context c has a term in the rows of the reflection in
  // slot s (computed once, for the jobs and for the skips).
  logic [MaxCols-1:0] term [Contexts*2];
  always_comb begin
    for (int c = 0; c < Contexts; c++)
      for (int s = 0; s < 2; s++)
        for (int j = 0; j < MaxCols; j++)
          term[c*2+s][j] = has_term(sl_s_q[c*2+s], pat_q[c*MaxCols + j]);
  end

  // The slots as the Update units see them, {context, k mod 2}, padded to a power of two.
  logic [2**(CtxBits+1)-1:0]    slot_v0_flat, slot_pub_flat, slot_hold_flat, slot_null_flat;
  logic [2**(CtxBits+1)*32-1:0] slot_beta_flat;
  logic [2**(CtxBits+1)*64-1:0] slot_vrow_flat;
  always_comb begin
    slot_v0_flat   = '0;
    slot_pub_flat  = '0;
    slot_hold_flat = '0;
    slot_null_flat = '0;
    slot_beta_flat = '0;
    slot_vrow_flat = '0;
    for (int e = 0; e < Contexts * 2; e++) begin
      slot_null_flat[e]          = sl_null_q[e];
      slot_vrow_flat[e*64 +: 64] = sl_vrow_q[e];
      slot_v0_flat[e]           = sl_v0_q[e];
      slot_hold_flat[e]         = ev_q_hold[e];
      slot_pub_flat[e]          = sl_valid_q[e];
      slot_beta_flat[e*32 +: 32] = sl_beta_q[e];
    end
  end

  for (genvar u = 0; u < NU; u++) begin : g_unit
    localparam int unsigned LU    = u % UPG;  // the unit's place in its group
    localparam int unsigned GU    = u / UPG;  // its group
    localparam int unsigned NCols = (MaxCols - LU + UPG - 1) / UPG;
    logic [NColsMax-1:0] cand;
    logic [3:0]          lane_lim;  // the job's lanes (the bench's run-time limit)
    logic                found, found_pivot, found_early;
    logic [CtxBits-1:0]  ctx;
    logic                slot;
    assign lane_lim = (lane_limit_i == 4'd0 || 32'(lane_limit_i) > Lanes) ? 4'(Lanes) :
                      lane_limit_i;

    always_comb begin
      logic [NColsMax-1:0] cs, wt;
      logic                piv;
      logic [5:0]          ncs;
      found       = 1'b0;
      found_pivot = 1'b0;
      found_early = 1'b0;
      ctx         = '0;
      slot        = 1'b0;
      cand        = '0;
      for (int c = 0; c < Contexts; c++) begin
        for (int s = 0; s < 2; s++) begin
          cs  = '0;
          wt  = '0;
          piv = 1'b0;
          ncs = 6'd0;
          for (int i = 0; i < NColsMax; i++) begin
            if (LU + i * UPG < MaxCols && c % Groups == GU) begin
              // Columns that still take the reflection before (in a job of it or waiting
              // for one): a job that holds no pivot waits to take them too.
              wt[i] = working[c] && loaded[c][LU + i*UPG] &&
                      (sl_valid_q[c*2+s] || sl_ann_q[c*2+s]) && !sl_null_q[c*2+s] &&
                      6'(LU + i * UPG) < cols_of[c] && 6'(LU + i * UPG) > sl_k_q[c*2+s] &&
                      applied_q[c*MaxCols + LU + i*UPG] == sl_k_q[c*2+s] - 6'd1 &&
                      term[c*2+s][LU + i*UPG];
              // Announced reflections take jobs too: their dot products start early.
              cs[i] = working[c] && loaded[c][LU + i*UPG] &&
                      (sl_valid_q[c*2+s] || sl_ann_q[c*2+s]) &&
                      !sl_null_q[c*2+s] &&
                      6'(LU + i * UPG) < cols_of[c] && 6'(LU + i * UPG) > sl_k_q[c*2+s] &&
                      applied_q[c*MaxCols + LU + i*UPG] == sl_k_q[c*2+s] &&
                      !busy_q[c*MaxCols + LU + i*UPG] && term[c*2+s][LU + i*UPG];
              if (cs[i] && 6'(LU + i * UPG) == sl_k_q[c*2+s] + 6'd1) piv = 1'b1;
              ncs = ncs + {5'd0, cs[i]};
            end
          end
          // A job that holds no pivot and would leave some of the unit's columns of its
          // reflection to a second job waits for them, unless it fills the lanes.
          if (!piv && wt != '0 && ncs < {2'd0, lane_lim}) cs = '0;
          // While a block loads, only the job holding its next pivot goes (the chain);
          // the other columns wait to be taken together once the block is in.
          if (cst_q[c] == CtxLoad && !piv) cs = '0;
          // The first (context, slot) holding the next pivot, else the first with work.
          if (cs != '0 && ((piv && !found_pivot) || !found)) begin
            found       = 1'b1;
            found_pivot = piv;
            ctx         = CtxBits'(c);
            slot        = s[0];
            cand        = cs;
          end
        end
      end
      // Else, or before a job that holds no pivot, the early pivot job ("The early pivot
      // job", docs/architecture.md): reflection k's job holding column k + 1 while the
      // reflection is not yet published (with EarlyFirst; else not yet announced) and the
      // unit's other thread still applies reflection k - 1 to that column. It takes that job's columns that have a term in
      // S_k (their pattern then includes S_{k-1}) and the unit's columns already at k; it
      // reads each row once it has landed.
      // With EarlyAll, a job without the pivot column goes early the same way when the
      // unit has nothing else to give, its reflection published or not (not a null one):
      // so each unit's jobs of reflection k run behind its jobs of k - 1 row by row.
      for (int c = 0; c < Contexts; c++) begin
        for (int s = 0; s < 2; s++) begin
          logic       base, pc, fc, eprev, baseall, anypc, kp1;
          logic [NColsMax-1:0] csall;
          cs    = '0;
          csall = '0;
          piv   = 1'b0;
          anypc = 1'b0;
          kp1   = 1'b0;
          eprev = (sl_s_q[c*2+s] & sl_s_q[c*2 + 1 - s]) != 64'd0;
          for (int i = 0; i < NColsMax; i++) begin
            if (EarlyPivot && LU + i * UPG < MaxCols && c % Groups == GU) begin
              base = working[c] && (sl_pre_q[c*2+s] || (EarlyFirst && sl_ann_q[c*2+s])) &&
                     loaded[c][LU + i*UPG] &&
                     6'(LU + i * UPG) < cols_of[c] && 6'(LU + i * UPG) > sl_k_q[c*2+s];
              baseall = EarlyAll && cst_q[c] == CtxElim &&
                        (sl_pre_q[c*2+s] || sl_ann_q[c*2+s] ||
                         (sl_valid_q[c*2+s] && !sl_null_q[c*2+s])) &&
                        6'(LU + i * UPG) < cols_of[c] && 6'(LU + i * UPG) > sl_k_q[c*2+s];
              pc   = busy_q[c*MaxCols + LU + i*UPG] && !ebusy_q[c*MaxCols + LU + i*UPG] &&
                     applied_q[c*MaxCols + LU + i*UPG] == sl_k_q[c*2+s] - 6'd1 &&
                     (term[c*2+s][LU + i*UPG] || eprev);
              fc   = !busy_q[c*MaxCols + LU + i*UPG] &&
                     applied_q[c*MaxCols + LU + i*UPG] == sl_k_q[c*2+s] &&
                     term[c*2+s][LU + i*UPG];
              cs[i] = base && (pc || fc);
              csall[i] = baseall && (pc || fc);
              if (baseall && pc) anypc = 1'b1;
              if (csall[i] && 6'(LU + i * UPG) == sl_k_q[c*2+s] + 6'd1) kp1 = 1'b1;
              if (base && pc && 6'(LU + i * UPG) == sl_k_q[c*2+s] + 6'd1) piv = 1'b1;
            end
          end
          if (piv && !found_pivot && (!found || EarlyFirst)) begin
            {found, found_pivot, found_early} = 3'b111;
            {ctx, slot, cand} = {CtxBits'(c), s[0], cs};
          end else if (anypc && !kp1 && !found) begin
            {found, found_pivot, found_early} = 3'b101;
            {ctx, slot, cand} = {CtxBits'(c), s[0], csall};
          end
        end
      end
    end

    // Lane l takes the l-th candidate (constant indices only). Each column's rank (the
    // candidates before it) is a sum of its own, added from the nearest column down so
    // that no two sums share a prefix: Yosys maps each to an adder tree, where one
    // running count through the columns was a chain of NColsMax compare-and-adds on
    // the engine's longest path.
    always_comb begin
      logic [5:0] rank;
      u_pick[u] = '0;
      job_lane_en[u]  = '0;
      job_lane_col[u] = '0;
      for (int i = 0; i < NColsMax; i++) begin
        rank = 6'd0;
        for (int n = 0; n < i; n++) rank = rank + {5'd0, cand[i - 1 - n]};
        u_pick[u][i] = cand[i] && rank < {2'd0, lane_lim};
        for (int l = 0; l < Lanes; l++) begin
          logic hit;
          hit = u_pick[u][i] && rank == 6'(l);
          job_lane_en[u][l] = job_lane_en[u][l] | hit;
          job_lane_col[u][l*LocBits +: LocBits] =
              job_lane_col[u][l*LocBits +: LocBits] | ({LocBits{hit}} & LocBits'(i));
        end
      end
    end

    assign job_valid[u] = found && job_ready[u];
    assign job_early[u] = found_early;
    assign job_epiv[u]  = found_early && found_pivot;
    assign job_s_of[u]  = sl_s_q[32'(ctx)*2 + 32'(slot)];
    assign job_ctx[u]   = ctx;
    assign job_slot[u]  = slot;

    logic [Pipes*NCols*32-1:0] rd_data;
    logic [NCols*32-1:0] wr_data;
    logic [Pipes*NCols-1:0] rd_present;
    logic [Pipes*AddrBits-1:0] rd_addr, wr_addr;
    logic [Pipes*(CtxBits+7)-1:0] v_addr;
    logic [Pipes*32-1:0] v_data;
    logic [NCols-1:0]    wr_en, wr_sel, done_cols;
    logic [1:0]          th_act_o;
    logic [2*CtxBits-1:0] th_ctx_o;
    logic [11:0]         th_k_o;
    logic [2*NCols-1:0]  th_cols_o;
    logic [13:0]         th_bound_o;
    for (genvar p = 0; p < 2; p++) begin : g_pipe
      if (p < Pipes) begin : g_on
        assign unit_rd_addr[u*2 + p] = rd_addr[p*AddrBits +: AddrBits];
        assign unit_wr_addr[u*2 + p] = wr_addr[p*AddrBits +: AddrBits];
        assign u_v_addr[u*Pipes + p] = v_addr[p*(CtxBits+7) +: CtxBits+7];
        assign rd_data[p*NCols*32 +: NCols*32] = unit_rd_data[u*2 + p][NCols*32-1:0];
        // The pattern bit of each of the unit's columns at the pipe's read address. The
        // context is selected explicitly: an index ctx * MaxCols + i would make Yosys build
        // a mux over every context's every column for each i.
        always_comb begin
          for (int i = 0; i < NCols; i++) begin
            rd_present[p*NCols + i] = 1'b0;
            for (int c = 0; c < Contexts; c++)
              if (unit_rd_addr[u*2 + p][AddrBits-1:6] == CtxBits'(c))
                rd_present[p*NCols + i] = pat_q[c*MaxCols + LU + i*UPG][unit_rd_addr[u*2 + p][5:0]];
          end
        end
        // v from the buffer of the lane that the job's context issues on.
        logic v_lane;
        always_comb begin
          v_lane = 1'b0;
          for (int c = 0; c < Contexts; c++)
            if (u_v_addr[u*Pipes + p][CtxBits+6:7] == CtxBits'(c)) v_lane = ev_lane_q[c];
`ifdef FGA_MUTANTS
          if (mutant == fga_pkg::MUT_QR_VLANE) v_lane = !v_lane;
`endif
        end
        assign v_data[p*32 +: 32] = v_lane ? vbuf_rd[1][(u*Pipes + p)*32 +: 32] :
                                             vbuf_rd[0][(u*Pipes + p)*32 +: 32];
      end else begin : g_off
        assign unit_rd_addr[u*2 + p] = '0;
        assign unit_wr_addr[u*2 + p] = '0;
      end
    end

    fga_qr_update #(
      .Lanes  (Lanes),
      .NCols  (NCols),
      .CtxBits(CtxBits),
      .LocBits(LocBits)
    ) u_update (
      .clk_i         (clk_i),
      .rst_ni        (rst_ni),
      .job_ready_o   (job_ready[u]),
      .job_valid_i   (job_valid[u]),
      .job_pivot_i   (found_pivot),
      .job_early_i   (found_early),
      .job_ctx_i     (ctx),
      .job_slot_i    (slot),
      .job_k_i       (sl_k_q[32'(ctx)*2 + 32'(slot)]),
      .job_s_i       (job_s_of[u]),
      .slot_v0_i     (slot_v0_flat),
      .slot_pub_i    (slot_pub_flat),
      .slot_hold_i   (slot_hold_flat),
      .slot_beta_i   (slot_beta_flat),
      .slot_null_i   (slot_null_flat),
      .slot_vrow_i   (slot_vrow_flat),
      .job_lane_en_i (job_lane_en[u]),
      .job_lane_col_i(job_lane_col[u]),
      .v_addr_o      (v_addr),
      .v_data_i      (v_data),
      .rd_addr_o     (rd_addr),
      .rd_data_i     (rd_data),
      .rd_present_i  (rd_present),
      .wr_en_o       (wr_en),
      .wr_sel_o      (wr_sel),
      .wr_addr_o     (wr_addr),
      .wr_data_o     (wr_data),
      .done_o        (u_done[u]),
      .done_ctx_o    (u_done_ctx[u]),
      .done_s_o      (u_done_s[u]),
      .done_cols_o   (done_cols),
      .done_flags_o  (u_done_flags[u]),
      .busy_lanes_o  (u_busy_lanes[u]),
      .th_act_o      (th_act_o),
      .th_ctx_o      (th_ctx_o),
      .th_k_o        (th_k_o),
      .th_cols_o     (th_cols_o),
      .th_bound_o    (th_bound_o)
    );
    for (genvar t = 0; t < 2; t++) begin : g_thread
      always_comb begin
        th_cols[u*2+t]            = '0;
        th_cols[u*2+t][NCols-1:0] = th_cols_o[t*NCols +: NCols];
      end
      assign th_act[u*2+t]   = th_act_o[t];
      assign th_ctx[u*2+t]   = th_ctx_o[t*CtxBits +: CtxBits];
      assign th_k[u*2+t]     = th_k_o[t*6 +: 6];
      assign th_bound[u*2+t] = th_bound_o[t*7 +: 7];
    end
    always_comb begin
      unit_wr_en[u]   = '0;
      unit_wr_sel[u]  = '0;
      unit_wr_data[u] = '0;
      u_done_cols[u]  = '0;
      unit_wr_en[u][NCols-1:0]         = wr_en;
      unit_wr_sel[u][NCols-1:0]        = wr_sel;
      unit_wr_data[u][NCols*32-1:0]    = wr_data;
      u_done_cols[u][NCols-1:0]        = done_cols;
    end
  end

  // ---------------------------------------------------------------------------
  // Output
  // ---------------------------------------------------------------------------
  logic               out_sel_valid, out_busy, out_free, out_row_final;
  logic [CtxBits-1:0] out_sel_ctx, out_ctx, out_hdr_ctx;
  logic [5:0]         out_col, out_row;
  logic [AddrBits-1:0] out_aux_addr;
  logic [31:0]        out_status;

  // The blocks go out in load order (oq_q[0] first, oq_n_q of them), each as soon as it
  // is in: its upper rows as they become final, the rest once it is done.
  logic [CtxBits-1:0] oq_q [Contexts];
  logic [CtxBits:0]   oq_n_q;
  logic               oq_pop;
  assign out_sel_ctx   = oq_q[0];
  assign out_sel_valid = oq_n_q != '0 && cst_q[oq_q[0]] != CtxLoad;
  assign oq_pop        = out_sel_valid && !out_busy;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      oq_n_q <= '0;
    end else begin
      oq_n_q <= oq_n_q + (CtxBits+1)'(ld_hdr) - (CtxBits+1)'(oq_pop);
    end
  end
  always_ff @(posedge clk_i) begin
    if (oq_pop)
      for (int e = 0; e + 1 < Contexts; e++) oq_q[e] <= oq_q[e + 1];
    if (ld_hdr) oq_q[32'(oq_n_q) - 32'(oq_pop)] <= ld_ctx;
  end

  // Row i of the context being output is final once pivot i is published and every
  // later column has taken it (its slot no longer holds it).
  assign out_row_final = kev_q[out_ctx] > out_row &&
                         !(sl_valid_q[32'(out_ctx)*2 + 32'(out_row[0])] &&
                           sl_k_q[32'(out_ctx)*2 + 32'(out_row[0])] == out_row);

  // Status word (docs/qr-engine.md); the output adds the non-finite result bit.
  always_comb begin
    logic [4:0] f;
    logic rejected;
    f          = flags_q[out_ctx];
    rejected   = reject_q[out_ctx] != 4'd0;
    out_status = '0;
    if (!rejected) begin
      out_status[0]     = f[4];  // nv
      out_status[2]     = f[3];  // dz
      out_status[3]     = f[2];  // of
      out_status[4]     = f[1];  // uf
      out_status[5]     = f[0];  // nx
      out_status[6]     = ndef_q[out_ctx] != 8'd0;
      out_status[7]     = nonfinite_in_q[out_ctx];
      out_status[23:16] = first_def_q[out_ctx];
      out_status[31:24] = ndef_q[out_ctx];
    end else begin
      out_status[23:16] = 8'hFF;
    end
    out_status[10] = reject_q[out_ctx][3];
    out_status[12] = reject_q[out_ctx][2];
    out_status[13] = reject_q[out_ctx][1];
    out_status[14] = reject_q[out_ctx][0];
  end

  always_comb begin
    out_hdr_ctx = out_ctx;
`ifdef FGA_MUTANTS
    if (mutant == fga_pkg::MUT_QR_TAG) out_hdr_ctx = out_ctx ^ CtxBits'(1);
`endif
  end

  fga_qr_output #(.CtxBits(CtxBits)) u_output (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .sel_valid_i(out_sel_valid && !out_busy),
    .sel_ctx_i  (out_sel_ctx),
    .busy_o     (out_busy),
    .ctx_o      (out_ctx),
    .row_o      (out_row),
    .row_final_i(out_row_final),
    .done_i     (cst_q[out_ctx] == CtxOut),
    .hdr_word_i ({hdr_q[out_hdr_ctx][31:24], hdr_q[out_ctx][23:0]}),
    .reject_i   (reject_q[out_ctx] != 4'd0),
    .status_i   (out_status),
    .cycles_i   (lat_q[out_ctx]),
    .residual_i (residual_q[out_ctx]),
    .col_o      (out_col),
    .alpha_i    (alpha_q[32'(out_ctx)*MaxCols + 32'(out_col)]),
    .present_i  (aux_present),
    .aux_gnt_i  (!ev_aux_req[0] && !cp_aux),
    .aux_addr_o (out_aux_addr),
    .aux_data_i (aux_data),
    .out_valid_o(out_valid_o),
    .out_ready_i(out_ready_i),
    .out_data_o (out_data_o),
    .out_last_o (out_last_o),
    .free_o     (out_free)
  );

  // The Evaluate unit has the shared read port whenever it asks, then the forwarding
  // copy, then the output.
  assign aux_addr  = ev_aux_req[0] ? ev_aux_addr[AddrBits-1:0] :
                     cp_aux ? {cp_src, cp_arow} : out_aux_addr;
  assign aux_col   = ev_aux_req[0] ? ev_aux_col[ColBits-1:0] :
                     cp_aux ? cp_acol : ColBits'(out_col);
  assign aux2_addr = ev_aux_addr[2*AddrBits-1:AddrBits];
  assign aux2_col  = ev_aux_col[2*ColBits-1:ColBits];
  for (genvar l = 0; l < 2; l++) begin : g_qrd
    assign qrd_addr[l] = ev_qrd_addr[l*AddrBits +: AddrBits];
    assign qrd_col[l]  = ev_qrd_col[l*ColBits +: ColBits];
  end

  // ---------------------------------------------------------------------------
  // Forwarding: one word per cycle into the first context (lowest index) whose next
  // forwarded row is final in its source: row R = h + r is final once pivot R is
  // published and every later column has taken reflection R. Row r is written at
  // columns r .. m-1 (m = source cols - 1 - h; source column h + c) and the last column
  // (the source's last): the source's output entries, R_RR from its alpha registers,
  // +0 outside its pattern.
  // ---------------------------------------------------------------------------
  logic               cp_found, cp_go, cp_aux, cp_diag, cp_last, cp_block;
  logic [CtxBits-1:0] cp_dst, cp_src;
  logic [5:0]         cp_arow, cp_brow, cp_bcol;
  logic [ColBits-1:0] cp_acol;  // the source column read (below MaxCols)
  logic [31:0]        cp_data;
  logic               fwd_mut;    // the mutant evaluates a pivot before its row is in
  logic               fwd_ok;     // the header on the input stream can bind to prev_ctx_q

`ifdef FGA_MUTANTS
  assign fwd_mut = (mutant == fga_pkg::MUT_TAU_EARLY);
`else
  assign fwd_mut = 1'b0;
`endif

  always_comb begin
    cp_found = 1'b0;
    cp_dst   = '0;
    for (int c = Contexts - 1; c >= 0; c--) begin
      logic [CtxBits-1:0] sc;
      logic [5:0]         rr;
      logic               ready;
      sc    = src_q[c];
      rr    = farow_q[c];
      // A block whose header asked for rows but did not bind (rejected) takes none.
      ready = working[c] && fbound_q[c] && fdone_q[c] < fwd_of[c] && kev_q[sc] > rr;
      // The row's diagonal (alpha) is known at the publication; the rest once reflection
      // rr has reached every later column.
      // (The source's applied counts selected by an explicit compare per context: an
      // index sc * MaxCols + j would build a mux over every context's every column.)
      for (int j = 0; j < MaxCols; j++) begin
        logic [5:0] a;
        a = applied_q[j];
        for (int s = 1; s < Contexts; s++)
          if (sc == CtxBits'(s)) a = applied_q[s*MaxCols + j];
        if (fpos_q[c] != fdone_q[c] && 6'(j) > rr && 6'(j) < cols_of[sc] && a <= rr)
          ready = 1'b0;
      end
      if (ready) begin
        cp_found = 1'b1;
        cp_dst   = CtxBits'(c);
      end
    end
    cp_src  = src_q[cp_dst];
    cp_brow = fdone_q[cp_dst];
    cp_arow = farow_q[cp_dst];
    cp_last = flast_q[cp_dst];
    cp_diag = fdiagw_q[cp_dst];
    cp_bcol = fbcol_q[cp_dst];
    cp_acol = ColBits'(facol_q[cp_dst]);
    // The destination bank's write port: an Update unit's write or a loaded value first.
    // (The unit's write by its bank's constant column, as the shared port's data above.)
    // The loader's request, not its write: it writes unless a unit writes that bank,
    // which blocks the copy there too, so the two are the same here; the write waits
    // for the loader's stream handshake, which waits for the units' writes, and that
    // path ran on through the copy's choice into the shared read port.
    cp_block = cp_bcol < 6'(MaxCols) && ld_val_req && ld_col == cp_bcol &&
               32'(ld_ctx) % Groups == 32'(cp_dst) % Groups;
    for (int u = 0; u < NU; u++)
      for (int i = 0; i < NColsMax; i++)
        if (u % UPG + i * UPG < MaxCols && unit_wr_en[u][i] &&
            32'(cp_bcol) == 32'(u % UPG + i * UPG) && 32'(cp_dst) % Groups == 32'(u / UPG))
          cp_block = 1'b1;
    cp_aux = cp_found && !cp_diag && !cp_block && !ev_aux_req[0];
    cp_go  = cp_found && !cp_block && (cp_diag || !ev_aux_req[0]);
  end
  assign cp_data = cp_diag ? alpha_q[32'(cp_src)*MaxCols + 32'(cp_arow)] :
                   aux_present ? aux_data :
                   fga_pkg::FP_POS_ZERO;

  // The header on the input stream (the loader's check): T rows from prev_ctx_q, which
  // must be kept and not rejected, with T <= its n_elim < its cols; the block must have
  // T <= n_elim, T <= rows and the m = cols_p - 1 - h mapped columns plus its last.
  always_comb begin
    logic [5:0] t, np, cpv, h, m;
    t      = {2'd0, in_data_i[23:20]};
    np     = nelim_of[prev_ctx_q];
    cpv    = cols_of[prev_ctx_q];
    h      = np - t;
    m      = cpv - 6'd1 - h;
    fwd_ok = prev_valid_q && reject_q[prev_ctx_q] == 4'd0 && t <= np && np < cpv &&
             t <= in_data_i[17:12] && t <= in_data_i[5:0] && m >= t &&
             m <= in_data_i[11:6] - 6'd1;
  end

  // ---------------------------------------------------------------------------
  // Context state updates
  // ---------------------------------------------------------------------------
  logic [Contexts-1:0] ctx_done;
  logic [Contexts-1:0] drained;  // no pivot and no job of the context in flight

  always_comb begin
    for (int c = 0; c < Contexts; c++) begin
      logic all_done;
      logic [5:0] nelim, cols;
      nelim    = nelim_of[c];
      cols     = cols_of[c];
      all_done = (kev_q[c] == nelim) && res_done_q[c];
      for (int j = 0; j < MaxCols; j++) begin
        if (6'(j) < cols && 6'(j) >= nelim &&
            (applied_q[c*MaxCols + j] != nelim || busy_q[c*MaxCols + j]))
          all_done = 1'b0;
      end
      ctx_done[c] = (cst_q[c] == CtxElim) && all_done;
      drained[c]  = ev_idle[c];
      for (int j = 0; j < MaxCols; j++)
        if (busy_q[c*MaxCols + j]) drained[c] = 1'b0;
    end
  end

  always_comb begin
    for (int c = 0; c < Contexts; c++) begin
      cst_d[c]          = cst_q[c];
      kev_d[c]          = kev_q[c];
      res_done_d[c]     = res_done_q[c];
      flags_d[c]        = flags_q[c];
      nonfinite_in_d[c] = nonfinite_in_q[c];
      if (ctx_done[c]) cst_d[c] = CtxOut;
      if (out_free && out_ctx == CtxBits'(c)) cst_d[c] = keep_q[c] ? CtxHeld : CtxFree;
      if (cst_q[c] == CtxHeld && !keep_q[c]) cst_d[c] = CtxFree;
      if (ld_hdr && ld_ctx == CtxBits'(c)) begin
        cst_d[c]          = CtxLoad;
        kev_d[c]          = 6'd0;
        res_done_d[c]     = 1'b0;
        flags_d[c]        = '0;
        nonfinite_in_d[c] = 1'b0;
      end
      if (ld_end && ld_ctx == CtxBits'(c)) cst_d[c] = (ld_reject != 4'd0) ? CtxDrain : CtxElim;
      if (cst_q[c] == CtxDrain && drained[c]) cst_d[c] = CtxOut;
      if (ld_val_we && ld_nonfinite && ld_ctx == CtxBits'(c)) nonfinite_in_d[c] = 1'b1;
      if ((ev_pub || ev_res) && ev_out_ctx == CtxBits'(c)) begin
        flags_d[c] = flags_d[c] | ev_out_flags;
        if (ev_pub) kev_d[c] = kev_q[c] + 6'd1;
        if (ev_res) res_done_d[c] = 1'b1;
      end
      for (int u = 0; u < NU; u++) begin
        if (u_done[u] && u_done_ctx[u] == CtxBits'(c)) flags_d[c] = flags_d[c] | u_done_flags[u];
      end
    end
  end

  // Per column: jobs, their completion, skips, loads.
  always_comb begin
    for (int c = 0; c < Contexts; c++) begin
      for (int j = 0; j < MaxCols; j++) begin
        logic [5:0]  k;
        logic        sv, skip, sn, st, done;
        k    = applied_q[c*MaxCols + j];
        // The slot of the column's next reflection.
        sv   = k[0] ? (sl_valid_q[c*2+1] && sl_k_q[c*2+1] == k) : (sl_valid_q[c*2] && sl_k_q[c*2] == k);
        sn   = k[0] ? sl_null_q[c*2+1] : sl_null_q[c*2];
        st   = k[0] ? term[c*2+1][j] : term[c*2][j];
        skip = working[c] && loaded[c][j] && 6'(j) < cols_of[c] && 6'(j) > k && sv &&
               !busy_q[c*MaxCols + j] && (sn || !st);
        pat_d[c*MaxCols + j]     = pat_q[c*MaxCols + j];
        applied_d[c*MaxCols + j] = k;
        busy_d[c*MaxCols + j]    = busy_q[c*MaxCols + j];
        ebusy_d[c*MaxCols + j]   = ebusy_q[c*MaxCols + j];
        if (skip) applied_d[c*MaxCols + j] = k + 6'd1;
        done = u_done[unit_of(c, 6'(j))] && u_done_ctx[unit_of(c, 6'(j))] == CtxBits'(c) &&
               u_done_cols[unit_of(c, 6'(j))][local_of(6'(j))];
        if (done) begin
          // A column in an early job too stays busy: that job is its next.
          applied_d[c*MaxCols + j] = k + 6'd1;
          busy_d[c*MaxCols + j]    = ebusy_q[c*MaxCols + j];
          ebusy_d[c*MaxCols + j]   = 1'b0;
          pat_d[c*MaxCols + j]     = pat_q[c*MaxCols + j] | u_done_s[unit_of(c, 6'(j))];
        end
        epick[c*MaxCols + j] = 1'b0;
        if (job_valid[unit_of(c, 6'(j))] && job_ctx[unit_of(c, 6'(j))] == CtxBits'(c) &&
            u_pick[unit_of(c, 6'(j))][local_of(6'(j))]) begin
          epick[c*MaxCols + j] = job_early[unit_of(c, 6'(j))];
          if (busy_q[c*MaxCols + j] && !done) ebusy_d[c*MaxCols + j] = 1'b1;
          else busy_d[c*MaxCols + j] = 1'b1;
        end
        if (ld_hdr && ld_ctx == CtxBits'(c)) begin
          applied_d[c*MaxCols + j] = 6'd0;
          busy_d[c*MaxCols + j]    = 1'b0;
          ebusy_d[c*MaxCols + j]   = 1'b0;
        end
        if (ld_pat_we && ld_ctx == CtxBits'(c) && ld_col == 6'(j)) pat_d[c*MaxCols + j] = ld_pat;
        // Rows at or past MaxRows never exist (the loader rejects such patterns): their
        // pattern bits are constant zeros, which the synthesis removes downstream.
        pat_d[c*MaxCols + j] = pat_d[c*MaxCols + j] & RowMask;
      end
    end
  end

  // An early pivot job of reflection epk_q (the context's pivot when it was given) holds
  // column epk_q + 1: once the reflection is announced and the job before it on that
  // column is done (its writes have all landed), its rows are the next pivot's pending
  // rows (epiv_load; a null reflection's job writes nothing: none).
  logic [Contexts-1:0] epiv_give, epiv_q, epiv_load, epiv_drop;
  logic [5:0]          epk_q [Contexts];
  always_comb begin
    epiv_give = '0;
    for (int u = 0; u < NU; u++)
      for (int c = 0; c < Contexts; c++)
        if (job_valid[u] && job_epiv[u] && job_ctx[u] == CtxBits'(c)) epiv_give[c] = 1'b1;
    for (int c = 0; c < Contexts; c++) begin
      logic [5:0] ek, japp;
      logic       ann, pub;
      ek   = epk_q[c];
      japp = '0;
      for (int j = 0; j < MaxCols; j++)
        if (ek[ColBits-1:0] + ColBits'(1) == ColBits'(j)) japp = applied_q[c*MaxCols + j];
      ann  = sl_ann_q[c*2 + 32'(ek[0])] || (ev_ann[c] && kev_q[c] == ek);
      pub  = sl_valid_q[c*2 + 32'(ek[0])] && sl_k_q[c*2 + 32'(ek[0])] == ek;
      epiv_drop[c] = epiv_q[c] && pub && sl_null_q[c*2 + 32'(ek[0])];
      epiv_load[c] = epiv_q[c] && !epiv_drop[c] && (ann || pub) && japp == ek;
    end
  end
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) epiv_q <= '0;
    else
      for (int c = 0; c < Contexts; c++) begin
        if (epiv_load[c] || epiv_drop[c] || (ld_hdr && ld_ctx == CtxBits'(c))) epiv_q[c] <= 1'b0;
        if (epiv_give[c]) epiv_q[c] <= 1'b1;
      end
  end
  always_ff @(posedge clk_i)
    for (int c = 0; c < Contexts; c++)
      if (epiv_give[c]) epk_q[c] <= kev_q[c];

  // Rows of each context's next pivot column whose update is still on its way: set
  // when the job holding that column is given out, cleared as its writes land.
  logic [63:0] pend_q [Contexts];
  logic [63:0] pend_d [Contexts];
  logic [Contexts*64-1:0] pend_flat;
  always_comb begin
    for (int c = 0; c < Contexts; c++) begin
      logic [5:0] k;
      logic [AddrBits-1:0] wa;
      k  = kev_q[c];
      pend_d[c] = pend_q[c];
      wa = col_waddr[unit_of(c, k)*NColsMax + local_of(k)];
      if (unit_wr_en[unit_of(c, k)][local_of(k)] && wa[AddrBits-1:6] == CtxBits'(c))
        pend_d[c][wa[5:0]] = 1'b0;
      if (job_valid[unit_of(c, k)] && job_ctx[unit_of(c, k)] == CtxBits'(c) &&
          u_pick[unit_of(c, k)][local_of(k)])
        pend_d[c] = job_s_of[unit_of(c, k)];
      // The job of an announced reflection k holding column k + 1: its last update
      // before it is the pivot (the Evaluate unit has read every row of column k).
      if (32'(k) + 1 < MaxCols && job_valid[unit_of(c, k + 6'd1)] &&
          job_ctx[unit_of(c, k + 6'd1)] == CtxBits'(c) &&
          u_pick[unit_of(c, k + 6'd1)][local_of(k + 6'd1)] && !job_early[unit_of(c, k + 6'd1)] &&
          sl_ann_q[c*2 + 32'(k[0])] && job_slot[unit_of(c, k + 6'd1)] == k[0])
        pend_d[c] = job_s_of[unit_of(c, k + 6'd1)];
      // The early pivot job has held column k + 1 since before the announcement (above).
      if (epiv_load[c]) pend_d[c] = sl_s_q[c*2 + 32'(epk_q[c][0])];
      if (ld_hdr && ld_ctx == CtxBits'(c)) pend_d[c] = '0;
      // Only a pivot's reads wait on it: the residual reads a column that is done, while
      // column n_elim (never a pivot) may still take jobs.
      pend_flat[c*64 +: 64] = (k < nelim_of[c]) ? pend_q[c] : 64'd0;
    end
  end

  // Reflection slots: published by the Evaluate unit, retired once every later column
  // has taken the reflection.
  always_comb begin
    for (int c = 0; c < Contexts; c++) begin
      for (int s = 0; s < 2; s++) begin
        logic taken;
        logic [5:0] cols;
        cols  = cols_of[c];
        taken = 1'b1;
        for (int j = 0; j < MaxCols; j++) begin
          if (6'(j) < cols && 6'(j) > sl_k_q[c*2+s] && applied_q[c*MaxCols + j] <= sl_k_q[c*2+s])
            taken = 1'b0;
        end
        sl_valid_d[c*2+s] = sl_valid_q[c*2+s] && !taken;
        sl_ann_d[c*2+s]   = sl_ann_q[c*2+s];
        sl_v0_d[c*2+s]    = sl_v0_q[c*2+s];
        sl_pre_d[c*2+s]   = sl_pre_q[c*2+s];
        sl_vrow_d[c*2+s]  = sl_vrow_q[c*2+s];
        for (int l = 0; l < 2; l++)
          if (ev_v_we[l] && ev_v_addr[l*(CtxBits+7) + 6 +: CtxBits+1] == (CtxBits+1)'(c*2+s))
            sl_vrow_d[c*2+s][ev_v_addr[l*(CtxBits+7) +: 6]] = 1'b1;
        // (v_0 of the reflection two before, the slot's last, is not this one's.)
        if (ev_start && !ev_residual && ev_ctx == CtxBits'(c) && ev_k[0] == s[0]) begin
          sl_pre_d[c*2+s]  = EarlyPivot;
          sl_vrow_d[c*2+s] = '0;
          sl_v0_d[c*2+s]   = 1'b0;
        end
        if (ev_ann[c] && kev_q[c][0] == s[0]) begin
          sl_ann_d[c*2+s] = 1'b1;
          sl_v0_d[c*2+s]  = 1'b0;
          sl_pre_d[c*2+s] = 1'b0;
        end
        if (ev_v0[c] && kev_q[c][0] == s[0]) sl_v0_d[c*2+s] = 1'b1;
        if (ev_pub && ev_out_ctx == CtxBits'(c) && ev_out_slot == s[0]) begin
          sl_valid_d[c*2+s] = 1'b1;
          sl_ann_d[c*2+s]   = 1'b0;
          sl_pre_d[c*2+s]   = 1'b0;
        end
        if (ld_hdr && ld_ctx == CtxBits'(c)) begin
          sl_valid_d[c*2+s] = 1'b0;
          sl_ann_d[c*2+s]   = 1'b0;
          sl_v0_d[c*2+s]    = 1'b0;
          sl_pre_d[c*2+s]   = 1'b0;
        end
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      for (int c = 0; c < Contexts; c++) begin
        cst_q[c]      <= CtxFree;
        kev_q[c]      <= '0;
        res_done_q[c] <= 1'b0;
      end
      for (int e = 0; e < NEntries; e++) begin
        applied_q[e] <= '0;
        busy_q[e]    <= 1'b0;
        ebusy_q[e]   <= 1'b0;
      end
      for (int s = 0; s < Contexts * 2; s++) begin
        sl_valid_q[s] <= 1'b0;
        sl_ann_q[s]   <= 1'b0;
        sl_v0_q[s]    <= 1'b0;
        sl_pre_q[s]   <= 1'b0;
        sl_vrow_q[s]  <= '0;
      end
      for (int c = 0; c < Contexts; c++) pend_q[c] <= '0;
      cycles_q    <= '0;
      blocks_q    <= '0;
      lane_busy_q <= '0;
    end else begin
      for (int c = 0; c < Contexts; c++) begin
        cst_q[c]      <= cst_d[c];
        kev_q[c]      <= kev_d[c];
        res_done_q[c] <= res_done_d[c];
      end
      for (int e = 0; e < NEntries; e++) begin
        applied_q[e] <= applied_d[e];
        busy_q[e]    <= busy_d[e];
        ebusy_q[e]   <= ebusy_d[e];
      end
      for (int s = 0; s < Contexts * 2; s++) begin
        sl_valid_q[s] <= sl_valid_d[s];
        sl_ann_q[s]   <= sl_ann_d[s];
        sl_v0_q[s]    <= sl_v0_d[s];
        sl_pre_q[s]   <= sl_pre_d[s];
        sl_vrow_q[s]  <= sl_vrow_d[s];
      end
      for (int c = 0; c < Contexts; c++) pend_q[c] <= pend_d[c];
      cycles_q <= cycles_q + 32'd1;
      if (out_free) blocks_q <= blocks_q + 32'd1;
      lane_busy_q <= lane_busy_q + busy_lane_sum;
    end
  end

  // Forwarding registers: binding at a header, release, the copy's progress.
  logic bind_hdr;
  assign bind_hdr = ld_hdr && ld_reject == 4'd0 && ld_hdr_word[23:20] != 4'd0;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      prev_valid_q <= 1'b0;
      for (int c = 0; c < Contexts; c++) begin
        keep_q[c]   <= 1'b0;
        bound_q[c]  <= 1'b0;
        fbound_q[c] <= 1'b0;
      end
    end else begin
      for (int c = 0; c < Contexts; c++) begin
        // A bound context is released once its successor has its rows or stops.
        if (bound_q[c] && (fdone_q[succ_q[c]] >= fwd_of[succ_q[c]] || !working[succ_q[c]])) begin
          keep_q[c]  <= 1'b0;
          bound_q[c] <= 1'b0;
        end
      end
      if (ld_hdr) begin
        if (prev_valid_q) begin
          if (bind_hdr) begin
            bound_q[prev_ctx_q] <= 1'b1;
            succ_q[prev_ctx_q]  <= ld_ctx;
          end else begin
            keep_q[prev_ctx_q] <= 1'b0;
          end
        end
        keep_q[ld_ctx]   <= ld_hdr_word[19] && ld_reject == 4'd0;
        bound_q[ld_ctx]  <= 1'b0;
        fbound_q[ld_ctx] <= bind_hdr && prev_valid_q;
        prev_valid_q    <= ld_hdr_word[19] && ld_reject == 4'd0;
        prev_ctx_q      <= ld_ctx;
      end
    end
  end

  // The copy's progress and the next word's registers (fm_q .. facol_q).
  logic [CtxBits-1:0] src_d [Contexts];
  logic [5:0]         fsh_d [Contexts], fm_d [Contexts], fdone_d [Contexts], fpos_d [Contexts];
  logic [5:0]         farow_d [Contexts], fbcol_d [Contexts], facol_d [Contexts];
  logic               flast_d [Contexts], fdiagw_d [Contexts];
  always_comb begin
    for (int c = 0; c < Contexts; c++) begin
      logic [5:0] dcols;
      src_d[c]   = src_q[c];
      fsh_d[c]   = fsh_q[c];
      fm_d[c]    = fm_q[c];
      dcols      = cols_of[c];
      fdone_d[c] = fdone_q[c];
      fpos_d[c]  = fpos_q[c];
      if (cp_go && cp_dst == CtxBits'(c)) begin
        if (cp_last) begin
          fdone_d[c] = fdone_q[c] + 6'd1;
          fpos_d[c]  = fdone_q[c] + 6'd1;
        end else begin
          fpos_d[c]  = fpos_q[c] + 6'd1;
        end
      end
      if (ld_hdr && ld_ctx == CtxBits'(c)) begin
        src_d[c]   = prev_ctx_q;
        fsh_d[c]   = nelim_of[prev_ctx_q] - {2'd0, ld_hdr_word[23:20]};
        fm_d[c]    = cols_of[prev_ctx_q] - 6'd1 - fsh_d[c];
        dcols      = ld_hdr_word[11:6];
        fdone_d[c] = 6'd0;
        fpos_d[c]  = 6'd0;
      end
      flast_d[c]  = fpos_d[c] >= fm_d[c];
      fdiagw_d[c] = fpos_d[c] == fdone_d[c];
      farow_d[c]  = fsh_d[c] + fdone_d[c];
      fbcol_d[c]  = flast_d[c] ? dcols - 6'd1 : fpos_d[c];
      facol_d[c]  = flast_d[c] ? cols_of[src_d[c]] - 6'd1 : fsh_d[c] + fpos_d[c];
    end
  end

  always_ff @(posedge clk_i) begin
    for (int c = 0; c < Contexts; c++) begin
      src_q[c]    <= src_d[c];
      fsh_q[c]    <= fsh_d[c];
      fm_q[c]     <= fm_d[c];
      fdone_q[c]  <= fdone_d[c];
      fpos_q[c]   <= fpos_d[c];
      farow_q[c]  <= farow_d[c];
      flast_q[c]  <= flast_d[c];
      fdiagw_q[c] <= fdiagw_d[c];
      fbcol_q[c]  <= fbcol_d[c];
      facol_q[c]  <= facol_d[c];
    end
  end

  logic [31:0] busy_lane_sum;
  always_comb begin
    busy_lane_sum = '0;
    for (int u = 0; u < NU; u++) busy_lane_sum = busy_lane_sum + 32'(u_busy_lanes[u]);
  end

  // Context fields that a new header resets (flags and status need no reset of their
  // own: the header initializes them before the context is used).
  always_ff @(posedge clk_i) begin
    for (int c = 0; c < Contexts; c++) begin
      flags_q[c]        <= flags_d[c];
      nonfinite_in_q[c] <= nonfinite_in_d[c];
      if (ld_pat_we && ld_ctx == CtxBits'(c)) ldcol_q[c] <= ld_col;
      if (ld_hdr && ld_ctx == CtxBits'(c)) begin
        ldcol_q[c]     <= 6'd0;
        hdr_q[c]       <= ld_hdr_word;
        start_q[c]     <= cycles_q;
        first_def_q[c] <= 8'hFF;
        ndef_q[c]      <= 8'd0;
        reject_q[c]    <= 4'd0;
      end
      if (ld_end && ld_ctx == CtxBits'(c)) begin
        reject_q[c] <= ld_reject;
        lat_q[c]    <= cycles_q - start_q[c];
      end
      if (ctx_done[c]) lat_q[c] <= cycles_q - start_q[c];
      if (ev_pub && ev_out_ctx == CtxBits'(c) && ev_out_null) begin
        ndef_q[c] <= ndef_q[c] + 8'd1;
        if (first_def_q[c] == 8'hFF) first_def_q[c] <= {2'd0, ev_out_k};
      end
      if (ev_res && ev_out_ctx == CtxBits'(c)) residual_q[c] <= ev_out_alpha;
    end
    for (int e = 0; e < NEntries; e++) pat_q[e] <= pat_d[e];
    if (ev_pub) begin
      alpha_q[32'(ev_out_ctx)*MaxCols + 32'(ev_out_k[ColBits-1:0])] <= ev_out_alpha;
      sl_k_q[32'(ev_out_ctx)*2 + 32'(ev_out_slot)]    <= ev_out_k;
      sl_s_q[32'(ev_out_ctx)*2 + 32'(ev_out_slot)]    <= ev_out_s & RowMask;
      sl_beta_q[32'(ev_out_ctx)*2 + 32'(ev_out_slot)] <= ev_out_beta;
      sl_null_q[32'(ev_out_ctx)*2 + 32'(ev_out_slot)] <= ev_out_null;
    end
    // A started pivot's rows and k, for the early pivot job (the slot is free then).
    if (EarlyPivot && ev_start && !ev_residual) begin
      sl_k_q[32'(ev_ctx)*2 + 32'(ev_k[0])]    <= ev_k;
      sl_s_q[32'(ev_ctx)*2 + 32'(ev_k[0])]    <= ev_rows & RowMask;
      sl_null_q[32'(ev_ctx)*2 + 32'(ev_k[0])] <= 1'b0;
    end
    // An announced reflection's rows and k, for the early jobs (never a null one).
    for (int c = 0; c < Contexts; c++) begin
      if (ev_ann[c]) begin
        sl_k_q[c*2 + 32'(kev_q[c][0])]    <= kev_q[c];
        sl_s_q[c*2 + 32'(kev_q[c][0])]    <= ev_ann_s[c*64 +: 64] & RowMask;
        sl_null_q[c*2 + 32'(kev_q[c][0])] <= 1'b0;
      end
    end
  end

  always_comb begin
    done_o     = ctx_done != '0;
    done_tag_o = '0;
    for (int c = Contexts - 1; c >= 0; c--) begin
      if (ctx_done[c]) done_tag_o = hdr_q[c][31:24];
    end
  end

  assign cycles_o    = cycles_q;
  assign blocks_o    = blocks_q;
  assign lane_busy_o = lane_busy_q;

  logic late_mutant;  // the assertion below knows about the mutant that breaks it
`ifdef FGA_MUTANTS
  int unsigned mutant;
  initial begin
    if (!$value$plusargs("fga_mutant=%d", mutant)) mutant = fga_pkg::MUT_NONE;
  end
  assign late_mutant = (mutant == fga_pkg::MUT_QR_LATE);
`else
  assign late_mutant = 1'b0;
`endif

`ifndef YOSYS
  // A job takes only columns that have exactly its reflection's count applied, from an
  // announced or published slot, and are in no other job: an Update unit never reads a
  // column before its reflection's rows are known, and never two units one column.
  logic [Contexts-1:0]   in_work, in_load, may_write;
  logic [Contexts*2-1:0] slot_valid;
  always_comb begin
    for (int c = 0; c < Contexts; c++) begin
      in_work[c]        = working[c];
      in_load[c]        = cst_q[c] == CtxLoad;
      may_write[c]      = working[c] || cst_q[c] == CtxDrain;
      slot_valid[c*2]   = sl_valid_q[c*2] || sl_ann_q[c*2] || sl_pre_q[c*2];
      slot_valid[c*2+1] = sl_valid_q[c*2+1] || sl_ann_q[c*2+1] || sl_pre_q[c*2+1];
    end
  end
  for (genvar u = 0; u < NU; u++) begin : g_job_checks
    // A bit select indexed by an array element stops Verilator 5.006 (internal error).
    logic [CtxBits-1:0] jc;
    logic               js, jv, slot_ok;
    assign jc      = job_ctx[u];
    assign js      = job_slot[u];
    assign jv      = job_valid[u];
    assign slot_ok = slot_valid[{jc, js}] && in_work[jc];
    assert property (@(posedge clk_i) disable iff (!rst_ni) jv |-> slot_ok);
  end
  // A busy column moves only when its job ends, and never takes a reflection that has
  // not been published (SVA over these arrays stops Verilator 5.006: immediate asserts).
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
    end else begin
      for (int c = 0; c < Contexts; c++) begin
        for (int j = 0; j < MaxCols; j++) begin
          // (An early pivot job may take it in the cycle its job ends.)
          if (busy_q[c*MaxCols + j] && !ebusy_q[c*MaxCols + j] && !epick[c*MaxCols + j])
            assert (!busy_d[c*MaxCols + j] || applied_d[c*MaxCols + j] == applied_q[c*MaxCols + j]);
          // A column is in at most two jobs (its reflection's and the early pivot job).
          if (ebusy_q[c*MaxCols + j]) assert (busy_q[c*MaxCols + j]);
          if (busy_d[c*MaxCols + j] && !busy_q[c*MaxCols + j]) assert (loaded[c][j]);
          if (cst_q[c] == CtxElim && 6'(j) < cols_of[c])
            assert (applied_q[c*MaxCols + j] <= kev_q[c]);
        end
      end
    end
  end
  // The loader writes only a context it is loading; the Update units only contexts
  // being loaded, eliminated or drained (no two contexts write one bank entry).
  assert property (@(posedge clk_i) disable iff (!rst_ni)
                   (ld_val_we || ld_pat_we) |-> in_load[ld_ctx]);
  for (genvar u = 0; u < NU; u++) begin : g_wr_checks
    for (genvar i = 0; i < NColsMax; i++) begin : g_col
      logic               we;
      logic [CtxBits-1:0] wctx;
      assign we   = unit_wr_en[u][i];
      assign wctx = col_waddr[u*NColsMax + i][AddrBits-1:6];
      assert property (@(posedge clk_i) disable iff (!rst_ni) we |-> may_write[wctx]);
    end
  end
  // The output queue holds each allocated context at most once.
  assert property (@(posedge clk_i) disable iff (!rst_ni) ld_hdr |-> 32'(oq_n_q) < Contexts);
  // A loaded value never meets an Update unit's write in its bank.
  assert property (@(posedge clk_i) disable iff (!rst_ni) ld_val_we |-> !ld_wr_block);
  assert property (@(posedge clk_i) disable iff (!rst_ni) ld_val_we == (ld_val_req && !ld_wr_block));
  // On each lane, the Evaluate unit reads a row only once its last update has landed,
  // and a forwarded row only once it is written.
  for (genvar l = 0; l < 2; l++) begin : g_ev_checks
    logic [AddrBits-1:0] a, qa;
    logic [CtxBits-1:0]  rd_ctx, q_ctx;
    logic                row_pending, row_unfwd, req, q_unfwd, qreq;
    assign req         = ev_aux_req[l];
    assign a           = ev_aux_addr[l*AddrBits +: AddrBits];
    assign rd_ctx      = a[AddrBits-1:6];
    assign row_pending = pend_flat[32'(rd_ctx)*64 + 32'(a[5:0])];
    assign row_unfwd   = a[5:0] < fwd_of[rd_ctx] && a[5:0] >= fdone_q[rd_ctx];
    assert property (@(posedge clk_i) disable iff (!rst_ni) req |-> (!row_pending || late_mutant));
    assert property (@(posedge clk_i) disable iff (!rst_ni) req |-> (!row_unfwd || fwd_mut));
    // (A read of column k + 1 for q_{k+1} is not the pivot's: the job of reflection k
    // holding that column writes it only after those reads. It reads forwarded row
    // k + 1's diagonal, written before the rest of the row.)
    assign qreq    = ev_qrd_req[l];
    assign qa      = ev_qrd_addr[l*AddrBits +: AddrBits];
    assign q_ctx   = qa[AddrBits-1:6];
    assign q_unfwd = qa[5:0] < fwd_of[q_ctx] && qa[5:0] >= fdone_q[q_ctx] &&
                     qa[5:0] >= fdiag[q_ctx];
    assert property (@(posedge clk_i) disable iff (!rst_ni) qreq |-> (!q_unfwd || fwd_mut));
  end
  // The copy reads only a kept source and writes only a working context; a kept context
  // is not freed.
  logic cp_src_kept, cp_dst_working;
  assign cp_src_kept    = keep_q[cp_src];
  assign cp_dst_working = working[cp_dst];
  assert property (@(posedge clk_i) disable iff (!rst_ni) cp_go |-> (cp_src_kept && cp_dst_working));
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
    end else begin
      for (int c = 0; c < Contexts; c++)
        if (cst_q[c] != CtxFree && cst_d[c] == CtxFree) assert (!keep_q[c]);
    end
  end
`endif

`ifndef YOSYS
  // Phase log (simulation only, +fga_phase_log; scripts/column_timeline.py reads it):
  // "PH time H context" at a block's header, "PH time L context column" when the pattern
  // word of a loading block's column comes (the columns before it are in), "PH time F
  // context row" when a forwarded row has been copied.
  bit plog_on;
  initial plog_on = $test$plusargs("fga_phase_log");
  always_ff @(posedge clk_i) begin
    if (plog_on && ld_hdr) $display("PH %0d H %0d", $time, ld_ctx);
    if (plog_on && ld_pat_we) $display("PH %0d L %0d %0d", $time, ld_ctx, ld_col);
    if (plog_on && cp_go && cp_last) $display("PH %0d F %0d %0d", $time, cp_dst, fdone_q[cp_dst]);
  end
`endif

endmodule
