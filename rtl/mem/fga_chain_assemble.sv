// fga_chain_assemble: elimination block j in the QR engine's input format
// (docs/architecture.md "Chain solver", block format in docs/qr-engine.md).
//
// Rows in stacking order: tau_j (tau_rows_i rows, its whole trapezoid declared), then
// keyframe j's records in stream order. Columns [x_j | x_{j+1} | rhs] (31, 30
// eliminated), or [x_j | rhs] (16, 15 eliminated) for the last keyframe. Per column:
// the pattern (each source's rows that carry the column, from fga_pkg::rec_col_mask),
// then the values of its record rows in increasing row, each read from the value memory
// at fga_pkg::rec_offset. tau_j's values are not sent: the header asks the engine to
// forward them from block j - 1 ([23:20] = tau_rows_i), and every block but the last
// holds its rows for the next ([19]). One word per cycle; the value memory's read
// register is the output stage's data.
module fga_chain_assemble #(
  parameter int unsigned MaxRecPerKf = 8,
  parameter int unsigned KfBits      = 6,
  parameter int unsigned RecBits     = 9,
  parameter int unsigned MemBits     = 15
) (
  input  logic               clk_i,
  input  logic               rst_ni,
  input  logic               start_i,      // assemble block kf_i (when idle)
  input  logic [KfBits-1:0]  kf_i,
  input  logic               last_i,       // kf_i is the last keyframe
  input  logic [4:0]         tau_rows_i,   // rows of tau_j (0 for j = 0)
  output logic               busy_o,
  output logic               rows_valid_o, // one-cycle pulse: rows_o is known
  output logic [6:0]         rows_o,       // rows of the block (0: nothing is sent)
  output logic               done_o,       // one-cycle pulse: the block's last word was taken
  // Record table (fga_chain_loader).
  output logic [KfBits-1:0]  kf_o,
  input  logic [RecBits-1:0] kf_first_i,
  input  logic [3:0]         kf_count_i,
  output logic [RecBits-1:0] rec_o,
  input  logic [2:0]         rec_type_i,
  input  logic [4:0]         rec_rows_i,
  input  logic [MemBits-1:0] rec_addr_i,
  // Value memory, synchronous read.
  output logic               mem_re_o,
  output logic [MemBits-1:0] mem_addr_o,
  input  logic [31:0]        mem_data_i,
  // To the QR engine.
  output logic               out_valid_o,
  input  logic               out_ready_i,
  output logic [31:0]        out_data_o,
  output logic               out_last_o
);

  localparam int unsigned NSrc = MaxRecPerKf + 1;  // source 0: tau (pattern only)

  if (MaxRecPerKf < 1 || MaxRecPerKf > 15) begin : g_param_check
    $error("fga_chain_assemble: MaxRecPerKf 1..15");
  end

  typedef enum logic [2:0] {AsIdle, AsSetup, AsHeader, AsPat0, AsPat1, AsValues, AsFlush}
    as_state_e;

  as_state_e          state_q, state_d;
  logic [KfBits-1:0]  kf_q, kf_d;
  logic               last_q, last_d;
  logic [3:0]         idx_q, idx_d;        // setup: next record of the keyframe
  logic [3:0]         nsrc_q, nsrc_d;      // sources in use (tau counted)
  logic [6:0]         rows_q, rows_d;
  logic [4:0]         col_q, col_d;
  logic [4:0]         tau_rows_q, tau_rows_d;
  logic [63:0]        rem_q, rem_d;        // record rows of this column not yet sent
  logic [2:0]         src_type_q [NSrc];
  logic [4:0]         src_rows_q [NSrc];
  logic [6:0]         src_base_q [NSrc];
  logic [MemBits-1:0] src_addr_q [NSrc];
  logic               src_we;
  logic [2:0]         src_type_d;
  logic [4:0]         src_rows_d;
  logic [MemBits-1:0] src_addr_d;
  logic               rows_valid_q, rows_valid_d;

  // Output stage: a word register, or a memory's read register.
  logic               out_valid_q, out_valid_d;
  logic               out_last_q, out_last_d;
  logic [31:0]        word_q, word_d;
  logic               out_sel_q, out_sel_d;  // 0 word, 1 value memory
  logic               advance;               // the output stage takes a word this cycle
  logic               done_q, done_d;

  logic [4:0]         cols;
  logic [4:0]         fc;                    // the column as the records number it
  logic               last_col;
  logic [63:0]        pattern;
  logic [5:0]         row;                   // next set row
  logic [63:0]        rem_next;
  logic [3:0]         src;                   // its source
  logic [3:0]         local_row;
  logic [8:0]         offset;

`ifdef FGA_MUTANTS
  int unsigned mutant;
  initial begin
    if (!$value$plusargs("fga_mutant=%d", mutant)) mutant = 0;
  end
`endif

  assign cols     = last_q ? 5'd16 : 5'd31;
  assign last_col = (col_q == cols - 5'd1);
  assign fc       = last_col ? fga_pkg::REC_RHS : col_q;
  assign advance  = !out_valid_q || out_ready_i;

  // ---------------------------------------------------------------------------
  // This column's pattern and the next value's source and address
  // ---------------------------------------------------------------------------
  always_comb begin
    pattern = 64'd0;
    for (int s = 0; s < NSrc; s++) begin
      if (s < nsrc_q) begin
        pattern = pattern | ({49'd0, fga_pkg::rec_col_mask(src_type_q[s], src_rows_q[s], fc)}
                             << src_base_q[s]);
      end
    end
  end

  always_comb begin
    row      = fga_pkg::lowest_set64(rem_q);
    rem_next = rem_q & ~(64'd1 << row);
    src      = 4'd0;
    for (int s = 1; s < NSrc; s++) begin
      if (s < nsrc_q && {1'b0, row} >= src_base_q[s]) src = 4'(s);
    end
    local_row = 4'({1'b0, row} - src_base_q[src]);
`ifdef FGA_MUTANTS
    if (mutant == fga_pkg::MUT_ASM_ROW && src == 4'd1 && local_row < 4'd2) local_row = local_row ^ 4'd1;
`endif
    offset = fga_pkg::rec_offset(src_type_q[src], local_row, fc);
  end

  assign mem_addr_o = src_addr_q[src] + MemBits'(offset);

  // ---------------------------------------------------------------------------
  // State machine
  // ---------------------------------------------------------------------------
  always_comb begin
    state_d      = state_q;
    kf_d         = kf_q;
    last_d       = last_q;
    idx_d        = idx_q;
    nsrc_d       = nsrc_q;
    rows_d       = rows_q;
    col_d        = col_q;
    rem_d        = rem_q;
    src_we       = 1'b0;
    src_type_d   = rec_type_i;
    src_rows_d   = rec_rows_i;
    src_addr_d   = rec_addr_i;
    rows_valid_d = 1'b0;
    out_valid_d  = out_valid_q;
    out_last_d   = out_last_q;
    word_d       = word_q;
    out_sel_d    = out_sel_q;
    mem_re_o     = 1'b0;
    tau_rows_d   = tau_rows_q;
    done_d       = 1'b0;
    if (out_valid_q && out_ready_i) out_valid_d = 1'b0;
    unique case (state_q)
      AsIdle: begin
        if (start_i) begin
          state_d    = AsSetup;
          kf_d       = kf_i;
          last_d     = last_i;
          idx_d      = 4'd0;
          nsrc_d     = 4'd1;
          rows_d     = {2'd0, tau_rows_i};
          tau_rows_d = tau_rows_i;
          src_we     = 1'b1;  // source 0: tau, laid out as a linear prior
          src_type_d = fga_pkg::REC_LINEAR;
          src_rows_d = tau_rows_i;
          src_addr_d = '0;
        end
      end
      AsSetup: begin
        if (idx_q < kf_count_i) begin
          src_we = 1'b1;
          idx_d  = idx_q + 4'd1;
          nsrc_d = nsrc_q + 4'd1;
          rows_d = rows_q + {2'd0, rec_rows_i};
        end else begin
          rows_valid_d = 1'b1;
          col_d        = 5'd0;
          state_d      = (rows_q == 7'd0) ? AsFlush : AsHeader;
        end
      end
      AsHeader: begin
        if (advance) begin
          out_valid_d = 1'b1;
          out_last_d  = 1'b0;
          out_sel_d   = 1'b0;
          word_d      = {8'(kf_q), tau_rows_q[3:0], !last_q, 1'b0,
                         6'((rows_q < (last_q ? 7'd15 : 7'd30)) ? rows_q : (last_q ? 7'd15 : 7'd30)),
                         {1'b0, cols}, rows_q[5:0]};
          state_d     = AsPat0;
        end
      end
      AsPat0: begin
        if (advance) begin
          out_valid_d = 1'b1;
          out_last_d  = 1'b0;
          out_sel_d   = 1'b0;
          word_d      = pattern[31:0];
          rem_d       = pattern & ({64{1'b1}} << tau_rows_q);
          state_d     = AsPat1;
        end
      end
      AsPat1: begin
        if (advance) begin
          out_valid_d = 1'b1;
          out_last_d  = last_col && (rem_q == 64'd0);
          out_sel_d   = 1'b0;
          word_d      = rem_q[63:32];  // above tau's rows: the whole pattern word
          if (rem_q != 64'd0) begin
            state_d = AsValues;
          end else if (last_col) begin
            state_d = AsFlush;
          end else begin
            col_d   = col_q + 5'd1;
            state_d = AsPat0;
          end
        end
      end
      AsValues: begin
        if (advance) begin
          out_valid_d = 1'b1;
          out_last_d  = last_col && (rem_next == 64'd0);
          rem_d       = rem_next;
          mem_re_o    = 1'b1;
          out_sel_d   = 1'b1;
          if (rem_next == 64'd0) begin
            if (last_col) begin
              state_d = AsFlush;
            end else begin
              col_d   = col_q + 5'd1;
              state_d = AsPat0;
            end
          end
        end
      end
      AsFlush: begin
        // The block's last word leaves the output stage (none for an empty block).
        if (!out_valid_q || (out_ready_i && out_last_q)) begin
          done_d  = 1'b1;
          state_d = AsIdle;
        end
      end
      default: state_d = AsIdle;
    endcase
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q      <= AsIdle;
      kf_q         <= '0;
      last_q       <= 1'b0;
      idx_q        <= 4'd0;
      nsrc_q       <= 4'd0;
      rows_q       <= 7'd0;
      col_q        <= 5'd0;
      tau_rows_q   <= 5'd0;
      rem_q        <= 64'd0;
      rows_valid_q <= 1'b0;
      out_valid_q  <= 1'b0;
      out_last_q   <= 1'b0;
      out_sel_q    <= 1'b0;
      done_q       <= 1'b0;
    end else begin
      state_q      <= state_d;
      kf_q         <= kf_d;
      last_q       <= last_d;
      idx_q        <= idx_d;
      nsrc_q       <= nsrc_d;
      rows_q       <= rows_d;
      col_q        <= col_d;
      tau_rows_q   <= tau_rows_d;
      rem_q        <= rem_d;
      rows_valid_q <= rows_valid_d;
      out_valid_q  <= out_valid_d;
      out_last_q   <= out_last_d;
      out_sel_q    <= out_sel_d;
      done_q       <= done_d;
    end
  end

  always_ff @(posedge clk_i) begin
    word_q <= word_d;
    if (src_we) begin
      src_type_q[nsrc_d - 4'd1] <= src_type_d;
      src_rows_q[nsrc_d - 4'd1] <= src_rows_d;
      src_addr_q[nsrc_d - 4'd1] <= src_addr_d;
      src_base_q[nsrc_d - 4'd1] <= (state_q == AsIdle) ? 7'd0 : rows_q;
    end
  end

  assign kf_o         = kf_q;
  assign rec_o        = kf_first_i + RecBits'(idx_q);
  assign busy_o       = (state_q != AsIdle);
  assign rows_valid_o = rows_valid_q;
  assign rows_o       = rows_q;
  assign done_o       = done_q;
  assign out_valid_o  = out_valid_q;
  assign out_last_o   = out_last_q;
  assign out_data_o   = out_sel_q ? mem_data_i : word_q;

`ifndef YOSYS
  // A block never has more rows than the engine takes (the loader's capacity check).
  always_ff @(posedge clk_i) begin
    if (rst_ni && state_q == AsHeader) assert (rows_q <= 7'd54);
  end
`endif

endmodule
