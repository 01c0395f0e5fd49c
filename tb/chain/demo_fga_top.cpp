// fga-demo: the LIO fixed-lag smoother with the Verilated fga_top doing every linear
// solve (make demo). The same smoother runs with the FP32 model and with the FP64
// serial chain solver; every RTL result frame is compared word by word with the FP32
// model's, the RTL trajectory with the FP32 model's bit for bit, and the accuracy of
// both with the FP64 run's. Writes build/results/demo.json and demo_<dataset>_*.tum.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "Vfga_top.h"
#include "chain_bench.hpp"
#include "fga/dataset.hpp"
#include "fga/fp32_solver.hpp"
#include "fga/graph.hpp"
#include "fga/metrics.hpp"
#include "fga/smoother.hpp"
#include "fga/solvers.hpp"

namespace {

using namespace fga;
using Bench = tb::ChainBench<Vfga_top>;

struct Options {
  std::string dataset = "walking";
  int keyframes = 24;
  int window = 10;
  int full_window = 30;  // the one-off 30-keyframe solve for the cycle figure (0: skip)
  std::uint64_t seed = 1;
  std::string out = "build/results";
  std::string gtsam;  // gtsam_<dataset>.json of bench/gtsam_baseline.py (empty: out/)
};

void usage(std::ostream& os) {
  os << "usage: fga-demo [--dataset walking|park|kitti-gps] [--keyframes N] [--window W]\n"
        "                [--full-window K] [--seed S] [--out DIR] [--gtsam FILE]\n"
        "Runs the LIO fixed-lag smoother over the first N keyframes (default 24; 0: the\n"
        "whole run, e.g. the whole kitti-gps drive, with a progress line) with a\n"
        "window of W keyframes (default 10), the Verilated fga_top solving every linear\n"
        "system, beside the FP32 model and the FP64 chain solver; then one K-keyframe\n"
        "window (default 30, 0: skip) through the RTL for the cycle figure. Writes\n"
        "DIR/demo.json and DIR/demo_<dataset>.json (default build/results) and the\n"
        "trajectories as TUM files.\n"
        "--gtsam FILE: bench/gtsam_baseline.py's JSON for the GTSAM solve time (default\n"
        "DIR/gtsam_<dataset>.json; absent: not given).\n";
}

[[noreturn]] void usageError(const std::string& msg) {
  std::cerr << "fga-demo: " << msg << "\n";
  usage(std::cerr);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usageError("option '" + a + "' needs a value");
      return argv[++i];
    };
    auto integer = [&](int lo) {
      const std::string v = value();
      char* end = nullptr;
      const long x = std::strtol(v.c_str(), &end, 10);
      if (!end || *end || x < lo || x > 100000) usageError("option '" + a + "': bad value '" + v + "'");
      return int(x);
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      std::exit(0);
    } else if (a == "--dataset") {
      o.dataset = value();
    } else if (a == "--keyframes") {
      o.keyframes = integer(0);
      if (o.keyframes == 1) usageError("--keyframes must be 0 (the whole run) or at least 2");
    } else if (a == "--window") {
      o.window = integer(2);
    } else if (a == "--full-window") {
      o.full_window = integer(0);
    } else if (a == "--seed") {
      o.seed = std::uint64_t(integer(0));
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--gtsam") {
      o.gtsam = value();
    } else {
      usageError("unknown option '" + a + "'");
    }
  }
  if (o.dataset != "walking" && o.dataset != "park" && o.dataset != "kitti-gps")
    usageError("unknown dataset '" + o.dataset + "'");
  if (o.window > 64 || o.full_window > 64) usageError("windows hold at most 64 keyframes (the core's memory)");
  return o;
}

StreamLimits coreLimits() {
  StreamLimits l;
  l.max_keyframes = 64;
  l.max_block_rows = 54;
  l.max_records_per_keyframe = 8;
  l.max_words = 32768;
  l.supported_modes = 0x1u;
  return l;
}

// The stream of a window (lambda: the largest damping it carries, 0 if none).
std::vector<AxisWord> streamOf(const LinearWindow& w) {
  StreamHeader h;
  for (const FactorBlock& f : w.factors)
    if (f.type == FactorType::kDamping)
      h.lambda = std::max(h.lambda, float(f.A(0, 0) * f.A(0, 0)));
  if (h.lambda == 0.0f)
    for (const FactorBlock& f : w.factors)
      if (f.type == FactorType::kDamping) h.lambda = 1.0f;
  std::vector<AxisWord> words;
  const StreamError e = writeStream(w, h, &words);
  if (e != StreamError::kOk) throw std::runtime_error(std::string("writeStream: ") + streamErrorName(e));
  return words;
}

LinearSolution fromFrame(const std::vector<AxisWord>& frame, int keyframes) {
  ResultStream rs;
  if (!readResultStream(frame, keyframes, false, &rs)) throw std::runtime_error("bad result frame");
  LinearSolution s;
  for (int j = 0; j < keyframes; ++j) {
    Vector15 d;
    for (int k = 0; k < kStateDim; ++k) d(k) = double(rs.delta[j][k]);
    s.delta.push_back(d);
  }
  s.residual_norm = rs.residual_norm;
  return s;
}

bool sameState(const State& a, const State& b) {
  return a.R == b.R && a.p == b.p && a.v == b.v && a.bias_acc == b.bias_acc && a.bias_gyro == b.bias_gyro;
}

struct RtlStats {
  long long solves = 0, mismatches = 0, words = 0;
  long long cycles = 0, keyframes = 0;
  long long full_solves = 0, full_cycles = 0;  // solves of a full window
  long long load = 0, elim = 0, bsub = 0;
  long long memory_words = 0, dense_words = 0;  // at the largest window
  int largest = 0;
  double sim_s = 0.0;
  std::uint64_t sim_cycles = 0;
  double model_fp32_us = 0.0;
};

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

double readGtsamCholeskyUs(const std::string& path) {
  std::ifstream f(path);
  if (!f) return NAN;
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("\"chol_solve_us\"");
  if (at == std::string::npos) return NAN;
  return std::strtod(text.c_str() + text.find(':', at) + 1, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    DatasetOptions dopt;
    dopt.dataset = o.dataset;
    dopt.keyframes = o.keyframes;
    dopt.seed = o.seed;
    const Problem problem = makeDataset(dopt);
    const int n = problem.keyframes();
    SmootherOptions sopt;
    sopt.window = o.window;
    sopt.compare_chain_dense = false;

    // FP64 and FP32-model runs (host only).
    FixedLagSmoother fp64(problem, solveChainSerial, sopt);
    const SmootherResult r64 = fp64.run();
    FixedLagSmoother fp32(problem, [](const LinearWindow& w) {
      std::size_t pos = 0;
      const std::vector<AxisWord> in = streamOf(w);
      return fromFrame(expectedResultStream(in, &pos, coreLimits()), w.keyframes);
    }, sopt);
    const SmootherResult r32 = fp32.run();

    // The RTL run.
    Bench bench(o.seed);
    RtlStats st;
    const auto t0 = std::chrono::steady_clock::now();
    auto last_print = t0;
    auto rtlSolve = [&](const LinearWindow& w) {
      const std::vector<AxisWord> in = streamOf(w);
      std::size_t pos = 0;
      const auto m0 = std::chrono::steady_clock::now();
      const std::vector<AxisWord> expected = expectedResultStream(in, &pos, coreLimits());
      st.model_fp32_us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - m0).count();
      const auto s0 = std::chrono::steady_clock::now();
      const tb::ChainResult r = bench.solve(in, expected);
      st.sim_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
      st.sim_cycles += r.cycles;
      if (r.watchdog) throw std::runtime_error("the RTL stopped making progress (watchdog)");
      ++st.solves;
      st.mismatches += long(r.mismatches);
      st.words += long(r.compared);
      st.cycles += r.cyc_total;
      st.keyframes += w.keyframes;
      st.load += r.cyc_load;
      st.elim += r.cyc_elim;
      st.bsub += r.cyc_bsub;
      if (w.keyframes == o.window) {
        ++st.full_solves;
        st.full_cycles += r.cyc_total;
      }
      if (w.keyframes >= st.largest) {
        st.largest = w.keyframes;
        st.memory_words = r.regs_mem_words;
        long rows = 0;
        for (const FactorBlock& f : w.factors) rows += long(f.A.rows());
        st.dense_words = rows * (long(kStateDim) * w.keyframes + 1);
      }
      return fromFrame(r.words, w.keyframes);
    };
    FixedLagSmoother rtl(problem, rtlSolve, sopt);
    const SmootherResult rr = rtl.run([&](int step, int total) {
      const auto now = std::chrono::steady_clock::now();
      if (step != total && now - last_print < std::chrono::milliseconds(500)) return;
      last_print = now;
      std::fprintf(stderr, "\rfga-demo %s: keyframe %d/%d, %lld solves through the RTL, %.0f s", o.dataset.c_str(),
                   step, total, st.solves, std::chrono::duration<double>(now - t0).count());
      if (step == total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    });

    // One full-size window (linearized at dead reckoning) for the 30-keyframe figure.
    long long cycles_full = 0, load_full = 0, elim_full = 0, bsub_full = 0, mismatches_full = 0;
    long long mem_full = 0, dense_full = 0, records_full = 0;
    int kf_full = 0;
    if (o.full_window > 0) {
      DatasetOptions d2 = dopt;
      d2.keyframes = o.full_window;
      const Problem p2 = makeDataset(d2);
      FactorGraph g(p2);
      addAllIntervals(g);
      const std::vector<State> x = deadReckoning(g);
      const LinearWindow w = linearizeWindow(g, WindowSpec{0, p2.keyframes(), nullptr}, x);
      const std::vector<AxisWord> in = streamOf(w);
      std::size_t pos = 0;
      const std::vector<AxisWord> expected = expectedResultStream(in, &pos, coreLimits());
      std::fprintf(stderr, "fga-demo: one %d-keyframe window through the RTL\n", w.keyframes);
      const tb::ChainResult r = bench.solve(in, expected, 0, 2000000);
      kf_full = w.keyframes;
      cycles_full = r.cyc_total;
      load_full = r.cyc_load;
      elim_full = r.cyc_elim;
      bsub_full = r.cyc_bsub;
      mismatches_full = long(r.mismatches) + (r.watchdog ? 1 : 0);
      mem_full = r.regs_mem_words;
      records_full = long(w.factors.size());
      long rows = 0;
      for (const FactorBlock& f : w.factors) rows += long(f.A.rows());
      dense_full = rows * (long(kStateDim) * w.keyframes + 1);
    }

    bool identical = rr.estimate.size() == r32.estimate.size();
    for (std::size_t i = 0; identical && i < rr.estimate.size(); ++i)
      identical = sameState(rr.estimate[i], r32.estimate[i]);
    std::vector<Pose3> est, est64, truth;
    for (int i = 0; i < n; ++i) {
      est.push_back(rr.estimate[i].pose());
      est64.push_back(r64.estimate[i].pose());
      truth.push_back(problem.truth[i].pose());
    }
    const TrajectoryErrors e = trajectoryErrors(est, truth);
    const TrajectoryErrors e64 = trajectoryErrors(est64, truth);
    double cpu_us = 0.0;
    for (double us : r64.solve_us) cpu_us += us;
    cpu_us = r64.solve_us.empty() ? 0.0 : cpu_us / double(r64.solve_us.size());
    const double cps = st.solves ? double(st.cycles) / double(st.solves) : 0.0;
    const double cps_full = st.full_solves ? double(st.full_cycles) / double(st.full_solves) : cps;
    const double latency_us = cps / 143.0;
    const double gtsam_us =
        readGtsamCholeskyUs(o.gtsam.empty() ? o.out + "/gtsam_" + o.dataset + ".json" : o.gtsam);
    const double sim_rate = st.sim_s > 0 ? double(st.sim_cycles) / st.sim_s : 0.0;

    std::filesystem::create_directories(o.out);
    const std::string base = o.out + "/demo_" + o.dataset;
    writeTum(base + "_rtl.tum", problem.times, est);
    writeTum(base + "_fp64.tum", problem.times, est64);
    writeTum(base + "_truth.tum", problem.times, truth);
    std::ostringstream js;
    js << "{\n"
       << "  \"dataset\": \"" << o.dataset << "\",\n"
       << "  \"keyframes\": " << n << ",\n"
       << "  \"window\": " << o.window << ",\n"
       << "  \"solves\": " << st.solves << ",\n"
       << "  \"cycles_per_solve\": " << num(cps) << ",\n"
       << "  \"cycles_per_full_window_solve\": " << num(cps_full) << ",\n"
       << "  \"cycles_per_keyframe\": " << num(st.keyframes ? double(st.cycles) / double(st.keyframes) : 0.0) << ",\n"
       << "  \"cycles_load\": " << st.load << ",\n"
       << "  \"cycles_elim\": " << st.elim << ",\n"
       << "  \"cycles_bsub\": " << st.bsub << ",\n"
       << "  \"latency_us_143mhz\": " << num(latency_us) << ",\n"
       << "  \"mismatches\": " << st.mismatches << ",\n"
       << "  \"words_compared\": " << st.words << ",\n"
       << "  \"trajectory_equals_fp32_model\": " << (identical ? "true" : "false") << ",\n"
       << "  \"rpe_rmse_m\": " << num(e.rpe_trans_rmse) << ",\n"
       << "  \"rpe_max_m\": " << num(e.rpe_trans_max) << ",\n"
       << "  \"ate_rmse_m\": " << num(e.ate_rmse) << ",\n"
       << "  \"fp64_rpe_rmse_m\": " << num(e64.rpe_trans_rmse) << ",\n"
       << "  \"fp64_rpe_max_m\": " << num(e64.rpe_trans_max) << ",\n"
       << "  \"fp64_ate_rmse_m\": " << num(e64.ate_rmse) << ",\n"
       << "  \"cpu_fp64_solve_us\": " << num(cpu_us) << ",\n"
       << "  \"cpu_fp32_model_solve_us\": " << num(st.solves ? st.model_fp32_us / double(st.solves) : 0.0) << ",\n"
       << "  \"gtsam_solve_us\": " << num(gtsam_us) << ",\n"
       << "  \"speedup_vs_cpu\": " << num(latency_us > 0 ? cpu_us / latency_us : 0.0) << ",\n"
       << "  \"speedup_vs_gtsam\": " << num(latency_us > 0 ? gtsam_us / latency_us : NAN) << ",\n"
       << "  \"speedup_note\": \"linear solve only, same windows; RTL at 143 MHz (simulated cycles)\",\n"
       << "  \"memory_words_sparse\": " << st.memory_words << ",\n"
       << "  \"memory_words_dense\": " << st.dense_words << ",\n"
       << "  \"memory_window_keyframes\": " << st.largest << ",\n"
       << "  \"full_window_keyframes\": " << kf_full << ",\n"
       << "  \"full_window_cycles\": " << cycles_full << ",\n"
       << "  \"full_window_cycles_load\": " << load_full << ",\n"
       << "  \"full_window_cycles_elim\": " << elim_full << ",\n"
       << "  \"full_window_cycles_bsub\": " << bsub_full << ",\n"
       << "  \"full_window_latency_us_143mhz\": " << num(double(cycles_full) / 143.0) << ",\n"
       << "  \"full_window_mismatches\": " << mismatches_full << ",\n"
       << "  \"full_window_memory_words\": " << mem_full << ",\n"
       << "  \"full_window_records\": " << records_full << ",\n"
       << "  \"full_window_dense_words\": " << dense_full << ",\n"
       << "  \"sim_cycles_per_s\": " << num(sim_rate) << "\n"
       << "}\n";
    // demo.json is the last run's (the keys other tools read); demo_<dataset>.json keeps
    // each profile's.
    for (const std::string& name : {std::string("demo.json"), "demo_" + o.dataset + ".json"}) {
      std::ofstream f(o.out + "/" + name);
      f << js.str();
      if (!f) throw std::runtime_error(o.out + "/" + name + ": cannot write");
    }

    std::printf("fgacc demo, %s: %d keyframes, window %d\n", o.dataset.c_str(), n, o.window);
    std::printf("  RTL solves %lld (%lld words compared with the FP32 model, %lld mismatches); "
                "trajectory %s the FP32 model's bit for bit\n",
                st.solves, st.words, st.mismatches, identical ? "equals" : "DIFFERS FROM");
    std::printf("  cycles per solve %.0f (full %d-keyframe windows %.0f), per keyframe %.0f; "
                "latency at 143 MHz %.1f us\n",
                cps, o.window, cps_full, st.keyframes ? double(st.cycles) / double(st.keyframes) : 0.0, latency_us);
    if (kf_full > 0)
      std::printf("  one %d-keyframe window: %lld cycles (load %lld, eliminate %lld, back-substitute %lld) "
                  "= %.0f us at 143 MHz, %lld mismatches\n",
                  kf_full, cycles_full, load_full, elim_full, bsub_full, double(cycles_full) / 143.0, mismatches_full);
    if (kf_full > 0)
      std::printf("  its memory: %lld value words + %lld record-table entries vs %lld dense A_b words (%.1fx)\n",
                  mem_full, records_full, dense_full,
                  mem_full ? double(dense_full) / double(mem_full + records_full) : 0.0);
    std::printf("  RPE RMSE / max: RTL %.2f / %.2f cm, FP64 %.2f / %.2f cm; ATE RTL %.2f cm, FP64 %.2f cm\n",
                100 * e.rpe_trans_rmse, 100 * e.rpe_trans_max, 100 * e64.rpe_trans_rmse, 100 * e64.rpe_trans_max,
                100 * e.ate_rmse, 100 * e64.ate_rmse);
    std::printf("  linear solve only: FP64 model on this CPU %.0f us", cpu_us);
    if (std::isfinite(gtsam_us)) std::printf(", GTSAM Cholesky %.0f us", gtsam_us);
    else std::printf(", GTSAM not measured (make bench writes gtsam_%s.json when gtsam is installed)", o.dataset.c_str());
    std::printf("; speedup of the RTL at 143 MHz %.2fx vs the CPU", latency_us > 0 ? cpu_us / latency_us : 0.0);
    if (std::isfinite(gtsam_us)) std::printf(", %.2fx vs GTSAM", gtsam_us / latency_us);
    std::printf("\n  memory: %lld value words in the sparse block memory vs %lld dense (%d keyframes, %.1fx)\n",
                st.memory_words, st.dense_words, st.largest,
                st.memory_words ? double(st.dense_words) / double(st.memory_words) : 0.0);
    std::printf("  simulation: %.0f cycles/s; wrote %s/demo.json and demo_%s.json\n", sim_rate, o.out.c_str(),
                o.dataset.c_str());
    return (st.mismatches == 0 && identical && mismatches_full == 0) ? 0 : 1;
  } catch (const std::exception& ex) {
    std::cerr << "fga-demo: " << ex.what() << "\n";
    return 1;
  }
}
