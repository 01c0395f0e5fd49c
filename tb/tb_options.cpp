#include "tb_options.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace fga::tb {

TbOptions& tbOptions() {
  static TbOptions options;
  return options;
}

void parseTbOptions(int& argc, char** argv) {
  TbOptions& o = tbOptions();
  if (const char* s = std::getenv("FGA_SEED")) o.seed = std::strtoull(s, nullptr, 0);
  if (const char* s = std::getenv("FGA_TRACE_DIR")) o.trace_dir = s;
  if (const char* s = std::getenv("FGA_SCALE")) o.scale = std::atof(s);
  if (const char* s = std::getenv("FGA_PHASE_LOG")) o.phase_log = *s && *s != '0';
  o.results_dir = FGA_RESULTS_DIR;
  if (const char* s = std::getenv("FGA_RESULTS_DIR")) o.results_dir = s;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (!std::strcmp(argv[i], "--seed") && has_value) {
      o.seed = std::strtoull(argv[++i], nullptr, 0);
    } else if (!std::strcmp(argv[i], "--trace-dir") && has_value) {
      o.trace_dir = argv[++i];
    } else if (!std::strcmp(argv[i], "--scale") && has_value) {
      o.scale = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--phase-log")) {
      o.phase_log = true;
    } else if (!std::strcmp(argv[i], "--help")) {
      std::printf(
          "bench options: --seed N (default 1), --trace-dir DIR (FST per test), --scale K\n"
          "  (vector counts x K), --phase-log (QR engine phase changes on stdout, for\n"
          "  scripts/column_timeline.py); env FGA_SEED, FGA_TRACE_DIR, FGA_SCALE,\n"
          "  FGA_PHASE_LOG=1, FGA_RESULTS_DIR.\n"
          "GoogleTest options follow.\n");
      argv[out++] = argv[i];
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  argv[argc] = nullptr;
  std::printf("bench seed %llu, scale %g%s%s\n", static_cast<unsigned long long>(o.seed), o.scale,
              o.trace_dir.empty() ? "" : ", traces in ", o.trace_dir.c_str());
}

std::string traceFileForCurrentTest() {
  const TbOptions& o = tbOptions();
  if (o.trace_dir.empty()) return "";
  std::filesystem::create_directories(o.trace_dir);
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "run";
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  return o.trace_dir + "/" + name + ".fst";
}

void writeResult(const std::string& relative, const std::string& text) {
  const std::filesystem::path path = std::filesystem::path(tbOptions().results_dir) / relative;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream f(path);
  f << text;
}

}  // namespace fga::tb
