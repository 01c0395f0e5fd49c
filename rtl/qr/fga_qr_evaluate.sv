// fga_qr_evaluate: the Evaluate unit of the QR engine (docs/architecture.md, "QR engine").
//
// Pivot mode, for column k of a context (docs/arithmetic-order.md, "Householder
// elimination of one block"):
//   read the rows of S (k and the rows below k that may be non-zero) through the
//   engine's shared read port, copying each into the v buffer, and form
//   s = sumsq(x) with the lane's 8 partials and tree
//   s == +-0: publish a null reflection (rank-deficient column, R_kk = x_0)
//   else: root = sqrt(s); alpha = sign(x_0) ? root : -root; v_0 = x_0 - alpha;
//         beta = 1 / (s - x_0 * alpha); write v_0 into the v buffer; publish
// Residual mode: s = sumsq of the given rows of the given column, relative row index
// r - k (k = n_elim), +0 when there is no row.
//
// The multiplies and adds run on one fga_qr_lane; the square root and the divide on
// their own units. Decisions go through one issue register, as in fga_qr_update.
module fga_qr_evaluate #(
  parameter int unsigned CtxBits = 2,
  parameter int unsigned ColBits = 5
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  // Start
  output logic                 ready_o,
  input  logic                 start_i,
  input  logic                 residual_i,
  input  logic [CtxBits-1:0]   ctx_i,
  input  logic                 slot_i,
  input  logic [5:0]           k_i,      // pivot column (pivot mode), n_elim (residual mode)
  input  logic [ColBits-1:0]   col_i,    // column read
  input  logic [63:0]          rows_i,   // rows read: S, or the residual rows
  input  logic [63:0]          pat_i,    // the column's pattern: rows outside read as +0
  // Shared bank read port (this unit has priority)
  output logic                 aux_req_o,
  output logic [CtxBits+5:0]   aux_addr_o,
  output logic [ColBits-1:0]   aux_col_o,
  input  logic [31:0]          aux_data_i,
  // v buffer write port
  output logic                 v_we_o,
  output logic [CtxBits+6:0]   v_addr_o,  // {context, slot, row}
  output logic [31:0]          v_data_o,
  // Results: a reflection published, or a residual
  output logic                 pub_o,
  output logic                 res_o,
  output logic [CtxBits-1:0]   out_ctx_o,
  output logic                 out_slot_o,
  output logic [5:0]           out_k_o,
  output logic [63:0]          out_s_o,
  output logic [31:0]          out_beta_o,
  output logic [31:0]          out_alpha_o,  // R_kk; the residual in residual mode
  output logic                 out_null_o,
  output fga_pkg::fp_status_t  out_flags_o
);

  localparam int unsigned DrainCycles = 1 + fga_pkg::QR_MUL_LAT + fga_pkg::QR_ADD_LAT - 1;

  typedef enum logic [2:0] {
    EIdle, ERead, EDrain, ETree, ESqrt, EScalar, EPublish
  } state_e;

  localparam logic [1:0] IdV0 = 2'd0;  // x_0 - alpha
  localparam logic [1:0] IdP  = 2'd1;  // x_0 * alpha
  localparam logic [1:0] IdQ  = 2'd2;  // s - x_0 * alpha

  state_e             state_q, state_d;
  logic               residual_q;
  logic [CtxBits-1:0] ctx_q;
  logic               slot_q;
  logic [5:0]         k_q;
  logic [ColBits-1:0] col_q;
  logic [63:0]        s_rows_q, pat_q;
  logic [63:0]        rem_q, rem_d;
  logic [4:0]         cnt_q, cnt_d;
  logic [2:0]         pbusy_q [8];
  logic [2:0]         pbusy_d [8];
  logic [31:0]        x0_q, sum_q, alpha_q, v0_q, beta_q;
  logic               got_v0_q, got_beta_q;
  logic               take;

  // Issue register
  logic              iss_valid_q, iss_valid_d;
  fga_pkg::lane_op_e iss_op_q, iss_op_d;
  logic [5:0]        iss_row_q, iss_row_d;
  logic [2:0]        iss_q_q, iss_q_d, iss_qa_q, iss_qa_d, iss_qb_q, iss_qb_d;
  logic [31:0]       iss_a_q, iss_a_d, iss_b_q, iss_b_d;
  logic              iss_sub_q, iss_sub_d;
  logic [1:0]        iss_id_q, iss_id_d;

  logic       tree_start, tree_valid, tree_done;
  logic [2:0] tree_dst, tree_qa, tree_qb;
  logic       sqrt_in, sqrt_out, div_in, div_out;
  logic [31:0] sqrt_result, div_result, root_alpha;
  fga_pkg::fp_status_t sqrt_status, div_status, flags_q, flags_d, lane_flags;
  logic       lane_res_valid, lane_idle;
  logic [1:0] lane_res_id;
  logic [31:0] lane_res, lane_acc0;

  logic [5:0] row;
  logic [2:0] part;
  logic [31:0] x;  // the value read, structural zeros as +0

  assign take    = (state_q == EIdle) && start_i;
  assign ready_o = (state_q == EIdle);
  assign row     = fga_pkg::lowest_set64(rem_q);
  assign part    = 3'(row - k_q);
  assign x       = pat_q[iss_row_q] ? aux_data_i : fga_pkg::FP_POS_ZERO;

  // alpha = -sigma * sqrt(s): the square root with the sign opposite to x_0's (the sign
  // flip of a NaN is the canonical NaN again).
  assign root_alpha = (x0_q[31] || sqrt_result[30:22] == 9'h1FF) ? sqrt_result
                                                                   : {~sqrt_result[31], sqrt_result[30:0]};

  // ---------------------------------------------------------------------------
  // Decisions
  // ---------------------------------------------------------------------------
  always_comb begin
    state_d     = state_q;
    rem_d       = rem_q;
    cnt_d       = (cnt_q != 5'd0) ? cnt_q - 5'd1 : 5'd0;
    for (int i = 0; i < 8; i++) pbusy_d[i] = (pbusy_q[i] != 3'd0) ? pbusy_q[i] - 3'd1 : 3'd0;
    iss_valid_d = 1'b0;
    iss_op_d    = fga_pkg::LaneNop;
    iss_row_d   = row;
    iss_q_d     = part;
    iss_qa_d    = tree_qa;
    iss_qb_d    = tree_qb;
    iss_a_d     = x0_q;
    iss_b_d     = alpha_q;
    iss_sub_d   = 1'b1;
    iss_id_d    = IdV0;
    tree_start  = 1'b0;
    sqrt_in     = 1'b0;
    div_in      = 1'b0;
    pub_o       = 1'b0;
    res_o       = 1'b0;
    flags_d     = flags_q | (sqrt_out ? sqrt_status : '0) | (div_out ? div_status : '0);

    unique case (state_q)
      EIdle: begin
        if (start_i) begin
          flags_d     = '0;
          iss_valid_d = 1'b1;
          iss_op_d    = fga_pkg::LaneInit;
          rem_d       = rows_i;
          state_d     = ERead;
          if (rows_i == 64'd0) begin
            // A residual without rows (a pivot always has row k).
            cnt_d   = 5'(DrainCycles);
            state_d = EDrain;
          end
        end
      end
      ERead: begin
        if (pbusy_q[part] == 3'd0) begin
          iss_valid_d   = 1'b1;
          iss_op_d      = fga_pkg::LaneDot;
          pbusy_d[part] = 3'(fga_pkg::QR_ADD_LAT);
          rem_d         = rem_q & ~(64'd1 << row);
          if (rem_d == 64'd0) begin
            cnt_d   = 5'(DrainCycles);
            state_d = EDrain;
          end
        end
      end
      EDrain: begin
        if (cnt_q == 5'd0) begin
          tree_start = 1'b1;
          state_d    = ETree;
        end
      end
      ETree: begin
        if (tree_done) begin
          if (residual_q) begin
            res_o   = 1'b1;
            state_d = EIdle;
          end else if (lane_acc0[30:0] == 31'd0) begin
            pub_o   = 1'b1;  // null reflection
            state_d = EIdle;
          end else begin
            sqrt_in = 1'b1;
            state_d = ESqrt;
          end
        end
      end
      ESqrt: begin
        if (sqrt_out) begin
          iss_valid_d = 1'b1;
          iss_op_d    = fga_pkg::LaneAdd;
          iss_b_d     = root_alpha;
          state_d     = EScalar;
        end
      end
      EScalar: begin
        // x_0 - alpha was issued on entry; x_0 * alpha follows at once.
        if (iss_op_q == fga_pkg::LaneAdd && iss_id_q == IdV0) begin
          iss_valid_d = 1'b1;
          iss_op_d    = fga_pkg::LaneMul;
          iss_id_d    = IdP;
        end
        if (lane_res_valid && lane_res_id == IdP) begin
          iss_valid_d = 1'b1;
          iss_op_d    = fga_pkg::LaneAdd;
          iss_a_d     = sum_q;
          iss_b_d     = lane_res;
          iss_id_d    = IdQ;
        end
        if (lane_res_valid && lane_res_id == IdQ) div_in = 1'b1;
        if (got_v0_q && got_beta_q) state_d = EPublish;
      end
      EPublish: begin
        pub_o   = 1'b1;
        state_d = EIdle;
      end
      default: state_d = EIdle;
    endcase

    if (tree_valid) begin
      iss_valid_d = 1'b1;
      iss_op_d    = fga_pkg::LaneTree;
      iss_q_d     = tree_dst;
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q     <= EIdle;
      iss_valid_q <= 1'b0;
      iss_op_q    <= fga_pkg::LaneNop;
      iss_id_q    <= IdV0;
      cnt_q       <= '0;
      rem_q       <= '0;
      flags_q     <= '0;
      got_v0_q    <= 1'b0;
      got_beta_q  <= 1'b0;
      for (int i = 0; i < 8; i++) pbusy_q[i] <= '0;
    end else begin
      state_q     <= state_d;
      iss_valid_q <= iss_valid_d;
      iss_op_q    <= iss_op_d;
      iss_id_q    <= iss_id_d;
      cnt_q       <= cnt_d;
      rem_q       <= rem_d;
      flags_q     <= flags_d;
      for (int i = 0; i < 8; i++) pbusy_q[i] <= pbusy_d[i];
      if (take) begin
        got_v0_q   <= 1'b0;
        got_beta_q <= 1'b0;
      end else begin
        if (lane_res_valid && lane_res_id == IdV0) got_v0_q <= 1'b1;
        if (div_out) got_beta_q <= 1'b1;
      end
    end
  end

  // Datapath and job registers: not reset.
  always_ff @(posedge clk_i) begin
    iss_row_q <= iss_row_d;
    iss_q_q   <= iss_q_d;
    iss_qa_q  <= iss_qa_d;
    iss_qb_q  <= iss_qb_d;
    iss_a_q   <= iss_a_d;
    iss_b_q   <= iss_b_d;
    iss_sub_q <= iss_sub_d;
    if (take) begin
      residual_q <= residual_i;
      ctx_q      <= ctx_i;
      slot_q     <= slot_i;
      k_q        <= k_i;
      col_q      <= col_i;
      s_rows_q   <= rows_i;
      pat_q      <= pat_i;
      x0_q       <= fga_pkg::FP_POS_ZERO;
    end
    if (iss_valid_q && iss_op_q == fga_pkg::LaneDot && iss_row_q == k_q) x0_q <= x;
    if (state_q == ETree && tree_done) sum_q <= lane_acc0;
    if (sqrt_out) alpha_q <= root_alpha;
    if (lane_res_valid && lane_res_id == IdV0) v0_q <= lane_res;
    if (div_out) beta_q <= div_result;
  end

  // ---------------------------------------------------------------------------
  // Datapath
  // ---------------------------------------------------------------------------
  assign aux_req_o  = iss_valid_q && iss_op_q == fga_pkg::LaneDot;
  assign aux_addr_o = {ctx_q, iss_row_q};
  assign aux_col_o  = col_q;

  // x goes to the v buffer as it is read; v_0 replaces row k when the reflection is known.
  assign v_we_o   = (aux_req_o && !residual_q) || state_q == EPublish;
  assign v_addr_o = {ctx_q, slot_q, (state_q == EPublish) ? k_q : iss_row_q};
  assign v_data_o = (state_q == EPublish) ? v0_q : x;

  // The Evaluate's lane never runs LaneUpd.
  logic        unused_wr_valid;
  logic [5:0]  unused_wr_row;
  logic [31:0] unused_wr_data;

  fga_qr_lane u_lane (
    .clk_i        (clk_i),
    .rst_ni       (rst_ni),
    .op_valid_i   (iss_valid_q),
    .op_i         (iss_op_q),
    .a_i          ((iss_op_q == fga_pkg::LaneDot) ? x : iss_a_q),
    .b_i          ((iss_op_q == fga_pkg::LaneDot) ? x : iss_b_q),
    .present_i    (1'b1),
    .sub_i        (iss_sub_q),
    .to_t_i       (1'b0),
    .q_i          (iss_q_q),
    .qa_i         (iss_qa_q),
    .qb_i         (iss_qb_q),
    .row_i        (iss_row_q),
    .res_id_i     (iss_id_q),
    .flags_clear_i(take),
    .res_valid_o  (lane_res_valid),
    .res_id_o     (lane_res_id),
    .res_o        (lane_res),
    .wr_valid_o   (unused_wr_valid),
    .wr_row_o     (unused_wr_row),
    .wr_data_o    (unused_wr_data),
    .acc0_o       (lane_acc0),
    .flags_o      (lane_flags),
    .idle_o       (lane_idle)
  );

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

  logic unused_sqrt_tag, unused_div_tag;

  fga_fp_sqrt #(.TagWidth(1)) u_sqrt (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (sqrt_in),
    .a_i        (lane_acc0),
    .tag_i      (1'b0),
    .out_valid_o(sqrt_out),
    .result_o   (sqrt_result),
    .status_o   (sqrt_status),
    .tag_o      (unused_sqrt_tag)
  );

  fga_fp_div #(.TagWidth(1)) u_div (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (div_in),
    .a_i        (fga_pkg::FP_ONE),
    .b_i        (lane_res),
    .tag_i      (1'b0),
    .out_valid_o(div_out),
    .result_o   (div_result),
    .status_o   (div_status),
    .tag_o      (unused_div_tag)
  );

  // ---------------------------------------------------------------------------
  // Results
  // ---------------------------------------------------------------------------
  assign out_ctx_o   = ctx_q;
  assign out_slot_o  = slot_q;
  assign out_k_o     = k_q;
  assign out_s_o     = s_rows_q;
  assign out_beta_o  = beta_q;
  // R_kk: alpha, or x_0 for a null reflection; the sum itself in residual mode (+0 without rows).
  assign out_null_o  = (state_q == ETree);
  assign out_alpha_o = (state_q == EPublish) ? alpha_q :
                       residual_q ? ((s_rows_q == 64'd0) ? fga_pkg::FP_POS_ZERO : lane_acc0) : x0_q;
  assign out_flags_o = flags_q | lane_flags;

`ifndef YOSYS
  assert property (@(posedge clk_i) disable iff (!rst_ni) take |-> lane_idle);
  assert property (@(posedge clk_i) disable iff (!rst_ni)
                   (start_i && !residual_i) |-> rows_i[k_i]);
`endif

endmodule
