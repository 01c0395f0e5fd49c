// fga_axil_regs: the AXI4-Lite register file of the accelerator top (SPEC section 6).
//
// The registers start, report and count; they never override a problem's header.
//
// Register map: 32-bit registers at word-aligned byte addresses (address bits [1:0]
// are ignored); RO = read only.
//
// | addr | name      | access      | content                                               |
// | ---- | --------- | ----------- | ----------------------------------------------------- |
// | 0x00 | CTRL      | W (reads 0) | bit 0: write 1 = start (arms the core for one problem) |
// | 0x04 | STATUS    | RO          | bit 0 busy (busy_i); bit 1 done (set by done_i,       |
// |      |           |             | cleared by start); bit 2 error (ERROR != 0)           |
// | 0x08 | MODES     | RO          | SupportedModes: bit m set = stream mode m (0 serial)  |
// | 0x0C | ERROR     | RO          | error code: last status word [7:0]                    |
// | 0x10 | FLAGS     | RO          | sticky IEEE flags: last status word [12:8] in [4:0]   |
// |      |           |             | (4 invalid, 3 divide-by-zero, 2 overflow, 1 underflow, |
// |      |           |             | 0 inexact)                                            |
// | 0x14 | RESULT    | RO          | the last status word                                  |
// | 0x18 | KEYFRAMES | RO          | keyframes_i: header word 1 of the current/last problem |
// | 0x1C | MODE      | RO          | mode_i: header word 2                                 |
// | 0x20 | LAMBDA    | RO          | lambda_i: header word 3 (FP32 bits)                   |
// | 0x24 | CYC_LOAD  | RO          | cyc_load_i: cycles of the load phase                  |
// | 0x28 | CYC_ELIM  | RO          | cyc_elim_i: cycles of the elimination phase           |
// | 0x2C | CYC_BSUB  | RO          | cyc_bsub_i: cycles of the back-substitution phase     |
// | 0x30 | CYC_TOTAL | RO          | cyc_total_i: cycles of the whole problem              |
// | 0x34 | PROBLEMS  | RO          | done_i pulses since reset (wraps at 2^32)             |
// | 0x38 | MEM_WORDS | RO          | mem_words_i: sparse block memory words used           |
// | 0x3C | ID        | RO          | 32'h4647_4101 ("FGA", version 1)                      |
//
// Responses: a read of an unmapped address (0x40 and up) returns 0 with RRESP SLVERR;
// a write to a RO or unmapped address is ignored with BRESP SLVERR; everything else
// is OKAY. A CTRL write starts only when wstrb[0] is set and wdata[0] is 1; other
// CTRL writes are OKAY and do nothing.
//
// "Last status word" (ERROR, FLAGS, RESULT, STATUS.error) is the status_word_i latched
// by the latest done_i, 0 after reset. KEYFRAMES .. CYC_TOTAL and MEM_WORDS pass the
// core's inputs through; busy is busy_i.
//
// Timing (what the bench's register model relies on):
// - AW and W are each taken into a one-entry holding register, in either order or in
//   the same cycle. A write takes effect at the clock edge that raises BVALID, one
//   cycle after both are held; start_o is high in exactly that first BVALID cycle.
//   The next AW / W may be taken while the response waits for BREADY; it takes
//   effect after that response has been taken.
// - A read samples the registers and the core's inputs at the AR handshake edge;
//   RVALID rises after it. ARREADY is low while a read response waits for RREADY.
// - If done_i and a start fall in the same cycle, done stays set: no done is lost.
// - Every output is a flip-flop or the inverse of one: no valid depends on a ready,
//   no input reaches an output combinationally.
module fga_axil_regs #(
  // Bit m set: stream mode m supported (0 serial).
  parameter logic [31:0] SupportedModes = 32'h0000_0001
) (
  input  logic        clk_i,
  input  logic        rst_ni,            // active-low asynchronous reset
  // AXI4-Lite slave, 32-bit data, byte addresses [7:0]
  input  logic        s_awvalid_i,
  output logic        s_awready_o,
  input  logic [7:0]  s_awaddr_i,
  input  logic        s_wvalid_i,
  output logic        s_wready_o,
  input  logic [31:0] s_wdata_i,
  input  logic [3:0]  s_wstrb_i,
  output logic        s_bvalid_o,
  input  logic        s_bready_i,
  output logic [1:0]  s_bresp_o,
  input  logic        s_arvalid_i,
  output logic        s_arready_o,
  input  logic [7:0]  s_araddr_i,
  output logic        s_rvalid_o,
  input  logic        s_rready_i,
  output logic [31:0] s_rdata_o,
  output logic [1:0]  s_rresp_o,
  // To the core
  output logic        start_o,           // one-cycle pulse: CTRL written with bit 0 = 1
  // From the core
  input  logic        busy_i,            // a problem is being taken in, solved or sent out
  input  logic        done_i,            // one-cycle pulse: a problem's status word has left
  input  logic [31:0] status_word_i,     // that problem's status word (valid with done_i)
  input  logic [31:0] keyframes_i,       // header word 1 of the current/last problem
  input  logic [31:0] mode_i,            // header word 2
  input  logic [31:0] lambda_i,          // header word 3 (FP32 bits)
  input  logic [31:0] cyc_load_i,        // cycle counters per phase of the current/last problem
  input  logic [31:0] cyc_elim_i,
  input  logic [31:0] cyc_bsub_i,
  input  logic [31:0] cyc_total_i,
  input  logic [31:0] mem_words_i        // sparse block memory words the problem used
);

  localparam logic [31:0] ID_VALUE    = 32'h4647_4101;
  localparam logic [1:0]  RESP_OKAY   = 2'b00;
  localparam logic [1:0]  RESP_SLVERR = 2'b10;

  // Word addresses (byte address [7:2]); 6'h10 and up are unmapped.
  localparam logic [5:0] REG_CTRL      = 6'h00;
  localparam logic [5:0] REG_STATUS    = 6'h01;
  localparam logic [5:0] REG_MODES     = 6'h02;
  localparam logic [5:0] REG_ERROR     = 6'h03;
  localparam logic [5:0] REG_FLAGS     = 6'h04;
  localparam logic [5:0] REG_RESULT    = 6'h05;
  localparam logic [5:0] REG_KEYFRAMES = 6'h06;
  localparam logic [5:0] REG_MODE      = 6'h07;
  localparam logic [5:0] REG_LAMBDA    = 6'h08;
  localparam logic [5:0] REG_CYC_LOAD  = 6'h09;
  localparam logic [5:0] REG_CYC_ELIM  = 6'h0A;
  localparam logic [5:0] REG_CYC_BSUB  = 6'h0B;
  localparam logic [5:0] REG_CYC_TOTAL = 6'h0C;
  localparam logic [5:0] REG_PROBLEMS  = 6'h0D;
  localparam logic [5:0] REG_MEM_WORDS = 6'h0E;
  localparam logic [5:0] REG_ID        = 6'h0F;

  // ---------------------------------------------------------------------------
  // Write channel: AW and W holding registers, then one response
  // ---------------------------------------------------------------------------
  logic       aw_full_q, aw_full_d;
  logic [5:0] aw_word_q, aw_word_d;    // word address of the held AW
  logic       w_full_q, w_full_d;
  logic       w_start_q, w_start_d;    // the held W asks for a start: wstrb[0] and wdata[0]
  logic       b_valid_q, b_valid_d;
  logic [1:0] b_resp_q, b_resp_d;
  logic       start_q, start_d;
  logic       aw_take, w_take, wr_do;
  logic       unused_wr;               // write bits no register keeps

  assign aw_take   = s_awvalid_i && !aw_full_q;
  assign w_take    = s_wvalid_i && !w_full_q;
  // Both halves held and the previous response taken: the write happens now.
  assign wr_do     = aw_full_q && w_full_q && !b_valid_q;
  assign unused_wr = ^{s_awaddr_i[1:0], s_wdata_i[31:1], s_wstrb_i[3:1]};

  always_comb begin
    aw_full_d = aw_full_q;
    aw_word_d = aw_word_q;
    w_full_d  = w_full_q;
    w_start_d = w_start_q;
    b_valid_d = b_valid_q;
    b_resp_d  = b_resp_q;
    start_d   = 1'b0;
    if (s_bready_i) b_valid_d = 1'b0;
    if (wr_do) begin
      aw_full_d = 1'b0;
      w_full_d  = 1'b0;
      b_valid_d = 1'b1;
      // CTRL is the only writable register: everything else is RO or unmapped.
      b_resp_d  = (aw_word_q == REG_CTRL) ? RESP_OKAY : RESP_SLVERR;
      start_d   = (aw_word_q == REG_CTRL) && w_start_q;
    end
    if (aw_take) begin
      aw_full_d = 1'b1;
      aw_word_d = s_awaddr_i[7:2];
    end
    if (w_take) begin
      w_full_d  = 1'b1;
      w_start_d = s_wstrb_i[0] && s_wdata_i[0];
    end
  end

  // ---------------------------------------------------------------------------
  // Status registers: latched on done_i
  // ---------------------------------------------------------------------------
  logic        done_q, done_d;
  logic [31:0] last_status_q, last_status_d;
  logic [31:0] problems_q, problems_d;

  always_comb begin
    done_d        = done_i || (done_q && !start_d);
    last_status_d = done_i ? status_word_i : last_status_q;
    problems_d    = problems_q + {31'd0, done_i};
  end

  // ---------------------------------------------------------------------------
  // Read channel: the register addressed by the AR handshake into the R register
  // ---------------------------------------------------------------------------
  logic        r_valid_q, r_valid_d;
  logic [31:0] r_data_q, r_data_d;
  logic [1:0]  r_resp_q, r_resp_d;
  logic        ar_take;
  logic [31:0] rd_word;
  logic        rd_mapped;
  logic        unused_rd;              // byte offset of a read: registers are words

  assign ar_take   = s_arvalid_i && !r_valid_q;
  assign unused_rd = ^s_araddr_i[1:0];

  always_comb begin
    rd_word   = 32'd0;
    rd_mapped = 1'b1;
    unique case (s_araddr_i[7:2])
      REG_CTRL:      rd_word = 32'd0;
      REG_STATUS:    rd_word = {29'd0, last_status_q[7:0] != 8'd0, done_q, busy_i};
      REG_MODES:     rd_word = SupportedModes;
      REG_ERROR:     rd_word = {24'd0, last_status_q[7:0]};
      REG_FLAGS:     rd_word = {27'd0, last_status_q[12:8]};
      REG_RESULT:    rd_word = last_status_q;
      REG_KEYFRAMES: rd_word = keyframes_i;
      REG_MODE:      rd_word = mode_i;
      REG_LAMBDA:    rd_word = lambda_i;
      REG_CYC_LOAD:  rd_word = cyc_load_i;
      REG_CYC_ELIM:  rd_word = cyc_elim_i;
      REG_CYC_BSUB:  rd_word = cyc_bsub_i;
      REG_CYC_TOTAL: rd_word = cyc_total_i;
      REG_PROBLEMS:  rd_word = problems_q;
      REG_MEM_WORDS: rd_word = mem_words_i;
      REG_ID:        rd_word = ID_VALUE;
      default: begin
        rd_word   = 32'd0;
        rd_mapped = 1'b0;
      end
    endcase
  end

  always_comb begin
    r_valid_d = r_valid_q;
    r_data_d  = r_data_q;
    r_resp_d  = r_resp_q;
    if (s_rready_i) r_valid_d = 1'b0;
    if (ar_take) begin
      r_valid_d = 1'b1;
      r_data_d  = rd_word;
      r_resp_d  = rd_mapped ? RESP_OKAY : RESP_SLVERR;
    end
  end

  // ---------------------------------------------------------------------------
  // Registers: control and status reset, response payloads not (read only with valid)
  // ---------------------------------------------------------------------------
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      aw_full_q     <= 1'b0;
      w_full_q      <= 1'b0;
      b_valid_q     <= 1'b0;
      start_q       <= 1'b0;
      r_valid_q     <= 1'b0;
      done_q        <= 1'b0;
      last_status_q <= 32'd0;
      problems_q    <= 32'd0;
    end else begin
      aw_full_q     <= aw_full_d;
      w_full_q      <= w_full_d;
      b_valid_q     <= b_valid_d;
      start_q       <= start_d;
      r_valid_q     <= r_valid_d;
      done_q        <= done_d;
      last_status_q <= last_status_d;
      problems_q    <= problems_d;
    end
  end

  always_ff @(posedge clk_i) begin
    aw_word_q <= aw_word_d;
    w_start_q <= w_start_d;
    b_resp_q  <= b_resp_d;
    r_data_q  <= r_data_d;
    r_resp_q  <= r_resp_d;
  end

  // ---------------------------------------------------------------------------
  // Outputs
  // ---------------------------------------------------------------------------
  assign s_awready_o = !aw_full_q;
  assign s_wready_o  = !w_full_q;
  assign s_bvalid_o  = b_valid_q;
  assign s_bresp_o   = b_resp_q;
  assign s_arready_o = !r_valid_q;
  assign s_rvalid_o  = r_valid_q;
  assign s_rdata_o   = r_data_q;
  assign s_rresp_o   = r_resp_q;
  assign start_o     = start_q;

`ifndef YOSYS
  // A start is the response of an OKAY CTRL write, in its first cycle.
  assert property (@(posedge clk_i) disable iff (!rst_ni)
                   start_o |-> s_bvalid_o && s_bresp_o == RESP_OKAY);
  // A write happens only with the previous response gone, so responses never merge.
  assert property (@(posedge clk_i) disable iff (!rst_ni) wr_do |-> !s_bvalid_o);
`endif

endmodule
