// Sweep of fga_qr_engine: one Verilated build per number of Update units (NU 1, 2, 4,
// 5, 8 with Lanes 8, Contexts 4, Groups 1, and NU 8 in two groups), lanes per job
// (lane_limit_i) and blocks kept in flight, on the undamped 39x31 LIO block and the
// damped 54x31 one. Cycles per block against the Update units' lower bound; every word
// still compared with the model. Writes build/results/qr_engine.json (plot:
// scripts/plot_qr.py).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "Vqr_sweep_nu1.h"
#include "Vqr_sweep_nu2.h"
#include "Vqr_sweep_nu4.h"
#include "Vqr_sweep_nu5.h"
#include "Vqr_sweep_nu8.h"
#include "Vqr_sweep_nu8g2.h"
#include "qr_bench.hpp"
#include "qr_blocks.hpp"
#include "tb_options.hpp"

namespace {

using namespace fga::tb;

constexpr int kBuildLanes = 8, kBuildContexts = 4;

struct Shape {
  const char* name;
  std::vector<QrBlock> blocks;  // N blocks of this shape
};

void usage() {
  std::printf(
      "bench_fga_qr_sweep: fga_qr_engine builds with NU in {1,2,4,5,8} (Groups 1) and NU 8 in 2 groups\n"
      "(Lanes %d, Contexts %d), lanes in {2,4,8}, blocks in flight in {1,2,4}, shapes 39x31 (walking LIO, elim 30) and\n"
      "54x31 damped (elim 30). Options:\n"
      "  --out FILE     results JSON (default %s/qr_engine.json)\n"
      "  --blocks N     blocks per configuration (default 8)\n"
      "  --seed N       seed (default 1)\n"
      "  --quick        NU {1,8} x lanes {8} x in flight {1,4} only\n"
      "  --help         this text\n",
      kBuildLanes, kBuildContexts, FGA_RESULTS_DIR);
}

// Blocks of one shape from a trace, repeated to n (different windows by seed).
std::vector<QrBlock> pickShape(int rows, int cols, double lambda, int n, std::uint64_t seed) {
  std::vector<QrBlock> out;
  for (std::uint64_t s = seed; int(out.size()) < n && s < seed + 20; ++s) {
    std::string why;
    std::vector<QrBlock> t = lioTraceBlocks("walking", 30, lambda, s, &why);
    if (rows == 54 || t.empty()) {
      // Damped walking blocks are 51 or 54 rows; random LIO windows have GPS on every keyframe.
      std::vector<QrBlock> r = randomWindowBlocks(12, lambda, s);
      t.insert(t.end(), r.begin(), r.end());
    }
    for (QrBlock& b : t)
      if (b.rows == rows && b.cols == cols && b.n_elim == 30 && int(out.size()) < n) out.push_back(b);
  }
  return out;
}

// One build's part of the sweep: every shape, lane limit and number of blocks in flight.
struct SweepContext {
  std::vector<Shape>* shapes;
  std::vector<int> lanes, inFlight;
  std::uint64_t seed;
  std::ostringstream* json;
  bool* firstConfig;
  std::size_t* mismatchesTotal;
  std::size_t* done;
  std::size_t total;
};

template <class Model>
void sweepBuild(int nu, int groups, SweepContext& x) {
  for (const Shape& shape : *x.shapes) {
    const std::vector<QrItem> items = qrItemsFromBlocks(shape.blocks);
    double macs = 0.0;
    for (const QrItem& it : items) macs += double(it.update_macs);
    macs /= double(items.size());
    for (int ln : x.lanes)
      for (int bif : x.inFlight) {
        QrRunConfig cfg;
        cfg.seed = x.seed;
        cfg.idle_prob = 0.0;
        cfg.backpressure_prob = 0.0;
        cfg.max_in_flight = bif;
        cfg.lane_limit = unsigned(ln);
        cfg.watchdog_cycles = 50000;  // one block alone takes < 10,000
        QrSim<Model> sim(cfg);
        sim.setStatic(cfg.lane_limit);
        sim.reset();
        const QrRunStats s = runQrItems(sim, items, cfg);
        const bool complete = !s.watchdog_fired && s.blocks_done == items.size() &&
                              s.words_compared == s.words_expected;
        const std::size_t mismatches = s.mismatches + (complete ? 0 : 1);
        *x.mismatchesTotal += mismatches;
        // An incomplete run (watchdog) has no cycle figure: 0, and utilization 0.
        const double cycles =
            complete ? double(std::uint32_t(s.cycles_o_last_output - s.cycles_o_first_input)) /
                           double(items.size())
                     : 0.0;
        // Every Update unit has FGA_QR_PIPES issue pipes of ln multiply-add lanes each.
        const double bound = macs / double(nu * ln * FGA_QR_PIPES);
        const double utilization = cycles > 0.0 ? bound / cycles : 0.0;
        const bool isDefault = nu == FGA_QR_NU && groups == FGA_QR_GROUPS && ln == FGA_QR_LANES &&
                               bif == FGA_QR_CONTEXTS && kBuildContexts == FGA_QR_CONTEXTS;
        ++*x.done;
        std::printf("[%3zu/%zu] %-12s NU %d groups %d lanes %d in flight %d: %8.1f cycles/block, "
                    "bound %7.1f, utilization %.3f, %zu mismatches%s (%.1f s)\n",
                    *x.done, x.total, shape.name, nu, groups, ln, bif, cycles, bound, utilization,
                    mismatches, s.watchdog_fired ? " WATCHDOG" : "", s.wall_s);
        std::fflush(stdout);
        if (!s.first_mismatch.empty()) std::printf("    first mismatch: %s\n", s.first_mismatch.c_str());
        const QrBlock& b = shape.blocks[0];
        *x.json << (*x.firstConfig ? "" : ",") << "\n{\"nu\":" << nu << ",\"groups\":" << groups
                << ",\"lanes\":" << ln << ",\"pipes\":" << FGA_QR_PIPES
                << ",\"contexts\":" << kBuildContexts
                << ",\"blocks_in_flight\":" << bif << ",\"rows\":" << b.rows << ",\"cols\":" << b.cols
                << ",\"elim\":" << b.n_elim << ",\"cycles\":" << cycles
                << ",\"lower_bound_cycles\":" << bound << ",\"utilization\":" << utilization
                << ",\"vectors\":" << s.blocks_compared << ",\"mismatches\":" << mismatches
                << ",\"default\":" << (isDefault ? "true" : "false") << "}";
        *x.firstConfig = false;
      }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = std::string(FGA_RESULTS_DIR) + "/qr_engine.json";
  int nBlocks = 8;
  std::uint64_t seed = 1;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    const bool hasValue = i + 1 < argc;
    if (!std::strcmp(argv[i], "--help")) {
      usage();
      return 0;
    } else if (!std::strcmp(argv[i], "--out") && hasValue) {
      out = argv[++i];
    } else if (!std::strcmp(argv[i], "--blocks") && hasValue) {
      nBlocks = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--seed") && hasValue) {
      seed = std::strtoull(argv[++i], nullptr, 0);
    } else if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else {
      std::fprintf(stderr, "unknown argument %s (see --help)\n", argv[i]);
      return 2;
    }
  }
  std::printf("bench_fga_qr_sweep seed %llu, %d blocks per configuration\n",
              static_cast<unsigned long long>(seed), nBlocks);
  std::vector<Shape> shapes = {{"39x31", pickShape(39, 31, 0.0, nBlocks, seed)},
                               {"54x31 damped", pickShape(54, 31, 1e-3, nBlocks, seed)}};
  for (const Shape& shape : shapes) {
    if (shape.blocks.empty()) {
      std::fprintf(stderr, "no %s block found in the traces\n", shape.name);
      return 1;
    }
  }
  std::ostringstream json;
  bool firstConfig = true;
  std::size_t mismatchesTotal = 0, done = 0;
  SweepContext x{&shapes, {2, 4, 8}, {1, 2, 4}, seed, &json, &firstConfig, &mismatchesTotal, &done, 0};
  if (quick) {
    x.lanes = {8};
    x.inFlight = {1, 4};
  }
  const int builds = quick ? 2 : 6;
  x.total = shapes.size() * x.lanes.size() * x.inFlight.size() * std::size_t(builds);
  json << "{\"configs\":[";
  sweepBuild<Vqr_sweep_nu1>(1, 1, x);
  if (!quick) {
    sweepBuild<Vqr_sweep_nu2>(2, 1, x);
    sweepBuild<Vqr_sweep_nu4>(4, 1, x);
    sweepBuild<Vqr_sweep_nu5>(5, 1, x);
    sweepBuild<Vqr_sweep_nu8>(8, 1, x);
  }
  sweepBuild<Vqr_sweep_nu8g2>(8, 2, x);
  json << "\n]}\n";
  std::ofstream f(out);
  f << json.str();
  std::printf("wrote %s (%zu configurations, %zu mismatches)\n", out.c_str(), x.total, mismatchesTotal);
  return mismatchesTotal ? 1 : 0;
}
