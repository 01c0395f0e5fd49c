#pragma once
// Layered bench for one FP32 unit (any Verilated model with the common ports of
// docs/fp-units.md: the RTL and its Yosys netlists alike):
//   FpSim        owns context, model, clock, reset, tracing;
//   FpDriver     drives operands with random idle cycles, never checks;
//   FpMonitor    samples results that leave the pipeline, never drives;
//   FpScoreboard holds the oracle's predictions and compares bit for bit.

#include <verilated.h>
#include <verilated_fst_c.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "rtl_sim.hpp"

#include "fp_oracle.hpp"
#include "fp_vectors.hpp"

namespace fga::tb {

// Events a bench counts; each operation can produce only some of them.
enum FpEvent { kEvTie, kEvNv, kEvDz, kEvOf, kEvUf, kEvNx, kEvSubIn, kEvSubOut, kEvCount };
const char* eventName(int ev);
// Which events op can produce at all (the table in docs/verification.md).
bool eventReachable(FpOp op, int ev);

struct FpRunConfig {
  FpOp op = FpOp::kAdd;          // kAdd means the add/sub unit: a random mix of both
  std::uint64_t seed = 1;
  unsigned mutant = 0;           // +fga_mutant=N (RTL builds with FGA_MUTANTS only)
  double idle_prob = 0.2;        // input valid low
  double stall_prob = 0.2;       // en_i low
  bool stop_on_mismatch = true;  // false for mutant runs: count them all
  std::string trace_file;        // empty: no waveform
  std::size_t sample_every = 0;  // keep every Nth result for the second oracle (0: none)
};

// One compared result kept for the second oracle (scripts/softfloat_check.py).
struct FpSample {
  FpOp op;
  std::uint32_t a, b, bits;
  std::uint8_t flags;
};

struct FpRunStats {
  std::size_t sent = 0;
  std::size_t compared = 0;
  std::size_t mismatches = 0;
  std::uint64_t cycles = 0;
  std::uint64_t stall_cycles = 0;  // en_i low
  std::uint64_t idle_cycles = 0;   // input valid low while vectors remained
  unsigned max_latency = 0;        // accept-to-result cycles, stalls excluded
  std::uint64_t events[kEvCount] = {};
  bool watchdog_fired = false;
  std::string first_mismatch;
  double wall_s = 0.0;
  std::uint64_t last_accept_cycle = 0;
  std::vector<FpSample> samples;  // every sample_every-th result
};

struct FpExpected {
  FpVector v;
  FpOp op;
  FpResult host;
  std::uint8_t tag;
  std::uint64_t accept_cycle;
  std::uint64_t stalls_at_accept;
};

std::string describeMismatch(const FpExpected& e, std::uint32_t bits, std::uint8_t flags,
                             std::uint8_t tag);
// Compares one RTL result with the oracle: non-NaN bit for bit, NaN as 0x7FC00000, flags.
bool resultMatches(const FpResult& host, std::uint32_t bits, std::uint8_t flags);
void countEvents(const FpExpected& e, FpRunStats& stats);

// Clock, reset, tracing and random initial values: tb/rtl_sim.hpp; the FP units' idle
// inputs here.
template <class Model>
class FpSim : public RtlSim<Model> {
 public:
  explicit FpSim(const FpRunConfig& cfg) : RtlSim<Model>(cfg.seed, cfg.trace_file, cfg.mutant) {}
  void reset() {
    RtlSim<Model>::reset([](Model& t) {
      t.en_i = 0;
      t.in_valid_i = 0;
    });
  }
};

// Ports: a traits class with template<class M> static void drive(M&, const FpVector&, bool sub).
template <class Model, class Ports>
FpRunStats runFpUnit(const FpRunConfig& cfg, const std::vector<FpVector>& vectors,
                     const std::vector<bool>& subtract) {
  FpSim<Model> sim(cfg);
  std::mt19937_64 rng(cfg.seed ^ 0x5EED5EEDull);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  FpRunStats stats;
  std::deque<FpExpected> expected;  // the scoreboard's predictions, in order
  const std::uint64_t kWatchdogCycles = 2000;
  std::uint64_t last_progress = 0;

  const auto t0 = std::chrono::steady_clock::now();
  sim.reset();
  Model& m = sim.top();
  std::size_t next = 0;
  while (stats.compared < vectors.size()) {
    // Driver and stall: set this cycle's inputs.
    const bool en = u(rng) >= cfg.stall_prob;
    const bool valid = next < vectors.size() && u(rng) >= cfg.idle_prob;
    m.en_i = en;
    m.in_valid_i = valid;
    const FpVector& v = vectors[next < vectors.size() ? next : 0];
    Ports::drive(m, v, next < vectors.size() && subtract[next]);
    m.tag_i = static_cast<std::uint8_t>(next);
    sim.evalLow();

    // Monitor: a result leaves the pipeline on an edge where en_i is high.
    if (en && m.out_valid_o) {
      if (expected.empty()) {
        stats.mismatches++;
        if (stats.first_mismatch.empty()) stats.first_mismatch = "result with nothing expected";
        break;
      }
      const FpExpected e = expected.front();
      expected.pop_front();
      const std::uint32_t bits = m.result_o;
      const std::uint8_t flags = m.status_o;
      const std::uint8_t tag = m.tag_o;
      stats.compared++;
      const unsigned latency =
          static_cast<unsigned>(stats.cycles - e.accept_cycle - (stats.stall_cycles - e.stalls_at_accept));
      if (latency > stats.max_latency) stats.max_latency = latency;
      countEvents(e, stats);
      if (cfg.sample_every && stats.compared % cfg.sample_every == 0) {
        stats.samples.push_back({e.op, e.v.a, e.v.b, bits, flags});
      }
      if (!resultMatches(e.host, bits, flags) || tag != e.tag) {
        stats.mismatches++;
        if (stats.first_mismatch.empty()) stats.first_mismatch = describeMismatch(e, bits, flags, tag);
        if (cfg.stop_on_mismatch) {
          sim.flushTrace();
          break;
        }
      }
      last_progress = stats.cycles;
    }
    sim.edge();
    if (!en) stats.stall_cycles++;
    if (!valid && next < vectors.size()) stats.idle_cycles++;
    if (valid && en) {
      FpOp op = cfg.op;
      if (op == FpOp::kAdd && subtract[next]) op = FpOp::kSub;
      expected.push_back({v, op, hostCompute(op, v.a, v.b), static_cast<std::uint8_t>(next),
                          stats.cycles, stats.stall_cycles});
      stats.sent++;
      stats.last_accept_cycle = stats.cycles;
      next++;
      last_progress = stats.cycles;
    }
    stats.cycles++;
    if (stats.cycles - last_progress > kWatchdogCycles) {
      stats.watchdog_fired = true;  // a hang is a failure, not a stuck test
      sim.flushTrace();
      break;
    }
  }
  stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace fga::tb
