#pragma once
// Options every bench takes: --seed N, --trace-dir DIR (one FST per test), --scale K,
// --phase-log (the QR engine's units print their phase changes: +fga_phase_log).
// Environment variables FGA_SEED, FGA_TRACE_DIR, FGA_SCALE and FGA_PHASE_LOG=1 do the same
// for ctest runs.

#include <cstdint>
#include <string>

namespace fga::tb {

struct TbOptions {
  std::uint64_t seed = 1;
  std::string trace_dir;  // empty: waveforms off
  double scale = 1.0;     // vector counts multiply by this (make test-long: 100)
  std::string results_dir;
  bool phase_log = false;  // +fga_phase_log to every model (scripts/column_timeline.py)
};

TbOptions& tbOptions();
// Parses and removes the bench's own arguments; prints the seed.
void parseTbOptions(int& argc, char** argv);
// The FST file for the current GoogleTest test, or "" when tracing is off.
std::string traceFileForCurrentTest();
// Writes text to results_dir/relative, creating folders.
void writeResult(const std::string& relative, const std::string& text);

}  // namespace fga::tb
