#pragma once
// Simulation control shared by the RTL benches: owns the Verilator context, the
// model, the clock, the reset and FST tracing. Arguments reach Verilator before the
// model is built: random initial values in every unreset register (randReset(2)),
// seeded per run; +fga_mutant=N selects a mutant in
// benches built with FGA_MUTANTS.
//
//   RtlSim<Vtop> sim(seed, traceFile);        // traceFile "": no waveform
//   sim.reset([](Vtop& t) { t.in_valid_i = 0; });
//   sim.evalLow(); ...drive inputs...; sim.edge();

#include <verilated.h>
#include <verilated_fst_c.h>

#include "tb_options.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fga::tb {

template <class Model>
class RtlSim {
 public:
  RtlSim(std::uint64_t seed, const std::string& traceFile, unsigned mutant = 0)
      : ctx_(std::make_unique<VerilatedContext>()) {
    ctx_->randReset(2);
    ctx_->randSeed(static_cast<int>(seed % 0x7FFFFFFF + 1));
    // randReset(2) does what +verilator+rand+reset+2 would; the plusarg itself fails
    // Verilator 5.006's parser when a second model is built in the same process.
    args_ = {"fga_bench", "+fga_mutant=" + std::to_string(mutant)};
    if (tbOptions().phase_log) args_.push_back("+fga_phase_log");
    std::vector<const char*> argv;
    for (const auto& a : args_) argv.push_back(a.c_str());
    ctx_->commandArgs(static_cast<int>(argv.size()), argv.data());
    if (!traceFile.empty()) ctx_->traceEverOn(true);
    top_ = std::make_unique<Model>(ctx_.get());
    if (!traceFile.empty()) {
      trace_ = std::make_unique<VerilatedFstC>();
      top_->trace(trace_.get(), 99);
      trace_->open(traceFile.c_str());
    }
    top_->clk_i = 0;
    top_->rst_ni = 0;
  }
  ~RtlSim() {
    top_->final();
    if (trace_) trace_->close();
  }
  RtlSim(const RtlSim&) = delete;
  RtlSim& operator=(const RtlSim&) = delete;

  Model& top() { return *top_; }
  // Clock low, evaluate: outputs of the cycle about to end are visible.
  void evalLow() {
    top_->clk_i = 0;
    top_->eval();
    dump();
  }
  // Rising edge: registers take the inputs driven since evalLow().
  void edge() {
    top_->clk_i = 1;
    top_->eval();
    dump();
    ++cycles_;
  }
  // Holds reset for `cycles` clocks with the inputs idleInputs sets, then releases it.
  template <class IdleInputs>
  void reset(IdleInputs idleInputs, int cycles = 4) {
    top_->rst_ni = 0;
    idleInputs(*top_);
    for (int i = 0; i < cycles; ++i) {
      evalLow();
      edge();
    }
    top_->rst_ni = 1;
  }
  void flushTrace() {
    if (trace_) trace_->flush();
  }
  std::uint64_t cycles() const { return cycles_; }

 private:
  void dump() {
    if (trace_) trace_->dump(static_cast<std::uint64_t>(ctx_->time()));
    ctx_->timeInc(1);
  }
  std::vector<std::string> args_;
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<Model> top_;
  std::unique_ptr<VerilatedFstC> trace_;
  std::uint64_t cycles_ = 0;
};

}  // namespace fga::tb
