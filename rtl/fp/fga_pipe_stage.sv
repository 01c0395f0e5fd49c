// fga_pipe_stage: one optional register stage of an FP pipeline.
// With Present = 0 it is a wire, so a unit's depth parameter decides which of its
// cut points hold registers. The pipeline advances only while en_i is high.
module fga_pipe_stage #(
  parameter int unsigned Width   = 1,
  parameter bit          Present = 1'b1
) (
  input  logic             clk_i,
  input  logic             rst_ni,
  input  logic             en_i,
  input  logic             valid_i,
  input  logic [Width-1:0] data_i,
  output logic             valid_o,
  output logic [Width-1:0] data_o
);

  if (Present) begin : g_reg
    logic             valid_d, valid_q;
    logic [Width-1:0] data_d, data_q;

    always_comb begin
      valid_d = valid_q;
      data_d  = data_q;
      if (en_i) begin
        valid_d = valid_i;
        data_d  = data_i;
      end
    end

    // Only valid is reset; the datapath needs none (checked with random reset values).
    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) valid_q <= 1'b0;
      else         valid_q <= valid_d;
    end

    always_ff @(posedge clk_i) begin
      data_q <= data_d;
    end

    assign valid_o = valid_q;
    assign data_o  = data_q;
  end else begin : g_wire
    logic unused_en;
    assign unused_en = en_i ^ clk_i ^ rst_ni;
    assign valid_o   = valid_i;
    assign data_o    = data_i;
  end

endmodule
