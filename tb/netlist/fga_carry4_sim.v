// Simulation model of the Xilinx 7-series CARRY4 for Verilator runs of synth_xilinx
// netlists. It replaces the model in Yosys's xilinx/cells_sim.v, whose carries are
// bits of the CO output vector that feed one another: Verilator 5.006 evaluates such
// a self-feeding vector in the wrong order and gives wrong sums (the divider's xc7
// netlist failed through it). Here each carry is its own net.
module CARRY4 (
  output [3:0] CO,
  output [3:0] O,
  input        CI,
  input        CYINIT,
  input  [3:0] DI,
  input  [3:0] S
);
  wire c_in = CI | CYINIT;
  wire c0 = S[0] ? c_in : DI[0];
  wire c1 = S[1] ? c0 : DI[1];
  wire c2 = S[2] ? c1 : DI[2];
  wire c3 = S[3] ? c2 : DI[3];

  assign CO = {c3, c2, c1, c0};
  assign O  = S ^ {c2, c1, c0, c_in};
endmodule
