// fga_chain_collect: the QR engine's result of block j into the chain's memories
// (docs/architecture.md "Chain solver", result format in docs/qr-engine.md).
//
//   rows 0..14      R_j, T_j, d_j (the engine sends each row once it is final, while
//                   block j is still eliminated): the Bayes-net memory at j * BN_STRIDE,
//                   row i at i*cols - i(i-1)/2 (the layout fga_bsub reads)
//   rows 15..       tau_{j+1}: dropped, the engine forwards them into block j + 1 itself
//   remainder       dropped (its last column's sum of squares comes next)
//   residual        total := total + residual (FP32; the model's running sum, since
//                   a sum of squares is never -0, adding it to +0 is exact)
//   status          the solve's sticky flags, status bits, first rank-deficient keyframe
// A block with fewer than 15 rows leaves rows of its conditional unwritten: they are
// written as +0, as the model's conditional holds them. A block of 0 rows has no
// engine frame (empty_i): its conditional is all +0.
module fga_chain_collect #(
  parameter int unsigned KfBits     = 6,
  parameter int unsigned BnAddrBits = 15
) (
  input  logic                  clk_i,
  input  logic                  rst_ni,
  input  logic                  clear_i,         // a new solve: total, flags, status cleared
  input  logic                  start_i,         // collect block kf_i (when idle)
  input  logic [KfBits-1:0]     kf_i,
  input  logic                  empty_i,         // the block has no rows: no engine frame
  output logic                  busy_o,
  output logic                  done_o,          // one-cycle pulse: block collected
  // Engine result stream.
  input  logic                  in_valid_i,
  output logic                  in_ready_o,
  input  logic [31:0]           in_data_i,
  input  logic                  in_last_i,
  // Memories (write ports).
  output logic                  bn_we_o,
  output logic [BnAddrBits-1:0] bn_addr_o,
  output logic [31:0]           bn_data_o,
  // The solve so far.
  output logic [31:0]           total_o,         // running sum of the residual sums of squares
  output logic                  total_busy_o,    // an add to total is in flight
  output logic [4:0]            flags_o,         // sticky {nv, dz, of, uf, nx}
  output logic                  rank_def_o,
  output logic                  nonfinite_in_o,
  output logic                  nonfinite_res_o,
  output logic [15:0]           first_def_o,     // first rank-deficient keyframe (FFFF: none)
  output logic                  engine_error_o   // the engine rejected a block (never expected)
);

  typedef enum logic [2:0] {CoIdle, CoHeader, CoUpper, CoRemainder, CoResidual, CoStatus, CoCycles,
                            CoFill} co_state_e;

  co_state_e             state_q, state_d;
  logic [KfBits-1:0]     kf_q, kf_d;
  logic [5:0]            rows_q, rows_d;
  logic [5:0]            cols_q, cols_d;
  logic [5:0]            nelim_q, nelim_d;
  logic [5:0]            row_q, row_d;          // upper part: row i
  logic [5:0]            col_q, col_d;          // upper part: column c of row i
  logic [11:0]           rem_q, rem_d;          // remainder words left
  logic [8:0]            bn_off_q, bn_off_d;    // zero fill: next word of the conditional
  logic [8:0]            row_start;             // row_q's first word in the conditional
  logic [8:0]            nelim_start;           // where the rows the block lacks start
  logic                  rejected_q, rejected_d;
  logic [31:0]           total_q, total_d;
  logic [4:0]            flags_q, flags_d;
  logic                  rank_def_q, rank_def_d;
  logic                  nf_in_q, nf_in_d;
  logic                  nf_res_q, nf_res_d;
  logic [15:0]           first_def_q, first_def_d;
  logic                  engine_error_q, engine_error_d;
  logic                  done_q, done_d;
  logic                  take;
  logic                  add_valid;
  logic                  add_out_valid;
  logic [31:0]           add_result;
  fga_pkg::fp_status_t   add_status;
  logic                  unused_tag;            // one add at a time: no tag needed
  logic [2:0]            add_inflight_q;        // adds in flight (one expected)
  logic [8:0]            bn_size;               // words of this keyframe's conditional
  logic                  deficient;             // this block leaves the solve rank deficient

  assign in_ready_o = (state_q != CoIdle) && (state_q != CoFill);
  assign take       = in_valid_i && in_ready_o;
  assign bn_size    = (cols_q == 6'd31) ? 9'(fga_pkg::BN_STRIDE) : 9'd135;

  always_comb begin
    state_d        = state_q;
    kf_d           = kf_q;
    rows_d         = rows_q;
    cols_d         = cols_q;
    nelim_d        = nelim_q;
    row_d          = row_q;
    col_d          = col_q;
    rem_d          = rem_q;
    bn_off_d       = bn_off_q;
    rejected_d     = rejected_q;
    flags_d        = flags_q;
    rank_def_d     = rank_def_q;
    nf_in_d        = nf_in_q;
    nf_res_d       = nf_res_q;
    first_def_d    = first_def_q;
    engine_error_d = engine_error_q;
    done_d         = 1'b0;
    bn_we_o        = 1'b0;
    bn_data_o      = in_data_i;
    add_valid      = 1'b0;
    deficient      = 1'b0;
    unique case (state_q)
      CoIdle: begin
        if (start_i) begin
          kf_d       = kf_i;
          bn_off_d    = 9'd0;
          row_d      = 6'd0;
          col_d      = 6'd0;
          rejected_d = 1'b0;
          if (empty_i) begin
            cols_d    = 6'd31;  // the fill covers a whole inner conditional
            nelim_d   = 6'd0;
            deficient = 1'b1;
            state_d   = CoFill;
          end else begin
            state_d = CoHeader;
          end
        end
      end
      CoHeader: begin
        if (take) begin
          rows_d     = in_data_i[5:0];
          cols_d     = in_data_i[11:6];
          nelim_d    = in_data_i[17:12];
          rejected_d = in_data_i[18];
          rem_d      = 12'(({6'd0, in_data_i[11:6]} - {6'd0, in_data_i[17:12]}) *
                           ({6'd0, in_data_i[5:0]} - {6'd0, in_data_i[17:12]}));
          row_d      = 6'd0;
          if (in_data_i[5:0] < 6'd15) deficient = 1'b1;
          if (in_data_i[18]) begin
            engine_error_d = 1'b1;
            state_d        = CoStatus;
          end else if (in_data_i[17:12] != 6'd0) begin
            state_d = CoUpper;
          end else begin
            state_d = (rem_d != 12'd0) ? CoRemainder : CoResidual;
          end
        end
      end
      CoUpper: begin
        if (take) begin
          if (row_q < 6'd15) bn_we_o = 1'b1;
          if (col_q + 6'd1 == cols_q - row_q) begin
            col_d = 6'd0;
            row_d = row_q + 6'd1;
            if (row_q == nelim_q - 6'd1) state_d = (rem_q != 12'd0) ? CoRemainder : CoResidual;
          end else begin
            col_d = col_q + 6'd1;
          end
        end
      end
      CoRemainder: begin
        if (take) begin
          rem_d = rem_q - 12'd1;
          if (rem_q == 12'd1) state_d = CoResidual;
        end
      end
      CoResidual: begin
        if (take) begin
          add_valid = 1'b1;
          state_d   = CoStatus;
        end
      end
      CoStatus: begin
        if (take) begin
          flags_d = flags_q | {in_data_i[0], in_data_i[2], in_data_i[3], in_data_i[4], in_data_i[5]};
          if (in_data_i[6]) deficient = 1'b1;
          if (in_data_i[7]) nf_in_d = 1'b1;
          if (in_data_i[8]) nf_res_d = 1'b1;
          state_d = CoCycles;
        end
      end
      CoCycles: begin
        if (take) begin
          if (!in_last_i) engine_error_d = 1'b1;
          // Rows the block lacks (fewer than 15 eliminated) are +0.
          bn_off_d = nelim_start;
          state_d  = (nelim_start != bn_size) ? CoFill : CoIdle;
          done_d   = (nelim_start == bn_size);
        end
      end
      CoFill: begin
        bn_we_o   = 1'b1;
        bn_data_o = 32'd0;
        bn_off_d  = bn_off_q + 9'd1;
        if (bn_off_q + 9'd1 == bn_size) begin
          state_d = CoIdle;
          done_d  = 1'b1;
        end
      end
      default: state_d = CoIdle;
    endcase
    if (deficient) begin
      rank_def_d = 1'b1;
      if (first_def_q == 16'hFFFF) first_def_d = 16'(kf_d);
    end
  end

  // The residual sum: one FP32 add per block into the running total.
  fga_fp_add #(.TagWidth(1)) u_add (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (add_valid),
    .a_i        (total_q),
    .b_i        (in_data_i),
    .sub_i      (1'b0),
    .tag_i      (1'b0),
    .out_valid_o(add_out_valid),
    .result_o   (add_result),
    .status_o   (add_status),
    .tag_o      (unused_tag)
  );

  always_comb begin
    total_d = total_q;
    if (add_out_valid) total_d = add_result;
    if (clear_i) total_d = fga_pkg::FP_POS_ZERO;
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q        <= CoIdle;
      kf_q           <= '0;
      rows_q         <= 6'd0;
      cols_q         <= 6'd0;
      nelim_q        <= 6'd0;
      row_q          <= 6'd0;
      col_q          <= 6'd0;
      rem_q          <= 12'd0;
      bn_off_q       <= 9'd0;
      rejected_q     <= 1'b0;
      total_q        <= 32'd0;
      flags_q        <= 5'd0;
      rank_def_q     <= 1'b0;
      nf_in_q        <= 1'b0;
      nf_res_q       <= 1'b0;
      first_def_q    <= 16'hFFFF;
      engine_error_q <= 1'b0;
      done_q         <= 1'b0;
      add_inflight_q <= 3'd0;
    end else begin
      state_q        <= state_d;
      kf_q           <= kf_d;
      rows_q         <= rows_d;
      cols_q         <= cols_d;
      nelim_q        <= nelim_d;
      row_q          <= row_d;
      col_q          <= col_d;
      rem_q          <= rem_d;
      bn_off_q       <= bn_off_d;
      rejected_q     <= rejected_d;
      total_q        <= total_d;
      done_q         <= done_d;
      add_inflight_q <= add_inflight_q + 3'(add_valid) - 3'(add_out_valid);
      if (clear_i) begin
        flags_q        <= 5'd0;
        rank_def_q     <= 1'b0;
        nf_in_q        <= 1'b0;
        nf_res_q       <= 1'b0;
        first_def_q    <= 16'hFFFF;
        engine_error_q <= 1'b0;
      end else begin
        flags_q        <= flags_d | (add_out_valid ? add_status : 5'd0);
        rank_def_q     <= rank_def_d;
        nf_in_q        <= nf_in_d;
        nf_res_q       <= nf_res_d;
        first_def_q    <= first_def_d;
        engine_error_q <= engine_error_d;
      end
    end
  end

  // Row i of the conditional starts at i*cols - i(i-1)/2.
  function automatic logic [8:0] cond_row(input logic [5:0] i, input logic [5:0] cols);
    logic [8:0] ii;
    ii       = {3'd0, i};
    cond_row = 9'(ii * {3'd0, cols} - ((ii * (ii - 9'd1)) >> 1));
  endfunction

  assign row_start   = cond_row(row_q, cols_q);
  assign nelim_start = (nelim_q < 6'd15) ? cond_row(nelim_q, cols_q) : bn_size;

  logic [8:0] bn_off;
  assign bn_off = (state_q == CoFill) ? bn_off_q : 9'(row_start + {3'd0, col_q});
  assign bn_addr_o = BnAddrBits'(kf_q * fga_pkg::BN_STRIDE) + BnAddrBits'(bn_off);

  assign busy_o          = (state_q != CoIdle);
  assign done_o          = done_q;
  assign total_o         = total_q;
  assign total_busy_o    = (add_inflight_q != 3'd0) || add_valid;
  assign flags_o         = flags_q;
  assign rank_def_o      = rank_def_q;
  assign nonfinite_in_o  = nf_in_q;
  assign nonfinite_res_o = nf_res_q;
  assign first_def_o     = first_def_q;
  assign engine_error_o  = engine_error_q;

`ifndef YOSYS
  // One residual add at a time: the next block's residual is far behind.
  always_ff @(posedge clk_i) begin
    if (rst_ni) assert (add_inflight_q <= 3'd1);
  end
`endif

endmodule
