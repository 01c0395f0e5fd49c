// fga_top: the accelerator (docs/architecture.md "Chain solver"): the serial chain
// solver behind AXI4-Stream in and out, with the AXI4-Lite register file
// (fga_axil_regs, map in docs/registers.md). A write of 1 to CTRL.start arms the core
// for one problem; keyframe count, mode and lambda come from the stream header alone.
module fga_top #(
  parameter int unsigned MaxKeyframes = 64,
  parameter int unsigned MemWords     = 32768,
  parameter int unsigned NU           = 3,
  parameter int unsigned Lanes        = 8,
  parameter int unsigned Contexts     = 2,
  parameter int unsigned Groups       = 1
) (
  input  logic        clk_i,
  input  logic        rst_ni,
  // Problem stream (AXI4-Stream slave).
  input  logic        s_axis_tvalid_i,
  output logic        s_axis_tready_o,
  input  logic [31:0] s_axis_tdata_i,
  input  logic        s_axis_tlast_i,
  // Result stream (AXI4-Stream master).
  output logic        m_axis_tvalid_o,
  input  logic        m_axis_tready_i,
  output logic [31:0] m_axis_tdata_o,
  output logic        m_axis_tlast_o,
  // Registers (AXI4-Lite slave).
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
  output logic        irq_o            // the done pulse, for an interrupt controller
);

  localparam logic [31:0] SupportedModes = 32'h1;  // serial only

  logic        start, busy, done;
  logic [31:0] status_word, keyframes, mode, lambda, mem_words;
  logic [31:0] cyc_load, cyc_elim, cyc_bsub, cyc_total;

  fga_chain #(
    .MaxKeyframes  (MaxKeyframes),
    .MemWords      (MemWords),
    .SupportedModes(SupportedModes),
    .NU            (NU),
    .Lanes         (Lanes),
    .Contexts      (Contexts),
    .Groups        (Groups)
  ) u_chain (
    .clk_i        (clk_i),
    .rst_ni       (rst_ni),
    .start_i      (start),
    .in_valid_i   (s_axis_tvalid_i),
    .in_ready_o   (s_axis_tready_o),
    .in_data_i    (s_axis_tdata_i),
    .in_last_i    (s_axis_tlast_i),
    .out_valid_o  (m_axis_tvalid_o),
    .out_ready_i  (m_axis_tready_i),
    .out_data_o   (m_axis_tdata_o),
    .out_last_o   (m_axis_tlast_o),
    .busy_o       (busy),
    .done_o       (done),
    .status_word_o(status_word),
    .keyframes_o  (keyframes),
    .mode_o       (mode),
    .lambda_o     (lambda),
    .mem_words_o  (mem_words),
    .cyc_load_o   (cyc_load),
    .cyc_elim_o   (cyc_elim),
    .cyc_bsub_o   (cyc_bsub),
    .cyc_total_o  (cyc_total)
  );

  fga_axil_regs #(
    .SupportedModes(SupportedModes)
  ) u_regs (
    .clk_i        (clk_i),
    .rst_ni       (rst_ni),
    .s_awvalid_i  (s_awvalid_i),
    .s_awready_o  (s_awready_o),
    .s_awaddr_i   (s_awaddr_i),
    .s_wvalid_i   (s_wvalid_i),
    .s_wready_o   (s_wready_o),
    .s_wdata_i    (s_wdata_i),
    .s_wstrb_i    (s_wstrb_i),
    .s_bvalid_o   (s_bvalid_o),
    .s_bready_i   (s_bready_i),
    .s_bresp_o    (s_bresp_o),
    .s_arvalid_i  (s_arvalid_i),
    .s_arready_o  (s_arready_o),
    .s_araddr_i   (s_araddr_i),
    .s_rvalid_o   (s_rvalid_o),
    .s_rready_i   (s_rready_i),
    .s_rdata_o    (s_rdata_o),
    .s_rresp_o    (s_rresp_o),
    .start_o      (start),
    .busy_i       (busy),
    .done_i       (done),
    .status_word_i(status_word),
    .keyframes_i  (keyframes),
    .mode_i       (mode),
    .lambda_i     (lambda),
    .cyc_load_i   (cyc_load),
    .cyc_elim_i   (cyc_elim),
    .cyc_bsub_i   (cyc_bsub),
    .cyc_total_i  (cyc_total),
    .mem_words_i  (mem_words)
  );

  assign irq_o = done;

endmodule
