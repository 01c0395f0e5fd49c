// fga-model: runs the golden model's fixed-lag LIO smoother on a generated data set
// and reports its accuracy (SPEC section 7), see --help.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "fga/dataset.hpp"
#include "fga/json.hpp"
#include "fga/fp32_solver.hpp"
#include "fga/metrics.hpp"
#include "fga/smoother.hpp"
#include "fga/solvers.hpp"

namespace {

const char* kUsage = R"(usage: fga-model [options]

Generates a LIO problem, runs the fixed-lag smoother (Levenberg-Marquardt per window,
oldest keyframe marginalized into a linear prior) and reports accuracy.

  --dataset NAME     walking | park | kitti-gps            (default walking)
  --keyframes N      number of keyframes, 0 = the whole run (default 200)
  --window W         fixed-lag window in keyframes          (default 30)
  --solver S         dense | serial | parallel | incremental (default serial)
                     incremental: the paper's schedule (batch at steps 5, 15, 25, ...
                     with the serial chain solver, incremental steps between)
  --precision P      fp64 | fp32 (fp32: the FP32 chain solver in the RTL's order)
  --seed S           data-set seed                           (default 1)
  --gn               Gauss-Newton instead of Levenberg-Marquardt
  --out DIR          output folder                           (default build/results)
  --export FILE      write the problem (sensor data, noise, initial values) as JSON
  --export-linear FILE  write each factor's A and b at the initial values (JSON)
  --export-only      stop after writing the exports (no smoother run)
  --quiet            no progress line
  --help             this text

Writes DIR/model_<dataset>.json and the TUM trajectories
DIR/model_<dataset>_estimate.tum and DIR/model_<dataset>_truth.tum.
Exit status: 0 ok, 1 error, 2 a requested feature is not available.
)";

struct Options {
  std::string dataset = "walking";
  int keyframes = 200;
  int window = 30;
  std::string solver = "serial";
  std::string precision = "fp64";
  std::uint64_t seed = 1;
  bool gauss_newton = false;
  std::string out = "build/results";
  std::string export_file, export_linear_file;
  bool quiet = false;
  bool export_only = false;
};

[[noreturn]] void usageError(const std::string& msg) {
  std::cerr << "fga-model: " << msg << "\n(try --help)\n";
  std::exit(1);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usageError("option " + a + " needs a value");
      return argv[++i];
    };
    auto integer = [&](const std::string& v) -> long long {
      char* end = nullptr;
      const long long x = std::strtoll(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || x < 0) usageError("option " + a + ": bad number '" + v + "'");
      return x;
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "--dataset") {
      o.dataset = value();
    } else if (a == "--keyframes") {
      o.keyframes = static_cast<int>(integer(value()));
    } else if (a == "--window") {
      o.window = static_cast<int>(integer(value()));
    } else if (a == "--solver") {
      o.solver = value();
    } else if (a == "--precision") {
      o.precision = value();
    } else if (a == "--seed") {
      o.seed = static_cast<std::uint64_t>(integer(value()));
    } else if (a == "--gn") {
      o.gauss_newton = true;
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--export") {
      o.export_file = value();
    } else if (a == "--export-linear") {
      o.export_linear_file = value();
    } else if (a == "--export-only") {
      o.export_only = true;
    } else if (a == "--quiet") {
      o.quiet = true;
    } else {
      usageError("unknown option '" + a + "'");
    }
  }
  if (o.dataset != "walking" && o.dataset != "park" && o.dataset != "kitti-gps")
    usageError("unknown dataset '" + o.dataset + "'");
  if (o.solver != "dense" && o.solver != "serial" && o.solver != "parallel" && o.solver != "incremental")
    usageError("unknown solver '" + o.solver + "'");
  if (o.precision != "fp64" && o.precision != "fp32") usageError("unknown precision '" + o.precision + "'");
  if (o.window < 2) usageError("--window must be at least 2");
  if (o.keyframes == 1) usageError("--keyframes must be 0 or at least 2");
  return o;
}

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  using namespace fga;
  try {
    fga::LinearSolver solver;
    if (o.precision == "fp32") {
      if (o.solver != "serial" && o.solver != "incremental") {
        std::cerr << "fga-model: --precision fp32 with --solver " << o.solver
                  << ": not yet available (the FP32 model has the serial chain solver only)\n";
        return 2;
      }
      solver = [](const LinearWindow& w) { return toLinearSolution(solveChainFp32(w)); };
    } else if (o.solver == "dense") {
      solver = solveDense;
    } else if (o.solver == "parallel") {
      solver = solveChainParallel;
    } else {
      solver = solveChainSerial;
    }

    const auto t_start = std::chrono::steady_clock::now();
    DatasetOptions dopt;
    dopt.dataset = o.dataset;
    dopt.keyframes = o.keyframes;
    dopt.seed = o.seed;
    const Problem problem = makeDataset(dopt);
    const int n = problem.keyframes();

    if (!o.export_file.empty()) writeProblemJson(o.export_file, problem);
    if (!o.export_linear_file.empty()) writeLinearizationJson(o.export_linear_file, problem);
    if (o.export_only) return 0;

    SmootherOptions sopt;
    sopt.window = o.window;
    sopt.lm.gauss_newton = o.gauss_newton;
    sopt.paper_schedule = (o.solver == "incremental");
    FixedLagSmoother smoother(problem, solver, sopt);
    auto last_print = std::chrono::steady_clock::now();
    const auto progress = [&](int step, int total) {
      if (o.quiet) return;
      const auto now = std::chrono::steady_clock::now();
      if (step != total && now - last_print < std::chrono::milliseconds(200)) return;
      last_print = now;
      const double el = std::chrono::duration<double>(now - t_start).count();
      std::fprintf(stderr, "\rfga-model %s: keyframe %d/%d  %.1f s", o.dataset.c_str(), step, total, el);
      if (step == total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
    const SmootherResult res = smoother.run(progress);
    const double runtime = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

    std::vector<Pose3> est, truth;
    for (int i = 0; i < n; ++i) {
      est.push_back(res.estimate[i].pose());
      truth.push_back(problem.truth[i].pose());
    }
    const TrajectoryErrors err = trajectoryErrors(est, truth);
    std::vector<Pose3> next;
    for (int i = 0; i < n; ++i) next.push_back(res.next_at_marginalization[i].pose());
    const TrajectoryErrors err_joint = trajectoryErrors(est, truth, &next);
    double solve_sum = 0.0;
    for (double us : res.solve_us) solve_sum += us;
    const double solve_mean = res.solve_us.empty() ? 0.0 : solve_sum / res.solve_us.size();
    int gps_count = 0;
    for (const auto& g : problem.gps) gps_count += g ? 1 : 0;
    double path = 0.0;
    for (int i = 0; i + 1 < n; ++i) path += (truth[i + 1].p - truth[i].p).norm();

    std::filesystem::create_directories(o.out);
    const std::string base = o.out + "/model_" + o.dataset;
    writeTum(base + "_estimate.tum", problem.times, est);
    writeTum(base + "_truth.tum", problem.times, truth);
    {
      std::ofstream js(base + ".json");
      js << "{\n"
         << "  \"dataset\": \"" << o.dataset << "\",\n"
         << "  \"keyframes\": " << n << ",\n"
         << "  \"window\": " << o.window << ",\n"
         << "  \"solver\": \"" << o.solver << "\",\n"
         << "  \"precision\": \"" << o.precision << "\",\n"
         << "  \"optimizer\": \"" << (o.gauss_newton ? "gauss-newton" : "levenberg-marquardt") << "\",\n"
         << "  \"seed\": " << o.seed << ",\n"
         << "  \"duration_s\": " << num(problem.times.back()) << ",\n"
         << "  \"path_length_m\": " << num(path) << ",\n"
         << "  \"gps_fixes\": " << gps_count << ",\n"
         << "  \"rpe_rmse_m\": " << num(err.rpe_trans_rmse) << ",\n"
         << "  \"rpe_max_m\": " << num(err.rpe_trans_max) << ",\n"
         << "  \"rpe_rot_rmse_deg\": " << num(err.rpe_rot_rmse_deg) << ",\n"
         << "  \"rpe_rot_max_deg\": " << num(err.rpe_rot_max_deg) << ",\n"
         << "  \"rpe_joint_rmse_m\": " << num(err_joint.rpe_trans_rmse) << ",\n"
         << "  \"rpe_joint_max_m\": " << num(err_joint.rpe_trans_max) << ",\n"
         << "  \"ate_rmse_m\": " << num(err.ate_rmse) << ",\n"
         << "  \"ate_max_m\": " << num(err.ate_max) << ",\n"
         << "  \"steps\": " << res.steps << ",\n"
         << "  \"batch_steps\": " << res.batch_steps << ",\n"
         << "  \"incremental_steps\": " << res.incremental_steps << ",\n"
         << "  \"iterations\": " << res.iterations << ",\n"
         << "  \"iterations_per_step_mean\": " << num(res.steps ? double(res.iterations) / res.steps : 0.0) << ",\n"
         << "  \"linear_solves\": " << res.linear_solves << ",\n"
         << "  \"linear_solve_us_mean\": " << num(solve_mean) << ",\n"
         << "  \"chain_vs_dense_max_abs\": " << num(res.chain_vs_dense_max_abs) << ",\n"
         << "  \"compared_window_keyframes\": " << res.compared_window << ",\n"
         << "  \"fp32_vs_fp64_max_abs\": " << num(res.fp32_vs_fp64_max_abs) << ",\n"
         << "  \"fp32_vs_fp64_max_rel\": " << num(res.fp32_vs_fp64_max_rel) << ",\n"
         << "  \"macs_compressed_update\": " << res.macs_compressed_update << ",\n"
         << "  \"macs_compressed_evaluate\": " << res.macs_compressed_evaluate << ",\n"
         << "  \"macs_paper_update\": " << res.macs_paper_update << ",\n"
         << "  \"macs_paper_evaluate\": " << res.macs_paper_evaluate << ",\n"
         << "  \"runtime_s\": " << num(runtime) << "\n"
         << "}\n";
    }

    std::printf("\n%-24s %s\n", "dataset", o.dataset.c_str());
    std::printf("%-24s %d (%.1f s, %.0f m, %d GPS fixes)\n", "keyframes", n, problem.times.back(), path, gps_count);
    std::printf("%-24s %d, solver %s, %s, %s\n", "window", o.window, o.solver.c_str(), o.precision.c_str(),
                o.gauss_newton ? "Gauss-Newton" : "Levenberg-Marquardt");
    std::printf("%-24s %.4f m RMSE, %.4f m max\n", "RPE translation", err.rpe_trans_rmse, err.rpe_trans_max);
    std::printf("%-24s %.4f m RMSE, %.4f m max\n", "RPE (pairs as estimated)", err_joint.rpe_trans_rmse,
                err_joint.rpe_trans_max);
    std::printf("%-24s %.4f deg RMSE, %.4f deg max\n", "RPE rotation", err.rpe_rot_rmse_deg, err.rpe_rot_max_deg);
    std::printf("%-24s %.4f m RMSE, %.4f m max\n", "ATE (no alignment)", err.ate_rmse, err.ate_max);
    std::printf("%-24s %lld (%.2f per step), %lld linear solves\n", "iterations", res.iterations,
                res.steps ? double(res.iterations) / res.steps : 0.0, res.linear_solves);
    std::printf("%-24s %.1f us mean\n", "linear solve", solve_mean);
    std::printf("%-24s %.3g (first %d-keyframe window)\n", "chain vs dense max|d|", res.chain_vs_dense_max_abs,
                res.compared_window);
    std::printf("%-24s %.3g abs, %.3g rel (same window)\n", "FP32 vs FP64 max|d|", res.fp32_vs_fp64_max_abs,
                res.fp32_vs_fp64_max_rel);
    std::printf("%-24s %.3f M compressed, %.3f M paper form (Update + Evaluate)\n", "MACs per solve",
                (res.macs_compressed_update + res.macs_compressed_evaluate) * 1e-6,
                (res.macs_paper_update + res.macs_paper_evaluate) * 1e-6);
    std::printf("%-24s %.2f s\n", "run time", runtime);
    std::printf("%-24s %s.json, %s_{estimate,truth}.tum\n", "written", base.c_str(), base.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "fga-model: error: " << e.what() << "\n";
    return 1;
  }
}
