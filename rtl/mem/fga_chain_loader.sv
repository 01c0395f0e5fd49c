// fga_chain_loader: the problem stream's parser and the sparse block memory
// (docs/architecture.md "Chain solver", format in docs/stream-format.md).
//
// Armed by start_i, takes one problem from the input stream: the 5-word header, then
// the factor records. Every check is the model reader's (readStream), in its order,
// with its error code (fga::StreamError); a bad problem is drained to its TLAST. Record
// values go to one word memory in arrival order (no indices, no structural zeros); the
// record table keeps (type, rows, address) per record and each keyframe's first record
// and record count, which the assembler reads, keyframe by keyframe as they complete.
module fga_chain_loader #(
  parameter int unsigned MaxKeyframes   = 64,
  parameter int unsigned MemWords       = 32768,
  parameter int unsigned MaxRecPerKf    = 8,
  parameter int unsigned MaxRows        = 54,          // rows of an elimination block
  parameter logic [31:0] SupportedModes = 32'h1,       // bit m: stream mode m
  parameter int unsigned KfBits         = $clog2(MaxKeyframes),
  parameter int unsigned RecBits        = $clog2(MaxKeyframes * MaxRecPerKf),
  parameter int unsigned MemBits        = $clog2(MemWords)
) (
  input  logic               clk_i,
  input  logic               rst_ni,
  input  logic               start_i,      // take one problem (when idle)
  input  logic               in_valid_i,
  output logic               in_ready_o,
  input  logic [31:0]        in_data_i,
  input  logic               in_last_i,
  output logic               busy_o,
  output logic               done_o,       // one-cycle pulse: the problem is in, or rejected
  output logic [7:0]         error_o,      // fga::StreamError of the last problem (0: ok)
  output logic [31:0]        keyframes_o,  // header words 1, 2, 3 of the last problem
  output logic [31:0]        mode_o,
  output logic [31:0]        lambda_o,
  output logic [31:0]        words_o,      // value words stored
  // Keyframes whose records are all in (the chain may eliminate them while the rest of
  // the problem streams in): a record at keyframe v closes every keyframe below v, the
  // problem's last word closes all. Never counts past an error.
  output logic [31:0]        kf_done_o,
  // Record table (asynchronous read).
  input  logic [KfBits-1:0]  kf_i,
  output logic [RecBits-1:0] kf_first_o,
  output logic [3:0]         kf_count_o,
  input  logic [RecBits-1:0] rec_i,
  output logic [2:0]         rec_type_o,
  output logic [4:0]         rec_rows_o,
  output logic [MemBits-1:0] rec_addr_o,
  // Value memory read port (synchronous: data the cycle after mem_re_i).
  input  logic               mem_re_i,
  input  logic [MemBits-1:0] mem_addr_i,
  output logic [31:0]        mem_data_o
);

  localparam int unsigned MaxRecords = MaxKeyframes * MaxRecPerKf;

  if (MaxKeyframes < 2 || MaxRecPerKf > 15 || MaxRows > 64 || MaxRows < 16 ||
      KfBits < $clog2(MaxKeyframes) || RecBits < $clog2(MaxRecords) ||
      MemBits < $clog2(MemWords)) begin : g_param_check
    $error("fga_chain_loader: MaxKeyframes >= 2, MaxRecPerKf <= 15, MaxRows 16..64, widths too small");
  end

  // fga::StreamError codes.
  localparam logic [7:0] ErrBadMagic     = 8'd2;
  localparam logic [7:0] ErrBadVersion   = 8'd3;
  localparam logic [7:0] ErrMode         = 8'd4;
  localparam logic [7:0] ErrKeyframes    = 8'd5;
  localparam logic [7:0] ErrRecordType   = 8'd6;
  localparam logic [7:0] ErrRowCount     = 8'd7;
  localparam logic [7:0] ErrVarRange     = 8'd8;
  localparam logic [7:0] ErrOutOfOrder   = 8'd9;
  localparam logic [7:0] ErrEarlyTlast   = 8'd10;
  localparam logic [7:0] ErrMissingTlast = 8'd11;
  localparam logic [7:0] ErrDamping      = 8'd13;
  localparam logic [7:0] ErrCapacity     = 8'd16;

  typedef enum logic [2:0] {LdIdle, LdHeader, LdRecHdr, LdData, LdDrain} ld_state_e;

  ld_state_e          state_q, state_d;
  logic [2:0]         hidx_q, hidx_d;           // header word index
  logic [31:0]        hw0_q, hw0_d;
  logic [31:0]        kfs_q, kfs_d;
  logic [31:0]        mode_q, mode_d;
  logic [31:0]        lambda_q, lambda_d;
  logic [31:0]        nrec_q, nrec_d;           // records declared
  logic [31:0]        rec_q, rec_d;             // records taken
  logic [15:0]        prev_var_q, prev_var_d;
  logic [6:0]         var_rows_q, var_rows_d;   // rows of the records at prev_var
  logic [3:0]         var_recs_q, var_recs_d;
  logic [31:0]        words_q, words_d;         // value words stored (also the write address)
  logic [8:0]         left_q, left_d;           // value words left in this record
  logic [7:0]         error_q, error_d;
  logic [31:0]        kf_done_q, kf_done_d;
  logic               done_q, done_d;

  logic [2:0]         rec_type_q [MaxRecords];
  logic [4:0]         rec_rows_q [MaxRecords];
  logic [MemBits-1:0] rec_addr_q [MaxRecords];
  logic [RecBits-1:0] kf_first_q [MaxKeyframes];
  logic [3:0]         kf_count_q [MaxKeyframes];
  logic [MaxKeyframes-1:0] kf_valid_q, kf_valid_d;
  logic [31:0]        mem_q [MemWords];
  logic [31:0]        mem_rdata_q;

  logic               take;
  logic               rec_we;
  logic               kf_new;                   // the record opens its keyframe's list
  logic               mem_we;

  assign in_ready_o = (state_q != LdIdle);
  assign take       = in_valid_i && in_ready_o;

  // ---------------------------------------------------------------------------
  // Checks (each the reader's, on the word being taken)
  // ---------------------------------------------------------------------------
  logic [2:0]  rh_type;
  logic [4:0]  rh_rows;
  logic [15:0] rh_var;
  logic [4:0]  rh_fixed;
  logic        rh_new_var;
  logic [6:0]  rh_var_rows;
  logic [3:0]  rh_var_recs;
  logic [31:0] rh_words;
  logic [7:0]  rh_error;
  logic [7:0]  hdr_error;
  logic        lambda_bad;
  logic        final_record;

  assign rh_type     = in_data_i[26:24];
  assign rh_rows     = in_data_i[20:16];
  assign rh_var      = in_data_i[15:0];
  assign rh_fixed    = fga_pkg::rec_fixed_rows(rh_type);
  assign rh_new_var  = (rec_q == 32'd0) || (rh_var != prev_var_q);
  assign rh_var_rows = (rh_new_var ? 7'd0 : var_rows_q) + {2'd0, rh_rows};
  assign rh_var_recs = (rh_new_var ? 4'd0 : var_recs_q) + 4'd1;
  assign rh_words    = words_q + {23'd0, fga_pkg::rec_payload(rh_type, rh_rows)};
  // lambda must be >= 0 and finite: +-0 or a positive finite number.
  assign lambda_bad  = (lambda_q[30:23] == 8'hFF) || (lambda_q[31] && lambda_q[30:0] != 31'd0);
  assign final_record = (rec_q + 32'd1 == nrec_q);

  always_comb begin
    hdr_error = 8'd0;
    if (hw0_q[31:8] != 24'h464741) hdr_error = ErrBadMagic;
    else if (hw0_q[7:0] != 8'd1) hdr_error = ErrBadVersion;
    else if (kfs_q == 32'd0 || kfs_q > MaxKeyframes) hdr_error = ErrKeyframes;
    else if ((mode_q & ~32'h10F) != 32'd0 || mode_q[3:0] > 4'd2 ||
             !SupportedModes[{1'b0, mode_q[3:0]}]) hdr_error = ErrMode;
    else if (lambda_bad) hdr_error = ErrDamping;
  end

  always_comb begin
    rh_error = 8'd0;
    if (in_data_i[31:24] == 8'd0 || in_data_i[31:27] != 5'd0) rh_error = ErrRecordType;
    else if (in_data_i[23:21] != 3'd0 ||
             (rh_fixed != 5'd0 && rh_rows != rh_fixed) ||
             (rh_fixed == 5'd0 && (rh_rows == 5'd0 || rh_rows > 5'd15))) rh_error = ErrRowCount;
    else if ({16'd0, rh_var} >= kfs_q ||
             (fga_pkg::rec_binary(rh_type) && {16'd0, rh_var} + 32'd1 >= kfs_q)) rh_error = ErrVarRange;
    else if (rh_var < prev_var_q) rh_error = ErrOutOfOrder;
    else if (rh_type == fga_pkg::REC_DAMPING && lambda_q[30:0] == 31'd0) rh_error = ErrDamping;
    else if ({25'd0, rh_var_rows} + ((rh_var != 16'd0) ? 32'd15 : 32'd0) > MaxRows ||
             {28'd0, rh_var_recs} > MaxRecPerKf || rh_words > MemWords) rh_error = ErrCapacity;
  end

  // ---------------------------------------------------------------------------
  // State machine
  // ---------------------------------------------------------------------------
  always_comb begin
    state_d    = state_q;
    hidx_d     = hidx_q;
    hw0_d      = hw0_q;
    kfs_d      = kfs_q;
    mode_d     = mode_q;
    lambda_d   = lambda_q;
    nrec_d     = nrec_q;
    rec_d      = rec_q;
    prev_var_d = prev_var_q;
    var_rows_d = var_rows_q;
    var_recs_d = var_recs_q;
    words_d    = words_q;
    left_d     = left_q;
    error_d    = error_q;
    kf_done_d  = kf_done_q;
    kf_valid_d = kf_valid_q;
    done_d     = 1'b0;
    rec_we     = 1'b0;
    kf_new     = 1'b0;
    mem_we     = 1'b0;
    unique case (state_q)
      LdIdle: begin
        if (start_i) begin
          state_d    = LdHeader;
          hidx_d     = 3'd0;
          rec_d      = 32'd0;
          prev_var_d = 16'd0;
          words_d    = 32'd0;
          error_d    = 8'd0;
          kf_done_d  = 32'd0;
          kf_valid_d = '0;
        end
      end
      LdHeader: begin
        if (take) begin
          hidx_d = hidx_q + 3'd1;
          unique case (hidx_q)
            3'd0:    hw0_d    = in_data_i;
            3'd1:    kfs_d    = in_data_i;
            3'd2:    mode_d   = in_data_i;
            3'd3:    lambda_d = in_data_i;
            default: nrec_d   = in_data_i;
          endcase
          if (hidx_q != 3'd4) begin
            if (in_last_i) begin
              error_d = ErrEarlyTlast;
              state_d = LdIdle;
              done_d  = 1'b1;
            end
          end else if (hdr_error != 8'd0) begin
            error_d = hdr_error;
            state_d = in_last_i ? LdIdle : LdDrain;
            done_d  = in_last_i;
          end else if (in_data_i == 32'd0) begin
            error_d = in_last_i ? 8'd0 : ErrMissingTlast;
            state_d = in_last_i ? LdIdle : LdDrain;
            done_d  = in_last_i;
            if (in_last_i) kf_done_d = kfs_q;
          end else if (in_last_i) begin
            error_d = ErrEarlyTlast;
            state_d = LdIdle;
            done_d  = 1'b1;
          end else begin
            state_d = LdRecHdr;
          end
        end
      end
      LdRecHdr: begin
        if (take) begin
          if (in_last_i) begin
            error_d = ErrEarlyTlast;
            state_d = LdIdle;
            done_d  = 1'b1;
          end else if (rh_error != 8'd0) begin
            error_d = rh_error;
            state_d = LdDrain;
          end else begin
            rec_we     = 1'b1;
            kf_new     = rh_new_var;
            kf_done_d  = {16'd0, rh_var};
            kf_valid_d[rh_var[KfBits-1:0]] = 1'b1;
            prev_var_d = rh_var;
            var_rows_d = rh_var_rows;
            var_recs_d = rh_var_recs;
            left_d     = fga_pkg::rec_payload(rh_type, rh_rows);
            state_d    = LdData;
          end
        end
      end
      LdData: begin
        if (take) begin
          mem_we  = 1'b1;
          words_d = words_q + 32'd1;
          left_d  = left_q - 9'd1;
          if (left_q == 9'd1) begin
            rec_d = rec_q + 32'd1;
            if (final_record) begin
              error_d = in_last_i ? 8'd0 : ErrMissingTlast;
              state_d = in_last_i ? LdIdle : LdDrain;
              done_d  = in_last_i;
              if (in_last_i) kf_done_d = kfs_q;
            end else if (in_last_i) begin
              error_d = ErrEarlyTlast;
              state_d = LdIdle;
              done_d  = 1'b1;
            end else begin
              state_d = LdRecHdr;
            end
          end else if (in_last_i) begin
            error_d = ErrEarlyTlast;
            state_d = LdIdle;
            done_d  = 1'b1;
          end
        end
      end
      LdDrain: begin
        if (take && in_last_i) begin
          state_d = LdIdle;
          done_d  = 1'b1;
        end
      end
      default: state_d = LdIdle;
    endcase
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q    <= LdIdle;
      hidx_q     <= 3'd0;
      rec_q      <= 32'd0;
      prev_var_q <= 16'd0;
      var_rows_q <= 7'd0;
      var_recs_q <= 4'd0;
      words_q    <= 32'd0;
      left_q     <= 9'd0;
      error_q    <= 8'd0;
      kf_done_q  <= 32'd0;
      done_q     <= 1'b0;
      kf_valid_q <= '0;
      hw0_q      <= 32'd0;
      kfs_q      <= 32'd0;
      mode_q     <= 32'd0;
      lambda_q   <= 32'd0;
      nrec_q     <= 32'd0;
    end else begin
      state_q    <= state_d;
      hidx_q     <= hidx_d;
      rec_q      <= rec_d;
      prev_var_q <= prev_var_d;
      var_rows_q <= var_rows_d;
      var_recs_q <= var_recs_d;
      words_q    <= words_d;
      left_q     <= left_d;
      error_q    <= error_d;
      kf_done_q  <= kf_done_d;
      done_q     <= done_d;
      kf_valid_q <= kf_valid_d;
      hw0_q      <= hw0_d;
      kfs_q      <= kfs_d;
      mode_q     <= mode_d;
      lambda_q   <= lambda_d;
      nrec_q     <= nrec_d;
    end
  end

  // ---------------------------------------------------------------------------
  // Record table and value memory (no reset: written before they are read)
  // ---------------------------------------------------------------------------
  always_ff @(posedge clk_i) begin
    if (rec_we) begin
      rec_type_q[rec_q[RecBits-1:0]] <= rh_type;
      rec_rows_q[rec_q[RecBits-1:0]] <= rh_rows;
      rec_addr_q[rec_q[RecBits-1:0]] <= words_q[MemBits-1:0];
      if (kf_new) begin
        kf_first_q[rh_var[KfBits-1:0]] <= rec_q[RecBits-1:0];
        kf_count_q[rh_var[KfBits-1:0]] <= 4'd1;
      end else begin
        kf_count_q[rh_var[KfBits-1:0]] <= rh_var_recs;
      end
    end
  end

  always_ff @(posedge clk_i) begin
    if (mem_we) mem_q[words_q[MemBits-1:0]] <= in_data_i;
    if (mem_re_i) mem_rdata_q <= mem_q[mem_addr_i];
  end

  assign kf_first_o  = kf_first_q[kf_i];
  assign kf_count_o  = kf_valid_q[kf_i] ? kf_count_q[kf_i] : 4'd0;
  assign rec_type_o  = rec_type_q[rec_i];
  assign rec_rows_o  = rec_rows_q[rec_i];
  assign rec_addr_o  = rec_addr_q[rec_i];
  assign mem_data_o  = mem_rdata_q;

  assign busy_o      = (state_q != LdIdle);
  assign done_o      = done_q;
  assign error_o     = error_q;
  assign keyframes_o = kfs_q;
  assign mode_o      = mode_q;
  assign lambda_o    = lambda_q;
  assign words_o     = words_q;
  assign kf_done_o   = kf_done_q;

`ifndef YOSYS
  // A record's values never run past the memory (the capacity check keeps them in).
  always_ff @(posedge clk_i) begin
    if (rst_ni && mem_we) assert (words_q < MemWords);
  end
`endif

endmodule
