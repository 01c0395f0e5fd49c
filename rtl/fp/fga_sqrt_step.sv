// fga_sqrt_step: one radix-2 SRT square-root iteration on a carry-save remainder.
//
// Fixed-point formats (FracBits fraction bits, FracBits = 25 in fga_fp_sqrt):
//   remainder  w, two's complement, 3 integer bits: w = (sum + carry) / 2^FracBits in [-4, 4)
//   root       S and S - 2^-Iter, unsigned, 1 integer bit: value = root / 2^FracBits
// Iteration Iter picks digit s in {-1, 0, 1} of weight 2^-(Iter+1) and computes
//   w' = 2w - s * (2S + s * 2^-(Iter+1)),   S' = S + s * 2^-(Iter+1).
// The digit comes from the remainder estimate: sum and carry truncated to 1 fraction bit
// and added (error below 1): s = 1 if the estimate >= 0, 0 if it is -1/2, else -1.
// s = 0 then has 2w in [-1, 1), inside its range [-2S, 2S] because S >= 1/2 (and S > 1/2
// whenever w < 0).
// With the radicand in [1/4, 1) and S0 = 1 this keeps |w| < 2S + 2^-Iter, so S' stays
// within 2^-(Iter+1) of the root. The root and root - ulp are both kept (on-the-fly
// conversion), so the signed digits never need a carry-propagate addition.
module fga_sqrt_step #(
  parameter int unsigned Iter      = 0,
  parameter int unsigned FracBits  = 25,
  localparam int unsigned RemWidth  = FracBits + 3,
  localparam int unsigned RootWidth = FracBits + 1
) (
  input  logic [RemWidth-1:0]  rem_sum_i,
  input  logic [RemWidth-1:0]  rem_carry_i,
  input  logic [RootWidth-1:0] root_i,     // S, a multiple of 2^-Iter
  input  logic [RootWidth-1:0] root_m1_i,  // S - 2^-Iter
  output logic [RemWidth-1:0]  rem_sum_o,
  output logic [RemWidth-1:0]  rem_carry_o,
  output logic [RootWidth-1:0] root_o,
  output logic [RootWidth-1:0] root_m1_o
);

  if (Iter >= FracBits) begin : g_iter_check
    $error("fga_sqrt_step Iter %0d out of range 0..%0d", Iter, FracBits - 1);
  end

  // Bit of the new digit in root units; in the remainder 2S sits one bit higher.
  localparam int unsigned DigitBit = FracBits - 1 - Iter;
  localparam logic [RootWidth-1:0] DIGIT = RootWidth'(1) << DigitBit;
  // -(2S + 2^-(Iter+1)) and 2(S - 2^-Iter) + 3 * 2^-(Iter+1) share their two lowest set
  // bits (at the digit and one above) and have only zeros below.
  localparam logic [RemWidth-1:0] LOW_ONES  = RemWidth'(3) << DigitBit;
  localparam logic [RemWidth-1:0] HIGH_MASK = {RemWidth{1'b1}} << (DigitBit + 2);

  logic [3:0]          est_sum, est_carry;
  logic                est_cy, est_neg, est_minus_half;
  logic                sel_pos, sel_neg;
  logic [RemWidth-1:0] two_root, two_root_m1;
  logic [RemWidth-1:0] term, sum2, carry2;
  logic [RemWidth-1:0] maj;
  logic                unused_maj;

  always_comb begin
    // -------------------------------------------------------------------------
    // Digit selection from the top 4 bits of sum and carry
    // -------------------------------------------------------------------------
    // Written as gates, not '+': a carry chain would cost two levels of CARRY4.
    est_sum   = rem_sum_i[RemWidth-1 -: 4];
    est_carry = rem_carry_i[RemWidth-1 -: 4];
    est_cy    = 1'b0;
    for (int i = 0; i < 3; i++) begin
      est_cy = (est_sum[i] & est_carry[i]) | (est_cy & (est_sum[i] ^ est_carry[i]));
    end
    est_neg = est_sum[3] ^ est_carry[3] ^ est_cy;
    // The sum is all ones (-1/2) exactly when the two halves are complements.
    est_minus_half = &(est_sum ^ est_carry);

    sel_pos = !est_neg;
    sel_neg = est_neg && !est_minus_half;

    // -------------------------------------------------------------------------
    // Carry-save update: w' = 2w + term
    // -------------------------------------------------------------------------
    two_root    = {1'b0, root_i, 1'b0};
    two_root_m1 = {1'b0, root_m1_i, 1'b0};
    term        = '0;
    if (sel_pos) term = (~two_root & HIGH_MASK) | LOW_ONES;
    if (sel_neg) term = (two_root_m1 & HIGH_MASK) | LOW_ONES;

    sum2        = {rem_sum_i[RemWidth-2:0], 1'b0};
    carry2      = {rem_carry_i[RemWidth-2:0], 1'b0};
    rem_sum_o   = sum2 ^ carry2 ^ term;
    maj         = (sum2 & carry2) | (sum2 & term) | (carry2 & term);
    rem_carry_o = {maj[RemWidth-2:0], 1'b0};

    // -------------------------------------------------------------------------
    // On-the-fly root conversion
    // -------------------------------------------------------------------------
    if (sel_pos) begin
      root_o    = root_i | DIGIT;
      root_m1_o = root_i;
    end else if (sel_neg) begin
      root_o    = root_m1_i | DIGIT;
      root_m1_o = root_m1_i;
    end else begin
      root_o    = root_i;
      root_m1_o = root_m1_i | DIGIT;
    end
  end

  // The carry out of the top bit is the modular overflow of the remainder word.
  assign unused_maj = maj[RemWidth-1];

endmodule
