// fga_qr_bank: one column of every context of the QR engine's working blocks.
//
// 2^AddrBits words ({context, row}), one write port and six asynchronous read ports:
// ports 0 and 3 for the Update unit that owns the column (its issue pipes 0 and 1; port 3
// is tied off and removed with one pipe), port 1 shared by the Evaluate unit's lane 0,
// the forwarding copy and the output, port 2 for the Evaluate unit's lane 1, ports 4 and
// 5 for its lanes' reads of the next column (q_{k+1}). A LUT RAM
// on the FPGA; entries outside a block's pattern are never written and read as whatever
// is there (the readers mask them to +0).
module fga_qr_bank #(
  parameter int unsigned AddrBits = 8
) (
  input  logic                clk_i,
  input  logic                we_i,
  input  logic [AddrBits-1:0] waddr_i,
  input  logic [31:0]         wdata_i,
  input  logic [AddrBits-1:0] raddr0_i,
  output logic [31:0]         rdata0_o,
  input  logic [AddrBits-1:0] raddr1_i,
  output logic [31:0]         rdata1_o,
  input  logic [AddrBits-1:0] raddr2_i,
  output logic [31:0]         rdata2_o,
  input  logic [AddrBits-1:0] raddr3_i,
  output logic [31:0]         rdata3_o,
  input  logic [AddrBits-1:0] raddr4_i,
  output logic [31:0]         rdata4_o,
  input  logic [AddrBits-1:0] raddr5_i,
  output logic [31:0]         rdata5_o
);

  logic [31:0] mem_q [2**AddrBits];

  always_ff @(posedge clk_i) begin
    if (we_i) mem_q[waddr_i] <= wdata_i;
  end

  assign rdata0_o = mem_q[raddr0_i];
  assign rdata1_o = mem_q[raddr1_i];
  assign rdata2_o = mem_q[raddr2_i];
  assign rdata3_o = mem_q[raddr3_i];
  assign rdata4_o = mem_q[raddr4_i];
  assign rdata5_o = mem_q[raddr5_i];

endmodule
