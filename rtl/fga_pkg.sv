// fga_pkg: shared types, constants and constant functions of fgacc.
package fga_pkg;

  // Package constants serve many modules and each uses a few of them.
  /* verilator lint_off UNUSEDPARAM */

  // ---------------------------------------------------------------------------
  // IEEE-754 binary32
  // ---------------------------------------------------------------------------
  // Every NaN result of every unit is this pattern (SPEC section 5).
  localparam logic [31:0] CANONICAL_NAN = 32'h7FC0_0000;

  // The five IEEE exception flags. MXCSR bit order differs; the benches map it.
  typedef struct packed {
    logic nv;  // invalid operation
    logic dz;  // divide by zero
    logic of;  // overflow
    logic uf;  // underflow: tiny after rounding and inexact
    logic nx;  // inexact
  } fp_status_t;

  // Widths of the package's structs, for fields of a module's own pipeline structs:
  // Yosys 0.23 cannot resolve a package type inside a module's struct typedef.
  localparam int unsigned FP_STATUS_BITS  = 5;
  localparam int unsigned ROUND_PREP_BITS = 36;

  // Class of an FP result, decided from the operands: fga_fp_round_pack uses the
  // rounded value only for ClsFinite (module structs hold it as logic [1:0]).
  typedef enum logic [1:0] {
    ClsFinite = 2'd0,
    ClsZero   = 2'd1,
    ClsInf    = 2'd2,
    ClsNan    = 2'd3
  } fp_class_e;

  // Width of the rounding stage's unbounded exponent: biased, two's complement.
  localparam int unsigned ROUND_EXP_BITS = 10;
  // Significand handed to rounding: leading one at bit 26, then 23 fraction bits,
  // then guard and two more bits; everything below goes into a separate sticky bit.
  localparam int unsigned ROUND_MAN_BITS = 27;

  // Rounding decided, not yet applied: what the first half of rounding hands the second.
  typedef struct packed {
    logic       sign;
    logic       overflow;   // out of range before rounding, or carried there by it
    logic [7:0] exp_field;  // 0 for a subnormal result
    logic [22:0] frac;      // kept fraction bits (hidden bit dropped)
    logic       round_up;   // add one ulp
    logic       inexact;
    logic       tiny;       // below 2^-126 after rounding to 24 bits, exponent unbounded
  } round_prep_t;

  // Mutant selects (benches only, `FGA_MUTANTS builds, plusarg +fga_mutant=N).
  localparam int unsigned MUT_NONE            = 0;
  localparam int unsigned MUT_ROUND_HALF_AWAY = 1;  // ties round away from zero
  localparam int unsigned MUT_TINY_BEFORE     = 2;  // tininess detected before rounding
  localparam int unsigned MUT_DROP_STICKY     = 3;  // the unit's sticky bit ignored
  localparam int unsigned MUT_SUBNORM_EXP     = 4;  // subnormal output shifted one too few
  localparam int unsigned MUT_COUNT           = 5;

  // Stage i (0-based) of a unit with NumCuts cut points holds a register when the
  // unit's depth covers it. Cuts are listed by priority: cut 0 is filled first.
  function automatic logic cut_present(input int unsigned depth, input int unsigned cut);
    cut_present = (cut < depth);
  endfunction

  /* verilator lint_on UNUSEDPARAM */

endpackage
