// fga_fp_round_prep: first half of IEEE-754 binary32 rounding (nearest even).
//
// Takes an exact-enough non-zero finite result, (-1)^sign * 2^(exp-127) * mant/2^26
// with mant's leading one at bit 26, plus a sticky bit for everything below mant[0].
// Decides the rounding (shifting subnormal results right first) without applying it;
// fga_fp_round_pack adds the ulp and packs. Split in two so that a unit can put a
// register between the shifter and the 31-bit increment.
//
// Tininess is detected after rounding, as x86 SSE does: the result rounded to 24
// significant bits with an unbounded exponent is below 2^-126.
module fga_fp_round_prep (
  input  logic                                         sign_i,
  input  logic signed [fga_pkg::ROUND_EXP_BITS-1:0]    exp_i,
  input  logic        [fga_pkg::ROUND_MAN_BITS-1:0]    mant_i,
  input  logic                                         sticky_i,
  output fga_pkg::round_prep_t                         prep_o
);

`ifdef FGA_MUTANTS
  // Bench-only fault injection: one build serves the plain and the mutant runs.
  int unsigned mutant;
  initial begin
    if (!$value$plusargs("fga_mutant=%d", mutant)) mutant = fga_pkg::MUT_NONE;
  end
`endif

  localparam int unsigned MW = fga_pkg::ROUND_MAN_BITS;

  if ($bits(prep_o) != fga_pkg::ROUND_PREP_BITS) begin : g_width_check
    $error("fga_pkg::ROUND_PREP_BITS does not match round_prep_t");
  end

  logic        subnormal;
  logic [4:0]  shamt;
  logic [MW-1:0] shifted;
  logic [MW-1:0] mant_rev;
  logic [4:0]  trailing;  // trailing zeros of mant_i (31 when it is zero)
  logic        lost;
  logic        sticky_in;
  logic        guard, rest, lsb;
  logic        tiny_norm;
  logic        unused_hidden;  // the kept hidden bit is implied by exp_field

  assign unused_hidden = shifted[MW-1];

  // Bits shifted out are non-zero exactly when the shift exceeds the trailing zeros:
  // a trailing-zero count is cheaper than masking and OR-ing 27 bits.
  always_comb begin
    for (int unsigned i = 0; i < MW; i++) mant_rev[i] = mant_i[MW-1-i];
  end

  /* verilator lint_off PINCONNECTEMPTY */
  fga_lzc #(.Width(MW)) u_tzc (.in_i(mant_rev), .cnt_o(trailing), .empty_o());
  /* verilator lint_on PINCONNECTEMPTY */

  always_comb begin
    sticky_in = sticky_i;
`ifdef FGA_MUTANTS
    if (mutant == fga_pkg::MUT_DROP_STICKY) sticky_in = 1'b0;
`endif

    // ---------------------------------------------------------------------------
    // Subnormal results: shift right by 1 - exp, collecting what falls off
    // ---------------------------------------------------------------------------
    subnormal = (exp_i <= 0);
    shamt     = 5'd0;
    if (subnormal) begin
      // 1 - exp is at least 1; 28 or more pushes every bit into sticky.
      if (exp_i < -10'sd26) shamt = 5'd28;
      else                  shamt = 5'(10'sd1 - exp_i);
`ifdef FGA_MUTANTS
      if (mutant == fga_pkg::MUT_SUBNORM_EXP && shamt != 5'd28) shamt = shamt - 5'd1;
`endif
    end
    shifted = (shamt >= 5'd27) ? '0 : (mant_i >> shamt);
    lost    = (shamt > trailing);  // a zero mant_i has trailing = 31 > every shamt

    // ---------------------------------------------------------------------------
    // Round to nearest, ties to even
    // ---------------------------------------------------------------------------
    lsb   = shifted[3];
    guard = shifted[2];
    rest  = |shifted[1:0] | lost | sticky_in;

    prep_o.sign      = sign_i;
    // Overflow is known before the increment: 254 with an all-ones fraction that rounds
    // up carries to 255. The pack stage then needs no compare after its carry.
    prep_o.overflow  = (exp_i >= 10'sd255);
    prep_o.exp_field = subnormal ? 8'd0 : exp_i[7:0];
    prep_o.frac      = shifted[25:3];
    prep_o.round_up  = guard & (rest | lsb);
    prep_o.inexact   = guard | rest;
`ifdef FGA_MUTANTS
    if (mutant == fga_pkg::MUT_ROUND_HALF_AWAY) prep_o.round_up = guard;
`endif
    if (exp_i == 10'sd254 && (&shifted[25:3]) && prep_o.round_up) prep_o.overflow = 1'b1;

    // Tiny after rounding: exp 0 escapes only when the 24-bit rounding carries to
    // 2^-126 (all 24 kept bits one and the guard bit set; lsb is one then).
    tiny_norm   = (&mant_i[26:3]) & mant_i[2];
    prep_o.tiny = (exp_i < 0) || ((exp_i == 0) && !tiny_norm);
`ifdef FGA_MUTANTS
    if (mutant == fga_pkg::MUT_TINY_BEFORE) prep_o.tiny = subnormal;
`endif
  end

endmodule
