// Bench of fga_axil_regs, the AXI4-Lite register file of the top: a randomly timed
// AXI4-Lite master (random AW / W / AR delays, AW before W, W before AW or in the same
// cycle, random BREADY / RREADY back-pressure), random core inputs, a register model
// that predicts every read and write response, and a monitor that checks the AXI
// handshake rules on both sides (valid held until ready, payload stable meanwhile, no
// response without its request) and start_o cycle by cycle.
//
// Layers: RtlSim (clock, reset, trace), AxilMaster and CoreDriver (drive, never check),
// AxilMonitor (observes the ports, checks the protocol, never drives), Scoreboard
// (the register model; compares).
//
// The model relies on the timing fga_axil_regs.sv documents: a write takes effect at
// the clock edge that raises a new BVALID (start_o is high in that cycle); a read
// samples the registers and the core inputs at its AR handshake edge.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <memory>
#include <random>
#include <string>

#include "Vfga_axil_regs.h"
#include "rtl_sim.hpp"
#include "tb_options.hpp"

namespace fga::tb {
namespace {

using Top = Vfga_axil_regs;

constexpr std::uint32_t kIdValue = 0x4647'4101u;
constexpr std::uint32_t kSupportedModes = 0x0000'0001u;  // the RTL's default
constexpr std::uint8_t kOkay = 0;
constexpr std::uint8_t kSlvErr = 2;

// Byte addresses of the register map.
constexpr std::uint8_t kCtrl = 0x00, kStatus = 0x04, kModes = 0x08, kError = 0x0C;
constexpr std::uint8_t kFlags = 0x10, kResult = 0x14, kKeyframes = 0x18, kMode = 0x1C;
constexpr std::uint8_t kLambda = 0x20, kCycLoad = 0x24, kCycElim = 0x28, kCycBsub = 0x2C;
constexpr std::uint8_t kCycTotal = 0x30, kProblems = 0x34, kMemWords = 0x38, kId = 0x3C;

constexpr std::uint64_t kWatchdogCycles = 2000;  // no handshake for this long: a hang

std::size_t scaled(std::size_t n) {
  return std::max<std::size_t>(1, static_cast<std::size_t>(double(n) * tbOptions().scale));
}

std::string hex(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}

// Checker faults, injected on purpose to see that each checker can fail.
enum class Fault { kNone, kReadValue, kWriteResp, kStart, kNoBready, kMasterDropsValid };

// ---------------------------------------------------------------------------
// What was checked, and the failures
// ---------------------------------------------------------------------------
struct Checks {
  std::size_t reads = 0, writes = 0;           // responses compared with the model
  std::size_t slverr_reads = 0, slverr_writes = 0;
  std::size_t starts_expected = 0, starts_seen = 0;
  std::size_t aw_first = 0, w_first = 0, same_cycle = 0;  // handshake order of AW and W
  std::size_t b_stalls = 0, r_stalls = 0, aw_stalls = 0;  // valid high, ready low
  std::size_t read_errors = 0, resp_errors = 0, start_errors = 0, protocol_errors = 0;
  bool watchdog = false;
  std::string first;

  std::size_t errors() const {
    return read_errors + resp_errors + start_errors + protocol_errors + (watchdog ? 1 : 0);
  }
  void fail(std::size_t* counter, std::uint64_t cycle, const std::string& what) {
    ++*counter;
    if (first.empty()) first = "cycle " + std::to_string(cycle) + ": " + what;
  }
};

// ---------------------------------------------------------------------------
// Drivers
// ---------------------------------------------------------------------------
struct Timing {
  double p_wait;     // chance that a valid waits at all before it rises
  int max_wait;      // then 1..max_wait cycles
  double p_bready;   // per cycle
  double p_rready;
};
constexpr Timing kMixed{0.5, 12, 0.6, 0.6};
constexpr Timing kFullRate{0.0, 0, 1.0, 1.0};
constexpr Timing kBackPressure{0.3, 4, 0.15, 0.15};

struct WriteOp {
  std::uint8_t addr;
  std::uint32_t data;
  std::uint8_t strb;
};

// The AXI4-Lite master: one write op at a time on AW + W (the next once both halves are
// taken), one read op at a time on AR; no limit on responses outstanding, so the
// slave's back-pressure is what limits them. Payload lines carry noise when not valid.
class AxilMaster {
 public:
  AxilMaster(std::uint64_t seed, Fault fault) : rng_(seed), fault_(fault) {}
  void setTiming(const Timing& t) { timing_ = t; }
  void pushWrite(const WriteOp& op) { writes_.push_back(op); }
  void pushRead(std::uint8_t addr) { reads_.push_back(addr); }
  bool idle() const {
    return writes_.empty() && reads_.empty() && !w_active_ && !r_active_ && b_owed_ == 0 &&
           r_owed_ == 0;
  }

  void drive(Top& t) {
    if (!w_active_ && !writes_.empty()) {
      w_ = writes_.front();
      writes_.pop_front();
      w_active_ = true;
      aw_done_ = w_done_ = false;
      // Order of the two valids: AW first, W first or the same cycle.
      const int first = randomWait();
      const int second = first + 1 + randomWait();
      switch (pick(3)) {
        case 0: aw_wait_ = first, w_wait_ = second; break;
        case 1: aw_wait_ = second, w_wait_ = first; break;
        default: aw_wait_ = w_wait_ = first; break;
      }
    }
    if (!r_active_ && !reads_.empty()) {
      ar_addr_ = reads_.front();
      reads_.pop_front();
      r_active_ = true;
      ar_wait_ = randomWait();
    }
    t.s_awvalid_i = w_active_ && !aw_done_ && aw_wait_ == 0;
    if (fault_ == Fault::kMasterDropsValid && aw_held_ && !dropped_) {
      t.s_awvalid_i = 0;  // a protocol violation the monitor must see
      dropped_ = true;
    }
    t.s_awaddr_i = t.s_awvalid_i ? w_.addr : static_cast<std::uint8_t>(rng_());
    t.s_wvalid_i = w_active_ && !w_done_ && w_wait_ == 0;
    t.s_wdata_i = t.s_wvalid_i ? w_.data : static_cast<std::uint32_t>(rng_());
    t.s_wstrb_i = t.s_wvalid_i ? w_.strb : static_cast<std::uint8_t>(rng_() & 0xF);
    t.s_arvalid_i = r_active_ && ar_wait_ == 0;
    t.s_araddr_i = t.s_arvalid_i ? ar_addr_ : static_cast<std::uint8_t>(rng_());
    t.s_bready_i = fault_ != Fault::kNoBready && chance(timing_.p_bready);
    t.s_rready_i = chance(timing_.p_rready);
  }

  // The handshakes of the cycle just driven and evaluated.
  void update(const Top& t) {
    aw_held_ = t.s_awvalid_i && !t.s_awready_o;
    if (t.s_awvalid_i && t.s_awready_o) aw_done_ = true;
    if (w_active_ && !aw_done_ && aw_wait_ > 0) --aw_wait_;
    if (t.s_wvalid_i && t.s_wready_o) w_done_ = true;
    if (w_active_ && !w_done_ && w_wait_ > 0) --w_wait_;
    if (w_active_ && aw_done_ && w_done_) {
      w_active_ = false;
      ++b_owed_;
    }
    if (t.s_bvalid_o && t.s_bready_i && b_owed_ > 0) --b_owed_;
    if (t.s_arvalid_i && t.s_arready_o) {
      r_active_ = false;
      ++r_owed_;
    } else if (r_active_ && ar_wait_ > 0) {
      --ar_wait_;
    }
    if (t.s_rvalid_o && t.s_rready_i && r_owed_ > 0) --r_owed_;
  }

 private:
  bool chance(double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  int randomWait() { return chance(timing_.p_wait) ? 1 + pick(std::max(1, timing_.max_wait)) : 0; }

  std::mt19937_64 rng_;
  Fault fault_;
  Timing timing_ = kMixed;
  std::deque<WriteOp> writes_;
  std::deque<std::uint8_t> reads_;
  WriteOp w_{};
  bool w_active_ = false, aw_done_ = false, w_done_ = false;
  int aw_wait_ = 0, w_wait_ = 0;
  bool r_active_ = false;
  std::uint8_t ar_addr_ = 0;
  int ar_wait_ = 0;
  int b_owed_ = 0, r_owed_ = 0;
  bool aw_held_ = false, dropped_ = false;
};

// The core's side: random busy, done pulses with status words, pass-through values
// that change under the reads; or, in directed tests, done pulses on request. The
// status word carries noise between done pulses: only done_i may latch it.
class CoreDriver {
 public:
  explicit CoreDriver(std::uint64_t seed) : rng_(seed) {}
  void setRandom(bool on) { random_ = on; }
  void queueDone(std::uint32_t status) { dones_.push_back(status); }
  void setInputs(std::uint32_t value) { fixed_ = value; }  // directed: all pass-throughs
  bool idle() const { return dones_.empty(); }

  void drive(Top& t) {
    t.done_i = 0;
    t.status_word_i = static_cast<std::uint32_t>(rng_());
    if (random_) {
      if (chance(0.1)) t.busy_i = !t.busy_i;
      if (chance(0.05)) {
        t.done_i = 1;
        t.status_word_i = randomStatus();
      }
      std::uint32_t* inputs[] = {&t.keyframes_i, &t.mode_i,     &t.lambda_i,
                                 &t.cyc_load_i,  &t.cyc_elim_i, &t.cyc_bsub_i,
                                 &t.cyc_total_i, &t.mem_words_i};
      for (std::uint32_t* in : inputs)
        if (chance(0.15)) *in = static_cast<std::uint32_t>(rng_());
      return;
    }
    t.busy_i = 0;
    t.keyframes_i = fixed_ ^ 0x1111'1111u;
    t.mode_i = fixed_ ^ 0x2222'2222u;
    t.lambda_i = fixed_ ^ 0x3333'3333u;
    t.cyc_load_i = fixed_ ^ 0x4444'4444u;
    t.cyc_elim_i = fixed_ ^ 0x5555'5555u;
    t.cyc_bsub_i = fixed_ ^ 0x6666'6666u;
    t.cyc_total_i = fixed_ ^ 0x7777'7777u;
    t.mem_words_i = fixed_ ^ 0x8888'8888u;
    if (!dones_.empty()) {
      t.done_i = 1;
      t.status_word_i = dones_.front();
      dones_.pop_front();
    }
  }

 private:
  bool chance(double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }
  // Half the problems succeed (error 0), the rest carry an error code; flags and the
  // upper bits are random.
  std::uint32_t randomStatus() {
    std::uint32_t w = static_cast<std::uint32_t>(rng_()) & 0xFFFF'FF00u;
    if (chance(0.5)) w |= static_cast<std::uint32_t>(rng_() & 0xFF);
    return w;
  }

  std::mt19937_64 rng_;
  bool random_ = true;
  std::uint32_t fixed_ = 0;
  std::deque<std::uint32_t> dones_;
};

// ---------------------------------------------------------------------------
// Monitor: what happened on the ports in one cycle, and the AXI rules
// ---------------------------------------------------------------------------
struct PortSnapshot {
  bool awvalid, awready, wvalid, wready, bvalid, bready, arvalid, arready, rvalid, rready;
  std::uint8_t awaddr, wstrb, bresp, araddr, rresp;
  std::uint32_t wdata, rdata;
};

struct CycleEvents {
  bool aw = false, w = false, ar = false;  // handshakes this cycle
  bool new_b = false, new_r = false;       // a response appeared this cycle
  PortSnapshot now{};
};

class AxilMonitor {
 public:
  void restart() { have_prev_ = false; }
  CycleEvents observe(const Top& t, std::uint64_t cycle, Checks* checks) {
    CycleEvents ev;
    PortSnapshot& s = ev.now;
    s = PortSnapshot{t.s_awvalid_i != 0, t.s_awready_o != 0, t.s_wvalid_i != 0, t.s_wready_o != 0,
                     t.s_bvalid_o != 0,  t.s_bready_i != 0,  t.s_arvalid_i != 0, t.s_arready_o != 0,
                     t.s_rvalid_o != 0,  t.s_rready_i != 0,  t.s_awaddr_i,       t.s_wstrb_i,
                     t.s_bresp_o,        t.s_araddr_i,       t.s_rresp_o,        t.s_wdata_i,
                     t.s_rdata_o};
    ev.aw = s.awvalid && s.awready;
    ev.w = s.wvalid && s.wready;
    ev.ar = s.arvalid && s.arready;
    ev.new_b = s.bvalid && (!have_prev_ || !prev_.bvalid || prev_.bready);
    ev.new_r = s.rvalid && (!have_prev_ || !prev_.rvalid || prev_.rready);
    if (s.bvalid && !s.bready) ++checks->b_stalls;
    if (s.rvalid && !s.rready) ++checks->r_stalls;
    if (s.awvalid && !s.awready) ++checks->aw_stalls;
    if (have_prev_) {
      const PortSnapshot& p = prev_;
      auto rule = [&](bool ok, const char* what) {
        if (!ok) checks->fail(&checks->protocol_errors, cycle, what);
      };
      if (p.awvalid && !p.awready)
        rule(s.awvalid && s.awaddr == p.awaddr, "AWVALID/AWADDR changed before AWREADY");
      if (p.wvalid && !p.wready)
        rule(s.wvalid && s.wdata == p.wdata && s.wstrb == p.wstrb,
             "WVALID/WDATA/WSTRB changed before WREADY");
      if (p.arvalid && !p.arready)
        rule(s.arvalid && s.araddr == p.araddr, "ARVALID/ARADDR changed before ARREADY");
      if (p.bvalid && !p.bready)
        rule(s.bvalid && s.bresp == p.bresp, "BVALID/BRESP changed before BREADY");
      if (p.rvalid && !p.rready)
        rule(s.rvalid && s.rdata == p.rdata && s.rresp == p.rresp,
             "RVALID/RDATA/RRESP changed before RREADY");
    }
    prev_ = s;
    have_prev_ = true;
    return ev;
  }

 private:
  PortSnapshot prev_{};
  bool have_prev_ = false;
};

// ---------------------------------------------------------------------------
// Scoreboard: the register model and the requests waiting for their responses
// ---------------------------------------------------------------------------
struct CoreSample {  // the core inputs of one cycle, as the slave saw them
  bool busy = false, done = false;
  std::uint32_t status = 0, keyframes = 0, mode = 0, lambda = 0, cyc_load = 0, cyc_elim = 0,
                cyc_bsub = 0, cyc_total = 0, mem_words = 0;
  static CoreSample of(const Top& t) {
    CoreSample c;
    c.busy = t.busy_i;
    c.done = t.done_i;
    c.status = t.status_word_i;
    c.keyframes = t.keyframes_i;
    c.mode = t.mode_i;
    c.lambda = t.lambda_i;
    c.cyc_load = t.cyc_load_i;
    c.cyc_elim = t.cyc_elim_i;
    c.cyc_bsub = t.cyc_bsub_i;
    c.cyc_total = t.cyc_total_i;
    c.mem_words = t.mem_words_i;
    return c;
  }
};

class RegisterModel {
 public:
  void reset() {
    done_ = false;
    last_status_ = 0;
    problems_ = 0;
  }
  // One clock edge: the core inputs of the cycle before it, and whether a start took
  // effect at it. A done pulse and a start in the same cycle leave done set.
  void edge(const CoreSample& in, bool start) {
    done_ = in.done || (done_ && !start);
    if (in.done) {
      last_status_ = in.status;
      ++problems_;
    }
  }
  // The value and RRESP of a read at `addr` in a cycle with core inputs `in`.
  std::uint32_t read(std::uint8_t addr, const CoreSample& in, std::uint8_t* resp) const {
    *resp = kOkay;
    const std::uint32_t error = last_status_ & 0xFFu;
    switch (addr & 0xFCu) {
      case kCtrl: return 0;
      case kStatus: return (error != 0 ? 4u : 0u) | (done_ ? 2u : 0u) | (in.busy ? 1u : 0u);
      case kModes: return kSupportedModes;
      case kError: return error;
      case kFlags: return (last_status_ >> 8) & 0x1Fu;
      case kResult: return last_status_;
      case kKeyframes: return in.keyframes;
      case kMode: return in.mode;
      case kLambda: return in.lambda;
      case kCycLoad: return in.cyc_load;
      case kCycElim: return in.cyc_elim;
      case kCycBsub: return in.cyc_bsub;
      case kCycTotal: return in.cyc_total;
      case kProblems: return problems_;
      case kMemWords: return in.mem_words;
      case kId: return kIdValue;
      default: *resp = kSlvErr; return 0;
    }
  }
  static std::uint8_t writeResp(std::uint8_t addr) {
    return (addr & 0xFCu) == kCtrl ? kOkay : kSlvErr;
  }
  static bool writeStarts(const WriteOp& w) {
    return (w.addr & 0xFCu) == kCtrl && (w.strb & 1u) && (w.data & 1u);
  }

 private:
  bool done_ = false;
  std::uint32_t last_status_ = 0;
  std::uint32_t problems_ = 0;
};

class Scoreboard {
 public:
  explicit Scoreboard(Fault fault) : fault_(fault) {}
  void reset() {
    model_.reset();
    aw_.clear();
    w_.clear();
    r_.clear();
    have_prev_core_ = false;
  }
  bool drained() const { return aw_.empty() && w_.empty() && r_.empty(); }
  std::uint32_t lastReadData() const { return last_rdata_; }
  std::uint8_t lastReadResp() const { return last_rresp_; }
  std::uint8_t lastWriteResp() const { return last_bresp_; }

  // One cycle, observed with its inputs driven: the edge before it, its responses,
  // then its requests (a read is predicted from the state its AR handshake sees).
  void cycle(const Top& t, const CycleEvents& ev, std::uint64_t cycle, Checks* checks) {
    bool start = false;
    if (ev.new_b) {
      if (aw_.empty() || w_.empty() || aw_.front().cycle >= cycle || w_.front().cycle >= cycle) {
        checks->fail(&checks->protocol_errors, cycle, "BVALID without both AW and W taken");
      } else {
        const Req a = aw_.front(), d = w_.front();
        aw_.pop_front();
        w_.pop_front();
        const WriteOp op{a.addr, d.data, d.strb};
        std::uint8_t expected = RegisterModel::writeResp(op.addr);
        if (fault_ == Fault::kWriteResp) expected = kOkay;
        start = RegisterModel::writeStarts(op);
        if (start) ++checks->starts_expected;
        if (fault_ == Fault::kStart && (op.addr & 0xFCu) == kCtrl) start = true;
        ++checks->writes;
        if (expected == kSlvErr) ++checks->slverr_writes;
        if (ev.now.bresp != expected)
          checks->fail(&checks->resp_errors, cycle,
                       "write " + hex(op.addr) + " BRESP " + std::to_string(ev.now.bresp) +
                           ", model " + std::to_string(expected));
        last_bresp_ = ev.now.bresp;
        if (a.cycle < d.cycle) ++checks->aw_first;
        else if (d.cycle < a.cycle) ++checks->w_first;
        else ++checks->same_cycle;
      }
    }
    // start_o belongs to the write whose response appears in this cycle, and only to it.
    if (t.start_o) ++checks->starts_seen;
    if ((t.start_o != 0) != start)
      checks->fail(&checks->start_errors, cycle,
                   std::string("start_o ") + (t.start_o ? "1" : "0") + ", model " +
                       (start ? "1" : "0"));
    if (have_prev_core_) model_.edge(prev_core_, start);

    if (ev.new_r) {
      if (r_.empty() || r_.front().cycle >= cycle) {
        checks->fail(&checks->protocol_errors, cycle, "RVALID without an AR taken");
      } else {
        const Req rq = r_.front();
        r_.pop_front();
        ++checks->reads;
        if (rq.resp == kSlvErr) ++checks->slverr_reads;
        if (ev.now.rdata != rq.data || ev.now.rresp != rq.resp)
          checks->fail(&checks->read_errors, cycle,
                       "read " + hex(rq.addr) + ": " + hex(ev.now.rdata) + " resp " +
                           std::to_string(ev.now.rresp) + ", model " + hex(rq.data) + " resp " +
                           std::to_string(rq.resp));
        last_rdata_ = ev.now.rdata;
        last_rresp_ = ev.now.rresp;
      }
    }

    const CoreSample core = CoreSample::of(t);
    if (ev.aw) aw_.push_back(Req{ev.now.awaddr, 0, 0, 0, cycle});
    if (ev.w) w_.push_back(Req{0, ev.now.wdata, ev.now.wstrb, 0, cycle});
    if (ev.ar) {
      Req rq{ev.now.araddr, 0, 0, 0, cycle};
      rq.data = model_.read(rq.addr, core, &rq.resp);
      if (fault_ == Fault::kReadValue && (rq.addr & 0xFCu) == kProblems) rq.data ^= 1u;
      r_.push_back(rq);
    }
    prev_core_ = core;
    have_prev_core_ = true;
  }

 private:
  struct Req {
    std::uint8_t addr;
    std::uint32_t data;
    std::uint8_t strb;  // W: WSTRB
    std::uint8_t resp;  // AR: the predicted RRESP
    std::uint64_t cycle;
  };
  Fault fault_;
  RegisterModel model_;
  std::deque<Req> aw_, w_, r_;
  CoreSample prev_core_;
  bool have_prev_core_ = false;
  std::uint32_t last_rdata_ = 0;
  std::uint8_t last_rresp_ = 0, last_bresp_ = 0;
};

// ---------------------------------------------------------------------------
// The bench
// ---------------------------------------------------------------------------
class AxilBench {
 public:
  explicit AxilBench(std::uint64_t salt, Fault fault = Fault::kNone)
      : seed_(tbOptions().seed * 1000003u + salt),
        sim_(std::make_unique<RtlSim<Top>>(seed_, traceFileForCurrentTest())),
        master_(seed_ ^ 0xA5A5u, fault),
        core_(seed_ ^ 0x5A5Au),
        scoreboard_(fault),
        rng_(seed_) {
    reset();
  }

  Checks& checks() { return checks_; }
  AxilMaster& master() { return master_; }
  CoreDriver& core() { return core_; }
  std::mt19937_64& rng() { return rng_; }

  // Reset with both sides idle (the AXI rule: a reset ends every transaction).
  void reset() {
    sim_->reset([](Top& t) {
      t.s_awvalid_i = t.s_wvalid_i = t.s_arvalid_i = 0;
      t.s_bready_i = t.s_rready_i = 0;
      t.done_i = 0;
      t.busy_i = 0;
    });
    Top& t = sim_->top();
    if (t.s_bvalid_o || t.s_rvalid_o || t.start_o)
      checks_.fail(&checks_.protocol_errors, sim_->cycles(), "BVALID/RVALID/start_o in reset");
    scoreboard_.reset();
    monitor_.restart();
  }

  // One clock cycle: drive, evaluate, observe and check, then the rising edge.
  void step() {
    Top& t = sim_->top();
    master_.drive(t);
    core_.drive(t);
    sim_->evalLow();
    const std::uint64_t cycle = sim_->cycles();
    const std::size_t errors = checks_.errors();
    const CycleEvents ev = monitor_.observe(t, cycle, &checks_);
    scoreboard_.cycle(t, ev, cycle, &checks_);
    master_.update(t);
    const PortSnapshot& s = ev.now;
    if (ev.aw || ev.w || ev.ar || (s.bvalid && s.bready) || (s.rvalid && s.rready))
      last_progress_ = cycle;
    if (checks_.errors() != errors) sim_->flushTrace();
    sim_->edge();
  }

  // Runs until every request has its response; false (and the watchdog flag) on a hang.
  bool runUntilIdle() {
    last_progress_ = sim_->cycles();
    while (!(master_.idle() && core_.idle() && scoreboard_.drained())) {
      step();
      if (sim_->cycles() - last_progress_ > kWatchdogCycles) {
        checks_.watchdog = true;
        if (checks_.first.empty())
          checks_.first = "watchdog: no handshake for " + std::to_string(kWatchdogCycles) +
                          " cycles";
        sim_->flushTrace();
        return false;
      }
    }
    for (int i = 0; i < 3; ++i) step();  // nothing may follow the last response
    return true;
  }

  std::uint8_t write(std::uint8_t addr, std::uint32_t data, std::uint8_t strb = 0xF) {
    master_.pushWrite(WriteOp{addr, data, strb});
    runUntilIdle();
    return scoreboard_.lastWriteResp();
  }
  std::uint32_t read(std::uint8_t addr, std::uint8_t* resp = nullptr) {
    master_.pushRead(addr);
    runUntilIdle();
    if (resp) *resp = scoreboard_.lastReadResp();
    return scoreboard_.lastReadData();
  }
  void idle(int cycles) {
    for (int i = 0; i < cycles; ++i) step();
  }

  // Random traffic: n writes and about 3n reads, weighted to STATUS and PROBLEMS.
  void randomTraffic(std::size_t writes) {
    auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); };
    auto lowBits = [&]() { return static_cast<std::uint8_t>(pick(8) == 0 ? pick(4) : 0); };
    for (std::size_t i = 0; i < writes; ++i) {
      WriteOp w{0, static_cast<std::uint32_t>(rng_()), static_cast<std::uint8_t>(pick(16))};
      switch (pick(8)) {
        case 0: case 1: case 2:  // start
          w.addr = kCtrl | lowBits();
          w.data |= 1u;
          w.strb |= 1u;
          break;
        case 3:  // CTRL without a start: bit 0 clear or its byte not written
          w.addr = kCtrl | lowBits();
          if (pick(2)) {
            w.data &= ~1u;
          } else {
            w.strb &= 0xEu;
          }
          break;
        case 4: case 5:  // a read-only register
          w.addr = static_cast<std::uint8_t>(4 * (1 + pick(15))) | lowBits();
          break;
        default:  // unmapped
          w.addr = static_cast<std::uint8_t>(0x40 + pick(0xC0));
          break;
      }
      master_.pushWrite(w);
      for (int r = 0; r < 3; ++r) {
        const int k = pick(10);
        std::uint8_t addr;
        if (k < 3) addr = kStatus;
        else if (k < 4) addr = kProblems;
        else if (k < 8) addr = static_cast<std::uint8_t>(4 * pick(16)) | lowBits();
        else addr = static_cast<std::uint8_t>(0x40 + pick(0xC0));
        master_.pushRead(addr);
      }
    }
    runUntilIdle();
  }

  void report(const char* what) const {
    const Checks& c = checks_;
    std::printf(
        "%s (seed %llu): %zu reads (%zu SLVERR), %zu writes (%zu SLVERR) checked; starts %zu "
        "expected, %zu seen; AW/W order: %zu AW first, %zu W first, %zu same cycle; stalls: "
        "%zu B, %zu R, %zu AW; %llu cycles; %zu errors%s%s\n",
        what, static_cast<unsigned long long>(seed_), c.reads, c.slverr_reads, c.writes,
        c.slverr_writes, c.starts_expected, c.starts_seen, c.aw_first, c.w_first, c.same_cycle,
        c.b_stalls, c.r_stalls, c.aw_stalls, static_cast<unsigned long long>(sim_->cycles()),
        c.errors(), c.first.empty() ? "" : "; first: ", c.first.c_str());
  }
  void expectClean() const {
    EXPECT_FALSE(checks_.watchdog) << checks_.first;
    EXPECT_EQ(checks_.errors(), 0u) << checks_.first;
    EXPECT_EQ(checks_.starts_seen, checks_.starts_expected);
  }

 private:
  std::uint64_t seed_;
  std::unique_ptr<RtlSim<Top>> sim_;
  AxilMaster master_;
  CoreDriver core_;
  AxilMonitor monitor_;
  Scoreboard scoreboard_;
  Checks checks_;
  std::mt19937_64 rng_;
  std::uint64_t last_progress_ = 0;
};

std::string testName() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string(info->test_suite_name()) + "." + info->name();
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

// Every register after reset, with fixed core inputs; the constants spelled out here
// as well as in the model.
TEST(ChainAxil, ResetValues) {
  AxilBench b(1);
  b.core().setRandom(false);
  b.core().setInputs(0x0BAD'F00Du);
  std::uint8_t resp = 0xFF;
  EXPECT_EQ(b.read(kId, &resp), kIdValue);
  EXPECT_EQ(resp, kOkay);
  EXPECT_EQ(b.read(kModes), kSupportedModes);
  EXPECT_EQ(b.read(kCtrl, &resp), 0u);
  EXPECT_EQ(resp, kOkay);
  EXPECT_EQ(b.read(kStatus), 0u);
  EXPECT_EQ(b.read(kProblems), 0u);
  EXPECT_EQ(b.read(kResult), 0u);
  EXPECT_EQ(b.read(kError), 0u);
  EXPECT_EQ(b.read(kFlags), 0u);
  EXPECT_EQ(b.read(kKeyframes), 0x0BAD'F00Du ^ 0x1111'1111u);
  EXPECT_EQ(b.read(kMemWords), 0x0BAD'F00Du ^ 0x8888'8888u);
  for (std::uint8_t a = 0; a < 0x40; a += 4) b.read(a);
  b.report(testName().c_str());
  b.expectClean();
  EXPECT_EQ(b.checks().reads, 26u);
}

// start_o once per CTRL write of bit 0 with wstrb[0]; done sticky until a start;
// STATUS.error, ERROR, FLAGS, RESULT from the last status word; PROBLEMS counts done
// pulses (back to back too); a reset clears them.
TEST(ChainAxil, StartAndDone) {
  AxilBench b(2);
  b.core().setRandom(false);
  b.core().setInputs(0x1234'5678u);
  EXPECT_EQ(b.write(kCtrl, 0x0000'0001u), kOkay);
  EXPECT_EQ(b.checks().starts_seen, 1u);
  EXPECT_EQ(b.write(kCtrl, 0x0000'0000u), kOkay);         // bit 0 clear
  EXPECT_EQ(b.write(kCtrl, 0xFFFF'FFFFu, 0xEu), kOkay);   // byte 0 not written
  EXPECT_EQ(b.write(kCtrl, 0xFFFF'FFFEu), kOkay);
  EXPECT_EQ(b.write(kStatus, 0x0000'0001u), kSlvErr);      // a start at the wrong address
  EXPECT_EQ(b.checks().starts_seen, 1u);
  EXPECT_EQ(b.write(kCtrl, 0x0000'0003u, 0x1u), kOkay);
  EXPECT_EQ(b.checks().starts_seen, 2u);

  EXPECT_EQ(b.read(kStatus) & 2u, 0u);
  b.core().queueDone(0xABCD'1F03u);  // error 3, all five flags
  b.idle(2);
  EXPECT_EQ(b.read(kStatus), 6u);    // done, error
  EXPECT_EQ(b.read(kStatus), 6u);    // sticky
  EXPECT_EQ(b.read(kError), 3u);
  EXPECT_EQ(b.read(kFlags), 0x1Fu);
  EXPECT_EQ(b.read(kResult), 0xABCD'1F03u);
  EXPECT_EQ(b.read(kProblems), 1u);
  b.write(kCtrl, 1u);
  EXPECT_EQ(b.read(kStatus), 4u);    // done cleared by the start, the error stays
  b.write(kCtrl, 0u);
  b.core().queueDone(0x0000'0A00u);  // success, divide-by-zero and underflow flags
  b.idle(1);
  EXPECT_EQ(b.read(kStatus), 2u);
  EXPECT_EQ(b.read(kFlags), 0x0Au);
  for (int i = 0; i < 37; ++i) b.core().queueDone(static_cast<std::uint32_t>(i) << 8);
  b.idle(40);
  EXPECT_EQ(b.read(kProblems), 39u);
  EXPECT_EQ(b.read(kResult), 36u << 8);

  b.reset();
  EXPECT_EQ(b.read(kProblems), 0u);
  EXPECT_EQ(b.read(kStatus), 0u);
  EXPECT_EQ(b.read(kResult), 0u);
  b.report(testName().c_str());
  b.expectClean();
  EXPECT_EQ(b.checks().starts_expected, 3u);
  EXPECT_EQ(b.checks().writes, 8u);
  EXPECT_EQ(b.checks().reads, 15u);
}

// SLVERR and 0 on every unmapped read; SLVERR on every RO or unmapped write, which
// changes nothing.
TEST(ChainAxil, SlaveErrors) {
  AxilBench b(3);
  b.core().setRandom(false);
  b.core().setInputs(0x0F0F'0F0Fu);
  b.core().queueDone(0x0000'1207u);
  b.idle(2);
  std::uint32_t before[16];
  for (int i = 0; i < 16; ++i) before[i] = b.read(static_cast<std::uint8_t>(4 * i));
  for (int a = 0x40; a < 0x100; a += 4) {
    std::uint8_t resp = 0;
    EXPECT_EQ(b.read(static_cast<std::uint8_t>(a), &resp), 0u) << hex(a);
    EXPECT_EQ(resp, kSlvErr) << hex(a);
  }
  for (int a = 0x04; a < 0x100; a += 4)
    EXPECT_EQ(b.write(static_cast<std::uint8_t>(a), 0xFFFF'FFFFu), kSlvErr) << hex(a);
  for (int i = 0; i < 16; ++i)
    EXPECT_EQ(b.read(static_cast<std::uint8_t>(4 * i)), before[i]) << hex(4 * i);
  b.report(testName().c_str());
  b.expectClean();
  EXPECT_EQ(b.checks().starts_seen, 0u);
  EXPECT_EQ(b.checks().slverr_reads, 48u);
  EXPECT_EQ(b.checks().slverr_writes, 63u);
  EXPECT_EQ(b.checks().reads, 80u);
}

// Random traffic under three timing profiles; every order of AW and W must occur and
// every response must have waited for its ready at least once.
void randomRun(std::uint64_t salt, const Timing& timing, std::size_t writes, bool allOrders) {
  AxilBench b(salt);
  b.master().setTiming(timing);
  b.randomTraffic(writes);
  b.report(testName().c_str());
  b.expectClean();
  const Checks& c = b.checks();
  EXPECT_EQ(c.writes, writes);
  EXPECT_EQ(c.reads, 3 * writes);
  EXPECT_GT(c.starts_expected, writes / 4);
  EXPECT_GT(c.slverr_reads, 0u);
  EXPECT_GT(c.slverr_writes, 0u);
  if (allOrders) {
    EXPECT_GT(c.aw_first, 0u);
    EXPECT_GT(c.w_first, 0u);
    EXPECT_GT(c.same_cycle, 0u);
    EXPECT_GT(c.b_stalls, 0u);
    EXPECT_GT(c.r_stalls, 0u);
    EXPECT_GT(c.aw_stalls, 0u);
  }
}

TEST(ChainAxil, RandomMixed) { randomRun(10, kMixed, scaled(20000), true); }
TEST(ChainAxil, RandomFullRate) { randomRun(11, kFullRate, scaled(20000), false); }
TEST(ChainAxil, RandomBackPressure) { randomRun(12, kBackPressure, scaled(10000), true); }

// Each checker, given a wrong expectation or a broken master on purpose, must fail.
TEST(ChainAxil, CheckersCanFail) {
  struct Case {
    Fault fault;
    const char* name;
    std::size_t Checks::*counter;
  };
  const Case cases[] = {
      {Fault::kReadValue, "read value", &Checks::read_errors},
      {Fault::kWriteResp, "write response", &Checks::resp_errors},
      {Fault::kStart, "start pulse", &Checks::start_errors},
      {Fault::kMasterDropsValid, "handshake rule", &Checks::protocol_errors},
  };
  for (const Case& c : cases) {
    AxilBench b(20 + static_cast<std::uint64_t>(c.fault), c.fault);
    b.master().setTiming(kBackPressure);
    b.randomTraffic(200);
    std::printf("%s, %s fault: %zu errors; first: %s\n", testName().c_str(), c.name,
                b.checks().errors(), b.checks().first.c_str());
    EXPECT_GT(b.checks().*c.counter, 0u) << c.name;
  }
  AxilBench b(30, Fault::kNoBready);
  b.randomTraffic(10);
  std::printf("%s, no BREADY: watchdog %s\n", testName().c_str(),
              b.checks().watchdog ? "fired" : "silent");
  EXPECT_TRUE(b.checks().watchdog);
}

}  // namespace
}  // namespace fga::tb
