// fga_chain: the serial chain solver (docs/architecture.md "Chain solver").
//
// One problem at a time: the loader takes the stream into the sparse block memory;
// blocks 0 .. N-1 are assembled into the QR engine one after the other (block j + 1
// takes tau_{j+1} from block j inside the engine, row by row as it becomes final, so
// consecutive blocks overlap) and collected into the Bayes-net memory; then back
// substitution into the delta memory, and the result stream. Block j starts as soon as
// keyframe j's records are all in, so loading overlaps elimination. A rejected problem
// goes to its status word once every block sent is collected.
// Cycle counters per phase (load and elimination overlap).
module fga_chain #(
  parameter int unsigned MaxKeyframes   = 64,
  parameter int unsigned MemWords       = 32768,
  parameter logic [31:0] SupportedModes = 32'h1,
  // The QR engine (docs/qr-engine.md). Serial mode keeps two consecutive blocks in it
  // (the second takes tau from the first by forwarding): two contexts, a few units.
  parameter int unsigned NU             = 3,
  parameter int unsigned Lanes          = 8,
  parameter int unsigned Contexts       = 2,
  parameter int unsigned Groups         = 1
) (
  input  logic        clk_i,
  input  logic        rst_ni,
  input  logic        start_i,         // take one problem (when idle)
  input  logic        in_valid_i,
  output logic        in_ready_o,
  input  logic [31:0] in_data_i,
  input  logic        in_last_i,
  output logic        out_valid_o,
  input  logic        out_ready_i,
  output logic [31:0] out_data_o,
  output logic        out_last_o,
  output logic        busy_o,
  output logic        done_o,          // one-cycle pulse: the status word has left
  output logic [31:0] status_word_o,   // of the last problem
  output logic [31:0] keyframes_o,     // header words of the current / last problem
  output logic [31:0] mode_o,
  output logic [31:0] lambda_o,
  output logic [31:0] mem_words_o,
  output logic [31:0] cyc_load_o,
  output logic [31:0] cyc_elim_o,
  output logic [31:0] cyc_bsub_o,
  output logic [31:0] cyc_total_o
);

  localparam int unsigned MaxRecPerKf = 8;
  localparam int unsigned MaxRows     = 54;
  localparam int unsigned KfBits      = $clog2(MaxKeyframes);
  localparam int unsigned KfNBits     = $clog2(MaxKeyframes + 1);
  localparam int unsigned RecBits     = $clog2(MaxKeyframes * MaxRecPerKf);
  localparam int unsigned MemBits     = $clog2(MemWords);
  localparam int unsigned BnWords     = MaxKeyframes * fga_pkg::BN_STRIDE;
  localparam int unsigned BnAddrBits  = $clog2(BnWords);
  localparam int unsigned DlWords     = MaxKeyframes * fga_pkg::CHAIN_N;
  localparam int unsigned DlAddrBits  = $clog2(DlWords);

  typedef enum logic [2:0] {ChIdle, ChLoad, ChElim, ChResid, ChBsub, ChOut} ch_state_e;

  ch_state_e         state_q, state_d;
  logic [KfNBits-1:0] asm_n_q;               // blocks assembled (started)
  logic [KfNBits-1:0] rows_n_q;              // blocks whose row count is known
  logic [KfNBits-1:0] col_n_q;               // blocks collected (started)
  logic [4:0]         tau_next_q;            // tau rows of block asm_n_q
  logic               empty_q [MaxKeyframes]; // block j has no rows
  logic [31:0]       cyc_load_q, cyc_elim_q, cyc_bsub_q, cyc_total_q;

  // ---------------------------------------------------------------------------
  // Blocks
  // ---------------------------------------------------------------------------
  logic               ld_start, ld_done, ld_debug;
  logic               ld_finished_q, ld_finished_d;  // the loader's done pulse seen
  logic [31:0]        ld_kf_done;
  logic [7:0]         ld_error;
  logic [31:0]        ld_keyframes, ld_mode, ld_lambda, ld_words;
  logic [KfBits-1:0]  tab_kf;
  logic [RecBits-1:0] tab_kf_first, tab_rec;
  logic [3:0]         tab_kf_count;
  logic [2:0]         tab_type;
  logic [4:0]         tab_rows;
  logic [MemBits-1:0] tab_addr;
  logic               mem_re;
  logic [MemBits-1:0] mem_addr;
  logic [31:0]        mem_data;
  logic               ld_busy, co_busy, asm_busy;
  // Outputs the sequencer does not need: it follows the busy outputs and row counts.
  /* verilator lint_off UNUSEDSIGNAL */
  logic               asm_done;
  logic [31:0]        bs_cycles;        // the chain counts the phase itself
  /* verilator lint_on UNUSEDSIGNAL */

  fga_chain_loader #(
    .MaxKeyframes  (MaxKeyframes),
    .MemWords      (MemWords),
    .MaxRecPerKf   (MaxRecPerKf),
    .MaxRows       (MaxRows),
    .SupportedModes(SupportedModes),
    .KfBits        (KfBits),
    .RecBits       (RecBits),
    .MemBits       (MemBits)
  ) u_loader (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .start_i    (ld_start),
    .in_valid_i (in_valid_i),
    .in_ready_o (in_ready_o),
    .in_data_i  (in_data_i),
    .in_last_i  (in_last_i),
    .busy_o     (ld_busy),
    .done_o     (ld_done),
    .error_o    (ld_error),
    .keyframes_o(ld_keyframes),
    .mode_o     (ld_mode),
    .lambda_o   (ld_lambda),
    .words_o    (ld_words),
    .kf_done_o  (ld_kf_done),
    .kf_i       (tab_kf),
    .kf_first_o (tab_kf_first),
    .kf_count_o (tab_kf_count),
    .rec_i      (tab_rec),
    .rec_type_o (tab_type),
    .rec_rows_o (tab_rows),
    .rec_addr_o (tab_addr),
    .mem_re_i   (mem_re),
    .mem_addr_i (mem_addr),
    .mem_data_o (mem_data)
  );
  assign ld_debug = ld_mode[8];

  logic              asm_start, asm_rows_valid, asm_last;
  logic [6:0]        asm_rows;
  logic              eng_in_valid, eng_in_ready, eng_in_last;
  logic [31:0]       eng_in_data;

  fga_chain_assemble #(
    .MaxRecPerKf(MaxRecPerKf),
    .KfBits     (KfBits),
    .RecBits    (RecBits),
    .MemBits    (MemBits)
  ) u_assemble (
    .clk_i       (clk_i),
    .rst_ni      (rst_ni),
    .start_i     (asm_start),
    .kf_i        (asm_n_q[KfBits-1:0]),
    .last_i      (asm_last),
    .tau_rows_i  (tau_next_q),
    .busy_o      (asm_busy),
    .rows_valid_o(asm_rows_valid),
    .rows_o      (asm_rows),
    .done_o      (asm_done),
    .kf_o        (tab_kf),
    .kf_first_i  (tab_kf_first),
    .kf_count_i  (tab_kf_count),
    .rec_o       (tab_rec),
    .rec_type_i  (tab_type),
    .rec_rows_i  (tab_rows),
    .rec_addr_i  (tab_addr),
    .mem_re_o    (mem_re),
    .mem_addr_o  (mem_addr),
    .mem_data_i  (mem_data),
    .out_valid_o (eng_in_valid),
    .out_ready_i (eng_in_ready),
    .out_data_o  (eng_in_data),
    .out_last_o  (eng_in_last)
  );
  assign asm_last = (32'(asm_n_q) + 32'd1 == ld_keyframes);

  logic        eng_out_valid, eng_out_ready, eng_out_last;
  logic [31:0] eng_out_data;
  // The engine's own counters and done pulse: the collector follows its result stream,
  // and the chain counts its own phases.
  /* verilator lint_off UNUSEDSIGNAL */
  logic        eng_done;
  logic [7:0]  eng_done_tag;
  logic [31:0] eng_cycles, eng_blocks, eng_lane_busy;
  /* verilator lint_on UNUSEDSIGNAL */

  fga_qr_engine #(
    .MaxRows (MaxRows),
    .MaxCols (31),
    .NU      (NU),
    .Lanes   (Lanes),
    .Contexts(Contexts),
    .Groups  (Groups)
  ) u_engine (
    .clk_i       (clk_i),
    .rst_ni      (rst_ni),
    .in_valid_i  (eng_in_valid),
    .in_ready_o  (eng_in_ready),
    .in_data_i   (eng_in_data),
    .in_last_i   (eng_in_last),
    .out_valid_o (eng_out_valid),
    .out_ready_i (eng_out_ready),
    .out_data_o  (eng_out_data),
    .out_last_o  (eng_out_last),
    .done_o      (eng_done),
    .done_tag_o  (eng_done_tag),
    .lane_limit_i(4'd0),
    .cycles_o    (eng_cycles),
    .blocks_o    (eng_blocks),
    .lane_busy_o (eng_lane_busy)
  );

  logic                  co_clear, co_start, co_done;
  logic                  bn_we;
  logic [BnAddrBits-1:0] bn_waddr;
  logic [31:0]           bn_wdata;
  logic [31:0]           res_total;
  logic                  res_busy;
  logic [4:0]            co_flags;
  logic                  co_rank_def, co_nf_in, co_nf_res, co_engine_error;
  logic [15:0]           co_first_def;

  fga_chain_collect #(
    .KfBits    (KfBits),
    .BnAddrBits(BnAddrBits)
  ) u_collect (
    .clk_i          (clk_i),
    .rst_ni         (rst_ni),
    .clear_i        (co_clear),
    .start_i        (co_start),
    .kf_i           (col_n_q[KfBits-1:0]),
    .empty_i        (empty_q[col_n_q[KfBits-1:0]]),
    .busy_o         (co_busy),
    .done_o         (co_done),
    .in_valid_i     (eng_out_valid),
    .in_ready_o     (eng_out_ready),
    .in_data_i      (eng_out_data),
    .in_last_i      (eng_out_last),
    .bn_we_o        (bn_we),
    .bn_addr_o      (bn_waddr),
    .bn_data_o      (bn_wdata),
    .total_o        (res_total),
    .total_busy_o   (res_busy),
    .flags_o        (co_flags),
    .rank_def_o     (co_rank_def),
    .nonfinite_in_o (co_nf_in),
    .nonfinite_res_o(co_nf_res),
    .first_def_o    (co_first_def),
    .engine_error_o (co_engine_error)
  );

  logic                  bs_start, bs_busy, bs_done, bs_zero_diag;
  logic                  bs_bn_re;
  logic [1:0]            bs_tp_re;
  logic [BnAddrBits-1:0] bs_bn_addr;
  logic [2*BnAddrBits-1:0] bs_tp_addr;
  logic                  dl_we;
  logic [DlAddrBits-1:0] dl_waddr;
  logic [31:0]           dl_wdata;
  logic [4:0]            bs_flags;
  logic [31:0]           bn_rdata;
  logic [63:0]           tp_rdata;

  fga_bsub #(
    .MaxKeyframes(MaxKeyframes),
    .KfBits      (KfNBits),
    .BnAddrBits  (BnAddrBits),
    .DlAddrBits  (DlAddrBits)
  ) u_bsub (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .start_i    (bs_start),
    .keyframes_i(ld_keyframes[KfNBits-1:0]),
    .busy_o     (bs_busy),
    .done_o     (bs_done),
    .bn_re_o    (bs_bn_re),
    .bn_addr_o  (bs_bn_addr),
    .bn_data_i  (bn_rdata),
    .tp_re_o    (bs_tp_re),
    .tp_addr_o  (bs_tp_addr),
    .tp_data_i  (tp_rdata),
    .dl_we_o    (dl_we),
    .dl_addr_o  (dl_waddr),
    .dl_data_o  (dl_wdata),
    .flags_o    (bs_flags),
    .zero_diag_o(bs_zero_diag),
    .cycles_o   (bs_cycles)
  );

  logic                  ou_start, ou_busy, ou_done;
  logic                  ou_bn_re, ou_dl_re;
  logic [BnAddrBits-1:0] ou_bn_addr;
  logic [DlAddrBits-1:0] ou_dl_addr;
  logic [31:0]           dl_rdata;
  logic [7:0]            ou_error;
  // Back substitution's progress for the output: delta words written, and done.
  logic [DlAddrBits-1:0] dl_count_q;
  logic                  bs_fin_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      dl_count_q <= '0;
      bs_fin_q   <= 1'b0;
    end else begin
      if (bs_start) dl_count_q <= '0;
      else if (dl_we) dl_count_q <= dl_count_q + DlAddrBits'(1);
      if (bs_start) bs_fin_q <= 1'b0;
      else if (bs_done) bs_fin_q <= 1'b1;
    end
  end

  fga_chain_output #(
    .KfBits    (KfNBits),
    .BnAddrBits(BnAddrBits),
    .DlAddrBits(DlAddrBits)
  ) u_output (
    .clk_i          (clk_i),
    .rst_ni         (rst_ni),
    .start_i        (ou_start),
    .error_i        (ou_error),
    .keyframes_i    (ld_keyframes[KfNBits-1:0]),
    .debug_i        (ld_debug),
    .total_i        (res_total),
    .flags_i        (co_flags | bs_flags),
    .rank_def_i     (co_rank_def),
    .nonfinite_in_i (co_nf_in),
    .nonfinite_res_i(co_nf_res),
    .zero_diag_i    (bs_zero_diag),
    .first_def_i    (co_first_def),
    .dl_count_i     (dl_count_q),
    .bs_fin_i       (bs_fin_q),
    .busy_o         (ou_busy),
    .done_o         (ou_done),
    .status_word_o  (status_word_o),
    .bn_re_o        (ou_bn_re),
    .bn_addr_o      (ou_bn_addr),
    .bn_data_i      (bn_rdata),
    .dl_re_o        (ou_dl_re),
    .dl_addr_o      (ou_dl_addr),
    .dl_data_i      (dl_rdata),
    .out_valid_o    (out_valid_o),
    .out_ready_i    (out_ready_i),
    .out_data_o     (out_data_o),
    .out_last_o     (out_last_o)
  );
  assign ou_error = ld_error;

  // ---------------------------------------------------------------------------
  // Memories: Bayes net (port A: collector writes, back substitution's R program or the
  // output reads; ports B and C: back substitution's two T programs), delta (back
  // substitution writes, output reads). The collector is done before either reader
  // starts, so port A is one read-write port on one address; with three read ports the
  // Bayes-net memory is two copies of block RAM (A and B, the write and C).
  // ---------------------------------------------------------------------------
  logic [31:0] bn_mem [BnWords];
  logic [31:0] dl_mem [DlWords];
  logic        bn_re;
  logic [BnAddrBits-1:0] bn_addr;

  assign bn_re   = bs_busy ? bs_bn_re : ou_bn_re;
  assign bn_addr = bn_we ? bn_waddr : bs_busy ? bs_bn_addr : ou_bn_addr;

  always_ff @(posedge clk_i) begin
    if (bn_we) bn_mem[bn_addr] <= bn_wdata;
    if (bn_re) bn_rdata <= bn_mem[bn_addr];
  end
  always_ff @(posedge clk_i) begin
    if (bs_tp_re[0]) tp_rdata[31:0]  <= bn_mem[bs_tp_addr[BnAddrBits-1:0]];
    if (bs_tp_re[1]) tp_rdata[63:32] <= bn_mem[bs_tp_addr[2*BnAddrBits-1:BnAddrBits]];
  end
  always_ff @(posedge clk_i) begin
    if (dl_we) dl_mem[dl_waddr] <= dl_wdata;
    if (ou_dl_re) dl_rdata <= dl_mem[ou_dl_addr];
  end

  // ---------------------------------------------------------------------------
  // Sequencer
  // ---------------------------------------------------------------------------
  // Block j is assembled once keyframe j's records are all in and block j - 1 is sent
  // (the engine forwards tau_j into it; its header says how many rows: min(rows of
  // block j - 1, 30) - 15); the collector takes the blocks in order as their row counts
  // become known. A rejected problem goes to its status word once every block sent is
  // collected.
  logic stop;
  assign stop = ld_finished_q && ld_error != 8'd0;

  always_comb begin
    state_d       = state_q;
    ld_finished_d = ld_finished_q || ld_done;
    ld_start      = 1'b0;
    asm_start     = 1'b0;
    co_clear      = 1'b0;
    co_start      = 1'b0;
    bs_start      = 1'b0;
    ou_start      = 1'b0;
    unique case (state_q)
      ChIdle: begin
        if (start_i) begin
          ld_start      = 1'b1;
          co_clear      = 1'b1;
          ld_finished_d = 1'b0;
          state_d       = ChLoad;
        end
      end
      ChLoad: begin
        // The first keyframe's records are in, or the problem ended (perhaps rejected).
        if (ld_finished_d || ld_kf_done != 32'd0) state_d = ChElim;
      end
      ChElim: begin
        if (!stop && !asm_busy && 32'(asm_n_q) < ld_keyframes && ld_kf_done > 32'(asm_n_q))
          asm_start = 1'b1;
        if (!co_busy && col_n_q < rows_n_q) co_start = 1'b1;
        if (co_done && 32'(col_n_q) == ld_keyframes && !stop) state_d = ChResid;
        if (stop && !asm_busy && !co_busy && col_n_q == rows_n_q && asm_n_q == rows_n_q) begin
          ou_start = 1'b1;
          state_d  = ChOut;
        end
      end
      // Without debug mode the result stream starts with back substitution and sends
      // each delta_j once it is written; the debug part reads the Bayes-net memory's
      // port A, which back substitution holds, so it starts after it.
      ChResid: begin
        if (!res_busy) begin
          bs_start = 1'b1;
          ou_start = !ld_debug;
          state_d  = ChBsub;
        end
      end
      ChBsub: begin
        if (bs_done) begin
          ou_start = ld_debug;
          state_d  = ChOut;
        end
      end
      ChOut: begin
        if (ou_done) state_d = ChIdle;
      end
      default: state_d = ChIdle;
    endcase
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q       <= ChIdle;
      asm_n_q       <= '0;
      rows_n_q      <= '0;
      col_n_q       <= '0;
      tau_next_q    <= 5'd0;
      ld_finished_q <= 1'b0;
      cyc_load_q    <= 32'd0;
      cyc_elim_q    <= 32'd0;
      cyc_bsub_q    <= 32'd0;
      cyc_total_q   <= 32'd0;
    end else begin
      state_q       <= state_d;
      ld_finished_q <= ld_finished_d;
      if (asm_start) asm_n_q <= asm_n_q + KfNBits'(1);
      if (co_start) col_n_q <= col_n_q + KfNBits'(1);
      if (asm_rows_valid) begin
        rows_n_q   <= rows_n_q + KfNBits'(1);
        // tau of the next block: rows 15 .. n_elim - 1 of this one.
        tau_next_q <= (asm_rows > 7'd30) ? 5'd15 : (asm_rows > 7'd15) ? 5'(asm_rows - 7'd15) : 5'd0;
      end
      if (state_q == ChIdle && start_i) begin
        asm_n_q     <= '0;
        rows_n_q    <= '0;
        col_n_q     <= '0;
        tau_next_q  <= 5'd0;
        cyc_load_q  <= 32'd0;
        cyc_elim_q  <= 32'd0;
        cyc_bsub_q  <= 32'd0;
        cyc_total_q <= 32'd0;
      end else begin
        if (state_q != ChIdle && (ld_busy || state_q == ChLoad)) cyc_load_q <= cyc_load_q + 32'd1;
        if ((state_q == ChElim && !stop) || state_q == ChResid) cyc_elim_q <= cyc_elim_q + 32'd1;
        if (state_q == ChBsub) cyc_bsub_q <= cyc_bsub_q + 32'd1;
        if (state_q != ChIdle) cyc_total_q <= cyc_total_q + 32'd1;
      end
    end
  end

  // Which blocks have no rows (no engine frame): known at their row counts.
  always_ff @(posedge clk_i) begin
    if (asm_rows_valid) empty_q[rows_n_q[KfBits-1:0]] <= (asm_rows == 7'd0);
  end

  assign busy_o      = (state_q != ChIdle);
  assign done_o      = ou_done;
  assign keyframes_o = ld_keyframes;
  assign mode_o      = ld_mode;
  assign lambda_o    = ld_lambda;
  assign mem_words_o = ld_words;
  assign cyc_load_o  = cyc_load_q;
  assign cyc_elim_o  = cyc_elim_q;
  assign cyc_bsub_o  = cyc_bsub_q;
  assign cyc_total_o = cyc_total_q;

`ifndef YOSYS
  // The engine never rejects an assembled block; the Bayes-net memory's port A has one
  // reader, and no reader while the collector writes.
  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      assert (!co_engine_error);
      assert (!(bs_busy && ou_busy && ou_bn_re));
      assert (!(bn_we && (bn_re || bs_tp_re != 2'b00)));
      // Back substitution writes each delta word once: 15 N of them.
      assert (!bs_done || 32'(dl_count_q) + 32'(dl_we) == 15 * ld_keyframes);
    end
  end
`endif

endmodule
