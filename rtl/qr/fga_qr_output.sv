// fga_qr_output: a context onto the QR engine's result stream (docs/qr-engine.md), while
// it is eliminated.
//
// Header echo once the block is in (its reject bit known), then (unless the block was
// rejected) the upper rows i = 0 .. n_elim-1, each once it is final (row_final_i: pivot
// i published and taken by every later column), with columns i .. cols-1 (R_ii from the
// alpha registers, the rest from the banks); then, once the context is done, the
// remainder (columns and rows from n_elim, column-major), the residual sum of squares,
// the status word and the cycles word (TLAST). Entries outside the pattern are +0. The
// output register is the stream's: valid never waits for ready. The context is freed
// when its last word is taken.
module fga_qr_output #(
  parameter int unsigned CtxBits = 2
) (
  input  logic               clk_i,
  input  logic               rst_ni,
  input  logic               sel_valid_i,   // the next context in load order is in
  input  logic [CtxBits-1:0] sel_ctx_i,
  output logic               busy_o,        // a context is being output: ctx_o
  output logic [CtxBits-1:0] ctx_o,
  // The context's fields (ctx_o)
  output logic [5:0]         row_o,         // the upper row looked up in row_final_i
  input  logic               row_final_i,
  input  logic               done_i,        // eliminated (or drained): the rest is known
  input  logic [31:0]        hdr_word_i,
  input  logic               reject_i,
  input  logic [31:0]        status_i,      // everything but the non-finite result bit
  input  logic [31:0]        cycles_i,
  input  logic [31:0]        residual_i,
  output logic [5:0]         col_o,         // column looked up in alpha_i and the pattern
  input  logic [31:0]        alpha_i,
  input  logic               present_i,     // the shared port's entry is in its column's pattern
  // Shared bank read port (granted when the Evaluate unit does not use it)
  input  logic               aux_gnt_i,
  output logic [CtxBits+5:0] aux_addr_o,
  input  logic [31:0]        aux_data_i,
  // Result stream
  output logic               out_valid_o,
  input  logic               out_ready_i,
  output logic [31:0]        out_data_o,
  output logic               out_last_o,
  output logic               free_o         // the context's last word was taken
);

  typedef enum logic [2:0] {OIdle, OHead, OUpper, ORem, ORes, OStat, OCycles, OWait} state_e;

  state_e             state_q, state_d;
  logic [CtxBits-1:0] ctx_q;
  logic [5:0]         i_q, i_d, c_q, c_d;   // row and column of the next entry
  logic               nonfinite_q, nonfinite_d;
  logic               out_valid_q, out_valid_d, out_last_q, out_last_d;
  logic [31:0]        out_data_q, out_data_d;
  logic               can_load, load;
  logic [31:0]        word, entry;
  logic               take_sel;
  logic [5:0]         rows, cols, nelim;
  logic               rem_empty;

  assign rows      = hdr_word_i[5:0];
  assign cols      = hdr_word_i[11:6];
  assign nelim     = hdr_word_i[17:12];
  assign rem_empty = (nelim == rows) || (nelim == cols);
  assign can_load  = !out_valid_q || out_ready_i;
  assign take_sel  = (state_q == OIdle) && sel_valid_i;

  // The entry at (i_q, c_q): R_ii on the diagonal of the upper rows, else the bank.
  assign col_o      = c_q;
  assign aux_addr_o = {ctx_q, i_q};
  assign entry      = (state_q == OUpper && c_q == i_q) ? alpha_i :
                      present_i ? aux_data_i : fga_pkg::FP_POS_ZERO;

  always_comb begin
    state_d     = state_q;
    i_d         = i_q;
    c_d         = c_q;
    nonfinite_d = nonfinite_q;
    out_last_d  = 1'b0;
    word        = entry;
    load        = 1'b0;
    free_o      = out_valid_q && out_ready_i && out_last_q;
    unique case (state_q)
      OIdle: begin
        if (sel_valid_i) state_d = OHead;
      end
      OHead: begin
        load        = can_load;
        word        = hdr_word_i | {13'd0, reject_i, 18'd0};
        nonfinite_d = 1'b0;
        // The upper rows from (0, 0); with none, the remainder from (0, 0).
        i_d         = 6'd0;
        c_d         = 6'd0;
        if (reject_i) state_d = OStat;
        else if (nelim != 6'd0) state_d = OUpper;
        else state_d = rem_empty ? ORes : ORem;
      end
      OUpper: begin
        load = can_load && row_final_i && (c_q == i_q || aux_gnt_i);
        if (load) begin
          if (c_q == cols - 6'd1) begin
            i_d = i_q + 6'd1;
            c_d = i_q + 6'd1;
            if (i_q == nelim - 6'd1) begin
              i_d     = nelim;
              c_d     = nelim;
              state_d = rem_empty ? ORes : ORem;
            end
          end else begin
            c_d = c_q + 6'd1;
          end
        end
      end
      ORem: begin
        load = can_load && done_i && aux_gnt_i;
        if (load) begin
          if (i_q == rows - 6'd1) begin
            i_d = nelim;
            c_d = c_q + 6'd1;
            if (c_q == cols - 6'd1) state_d = ORes;
          end else begin
            i_d = i_q + 6'd1;
          end
        end
      end
      ORes: begin
        load = can_load && done_i;
        word = residual_i;
        if (load) state_d = OStat;
      end
      OStat: begin
        load = can_load && done_i;
        word = status_i | {23'd0, nonfinite_q, 8'd0};
        if (load) state_d = OCycles;
      end
      OCycles: begin
        load       = can_load;
        word       = cycles_i;
        out_last_d = 1'b1;
        if (load) state_d = OWait;
      end
      OWait: begin
        if (free_o) state_d = OIdle;
      end
      default: state_d = OIdle;
    endcase
    if (load && (state_q == OUpper || state_q == ORem) && word[30:23] == 8'hFF)
      nonfinite_d = 1'b1;
    out_valid_d = load ? 1'b1 : (out_ready_i ? 1'b0 : out_valid_q);
    out_data_d  = load ? word : out_data_q;
    if (!load) out_last_d = out_last_q && !out_ready_i;
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q     <= OIdle;
      out_valid_q <= 1'b0;
      out_last_q  <= 1'b0;
    end else begin
      state_q     <= state_d;
      out_valid_q <= out_valid_d;
      out_last_q  <= out_last_d;
    end
  end

  always_ff @(posedge clk_i) begin
    out_data_q  <= out_data_d;
    i_q         <= i_d;
    c_q         <= c_d;
    nonfinite_q <= nonfinite_d;
    if (take_sel) ctx_q <= sel_ctx_i;
  end

  assign busy_o      = (state_q != OIdle);
  assign ctx_o       = ctx_q;
  assign row_o       = i_q;
  assign out_valid_o = out_valid_q;
  assign out_data_o  = out_data_q;
  assign out_last_o  = out_last_q;

`ifndef YOSYS
  // AXI4-Stream: data and last hold while valid waits for ready.
  assert property (@(posedge clk_i) disable iff (!rst_ni)
                   (out_valid_o && !out_ready_i) |=> (out_valid_o && $stable(out_data_o) &&
                                                      $stable(out_last_o)));
`endif

endmodule
