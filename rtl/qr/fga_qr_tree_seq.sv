// fga_qr_tree_seq: the reduction tree's schedule on one lane's adder.
//
// After the last term of a reduction has reached its partial, the eight partials are
// combined as docs/arithmetic-order.md fixes:
//   level 1: P0 := P0 + P1, P2 := P2 + P3, P4 := P4 + P5, P6 := P6 + P7
//   level 2: P0 := P0 + P2, P4 := P4 + P6
//   level 3: P0 := P0 + P4
// Each operation is issued (decided) at a fixed count after start_i and reaches the lane
// one cycle later through its owner's issue register; a partial written by an add issued
// at count X is readable by a decision at count X + 7 (issue register 1, add 6). done_o
// rises in the first cycle in which P0 holds the result (count of level 3 + 8).
module fga_qr_tree_seq (
  input  logic       clk_i,
  input  logic       rst_ni,
  input  logic       start_i,
  output logic       op_valid_o,
  output logic [2:0] dst_o,
  output logic [2:0] qa_o,
  output logic [2:0] qb_o,
  output logic       done_o
);

  localparam int unsigned Gap = 1 + fga_pkg::QR_ADD_LAT;  // decision to readable partial

  logic       running_q, running_d;
  logic [4:0] cnt_q, cnt_d;

  // Counts of the seven additions. Level 2 waits for its later operand, level 3 for
  // the later of level 2. The mutant pairs level 2 as (P0, P4), (P2, P6).
  logic [4:0] at2a, at2b, at3, at_done;
  logic       swap;

  always_comb begin
    swap = 1'b0;
`ifdef FGA_MUTANTS
    swap = (mutant == fga_pkg::MUT_QR_SWAP_PAIR);
`endif
    at2a    = swap ? 5'(2 + Gap) : 5'(1 + Gap);
    at2b    = 5'(3 + Gap);
    at3     = at2b + 5'(Gap);
    at_done = at3 + 5'(Gap) + 5'd1;
  end

  always_comb begin
    running_d  = running_q;
    cnt_d      = cnt_q;
    op_valid_o = 1'b0;
    dst_o      = 3'd0;
    qa_o       = 3'd0;
    qb_o       = 3'd1;
    done_o     = 1'b0;
    if (start_i || running_q) begin
      cnt_d     = start_i ? 5'd1 : cnt_q + 5'd1;
      running_d = 1'b1;
      if (start_i || cnt_q < 5'd4) begin
        op_valid_o = 1'b1;
        dst_o      = start_i ? 3'd0 : {cnt_q[1:0], 1'b0};
        qa_o       = dst_o;
        qb_o       = dst_o | 3'd1;
      end else if (cnt_q == at2a) begin
        op_valid_o = 1'b1;
        dst_o      = 3'd0;
        qa_o       = 3'd0;
        qb_o       = swap ? 3'd4 : 3'd2;
      end else if (cnt_q == at2b) begin
        op_valid_o = 1'b1;
        dst_o      = swap ? 3'd2 : 3'd4;
        qa_o       = dst_o;
        qb_o       = 3'd6;
      end else if (cnt_q == at3) begin
        op_valid_o = 1'b1;
        dst_o      = 3'd0;
        qa_o       = 3'd0;
        qb_o       = swap ? 3'd2 : 3'd4;
      end else if (cnt_q == at_done) begin
        done_o    = 1'b1;
        running_d = 1'b0;
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      running_q <= 1'b0;
      cnt_q     <= '0;
    end else begin
      running_q <= running_d;
      cnt_q     <= cnt_d;
    end
  end

`ifdef FGA_MUTANTS
  int unsigned mutant;
  initial begin
    if (!$value$plusargs("fga_mutant=%d", mutant)) mutant = fga_pkg::MUT_NONE;
  end
`endif

`ifndef YOSYS
  assert property (@(posedge clk_i) disable iff (!rst_ni) !(start_i && running_q));
`endif

endmodule
