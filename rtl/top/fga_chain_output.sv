// fga_chain_output: the result stream of one problem (docs/stream-format.md, "Output
// stream"): in debug mode R_j (upper triangle, row-major), T_j (not for the last
// keyframe) and d_j per keyframe from the Bayes-net memory, then delta_{N-1} .. delta_0
// from the delta memory (the order back substitution finds them: each keyframe's 15 words
// go once back substitution has written them, so without debug mode the stream runs beside
// it), the residual norm (one square root of the residual total) and the status word, with
// TLAST, once back substitution is done. A rejected problem gives its status word alone.
// The memories' read registers are the output stage's data.
module fga_chain_output #(
  parameter int unsigned KfBits     = 7,   // keyframe count 1..2^KfBits - 1
  parameter int unsigned BnAddrBits = 15,
  parameter int unsigned DlAddrBits = 10
) (
  input  logic                  clk_i,
  input  logic                  rst_ni,
  input  logic                  start_i,
  input  logic [7:0]            error_i,        // fga::StreamError (0: solved)
  input  logic [KfBits-1:0]     keyframes_i,
  input  logic                  debug_i,
  input  logic [31:0]           total_i,        // residual total
  input  logic [4:0]            flags_i,        // the solve's sticky {nv, dz, of, uf, nx}
  input  logic                  rank_def_i,
  input  logic                  nonfinite_in_i,
  input  logic                  nonfinite_res_i,
  input  logic                  zero_diag_i,
  input  logic [15:0]           first_def_i,
  input  logic [DlAddrBits-1:0] dl_count_i,     // delta words back substitution has written
  input  logic                  bs_fin_i,       // back substitution done (its flags final)
  output logic                  busy_o,
  output logic                  done_o,         // one-cycle pulse: the status word was taken
  output logic [31:0]           status_word_o,  // of the last problem
  output logic                  bn_re_o,
  output logic [BnAddrBits-1:0] bn_addr_o,
  input  logic [31:0]           bn_data_i,
  output logic                  dl_re_o,
  output logic [DlAddrBits-1:0] dl_addr_o,
  input  logic [31:0]           dl_data_i,
  output logic                  out_valid_o,
  input  logic                  out_ready_i,
  output logic [31:0]           out_data_o,
  output logic                  out_last_o
);

  typedef enum logic [2:0] {OuIdle, OuSqrt, OuR, OuT, OuD, OuDelta, OuNorm, OuStatus} ou_state_e;

  ou_state_e           state_q, state_d;
  logic [KfBits-1:0]   kf_q, kf_d;        // keyframe j (debug part)
  logic [3:0]          r_q, r_d;
  logic [3:0]          c_q, c_d;
  logic [DlAddrBits-1:0] dl_q, dl_d;      // keyframe j's first delta word (15 j)
  logic [31:0]         norm_q;
  logic [4:0]          sqrt_flags_q;
  logic                nf_q, nf_d;        // a delta word or the norm is NaN / Inf
  logic                rejected_q, rejected_d;
  logic [31:0]         status_q, status_d;
  logic                done_q, done_d;
  logic                out_valid_q, out_valid_d;
  logic                out_last_q, out_last_d;
  logic [1:0]          out_sel_q, out_sel_d;  // 0 word, 1 Bayes net, 2 delta
  logic [31:0]         word_q, word_d;
  logic                advance;
  logic                sqrt_valid;
  logic                sqrt_out_valid;
  logic [31:0]         sqrt_result;
  fga_pkg::fp_status_t sqrt_status;
  logic                inner;             // keyframe j has a T (j < N - 1)
  logic [8:0]          row_start;         // row r of keyframe j's conditional
  logic [8:0]          bn_off;
  logic [DlAddrBits-1:0] dl_words;        // 15 N
  logic                unused_tag;        // one square root per problem: no tag
  logic                nf_now;
  logic [4:0]          flags_all;
  logic [7:0]          code;

  assign advance  = !out_valid_q || out_ready_i;
  assign inner    = (kf_q + KfBits'(1) != keyframes_i);
  assign row_start = 9'({5'd0, r_q} * (inner ? 9'd31 : 9'd16) -
                        (({5'd0, r_q} * ({5'd0, r_q} - 9'd1)) >> 1));
  assign dl_words = DlAddrBits'(keyframes_i * 15);
  assign nf_now   = nf_q || (out_valid_q && out_sel_q == 2'd2 && dl_data_i[30:23] == 8'hFF);
  assign flags_all = flags_i | sqrt_flags_q;
  always_comb begin
    if (nonfinite_in_i) code = 8'd1;
    else if (rank_def_i) code = 8'd2;
    else if (zero_diag_i) code = 8'd3;
    else if (nonfinite_res_i || nf_now) code = 8'd4;
    else code = 8'd0;
  end

  always_comb begin
    unique case (state_q)
      OuT:     bn_off = row_start + 9'd15 - {5'd0, r_q} + {5'd0, c_q};
      OuD:     bn_off = row_start + (inner ? 9'd30 : 9'd15) - {5'd0, r_q};
      default: bn_off = row_start + {5'd0, c_q} - {5'd0, r_q};
    endcase
  end
  assign bn_addr_o = BnAddrBits'(kf_q * fga_pkg::BN_STRIDE) + BnAddrBits'(bn_off);
  assign dl_addr_o = dl_q + DlAddrBits'(c_q);

  always_comb begin
    state_d     = state_q;
    kf_d        = kf_q;
    r_d         = r_q;
    c_d         = c_q;
    dl_d        = dl_q;
    nf_d        = nf_now;
    rejected_d  = rejected_q;
    status_d    = status_q;
    done_d      = 1'b0;
    out_valid_d = out_valid_q;
    out_last_d  = out_last_q;
    out_sel_d   = out_sel_q;
    word_d      = word_q;
    bn_re_o     = 1'b0;
    dl_re_o     = 1'b0;
    sqrt_valid  = 1'b0;
    if (out_valid_q && out_ready_i) begin
      out_valid_d = 1'b0;
      if (out_last_q) done_d = 1'b1;
    end
    unique case (state_q)
      OuIdle: begin
        if (start_i) begin
          kf_d       = '0;
          r_d        = 4'd0;
          c_d        = 4'd0;
          dl_d       = dl_words - DlAddrBits'(15);  // delta_{N-1} first
          nf_d       = 1'b0;
          rejected_d = (error_i != 8'd0);
          if (error_i != 8'd0) begin
            state_d = OuStatus;
          end else begin
            sqrt_valid = 1'b1;
            state_d    = OuSqrt;
          end
        end
      end
      OuSqrt: begin
        if (sqrt_out_valid) state_d = debug_i ? OuR : OuDelta;
      end
      OuR: begin
        if (advance) begin
          bn_re_o     = 1'b1;
          out_valid_d = 1'b1;
          out_last_d  = 1'b0;
          out_sel_d   = 2'd1;
          if (c_q == 4'd14) begin
            if (r_q == 4'd14) begin
              r_d     = 4'd0;
              c_d     = 4'd0;
              state_d = inner ? OuT : OuD;
            end else begin
              r_d = r_q + 4'd1;
              c_d = r_q + 4'd1;
            end
          end else begin
            c_d = c_q + 4'd1;
          end
        end
      end
      OuT: begin
        if (advance) begin
          bn_re_o     = 1'b1;
          out_valid_d = 1'b1;
          out_last_d  = 1'b0;
          out_sel_d   = 2'd1;
          if (c_q == 4'd14) begin
            c_d = 4'd0;
            if (r_q == 4'd14) begin
              r_d     = 4'd0;
              state_d = OuD;
            end else begin
              r_d = r_q + 4'd1;
            end
          end else begin
            c_d = c_q + 4'd1;
          end
        end
      end
      OuD: begin
        if (advance) begin
          bn_re_o     = 1'b1;
          out_valid_d = 1'b1;
          out_last_d  = 1'b0;
          out_sel_d   = 2'd1;
          if (r_q == 4'd14) begin
            r_d = 4'd0;
            c_d = 4'd0;
            if (!inner) begin
              state_d = OuDelta;
            end else begin
              kf_d    = kf_q + KfBits'(1);
              state_d = OuR;
            end
          end else begin
            r_d = r_q + 4'd1;
          end
        end
      end
      OuDelta: begin
        // Keyframe j's words once back substitution has written delta_{N-1} .. delta_j
        // (15 (N - j) words, in that order).
        if (advance && dl_count_i >= dl_words - dl_q) begin
          dl_re_o     = 1'b1;
          out_valid_d = 1'b1;
          out_last_d  = 1'b0;
          out_sel_d   = 2'd2;
          c_d         = c_q + 4'd1;
          if (c_q == 4'd14) begin
            c_d  = 4'd0;
            dl_d = dl_q - DlAddrBits'(15);
            if (dl_q == '0) state_d = OuNorm;
          end
        end
      end
      OuNorm: begin
        if (advance) begin
          out_valid_d = 1'b1;
          out_last_d  = 1'b0;
          out_sel_d   = 2'd0;
          word_d      = norm_q;
          if (norm_q[30:23] == 8'hFF) nf_d = 1'b1;
          state_d     = OuStatus;
        end
      end
      OuStatus: begin
        if (advance && (rejected_q || bs_fin_i)) begin
          out_valid_d = 1'b1;
          out_last_d  = 1'b1;
          out_sel_d   = 2'd0;
          if (rejected_q) begin
            word_d = {16'hFFFF, 8'd0, 8'(8'd16 + error_i)};
          end else begin
            word_d = {first_def_i, 2'd0, rank_def_i,
                      flags_all[0], flags_all[1], flags_all[2], flags_all[3], flags_all[4], code};
          end
          status_d = word_d;
          state_d  = OuIdle;
        end
      end
      default: state_d = OuIdle;
    endcase
  end

  fga_fp_sqrt #(.TagWidth(1)) u_sqrt (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (sqrt_valid),
    .a_i        (total_i),
    .tag_i      (1'b0),
    .out_valid_o(sqrt_out_valid),
    .result_o   (sqrt_result),
    .status_o   (sqrt_status),
    .tag_o      (unused_tag)
  );

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q      <= OuIdle;
      kf_q         <= '0;
      r_q          <= 4'd0;
      c_q          <= 4'd0;
      dl_q         <= '0;
      nf_q         <= 1'b0;
      rejected_q   <= 1'b0;
      status_q     <= 32'd0;
      done_q       <= 1'b0;
      out_valid_q  <= 1'b0;
      out_last_q   <= 1'b0;
      out_sel_q    <= 2'd0;
      sqrt_flags_q <= 5'd0;
      norm_q       <= 32'd0;
    end else begin
      state_q      <= state_d;
      kf_q         <= kf_d;
      r_q          <= r_d;
      c_q          <= c_d;
      dl_q         <= dl_d;
      nf_q         <= nf_d;
      rejected_q   <= rejected_d;
      status_q     <= status_d;
      done_q       <= done_d;
      out_valid_q  <= out_valid_d;
      out_last_q   <= out_last_d;
      out_sel_q    <= out_sel_d;
      if (start_i && state_q == OuIdle) sqrt_flags_q <= 5'd0;
      else if (sqrt_out_valid) sqrt_flags_q <= sqrt_status;
      if (sqrt_out_valid) norm_q <= sqrt_result;
    end
  end

  always_ff @(posedge clk_i) word_q <= word_d;

  assign busy_o        = (state_q != OuIdle) || out_valid_q;
  assign done_o        = done_q;
  assign status_word_o = status_q;
  assign out_valid_o   = out_valid_q;
  assign out_last_o    = out_last_q;
  always_comb begin
    unique case (out_sel_q)
      2'd1:    out_data_o = bn_data_i;
      2'd2:    out_data_o = dl_data_i;
      default: out_data_o = word_q;
    endcase
  end

endmodule
