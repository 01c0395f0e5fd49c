// fga_qr_lane: one multiply-add lane of the QR engine (docs/architecture.md, "QR engine").
//
// A multiply (fga_fp_mul) and an add (fga_fp_add) with the K = fga_pkg::QR_K partial sums
// of the column the lane is working on. Operations arrive from the owner's issue register
// (fga_qr_update or fga_qr_evaluate), which also keeps them apart in time: the lane
// asserts what it relies on and schedules nothing itself.
//
// Banks of partials, scales and flags (bank_i: one per job or thread the owner holds),
// so that one job's reduction can run while another job's operations are issued.
//
//   LaneInit  every partial of the bank := -0, its flags := 0
//   LaneDot   partial[q] := partial[q] + (present ? a * b : -0)      (multiply, then add)
//   (an add reads a partial in the cycle its previous add lands: forwarded from the adder)
//   LaneTree  partial[dst] := partial[qa] + partial[qb]
//   LaneMul   the bank's scale t := a * partial[0]   (its reduction; forwarded as it lands)
//   LaneUpd   write row: b - t * a                                   (multiply, then subtract)
//
// An absent partial or term enters the add as -0. x + (-0) is exactly x for every x
// (also +0, -0, infinities and the canonical NaN) and raises no flag, so the lane always
// adds and still follows the "absent passes through" rule of docs/arithmetic-order.md.
// The flags of a multiply whose term is absent are dropped: the model never forms it.
module fga_qr_lane #(
  parameter int unsigned Banks      = 2,  // partial banks: jobs or threads the owner holds
  // Derived; leave at its default.
  parameter int unsigned BankBits   = (Banks > 1) ? $clog2(Banks) : 1,
  parameter int unsigned KBits      = fga_pkg::QR_KBITS
) (
  input  logic                  clk_i,
  input  logic                  rst_ni,
  input  logic                  op_valid_i,
  input  fga_pkg::lane_op_e     op_i,
  input  logic [31:0]           a_i,
  input  logic [31:0]           b_i,
  input  logic                  present_i,  // LaneDot: the term exists
  input  logic [KBits-1:0]      q_i,        // LaneDot: partial; LaneTree: destination
  input  logic [KBits-1:0]      qa_i,       // LaneTree sources
  input  logic [KBits-1:0]      qb_i,
  input  logic [5:0]            row_i,      // LaneUpd: row written
  input  logic [BankBits-1:0]   bank_i,     // partials, scale and flags used
  output logic                  wr_valid_o,
  output logic [BankBits-1:0]   wr_bank_o,
  output logic [5:0]            wr_row_o,
  output logic [31:0]           wr_data_o,
  output logic [Banks*32-1:0]   acc0_o,     // partial 0 of every bank: a reduction after its tree
  output logic [Banks*5-1:0]    flags_o,    // sticky per bank since its LaneInit, bank b at [5b +: 5]
  output logic                  idle_o      // no operation in flight
);

  localparam int unsigned MulTagW = 2 + KBits + 1 + BankBits + 6 + 32;
  localparam int unsigned AddTagW = 2 + BankBits + KBits + 6;

  // The bank used (a single bank is bank 0 whatever bank_i says, so that Yosys, which
  // synthesizes this module on its own, keeps one bank's partials and their selects).
  logic [BankBits-1:0] bank;
  assign bank = (Banks > 1) ? bank_i : '0;
  function automatic logic [BankBits-1:0] bk(input logic [BankBits-1:0] b);
    bk = (Banks > 1) ? b : '0;
  endfunction

  // What a product is for, and what a sum is for.
  localparam logic [1:0] KindAcc   = 2'd0;  // into a partial
  localparam logic [1:0] KindScale = 2'd1;  // into the bank's scale
  localparam logic [1:0] KindUpd   = 2'd2;  // to wr_*

  logic [31:0]        acc_q [2**BankBits*fga_pkg::QR_K];  // {bank, partial}
  logic [31:0]        t_q [2**BankBits];
  logic [Banks*5-1:0] flags_q, flags_d;
  logic [4:0]  inflight_q, inflight_d;

  // The add's result and tag (its datapath below), and the partial it lands this cycle:
  // that partial goes to an add or the scale that reads it in the same cycle (the bank
  // write is at the end of the cycle).
  typedef struct packed {
    logic [1:0]            kind;
    logic [BankBits-1:0]   bank;
    logic [KBits-1:0]      dst;
    logic [5:0]            row;
  } add_tag_t;

  logic        direct_add, from_mul;
  logic        add_in_valid, add_sub, add_out_valid;
  logic [31:0] add_a, add_b, add_result;
  add_tag_t    add_tag_in, add_tag_out;
  fga_pkg::fp_status_t add_status;

  logic                fwd_valid;
  logic [BankBits-1:0] fwd_bank;
  logic [KBits-1:0]    fwd_q;
  assign fwd_valid = add_out_valid && add_tag_out.kind == KindAcc;
  assign fwd_bank  = bk(add_tag_out.bank);
  assign fwd_q     = add_tag_out.dst;

  // ---------------------------------------------------------------------------
  // Multiply
  // ---------------------------------------------------------------------------
  typedef struct packed {
    logic [1:0]            kind;
    logic [KBits-1:0]      q;
    logic                  present;
    logic [BankBits-1:0]   bank;
    logic [5:0]            row;
    logic [31:0]           y;    // LaneUpd: the old value, subtracted from after the multiply
  } mul_tag_t;

  logic        mul_in_valid, mul_out_valid;
  logic [31:0] mul_a, mul_b, mul_result;
  mul_tag_t    mul_tag_in, mul_tag_out;
  fga_pkg::fp_status_t mul_status;

  always_comb begin
    mul_in_valid       = op_valid_i && (op_i == fga_pkg::LaneDot || op_i == fga_pkg::LaneMul ||
                                        op_i == fga_pkg::LaneUpd);
    mul_a              = (op_i == fga_pkg::LaneUpd) ? t_q[bank] : a_i;
    // LaneMul: partial 0 of the bank (the reduction), forwarded in the cycle it lands.
    mul_b              = (op_i == fga_pkg::LaneUpd) ? a_i :
                         (op_i != fga_pkg::LaneMul) ? b_i :
                         (fwd_valid && fwd_bank == bank && fwd_q == KBits'(0)) ? add_result :
                         acc_q[{bank, KBits'(0)}];
    mul_tag_in.kind    = (op_i == fga_pkg::LaneDot) ? KindAcc :
                         (op_i == fga_pkg::LaneUpd) ? KindUpd : KindScale;
    mul_tag_in.q       = q_i;
    mul_tag_in.present = present_i || op_i != fga_pkg::LaneDot;
    mul_tag_in.bank    = bank;
    mul_tag_in.row     = row_i;
    mul_tag_in.y       = b_i;
  end

  fga_fp_mul #(
    .Depth   (fga_pkg::QR_MUL_LAT),
    .TagWidth(MulTagW)
  ) u_mul (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (mul_in_valid),
    .a_i        (mul_a),
    .b_i        (mul_b),
    .tag_i      (mul_tag_in),
    .out_valid_o(mul_out_valid),
    .result_o   (mul_result),
    .status_o   (mul_status),
    .tag_o      (mul_tag_out)
  );

  // ---------------------------------------------------------------------------
  // Add: fed by the multiply (LaneDot, LaneUpd) or directly (LaneTree)
  // ---------------------------------------------------------------------------
  always_comb begin
    direct_add = op_valid_i && op_i == fga_pkg::LaneTree;
    from_mul   = mul_out_valid && mul_tag_out.kind != KindScale;
    add_in_valid = direct_add || from_mul;
    add_tag_in.row    = mul_tag_out.row;
    if (from_mul) begin
      add_tag_in.kind = mul_tag_out.kind;
      add_tag_in.bank = bk(mul_tag_out.bank);
      add_tag_in.dst  = mul_tag_out.q;
      if (mul_tag_out.kind == KindUpd) begin
        add_a   = mul_tag_out.y;
        add_b   = mul_result;
        add_sub = 1'b1;
      end else begin
        add_a   = (fwd_valid && fwd_bank == bk(mul_tag_out.bank) && fwd_q == mul_tag_out.q) ?
                  add_result : acc_q[{bk(mul_tag_out.bank), mul_tag_out.q}];
        add_b   = mul_tag_out.present ? mul_result : fga_pkg::FP_NEG_ZERO;
        add_sub = 1'b0;
      end
    end else begin
      // LaneTree
      add_tag_in.kind = KindAcc;
      add_tag_in.bank = bank;
      add_tag_in.dst  = q_i;
      add_a           = (fwd_valid && fwd_bank == bank && fwd_q == qa_i) ?
                        add_result : acc_q[{bank, qa_i}];
      add_b           = (fwd_valid && fwd_bank == bank && fwd_q == qb_i) ?
                        add_result : acc_q[{bank, qb_i}];
      add_sub         = 1'b0;
    end
  end

  fga_fp_add #(
    .Depth   (fga_pkg::QR_ADD_LAT),
    .TagWidth(AddTagW)
  ) u_add (
    .clk_i      (clk_i),
    .rst_ni     (rst_ni),
    .en_i       (1'b1),
    .in_valid_i (add_in_valid),
    .a_i        (add_a),
    .b_i        (add_b),
    .sub_i      (add_sub),
    .tag_i      (add_tag_in),
    .out_valid_o(add_out_valid),
    .result_o   (add_result),
    .status_o   (add_status),
    .tag_o      (add_tag_out)
  );

  // ---------------------------------------------------------------------------
  // Results, partials, flags
  // ---------------------------------------------------------------------------
  logic mul_scale;
  assign mul_scale = mul_out_valid && mul_tag_out.kind == KindScale;
  assign wr_valid_o  = add_out_valid && add_tag_out.kind == KindUpd;
  assign wr_bank_o   = bk(add_tag_out.bank);
  assign wr_row_o    = add_tag_out.row;
  assign wr_data_o   = add_result;
  always_comb begin
    for (int b = 0; b < Banks; b++) acc0_o[b*32 +: 32] = acc_q[b*fga_pkg::QR_K];
  end
  assign flags_o     = flags_q;
  assign idle_o      = (inflight_q == 5'd0);

  always_comb begin
    flags_d = flags_q;
    for (int b = 0; b < Banks; b++) begin
      if (op_valid_i && op_i == fga_pkg::LaneInit && bank == BankBits'(b)) flags_d[b*5 +: 5] = '0;
      if (mul_out_valid && mul_tag_out.present && bk(mul_tag_out.bank) == BankBits'(b))
        flags_d[b*5 +: 5] = flags_d[b*5 +: 5] | mul_status;
      if (add_out_valid && bk(add_tag_out.bank) == BankBits'(b))
        flags_d[b*5 +: 5] = flags_d[b*5 +: 5] | add_status;
    end
    // An operation enters at the multiply or the add and leaves at res, wr or a partial.
    inflight_d = inflight_q + {4'd0, mul_in_valid || direct_add}
                            - {4'd0, mul_scale} - {4'd0, add_out_valid};
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      flags_q    <= '0;
      inflight_q <= '0;
    end else begin
      flags_q    <= flags_d;
      inflight_q <= inflight_d;
    end
  end

  // Wide datapath registers: not reset (the benches start them random).
  always_ff @(posedge clk_i) begin
    if (op_valid_i && op_i == fga_pkg::LaneInit) begin
      for (int i = 0; i < fga_pkg::QR_K; i++) acc_q[{bank, KBits'(i)}] <= fga_pkg::FP_NEG_ZERO;
    end
    if (add_out_valid && add_tag_out.kind == KindAcc)
      acc_q[{bk(add_tag_out.bank), add_tag_out.dst}] <= add_result;
    if (mul_scale) t_q[bk(mul_tag_out.bank)] <= mul_result;
  end

`ifndef YOSYS
  // The owners keep the two ways into the add apart.
  assert property (@(posedge clk_i) disable iff (!rst_ni) !(direct_add && from_mul));
  assert property (@(posedge clk_i) disable iff (!rst_ni)
                   !(op_valid_i && op_i == fga_pkg::LaneInit && add_out_valid &&
                     add_tag_out.kind == KindAcc && bk(add_tag_out.bank) == bank));
  assert property (@(posedge clk_i) disable iff (!rst_ni) inflight_q < 5'd24);
`endif

endmodule
