// fga_qr_loader: the QR engine's input stream into a free context (docs/qr-engine.md).
//
// Header, then per column two pattern words and the values of the set pattern bits.
// The loader checks the header, the patterns and the framing (TLAST exactly on the
// block's last word), writes patterns and values, and reports the block's end with
// its reject reasons. A long frame is drained up to its TLAST. A header is taken only
// when a context is free; a value waits while an Update unit writes the same bank.
// A block whose first T rows are forwarded from the block before (header [23:20])
// carries those rows in its patterns but not their values; the engine says whether
// the block before can forward them (fwd_ok_i, for the header on the stream).
module fga_qr_loader #(
  parameter int unsigned MaxRows = 54,
  parameter int unsigned MaxCols = 31,
  parameter int unsigned CtxBits = 2
) (
  input  logic               clk_i,
  input  logic               rst_ni,
  input  logic               in_valid_i,
  output logic               in_ready_o,
  input  logic [31:0]        in_data_i,
  input  logic               in_last_i,
  input  logic               free_valid_i,  // a context is free
  input  logic [CtxBits-1:0] free_ctx_i,
  input  logic               wr_block_i,    // the bank of wr_col_o is busy this cycle
  input  logic               fwd_ok_i,      // the header's forwarded rows can be taken
  // Header accepted: the context is taken
  output logic               hdr_o,
  output logic [CtxBits-1:0] ctx_o,
  output logic [31:0]        hdr_word_o,    // with hdr_o
  // Pattern and value writes into the context ctx_o
  output logic               pat_we_o,
  output logic [63:0]        pat_o,
  output logic [5:0]         wr_col_o,      // column of the pattern or value write
  output logic               val_we_o,
  output logic               val_req_o,     // a value waits to be written (val_we_o once
                                            // its bank is free: not wr_block_i)
  output logic [5:0]         val_row_o,
  output logic [31:0]        val_data_o,    // NaN canonicalized
  output logic               nonfinite_o,   // with val_we_o: the value is NaN or infinite
  // End of the block
  output logic               end_o,
  output logic [3:0]         end_reject_o   // {bad header, short frame, long frame, bad pattern}
);

  typedef enum logic [2:0] {LHead, LPat0, LPat1, LVal, LDrain} state_e;

  state_e             state_q, state_d;
  logic [CtxBits-1:0] ctx_q;
  logic [5:0]         rows_q, cols_q, col_q, col_d;
  logic [63:0]        fwd_mask_q;           // the forwarded rows: no values sent
  logic [31:0]        pat_lo_q;
  logic [63:0]        rem_q, rem_d;
  logic [3:0]         reject_q, reject_d;
  logic               take, final_word, rows_ok;
  logic [5:0]         row;
  logic [63:0]        pattern, beyond, vals;

  // Header fields
  logic [5:0] h_rows, h_cols, h_nelim;
  logic       h_bad;
  assign h_rows  = in_data_i[5:0];
  assign h_cols  = in_data_i[11:6];
  assign h_nelim = in_data_i[17:12];
  assign h_bad   = (h_rows == 6'd0) || (32'(h_rows) > MaxRows) || (h_cols == 6'd0) ||
                   (32'(h_cols) > MaxCols) || (h_nelim > h_rows) || (h_nelim > h_cols) ||
                   in_data_i[18] || (in_data_i[23:20] != 4'd0 && !fwd_ok_i);

  assign row     = fga_pkg::lowest_set64(rem_q);
  assign pattern = {in_data_i, pat_lo_q};
  // Rows at or beyond the block's row count must not be set.
  assign beyond  = {64{1'b1}} << rows_q;
  assign rows_ok = (pattern & beyond) == 64'd0;
  // The rows whose values come: the pattern's, less the forwarded rows.
  assign vals    = pattern & ~fwd_mask_q;

  always_comb begin
    unique case (state_q)
      LHead:   in_ready_o = free_valid_i;
      LVal:    in_ready_o = !wr_block_i;
      default: in_ready_o = 1'b1;
    endcase
  end
  assign take = in_valid_i && in_ready_o;
  assign val_req_o = in_valid_i && state_q == LVal;

  // The block's last word: the last value of the last column, or the second pattern
  // word of a last column without values.
  always_comb begin
    final_word = 1'b0;
    if (col_q == cols_q - 6'd1) begin
      if (state_q == LPat1) final_word = (vals == 64'd0);
      if (state_q == LVal)  final_word = ((rem_q & (rem_q - 64'd1)) == 64'd0);
    end
  end

  always_comb begin
    state_d      = state_q;
    col_d        = col_q;
    rem_d        = rem_q;
    reject_d     = reject_q;
    hdr_o        = 1'b0;
    pat_we_o     = 1'b0;
    val_we_o     = 1'b0;
    end_o        = 1'b0;
    if (take) begin
      unique case (state_q)
        LHead: begin
          hdr_o    = 1'b1;
          col_d    = 6'd0;
          reject_d = {h_bad, 3'b000};
          if (h_bad) state_d = in_last_i ? LHead : LDrain;
          else if (in_last_i) begin
            reject_d[2] = 1'b1;  // TLAST on the header of a block with columns
            state_d     = LHead;
          end else state_d = LPat0;
          end_o = in_last_i;
        end
        LPat0: begin
          state_d = LPat1;
          if (in_last_i) begin
            reject_d[2] = 1'b1;
            end_o       = 1'b1;
            state_d     = LHead;
          end
        end
        LPat1: begin
          rem_d = vals;
          if (!rows_ok) begin
            reject_d[0] = 1'b1;
            state_d     = in_last_i ? LHead : LDrain;
            end_o       = in_last_i;
          end else begin
            pat_we_o = 1'b1;
            if (final_word) begin
              reject_d[1] = !in_last_i;
              state_d     = in_last_i ? LHead : LDrain;
              end_o       = in_last_i;
            end else if (in_last_i) begin
              reject_d[2] = 1'b1;
              end_o       = 1'b1;
              state_d     = LHead;
            end else if (vals == 64'd0) begin
              col_d   = col_q + 6'd1;
              state_d = LPat0;
            end else begin
              state_d = LVal;
            end
          end
        end
        LVal: begin
          val_we_o = 1'b1;
          rem_d    = rem_q & ~(64'd1 << row);
          if (final_word) begin
            reject_d[1] = !in_last_i;
            state_d     = in_last_i ? LHead : LDrain;
            end_o       = in_last_i;
          end else if (in_last_i) begin
            reject_d[2] = 1'b1;
            end_o       = 1'b1;
            state_d     = LHead;
          end else if (rem_d == 64'd0) begin
            col_d   = col_q + 6'd1;
            state_d = LPat0;
          end
        end
        LDrain: begin
          if (in_last_i) begin
            end_o   = 1'b1;
            state_d = LHead;
          end
        end
        default: state_d = LHead;
      endcase
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q  <= LHead;
      reject_q <= '0;
    end else begin
      state_q  <= state_d;
      reject_q <= reject_d;
    end
  end

  always_ff @(posedge clk_i) begin
    col_q <= col_d;
    rem_q <= rem_d;
    if (take && state_q == LHead) begin
      ctx_q      <= free_ctx_i;
      rows_q     <= h_rows;
      cols_q     <= h_cols;
      fwd_mask_q <= ~({64{1'b1}} << in_data_i[23:20]);
    end
    if (take && state_q == LPat0) pat_lo_q <= in_data_i;
  end

  assign ctx_o        = (state_q == LHead) ? free_ctx_i : ctx_q;
  assign hdr_word_o   = in_data_i;
  assign pat_o        = pattern;
  assign wr_col_o     = col_q;
  assign val_row_o    = row;
  assign val_data_o   = (in_data_i[30:23] == 8'hFF && in_data_i[22:0] != 23'd0) ?
                        fga_pkg::CANONICAL_NAN : in_data_i;
  assign nonfinite_o  = (in_data_i[30:23] == 8'hFF);
  assign end_reject_o = reject_d;

`ifndef YOSYS
  assert property (@(posedge clk_i) disable iff (!rst_ni)
                   (in_valid_i && !in_ready_o) |=> (in_valid_i && $stable(in_data_i) &&
                                                    $stable(in_last_i)));
  // A value is written only to a row of the column's pattern.
  assert property (@(posedge clk_i) disable iff (!rst_ni) val_we_o |-> rem_q[row]);
`endif

endmodule
