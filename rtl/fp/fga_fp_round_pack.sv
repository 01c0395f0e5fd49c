// fga_fp_round_pack: second half of binary32 rounding: add the ulp, pack, flags.
// The fraction increment carries into the exponent field, which turns the largest
// subnormal into the smallest normal and 1.11..1 * 2^e into 2^(e+1) for free.
// The increment is written as prefix ANDs (bit i flips when every bit below is one)
// rather than `+`, so that it maps to a LUT tree instead of an 8-deep CARRY4 chain;
// overflow comes decided from fga_fp_round_prep.
// It also puts the special results over the rounded one, the same way for every unit:
// a zero or an infinity of sign_i, or the canonical NaN, with the unit's own flags.
module fga_fp_round_pack (
  input  fga_pkg::round_prep_t prep_i,
  input  logic [1:0]           cls_i,      // fga_pkg::fp_class_e
  input  logic                 sign_i,     // sign of a zero or infinite result
  input  fga_pkg::fp_status_t  special_i,  // flags of a zero, infinite or NaN result
  output logic [31:0]          result_o,
  output fga_pkg::fp_status_t  status_o
);

  logic [30:0] unrounded;
  logic [30:0] magnitude;

  always_comb begin
    unrounded = {prep_i.exp_field, prep_i.frac};
    for (int unsigned i = 0; i < 31; i++) begin
      magnitude[i] = unrounded[i] ^ (prep_i.round_up & ((unrounded & ((31'd1 << i) - 31'd1))
                                                        == ((31'd1 << i) - 31'd1)));
    end

    result_o = {prep_i.sign, magnitude};
    if (prep_i.overflow) result_o = {prep_i.sign, 8'hFF, 23'd0};  // nearest even: infinity

    status_o    = '0;
    status_o.of = prep_i.overflow;
    status_o.uf = prep_i.tiny & prep_i.inexact & !prep_i.overflow;
    status_o.nx = prep_i.inexact | prep_i.overflow;

    unique case (cls_i)
      fga_pkg::ClsZero: begin
        result_o = {sign_i, 31'd0};
        status_o = special_i;
      end
      fga_pkg::ClsInf: begin
        result_o = {sign_i, 8'hFF, 23'd0};
        status_o = special_i;
      end
      fga_pkg::ClsNan: begin
        result_o = fga_pkg::CANONICAL_NAN;
        status_o = special_i;
      end
      default: ;
    endcase
  end

endmodule
