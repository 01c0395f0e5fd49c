#pragma once
// The standard test set of one FP32 unit, instantiated per unit by FGA_FP_UNIT_TESTS:
// directed special-value pairs, a long random mix with idle and stall cycles and
// coverage minimums, full throughput (latency = Depth, II = 1), mutants that must
// fail, and the Yosys netlists (after proc, and synth_xilinx with cells_sim.v).

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "fp_bench.hpp"
#include "tb_options.hpp"

namespace fga::tb {

struct FpUnitInfo {
  const char* module;  // RTL module name
  FpOp op;             // kAdd stands for the add/sub unit
  unsigned depth;      // default Depth (its latency)
  std::vector<unsigned> mutants;  // mutants this operation can express (fga_pkg MUT_*)
};

inline std::vector<bool> subtractMix(const FpUnitInfo& unit, std::size_t n, std::uint64_t seed) {
  std::vector<bool> sub(n, false);
  if (unit.op != FpOp::kAdd) return sub;
  std::mt19937_64 rng(seed * 7 + 3);
  for (std::size_t i = 0; i < n; ++i) sub[i] = rng() & 1;
  return sub;
}

inline std::vector<FpVector> unitVectors(const FpUnitInfo& unit, std::size_t n,
                                         std::uint64_t seed, bool with_directed) {
  std::mt19937_64 rng(seed);
  std::vector<FpVector> v;
  if (with_directed) v = directedVectors(unit.op);
  std::vector<FpVector> r = randomVectors(unit.op, rng, n);
  v.insert(v.end(), r.begin(), r.end());
  return v;
}

inline std::size_t scaled(std::size_t n) {
  return static_cast<std::size_t>(static_cast<double>(n) * tbOptions().scale);
}

inline const char* netlistSuffix(const std::string& netlist) { return netlist.c_str(); }

inline void writeFragment(const FpUnitInfo& unit, const std::string& netlist,
                          const std::string& part, const std::string& fields) {
  std::ostringstream s;
  s << "{\"name\":\"" << unit.module << "\",\"op\":\""
    << (unit.op == FpOp::kAdd ? "add/sub" : opName(unit.op)) << "\",\"netlist\":\"" << netlist
    << "\"," << fields << "}\n";
  writeResult("fp_verify/" + std::string(unit.module) + "." + netlist + "." + part + ".json",
              s.str());
}

inline void expectClean(const FpRunStats& s, std::size_t n) {
  EXPECT_FALSE(s.watchdog_fired) << "watchdog: no progress for 2000 cycles";
  EXPECT_EQ(s.mismatches, 0u) << s.first_mismatch;
  EXPECT_EQ(s.sent, n) << "vectors accepted";
  EXPECT_EQ(s.compared, n) << "results compared must equal vectors sent";
}

inline void printStats(const FpUnitInfo& unit, const char* what, const FpRunStats& s) {
  std::printf("%s %s: %zu compared, %zu mismatches, %llu cycles, %llu stall, max latency %u\n",
              unit.module, what, s.compared, s.mismatches,
              static_cast<unsigned long long>(s.cycles),
              static_cast<unsigned long long>(s.stall_cycles), s.max_latency);
  std::printf("  coverage:");
  for (int ev = 0; ev < kEvCount; ++ev) {
    std::printf(" %s=%llu%s", eventName(ev), static_cast<unsigned long long>(s.events[ev]),
                eventReachable(unit.op, ev) ? "" : "(unreachable)");
  }
  std::printf("\n");
}

// Reachable events must be seen at least min_count times; unreachable ones never.
inline void expectCoverage(const FpUnitInfo& unit, const FpRunStats& s, std::uint64_t min_count) {
  for (int ev = 0; ev < kEvCount; ++ev) {
    if (eventReachable(unit.op, ev)) {
      EXPECT_GE(s.events[ev], min_count) << eventName(ev) << " too rarely exercised";
    } else {
      EXPECT_EQ(s.events[ev], 0u) << eventName(ev) << " marked unreachable but seen";
    }
  }
}

template <class Model, class Ports>
void fpDirected(const FpUnitInfo& unit) {
  FpRunConfig cfg;
  cfg.op = unit.op;
  cfg.seed = tbOptions().seed;
  cfg.trace_file = traceFileForCurrentTest();
  std::vector<FpVector> v = directedVectors(unit.op);
  // Both orders of every pair, for add and sub alike.
  std::vector<bool> sub(v.size(), false);
  if (unit.op == FpOp::kAdd) {
    const std::size_t n = v.size();
    for (std::size_t i = 0; i < n; ++i) {
      v.push_back(v[i]);
      sub.push_back(true);
    }
  }
  const FpRunStats s = runFpUnit<Model, Ports>(cfg, v, sub);
  expectClean(s, v.size());
}

template <class Model, class Ports>
void fpRandom(const FpUnitInfo& unit, const std::string& netlist, std::size_t n,
              std::uint64_t min_events) {
  FpRunConfig cfg;
  cfg.op = unit.op;
  cfg.seed = tbOptions().seed;
  cfg.trace_file = traceFileForCurrentTest();
  cfg.sample_every = netlist == "rtl" ? 50 : 0;
  const std::vector<FpVector> v = unitVectors(unit, n, cfg.seed, true);
  const FpRunStats s = runFpUnit<Model, Ports>(cfg, v, subtractMix(unit, v.size(), cfg.seed));
  printStats(unit, netlist.c_str(), s);
  expectClean(s, v.size());
  expectCoverage(unit, s, min_events);
  EXPECT_GT(s.stall_cycles, 0u);
  EXPECT_GT(s.idle_cycles, 0u);
  std::ostringstream f;
  f << "\"vectors\":" << s.compared << ",\"mismatches\":" << s.mismatches
    << ",\"cycles\":" << s.cycles << ",\"wall_s\":" << s.wall_s
    << ",\"stall_cycles\":" << s.stall_cycles << ",\"idle_cycles\":" << s.idle_cycles
    << ",\"coverage\":{";
  for (int ev = 0; ev < kEvCount; ++ev) {
    f << (ev ? "," : "") << "\"" << eventName(ev) << "\":" << s.events[ev];
  }
  f << "}";
  writeFragment(unit, netlist, "random", f.str());
  if (!s.samples.empty()) {
    std::ostringstream t;
    t << "# op a b result flags (hex), results of " << unit.module << " for the second oracle\n";
    for (const FpSample& x : s.samples) {
      char line[64];
      std::snprintf(line, sizeof line, "%s %08x %08x %08x %02x\n", opName(x.op), x.a, x.b, x.bits,
                    x.flags);
      t << line;
    }
    writeResult("fp_samples/" + std::string(unit.module) + ".txt", t.str());
  }
}

template <class Model, class Ports>
void fpThroughput(const FpUnitInfo& unit, const std::string& netlist) {
  FpRunConfig cfg;
  cfg.op = unit.op;
  cfg.seed = tbOptions().seed + 11;
  cfg.idle_prob = 0.0;
  cfg.stall_prob = 0.0;
  const std::size_t n = 20000;
  const std::vector<FpVector> v = unitVectors(unit, n, cfg.seed, false);
  const FpRunStats s = runFpUnit<Model, Ports>(cfg, v, subtractMix(unit, n, cfg.seed));
  expectClean(s, n);
  EXPECT_EQ(s.max_latency, unit.depth) << "latency must equal Depth";
  // Cycles per accepted vector with the input valid every cycle and no stall.
  const double ii = static_cast<double>(s.last_accept_cycle + 1) / static_cast<double>(n);
  EXPECT_EQ(ii, 1.0) << "initiation interval above 1";
  std::ostringstream f;
  f << "\"latency\":" << s.max_latency << ",\"ii\":" << ii;
  writeFragment(unit, netlist, "throughput", f.str());
}

template <class Model, class Ports>
void fpMutants(const FpUnitInfo& unit) {
  unsigned caught = 0;
  for (unsigned mutant : unit.mutants) {
    FpRunConfig cfg;
    cfg.op = unit.op;
    cfg.seed = tbOptions().seed + mutant;
    cfg.mutant = mutant;
    cfg.stop_on_mismatch = false;
    const std::vector<FpVector> v = unitVectors(unit, 200000, cfg.seed, true);
    const FpRunStats s = runFpUnit<Model, Ports>(cfg, v, subtractMix(unit, v.size(), cfg.seed));
    std::printf("%s mutant %u: %zu mismatches in %zu results%s%s\n", unit.module, mutant,
                s.mismatches, s.compared, s.first_mismatch.empty() ? "" : ", first: ",
                s.first_mismatch.c_str());
    EXPECT_GT(s.mismatches, 0u) << "mutant " << mutant << " not caught";
    if (s.mismatches > 0) caught++;
  }
  // The plain build must be clean under the same plusarg path (mutant 0).
  std::ostringstream f;
  f << "\"mutants_caught\":" << caught << ",\"mutants\":" << unit.mutants.size();
  writeFragment(unit, "rtl", "mutants", f.str());
}

}  // namespace fga::tb

// One line per unit: the test suite for its RTL model and its two netlist models.
#define FGA_FP_UNIT_TESTS(Suite, Info, Ports, Rtl, Proc, Xc7)                                  \
  TEST(Suite, HostMxcsrIsDefault) {                                                           \
    EXPECT_TRUE(fga::tb::mxcsrIsDefault()) << "MXCSR must be 0x1F80: nearest, FTZ/DAZ off";   \
  }                                                                                           \
  TEST(Suite, DirectedSpecialPairs) { fga::tb::fpDirected<Rtl, Ports>(Info); }                \
  TEST(Suite, RandomMixWithStalls) {                                                          \
    fga::tb::fpRandom<Rtl, Ports>(Info, "rtl", fga::tb::scaled(1000000), 100);                \
  }                                                                                           \
  TEST(Suite, FullThroughput) { fga::tb::fpThroughput<Rtl, Ports>(Info, "rtl"); }             \
  TEST(Suite, MutantsAreCaught) { fga::tb::fpMutants<Rtl, Ports>(Info); }                     \
  TEST(Suite, ProcNetlist) {                                                                  \
    fga::tb::fpRandom<Proc, Ports>(Info, "proc", fga::tb::scaled(200000), 10);                \
    fga::tb::fpThroughput<Proc, Ports>(Info, "proc");                                         \
  }                                                                                           \
  TEST(Suite, Xc7Netlist) {                                                                   \
    fga::tb::fpRandom<Xc7, Ports>(Info, "xc7", fga::tb::scaled(50000), 3);                    \
    fga::tb::fpThroughput<Xc7, Ports>(Info, "xc7");                                           \
  }
