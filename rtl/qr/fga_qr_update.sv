// fga_qr_update: one Update unit of the QR engine (docs/architecture.md, "QR engine").
//
// Takes a job: a context, a published reflection k (its row set S, beta, and v in the
// v buffer) and up to Lanes of the unit's own columns that have exactly k reflections
// applied. Lane l works on column lane_col[l]; all lanes walk the rows of S in lock
// step, so one bank address and one v-buffer address serve them all:
//
//   D phase   w := v . y into the lane's 8 partials (row r of S -> partial (r - k) mod 8),
//             rows issued in increasing order; a row waits while its partial is busy
//   tree      fga_qr_tree_seq on every lane's adder
//   scale     t := beta * w
//   U phase   y_r := y_r - t * v_r for every r in S, written back to the bank
//   done      one-cycle pulse in the cycle the last write lands; the engine then marks
//             the columns (one more reflection applied, S added to their patterns)
//
// Entries outside a column's pattern are structural zeros: read as +0, and a D-phase
// term there is absent. Every decision goes through one issue register; the banks and
// the v buffer are read asynchronously in the cycle after the decision.
module fga_qr_update #(
  parameter int unsigned Lanes   = 4,
  parameter int unsigned NCols   = 8,  // columns (banks) of this unit
  parameter int unsigned CtxBits = 2,
  // Derived; leave at its default.
  parameter int unsigned LocBits = (NCols > 1) ? $clog2(NCols) : 1
) (
  input  logic                     clk_i,
  input  logic                     rst_ni,
  // Job
  output logic                     job_ready_o,
  input  logic                     job_valid_i,
  input  logic [CtxBits-1:0]       job_ctx_i,
  input  logic                     job_slot_i,
  input  logic [5:0]               job_k_i,
  input  logic [63:0]              job_s_i,
  input  logic [31:0]              job_beta_i,
  input  logic [Lanes-1:0]         job_lane_en_i,   // lanes 0 .. n-1
  input  logic [Lanes*LocBits-1:0] job_lane_col_i,  // local column of each lane
  input  logic [Lanes*64-1:0]      job_lane_pat_i,  // pattern of each lane's column
  // v buffer
  output logic [CtxBits+6:0]       v_addr_o,        // {context, slot, row}
  input  logic [31:0]              v_data_i,
  // Column banks
  output logic [CtxBits+5:0]       rd_addr_o,       // {context, row}
  input  logic [NCols*32-1:0]      rd_data_i,
  output logic [NCols-1:0]         wr_en_o,
  output logic [CtxBits+5:0]       wr_addr_o,
  output logic [NCols*32-1:0]      wr_data_o,
  // Completion
  output logic                     done_o,
  output logic [CtxBits-1:0]       done_ctx_o,
  output logic [63:0]              done_s_o,
  output logic [NCols-1:0]         done_cols_o,     // local columns that took the reflection
  output fga_pkg::fp_status_t      done_flags_o,
  output logic [3:0]               busy_lanes_o     // lanes issuing a multiply-add this cycle
);

  if (Lanes < 1 || Lanes > 8 || NCols < 1 || NCols > 32) begin : g_param_check
    $error("fga_qr_update: Lanes 1..8 and NCols 1..32, got %0d and %0d", Lanes, NCols);
  end

  localparam int unsigned DrainCycles = 1 + fga_pkg::QR_MUL_LAT + fga_pkg::QR_ADD_LAT - 1;
  localparam int unsigned ScaleCycles = fga_pkg::QR_MUL_LAT;

  typedef enum logic [2:0] {
    UIdle, UDot, UDotDrain, UTree, UScale, UUpd, UUpdDrain
  } state_e;

  // ---------------------------------------------------------------------------
  // Job registers
  // ---------------------------------------------------------------------------
  state_e                   state_q, state_d;
  logic [CtxBits-1:0]       ctx_q;
  logic                     slot_q;
  logic [5:0]               k_q;
  logic [63:0]              s_q;
  logic [31:0]              beta_q;
  logic [Lanes-1:0]         lane_en_q;
  logic [Lanes*LocBits-1:0] lane_col_q;
  logic [Lanes*64-1:0]      lane_pat_q;
  logic                     take_job;

  logic [63:0] rem_q, rem_d;       // rows of S still to issue in this phase
  logic [4:0]  cnt_q, cnt_d;       // drain and scale waits
  logic [2:0]  pbusy_q [8];        // cycles until a partial may take its next term
  logic [2:0]  pbusy_d [8];

  // Issue register: the decision of the previous cycle, as the lanes see it.
  logic                  iss_valid_q, iss_valid_d;
  fga_pkg::lane_op_e     iss_op_q, iss_op_d;
  logic [5:0]            iss_row_q, iss_row_d;
  logic [2:0]            iss_q_q, iss_q_d, iss_qa_q, iss_qa_d, iss_qb_q, iss_qb_d;
  logic [Lanes-1:0]      iss_present_q, iss_present_d;

  logic       tree_start, tree_valid, tree_done;
  logic [2:0] tree_dst, tree_qa, tree_qb;

  logic [5:0] row;
  logic [2:0] part;

  assign take_job    = (state_q == UIdle) && job_valid_i;
  assign job_ready_o = (state_q == UIdle);

  // ---------------------------------------------------------------------------
  // Decisions
  // ---------------------------------------------------------------------------
  always_comb begin
    row  = fga_pkg::lowest_set64(rem_q);
    part = 3'(row - k_q);
  end

  always_comb begin
    state_d       = state_q;
    rem_d         = rem_q;
    cnt_d         = (cnt_q != 5'd0) ? cnt_q - 5'd1 : 5'd0;
    for (int i = 0; i < 8; i++) pbusy_d[i] = (pbusy_q[i] != 3'd0) ? pbusy_q[i] - 3'd1 : 3'd0;
    iss_valid_d   = 1'b0;
    iss_op_d      = fga_pkg::LaneNop;
    iss_row_d     = row;
    iss_q_d       = part;
    iss_qa_d      = tree_qa;
    iss_qb_d      = tree_qb;
    iss_present_d = '0;
    for (int l = 0; l < Lanes; l++) iss_present_d[l] = lane_pat_q[l*64 + 32'(row)];
    tree_start    = 1'b0;
    done_o        = 1'b0;

    unique case (state_q)
      UIdle: begin
        if (job_valid_i) begin
          iss_valid_d = 1'b1;
          iss_op_d    = fga_pkg::LaneInit;
          rem_d       = job_s_i;
          state_d     = UDot;
        end
      end
      UDot: begin
        if (pbusy_q[part] == 3'd0) begin
          iss_valid_d   = 1'b1;
          iss_op_d      = fga_pkg::LaneDot;
          pbusy_d[part] = 3'(fga_pkg::QR_ADD_LAT);
          rem_d         = rem_q & ~(64'd1 << row);
          if (rem_d == 64'd0) begin
            cnt_d   = 5'(DrainCycles);
            state_d = UDotDrain;
          end
        end
      end
      UDotDrain: begin
        if (cnt_q == 5'd0) begin
          tree_start = 1'b1;
          state_d    = UTree;
        end
      end
      UTree: begin
        if (tree_done) begin
          iss_valid_d = 1'b1;
          iss_op_d    = fga_pkg::LaneMul;
          cnt_d       = 5'(ScaleCycles);
          rem_d       = s_q;
          state_d     = UScale;
        end
      end
      UScale, UUpd: begin
        if (state_q == UUpd || cnt_q == 5'd0) begin
          iss_valid_d = 1'b1;
          iss_op_d    = fga_pkg::LaneUpd;
          rem_d       = rem_q & ~(64'd1 << row);
          state_d     = UUpd;
          if (rem_d == 64'd0) begin
            cnt_d   = 5'(DrainCycles);
            state_d = UUpdDrain;
          end
        end
      end
      UUpdDrain: begin
        // The last write lands in this cycle's bank write.
        if (cnt_q == 5'd0) begin
          done_o  = 1'b1;
          state_d = UIdle;
        end
      end
      default: state_d = UIdle;
    endcase

    if (tree_valid) begin
      iss_valid_d = 1'b1;
      iss_op_d    = fga_pkg::LaneTree;
      iss_q_d     = tree_dst;
    end
  end

  fga_qr_tree_seq u_tree (
    .clk_i     (clk_i),
    .rst_ni    (rst_ni),
    .start_i   (tree_start),
    .op_valid_o(tree_valid),
    .dst_o     (tree_dst),
    .qa_o      (tree_qa),
    .qb_o      (tree_qb),
    .done_o    (tree_done)
  );

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q     <= UIdle;
      iss_valid_q <= 1'b0;
      iss_op_q    <= fga_pkg::LaneNop;
      cnt_q       <= '0;
      rem_q       <= '0;
      for (int i = 0; i < 8; i++) pbusy_q[i] <= '0;
    end else begin
      state_q     <= state_d;
      iss_valid_q <= iss_valid_d;
      iss_op_q    <= iss_op_d;
      cnt_q       <= cnt_d;
      rem_q       <= rem_d;
      for (int i = 0; i < 8; i++) pbusy_q[i] <= pbusy_d[i];
    end
  end

  // Datapath and job registers: not reset.
  always_ff @(posedge clk_i) begin
    iss_row_q     <= iss_row_d;
    iss_q_q       <= iss_q_d;
    iss_qa_q      <= iss_qa_d;
    iss_qb_q      <= iss_qb_d;
    iss_present_q <= iss_present_d;
    if (take_job) begin
      ctx_q      <= job_ctx_i;
      slot_q     <= job_slot_i;
      k_q        <= job_k_i;
      s_q        <= job_s_i;
      beta_q     <= job_beta_i;
      lane_en_q  <= job_lane_en_i;
      lane_col_q <= job_lane_col_i;
      lane_pat_q <= job_lane_pat_i;
    end
  end

  // ---------------------------------------------------------------------------
  // Lanes
  // ---------------------------------------------------------------------------
  assign rd_addr_o = {ctx_q, iss_row_q};
  assign v_addr_o  = {ctx_q, slot_q, iss_row_q};

  logic [Lanes-1:0]    lane_wr_valid, lane_idle;
  logic [Lanes*6-1:0]  lane_wr_row;
  logic [Lanes*32-1:0] lane_wr_data;
  logic [Lanes*fga_pkg::FP_STATUS_BITS-1:0] lane_flags;

  for (genvar l = 0; l < Lanes; l++) begin : g_lane
    logic [LocBits-1:0] col;
    logic [31:0]        y, acc0;
    logic               unused_res_valid;
    logic [1:0]         unused_res_id;
    logic [31:0]        unused_res;
    assign col = lane_col_q[l*LocBits +: LocBits];
    // A structural zero reads as +0, whatever the bank holds there.
    assign y   = iss_present_q[l] ? rd_data_i[col*32 +: 32] : fga_pkg::FP_POS_ZERO;

    fga_qr_lane u_lane (
      .clk_i        (clk_i),
      .rst_ni       (rst_ni),
      .op_valid_i   (iss_valid_q && lane_en_q[l]),
      .op_i         (iss_op_q),
      .a_i          ((iss_op_q == fga_pkg::LaneMul) ? beta_q : v_data_i),
      .b_i          ((iss_op_q == fga_pkg::LaneMul) ? acc0 : y),
      .present_i    (iss_present_q[l]),
      .sub_i        (1'b0),
      .to_t_i       (1'b1),
      .q_i          (iss_q_q),
      .qa_i         (iss_qa_q),
      .qb_i         (iss_qb_q),
      .row_i        (iss_row_q),
      .res_id_i     (2'd0),
      .flags_clear_i(take_job),
      .res_valid_o  (unused_res_valid),
      .res_id_o     (unused_res_id),
      .res_o        (unused_res),
      .wr_valid_o   (lane_wr_valid[l]),
      .wr_row_o     (lane_wr_row[l*6 +: 6]),
      .wr_data_o    (lane_wr_data[l*32 +: 32]),
      .acc0_o       (acc0),
      .flags_o      (lane_flags[l*fga_pkg::FP_STATUS_BITS +: fga_pkg::FP_STATUS_BITS]),
      .idle_o       (lane_idle[l])
    );
  end

  // Lane results to the banks of their columns; the lanes write the same row together.
  always_comb begin
    wr_en_o   = '0;
    wr_data_o = '0;
    for (int l = 0; l < Lanes; l++) begin
      if (lane_en_q[l] && lane_wr_valid[l]) begin
        wr_en_o[lane_col_q[l*LocBits +: LocBits]] = 1'b1;
        wr_data_o[lane_col_q[l*LocBits +: LocBits]*32 +: 32] = lane_wr_data[l*32 +: 32];
      end
    end
  end
  assign wr_addr_o = {ctx_q, lane_wr_row[5:0]};

  always_comb begin
    done_flags_o = '0;
    done_cols_o  = '0;
    busy_lanes_o = 4'd0;
    for (int l = 0; l < Lanes; l++) begin
      if (lane_en_q[l]) begin
        done_flags_o = done_flags_o | lane_flags[l*fga_pkg::FP_STATUS_BITS +: fga_pkg::FP_STATUS_BITS];
        done_cols_o[lane_col_q[l*LocBits +: LocBits]] = 1'b1;
        if (iss_valid_q && (iss_op_q == fga_pkg::LaneDot || iss_op_q == fga_pkg::LaneUpd))
          busy_lanes_o = busy_lanes_o + 4'd1;
      end
    end
  end
  assign done_ctx_o = ctx_q;
  assign done_s_o   = s_q;

`ifndef YOSYS
  // A job starts on idle lanes, and lane 0 always takes part.
  assert property (@(posedge clk_i) disable iff (!rst_ni)
                   take_job |-> (&lane_idle && job_lane_en_i[0] && job_s_i[job_k_i]));
  // Lanes in lock step write the same row.
  for (genvar l = 1; l < Lanes; l++) begin : g_lockstep
    assert property (@(posedge clk_i) disable iff (!rst_ni)
                     (lane_en_q[l] && lane_wr_valid[l]) |->
                     (lane_wr_valid[0] && lane_wr_row[l*6 +: 6] == lane_wr_row[5:0]));
  end
  // Two lanes of one job never hold the same column.
  for (genvar a = 0; a < Lanes; a++) begin : g_distinct
    for (genvar b = a + 1; b < Lanes; b++) begin : g_pair
      assert property (@(posedge clk_i) disable iff (!rst_ni)
                       (take_job && job_lane_en_i[b]) |->
                       job_lane_col_i[a*LocBits +: LocBits] != job_lane_col_i[b*LocBits +: LocBits]);
    end
  end
`endif

endmodule
