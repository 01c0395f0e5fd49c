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
  // QR engine mutants (rtl/qr/).
  localparam int unsigned MUT_QR_SWAP_PAIR    = 20;  // tree with partials 1 and 2 exchanged
  localparam int unsigned MUT_QR_LATE         = 21;  // pivot evaluated before its last update
  localparam int unsigned MUT_QR_TAG          = 22;  // output header carries another context's tag
  localparam int unsigned MUT_QR_EARLY_ROW    = 23;  // pivot row's term before v_0 is published
  localparam int unsigned MUT_QR_GUARD        = 24;  // down-dating's guard without its lower bound
  localparam int unsigned MUT_QR_VLANE        = 25;  // a unit reads v from the other lane's buffer
  localparam int unsigned MUT_QR_PRED_LAG     = 26;  // an early job reads a row a cycle before it lands
  localparam int unsigned MUT_QR_LANE_RUN     = 27;  // the Evaluate lane sequence runs on across problems
  // Chain solver mutants (rtl/mem/, rtl/bsub/, rtl/top/).
  localparam int unsigned MUT_BSUB_ORDER      = 30;  // back substitution: T part in increasing c
  localparam int unsigned MUT_BSUB_STALE      = 31;  // back substitution: T part uses +0 for delta_{j+1}
  localparam int unsigned MUT_ASM_ROW         = 32;  // assembly: two factor rows swapped
  localparam int unsigned MUT_TAU_EARLY       = 33;  // forwarded tau row's pivot before the row is in

  // ---------------------------------------------------------------------------
  // QR engine
  // ---------------------------------------------------------------------------
  // Reduction width K of every dot product and sum of squares (docs/arithmetic-order.md):
  // 2, 4 or 8. K = 4 is the least at which a row a cycle never waits for its partial (a
  // D-phase term may follow the one before on its partial QR_ADD_LAT cycles later) and
  // gives a two-level tree.
  localparam int unsigned QR_K         = 4;
  // Norm down-dating (docs/arithmetic-order.md, "Norm down-dating"): column k's sum of
  // squares from the sum q_k formed before reflection k - 1, guarded (shift G below). The
  // model's acceleratorOrder() and the benches' qrEngineOrder() follow this switch.
  localparam bit          QR_DOWNDATE  = 1'b1;
  localparam int unsigned QR_GUARD_SHIFT = 1;  // kDowndateGuardShift
  // The early pivot job (docs/architecture.md): reflection k's job holding column k + 1
  // starts before the announcement and reads each row once reflection k - 1's write of it
  // and the v row have landed. A schedule only: every result word is the same.
  localparam bit          QR_EARLY_PIVOT = 1'b1;
  // An Update unit's free thread takes the early pivot job before a job of another
  // reflection that holds no pivot (the other block's, in the chain).
  localparam bit          QR_EARLY_FIRST = 1'b1;
  // The Evaluate unit's reads of column k + 1 for q_{k+1} go row by row behind the
  // landing writes of reflection k - 1's job there, not after that job's end.
  localparam bit          QR_EARLY_Q     = 1'b1;
  // Issue pipes per Update unit (docs/architecture.md, "Two issue pipes"): 1, its two
  // job threads take turns on one multiply-add per lane; 2, each thread has its own
  // (its own lanes, bank read port and v-buffer read port), so both issue every cycle.
  localparam int unsigned QR_PIPES       = 2;
  // Early jobs for every reflection (docs/architecture.md, "Two issue pipes"): a unit's
  // job of reflection k without the pivot column may also be given while its other thread
  // still applies reflection k - 1 to those columns, and reads each row behind it.
  localparam bit          QR_EARLY_ALL   = 1'b1;
  localparam int unsigned QR_KBITS     = $clog2(QR_K);  // partial index width
  localparam int unsigned QR_ROW_BITS  = 6;   // row index; MaxRows <= 64
  localparam int unsigned QR_COL_BITS  = 6;   // column index and count; MaxCols <= 32
  localparam logic [31:0] FP_NEG_ZERO  = 32'h8000_0000;  // x + (-0) = x for every x, no flag
  localparam logic [31:0] FP_POS_ZERO  = 32'h0000_0000;
  localparam logic [31:0] FP_ONE       = 32'h3F80_0000;
  // Latencies the engine's schedules are built on: the units' default Depths, SPEC section 8's
  // "typical" 3 / 4 / 12 / 12 (a QR column step crosses 5 multiplies and 10 adds).
  localparam int unsigned QR_MUL_LAT   = 3;
  localparam int unsigned QR_ADD_LAT   = 4;
  localparam int unsigned QR_SQRT_LAT  = 12;
  localparam int unsigned QR_DIV_LAT   = 12;

  // ---------------------------------------------------------------------------
  // Chain solver (docs/architecture.md "Chain solver")
  // ---------------------------------------------------------------------------
  localparam int unsigned CHAIN_N      = 15;   // state dimension: [dtheta dp dv dba dbg]
  // Bayes-net memory: words per keyframe (R upper rows, T rows, d), docs/architecture.md.
  localparam int unsigned BN_STRIDE    = 360;

  // Lane operations (fga_qr_lane).
  typedef enum logic [2:0] {
    LaneNop  = 3'd0,
    LaneInit = 3'd1,  // every partial := -0 (absent)
    LaneDot  = 3'd2,  // partial[q] += present ? a * b : -0
    LaneTree = 3'd3,  // partial[dst] := partial[qa] + partial[qb]
    LaneMul  = 3'd4,  // the scale t := a * b
    LaneUpd  = 3'd6   // write row: b - t * a (t: the lane's scale register)
  } lane_op_e;

  // Step 0 .. QR_K - 2 of the reduction tree (docs/arithmetic-order.md): {a, b} for
  // P_a := P_a + P_b, level by level, neighbours first: for K = 4 (0,1) (2,3) (0,2); for
  // K = 8 (0,1) (2,3) (4,5) (6,7) (0,2) (4,6) (0,4). With swap (the mutant
  // MUT_QR_SWAP_PAIR) partials 1 and 2 trade places in every pair.
  function automatic logic [2*QR_KBITS-1:0] tree_step(input logic [2:0] step, input logic swap);
    logic [QR_KBITS-1:0] a, b;
    logic [31:0] i, first;
    a     = '0;
    b     = '0;
    first = 32'd0;
    for (int l = 0; l < QR_KBITS; l++) begin
      // Level l: QR_K >> (l + 1) adds; its add i is (i << (l + 1), (i << (l + 1)) + (1 << l)).
      i = 32'(step) - first;
      if (32'(step) >= first && i < 32'(QR_K >> (l + 1))) begin
        a = QR_KBITS'(i << (l + 1));
        b = QR_KBITS'((i << (l + 1)) + (32'd1 << l));
      end
      first = first + 32'(QR_K >> (l + 1));
    end
    if (swap) begin
      if (a == QR_KBITS'(1)) a = QR_KBITS'(2); else if (a == QR_KBITS'(2)) a = QR_KBITS'(1);
      if (b == QR_KBITS'(1)) b = QR_KBITS'(2); else if (b == QR_KBITS'(2)) b = QR_KBITS'(1);
    end
    tree_step = {a, b};
  endfunction

  // Position of the lowest set bit of a row mask (all zeros: 63). A balanced
  // tree of 2:1 selections, six levels for 64 rows.
  // The top bit of the last level only matters when the mask is empty.
  /* verilator lint_off UNUSEDSIGNAL */
  function automatic logic [5:0] lowest_set64(input logic [63:0] m);
    logic [31:0] l1;
    logic [15:0] l2;
    logic [7:0]  l3;
    logic [3:0]  l4;
    logic [5:0]  pos;
    pos[5] = (m[31:0] == 32'd0);
    l1     = pos[5] ? m[63:32] : m[31:0];
    pos[4] = (l1[15:0] == 16'd0);
    l2     = pos[4] ? l1[31:16] : l1[15:0];
    pos[3] = (l2[7:0] == 8'd0);
    l3     = pos[3] ? l2[15:8] : l2[7:0];
    pos[2] = (l3[3:0] == 4'd0);
    l4     = pos[2] ? l3[7:4] : l3[3:0];
    pos[1] = (l4[1:0] == 2'd0);
    pos[0] = pos[1] ? ~l4[2] : ~l4[0];
    lowest_set64 = pos;
  endfunction
  /* verilator lint_on UNUSEDSIGNAL */

  // ---------------------------------------------------------------------------
  // Record types of the input stream (docs/stream-format.md): value words, the rows
  // that carry a column, and where a value sits in the record. Column fc: 0..14 on
  // x_var, 15..29 on x_var+1, REC_RHS for b. A tau is laid out as a linear prior.
  // ---------------------------------------------------------------------------
  localparam logic [2:0] REC_PRIOR   = 3'd1;
  localparam logic [2:0] REC_GPS     = 3'd2;
  localparam logic [2:0] REC_LIDAR   = 3'd3;
  localparam logic [2:0] REC_IMU     = 3'd4;
  localparam logic [2:0] REC_BIAS    = 3'd5;
  localparam logic [2:0] REC_DAMPING = 3'd6;
  localparam logic [2:0] REC_LINEAR  = 3'd7;
  localparam logic [4:0] REC_RHS     = 5'd31;

  // Rows a record type must have (0: a linear prior, 1..15 free).
  function automatic logic [4:0] rec_fixed_rows(input logic [2:0] rtype);
    unique case (rtype)
      REC_PRIOR, REC_DAMPING: rec_fixed_rows = 5'd15;
      REC_GPS:                rec_fixed_rows = 5'd3;
      REC_LIDAR, REC_BIAS:    rec_fixed_rows = 5'd6;
      REC_IMU:                rec_fixed_rows = 5'd9;
      default:                rec_fixed_rows = 5'd0;
    endcase
  endfunction

  function automatic logic rec_binary(input logic [2:0] rtype);
    rec_binary = (rtype == REC_LIDAR) || (rtype == REC_IMU) || (rtype == REC_BIAS);
  endfunction

  // Start of row r of a trapezoid whose row r holds columns r..14 and b: 16r - r(r-1)/2.
  function automatic logic [8:0] trap_row(input logic [3:0] r);
    logic [8:0] rr;
    rr       = {5'd0, r};
    trap_row = 9'((rr << 4) - ((rr * (rr - 9'd1)) >> 1));
  endfunction

  // Value words of a record (its header word not counted).
  function automatic logic [8:0] rec_payload(input logic [2:0] rtype, input logic [4:0] rows);
    unique case (rtype)
      REC_PRIOR:   rec_payload = 9'd96;
      REC_GPS:     rec_payload = 9'd12;
      REC_LIDAR:   rec_payload = 9'd78;
      REC_IMU:     rec_payload = 9'd225;
      REC_BIAS:    rec_payload = 9'd18;
      REC_DAMPING: rec_payload = 9'd15;
      default:     rec_payload = (rows >= 5'd15) ? 9'd135 : trap_row(rows[3:0]);
    endcase
  endfunction

  // The rows (bit r) of a record of `rows` rows that carry column fc.
  // upto / have are 16 bits so that fc = 14 and rows = 15 shift in range; bit 15 unused.
  /* verilator lint_off UNUSEDSIGNAL */
  function automatic logic [14:0] rec_col_mask(input logic [2:0] rtype, input logic [4:0] rows,
                                               input logic [4:0] fc);
    logic        rhs;
    logic [15:0] upto;  // rows 0..fc
    logic [15:0] have;  // rows 0..rows-1
    rhs  = (fc == REC_RHS);
    upto = (16'd1 << (fc + 5'd1)) - 16'd1;
    have = (16'd1 << rows) - 16'd1;
    rec_col_mask = 15'd0;
    unique case (rtype)
      REC_PRIOR: begin
        if (rhs) rec_col_mask = 15'h7FFF;
        else if (fc < 5'd6) rec_col_mask = 15'h003F;
        else if (fc < 5'd9) rec_col_mask = 15'h01C0;
        else if (fc < 5'd15) rec_col_mask = 15'h7E00;
      end
      REC_GPS:   if (rhs || (fc >= 5'd3 && fc < 5'd6)) rec_col_mask = 15'h0007;
      REC_LIDAR: if (rhs || fc < 5'd6 || (fc >= 5'd15 && fc < 5'd21)) rec_col_mask = 15'h003F;
      REC_IMU:   if (rhs || fc < 5'd24) rec_col_mask = 15'h01FF;
      REC_BIAS: begin
        if (rhs) rec_col_mask = 15'h003F;
        else if (fc >= 5'd9 && fc < 5'd15) rec_col_mask = 15'd1 << (fc - 5'd9);
        else if (fc >= 5'd24 && fc < 5'd30) rec_col_mask = 15'd1 << (fc - 5'd24);
      end
      REC_DAMPING: if (!rhs && fc < 5'd15) rec_col_mask = 15'd1 << fc;
      REC_LINEAR: begin
        if (rhs) rec_col_mask = have[14:0];
        else if (fc < 5'd15) rec_col_mask = upto[14:0] & have[14:0];
      end
      default: rec_col_mask = 15'd0;
    endcase
  endfunction
  /* verilator lint_on UNUSEDSIGNAL */

  // Where the value of (row r, column fc) sits in a record's payload (fc in the mask).
  function automatic logic [8:0] rec_offset(input logic [2:0] rtype, input logic [3:0] r,
                                            input logic [4:0] fc);
    logic       rhs;
    logic [8:0] rr;
    logic [8:0] cc;
    rhs = (fc == REC_RHS);
    rr  = {5'd0, r};
    cc  = {4'd0, fc};
    unique case (rtype)
      REC_PRIOR: begin
        if (r < 4'd6)      rec_offset = 9'(rr * 9'd7 + (rhs ? 9'd6 : cc));
        else if (r < 4'd9) rec_offset = 9'(9'd42 + (rr - 9'd6) * 9'd4 + (rhs ? 9'd3 : cc - 9'd6));
        else               rec_offset = 9'(9'd54 + (rr - 9'd9) * 9'd7 + (rhs ? 9'd6 : cc - 9'd9));
      end
      REC_GPS:     rec_offset = 9'(rr * 9'd4 + (rhs ? 9'd3 : cc - 9'd3));
      REC_LIDAR:   rec_offset = 9'(rr * 9'd13 + (rhs ? 9'd12 : (cc < 9'd6 ? cc : cc - 9'd9)));
      REC_IMU:     rec_offset = 9'(rr * 9'd25 + (rhs ? 9'd24 : cc));
      REC_BIAS:    rec_offset = 9'(rr * 9'd3 + (rhs ? 9'd2 : (cc < 9'd15 ? 9'd0 : 9'd1)));
      REC_DAMPING: rec_offset = rr;
      default:     rec_offset = 9'(trap_row(r) + (rhs ? 9'd15 : cc) - rr);
    endcase
  endfunction

  // Stage i (0-based) of a unit with NumCuts cut points holds a register when the
  // unit's depth covers it. Cuts are listed by priority: cut 0 is filled first.
  function automatic logic cut_present(input int unsigned depth, input int unsigned cut);
    cut_present = (cut < depth);
  endfunction

  /* verilator lint_on UNUSEDPARAM */

endpackage
