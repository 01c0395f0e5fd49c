#pragma once
// Layered bench for fga_top (docs/verification.md "Chain solver"):
//   RtlSim<Vfga_top>  clock, reset, tracing (tb/rtl_sim.hpp)
//   AxilMaster        AXI4-Lite writes and reads with random timing; never checks values
//   AxisSource        sends problem words with random idle cycles; never checks
//   AxisSink          random back-pressure on the result stream; collects one frame
//   ChainScoreboard   the model's expected result words, compared word by word
//   ChainBench::solve start through the registers, stream, collect, check, read back
//                     the registers; a watchdog turns a hang into a failure.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "fga/stream.hpp"
#include "rtl_sim.hpp"

namespace fga::tb {

// Register map (docs/registers.md).
enum ChainReg : std::uint32_t {
  kRegCtrl = 0x00,
  kRegStatus = 0x04,
  kRegModes = 0x08,
  kRegError = 0x0C,
  kRegFlags = 0x10,
  kRegResult = 0x14,
  kRegKeyframes = 0x18,
  kRegMode = 0x1C,
  kRegLambda = 0x20,
  kRegCycLoad = 0x24,
  kRegCycElim = 0x28,
  kRegCycBsub = 0x2C,
  kRegCycTotal = 0x30,
  kRegProblems = 0x34,
  kRegMemWords = 0x38,
  kRegId = 0x3C,
};

struct ChainTiming {
  double in_idle = 0.1;       // s_axis_tvalid low between words
  double out_stall = 0.2;     // m_axis_tready low
  double axil_delay = 0.3;    // per-cycle chance that an AXI4-Lite valid / ready waits
};

// One AXI4-Lite transaction at a time, every valid and ready with random delays.
template <class Top>
class AxilMaster {
 public:
  AxilMaster(std::mt19937_64& rng, const ChainTiming& t) : rng_(rng), t_(t) {}
  void write(std::uint32_t addr, std::uint32_t data) { ops_.push_back(Op{true, addr, data, nullptr}); }
  void read(std::uint32_t addr, std::function<void(std::uint32_t, unsigned)> done) {
    ops_.push_back(Op{false, addr, 0, std::move(done)});
  }
  bool idle() const { return ops_.empty(); }
  unsigned lastWriteResp() const { return bresp_; }
  // Drives this cycle's inputs.
  void drive(Top& t) {
    t.s_awvalid_i = 0;
    t.s_wvalid_i = 0;
    t.s_bready_i = 0;
    t.s_arvalid_i = 0;
    t.s_rready_i = 0;
    if (ops_.empty()) return;
    const Op& op = ops_.front();
    if (op.write) {
      if (!aw_done_ && (aw_on_ || chance())) aw_on_ = true;
      if (!w_done_ && (w_on_ || chance())) w_on_ = true;
      t.s_awvalid_i = aw_on_;
      t.s_awaddr_i = op.addr;
      t.s_wvalid_i = w_on_;
      t.s_wdata_i = op.data;
      t.s_wstrb_i = 0xF;
      t.s_bready_i = aw_done_ && w_done_ && chance();
    } else {
      if (!ar_done_ && (ar_on_ || chance())) ar_on_ = true;
      t.s_arvalid_i = ar_on_;
      t.s_araddr_i = op.addr;
      t.s_rready_i = ar_done_ && chance();
    }
  }
  // After the inputs settled (clock low): which handshakes happen at this edge.
  void sample(Top& t) {
    if (ops_.empty()) return;
    Op& op = ops_.front();
    if (op.write) {
      if (t.s_awvalid_i && t.s_awready_o) aw_done_ = true, aw_on_ = false;
      if (t.s_wvalid_i && t.s_wready_o) w_done_ = true, w_on_ = false;
      if (t.s_bready_i && t.s_bvalid_o) {
        bresp_ = t.s_bresp_o;
        finish();
      }
    } else {
      if (t.s_arvalid_i && t.s_arready_o) ar_done_ = true, ar_on_ = false;
      if (t.s_rready_i && t.s_rvalid_o) {
        auto done = op.done;
        const std::uint32_t data = t.s_rdata_o;
        const unsigned resp = t.s_rresp_o;
        finish();
        if (done) done(data, resp);
      }
    }
  }
  std::size_t transactions() const { return transactions_; }

 private:
  struct Op {
    bool write;
    std::uint32_t addr, data;
    std::function<void(std::uint32_t, unsigned)> done;
  };
  bool chance() { return u_(rng_) >= t_.axil_delay; }
  void finish() {
    ops_.pop_front();
    aw_on_ = w_on_ = ar_on_ = aw_done_ = w_done_ = ar_done_ = false;
    ++transactions_;
  }
  std::mt19937_64& rng_;
  const ChainTiming& t_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  std::deque<Op> ops_;
  bool aw_on_ = false, w_on_ = false, ar_on_ = false;
  bool aw_done_ = false, w_done_ = false, ar_done_ = false;
  unsigned bresp_ = 0;
  std::size_t transactions_ = 0;
};

// The problem's words; a word once offered stays until taken (AXI4-Stream).
class AxisSource {
 public:
  AxisSource(std::mt19937_64& rng, const ChainTiming& t) : rng_(rng), t_(t) {}
  void load(const std::vector<AxisWord>& words) {
    words_ = words;
    next_ = 0;
    offered_ = false;
  }
  bool next(std::uint32_t* data, bool* last) {
    if (next_ >= words_.size()) return false;
    if (!offered_ && u_(rng_) < t_.in_idle) return false;
    offered_ = true;
    *data = words_[next_].data;
    *last = words_[next_].last;
    return true;
  }
  void taken() {
    offered_ = false;
    ++next_;
  }
  bool done() const { return next_ >= words_.size(); }
  std::size_t sent() const { return next_; }

 private:
  std::mt19937_64& rng_;
  const ChainTiming& t_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  std::vector<AxisWord> words_;
  std::size_t next_ = 0;
  bool offered_ = false;
};

struct ChainResult {
  std::vector<AxisWord> words;       // received, TLAST included
  std::size_t compared = 0;
  std::size_t mismatches = 0;
  std::string first_mismatch;
  bool watchdog = false;
  std::uint64_t cycles = 0;          // bench cycles from start to the status word
  std::uint32_t regs_status = 0, regs_error = 0, regs_result = 0, regs_flags = 0;
  std::uint32_t regs_keyframes = 0, regs_problems = 0, regs_mem_words = 0;
  std::uint32_t cyc_load = 0, cyc_elim = 0, cyc_bsub = 0, cyc_total = 0;
};

// Compares a received frame with the model's, word by word.
inline void compareFrames(const std::vector<AxisWord>& expected, ChainResult& r) {
  const std::size_t n = std::max(expected.size(), r.words.size());
  for (std::size_t i = 0; i < n; ++i) {
    const bool have = i < r.words.size(), want = i < expected.size();
    const bool same = have && want && r.words[i].data == expected[i].data &&
                      r.words[i].last == expected[i].last;
    if (have && want) ++r.compared;
    if (!same) {
      if (r.mismatches == 0) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "word %zu of %zu: got %s%08x, want %s%08x", i, expected.size(),
                      have ? "" : "(none) ", have ? r.words[i].data : 0u, want ? "" : "(none) ",
                      want ? expected[i].data : 0u);
        r.first_mismatch = buf;
      }
      ++r.mismatches;
    }
  }
}

template <class Top>
class ChainBench {
 public:
  explicit ChainBench(std::uint64_t seed, ChainTiming timing = ChainTiming(), unsigned mutant = 0,
                      const std::string& traceFile = "")
      : rng_(seed), timing_(timing), sim_(seed, traceFile, mutant),
        axil_(rng_, timing_), src_(rng_, timing_) {
    reset();
  }
  void reset() {
    sim_.reset([](Top& t) {
      t.s_axis_tvalid_i = 0;
      t.s_axis_tdata_i = 0;
      t.s_axis_tlast_i = 0;
      t.m_axis_tready_i = 0;
      t.s_awvalid_i = 0;
      t.s_wvalid_i = 0;
      t.s_bready_i = 0;
      t.s_arvalid_i = 0;
      t.s_rready_i = 0;
      t.s_awaddr_i = 0;
      t.s_araddr_i = 0;
      t.s_wdata_i = 0;
      t.s_wstrb_i = 0;
    });
  }
  Top& top() { return sim_.top(); }

  // One clock: the AXI4-Lite master, the stream source and sink drive, then the edge.
  // Returns true when a handshake happened (progress for the watchdog).
  bool cycle(std::vector<AxisWord>* received) {
    Top& t = sim_.top();
    axil_.drive(t);
    std::uint32_t data = 0;
    bool last = false;
    const bool offer = src_.next(&data, &last);
    t.s_axis_tvalid_i = offer;
    t.s_axis_tdata_i = data;
    t.s_axis_tlast_i = last;
    t.m_axis_tready_i = u_(rng_) >= timing_.out_stall;
    sim_.evalLow();
    const std::size_t before = axil_.transactions();
    axil_.sample(t);
    bool progress = axil_.transactions() != before;
    if (offer && t.s_axis_tready_o) {
      src_.taken();
      progress = true;
    }
    if (t.m_axis_tvalid_o && t.m_axis_tready_i) {
      if (received) received->push_back(AxisWord{t.m_axis_tdata_o, bool(t.m_axis_tlast_o)});
      progress = true;
    }
    sim_.edge();
    return progress;
  }

  // Start through CTRL, stream the problem, take its result frame (up to TLAST), read
  // the registers back. abortAfterWords > 0: return once that many input words are in.
  ChainResult solve(const std::vector<AxisWord>& in, const std::vector<AxisWord>& expected,
                    std::size_t abortAfterWords = 0, std::uint64_t watchdog = 200000) {
    ChainResult r;
    axil_.write(kRegCtrl, 1);
    src_.load(in);
    std::uint64_t idle = 0;
    const std::uint64_t start = sim_.cycles();
    while (r.words.empty() || !r.words.back().last) {
      if (abortAfterWords > 0 && src_.sent() >= abortAfterWords) return r;
      idle = cycle(&r.words) ? 0 : idle + 1;
      if (idle > watchdog) {
        r.watchdog = true;
        sim_.flushTrace();
        return r;
      }
    }
    r.cycles = sim_.cycles() - start;
    readRegisters(r);
    compareFrames(expected, r);
    if (r.mismatches) sim_.flushTrace();
    return r;
  }

  // Software's view: poll STATUS until done (the done bit follows the status word's
  // acceptance by a few cycles), then read the rest.
  void readRegisters(ChainResult& r) {
    auto into = [](std::uint32_t* dst) { return [dst](std::uint32_t v, unsigned) { *dst = v; }; };
    for (int poll = 0; poll < 100 && !(r.regs_status & 0x2u); ++poll) {
      axil_.read(kRegStatus, into(&r.regs_status));
      runAxil();
    }
    axil_.read(kRegError, into(&r.regs_error));
    axil_.read(kRegResult, into(&r.regs_result));
    axil_.read(kRegFlags, into(&r.regs_flags));
    axil_.read(kRegKeyframes, into(&r.regs_keyframes));
    axil_.read(kRegProblems, into(&r.regs_problems));
    axil_.read(kRegMemWords, into(&r.regs_mem_words));
    axil_.read(kRegCycLoad, into(&r.cyc_load));
    axil_.read(kRegCycElim, into(&r.cyc_elim));
    axil_.read(kRegCycBsub, into(&r.cyc_bsub));
    axil_.read(kRegCycTotal, into(&r.cyc_total));
    runAxil();
  }
  std::uint32_t readReg(std::uint32_t addr, unsigned* resp = nullptr) {
    std::uint32_t v = 0;
    unsigned rr = 0;
    axil_.read(addr, [&v, &rr](std::uint32_t d, unsigned x) { v = d, rr = x; });
    runAxil();
    if (resp) *resp = rr;
    return v;
  }
  unsigned writeReg(std::uint32_t addr, std::uint32_t data) {
    axil_.write(addr, data);
    runAxil();
    return axil_.lastWriteResp();
  }

 private:
  void runAxil() {
    for (int i = 0; i < 10000 && !axil_.idle(); ++i) cycle(nullptr);
    if (!axil_.idle()) throw std::runtime_error("AXI4-Lite transaction hung (10,000 cycles)");
  }
  std::mt19937_64 rng_;
  ChainTiming timing_;
  RtlSim<Top> sim_;
  AxilMaster<Top> axil_;
  AxisSource src_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
};

}  // namespace fga::tb
