// fga_fp_round_pack: second half of binary32 rounding: add the ulp, pack, overflow.
// The fraction increment carries into the exponent field, which turns the largest
// subnormal into the smallest normal and 1.11..1 * 2^e into 2^(e+1) for free.
module fga_fp_round_pack (
  input  fga_pkg::round_prep_t prep_i,
  output logic [31:0]          result_o,
  output fga_pkg::fp_status_t  status_o
);

  logic [30:0] magnitude;
  logic        overflow;

  always_comb begin
    magnitude = {prep_i.exp_field, prep_i.frac} + {30'd0, prep_i.round_up};
    overflow  = prep_i.overflow || (magnitude[30:23] == 8'hFF);

    result_o = {prep_i.sign, magnitude};
    if (overflow) result_o = {prep_i.sign, 8'hFF, 23'd0};  // nearest even: to infinity

    status_o    = '0;
    status_o.of = overflow;
    status_o.uf = prep_i.tiny & prep_i.inexact & !overflow;
    status_o.nx = prep_i.inexact | overflow;
  end

endmodule
