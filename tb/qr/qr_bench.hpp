#pragma once
// Layered bench for fga_qr_engine (docs/qr-engine.md):
//   QrSim        owns context, model, clock, reset, tracing, the static inputs;
//   QrDriver     sends block frames with random idle cycles, never checks;
//   QrMonitor    takes output words with random back-pressure, never drives data;
//   QrScoreboard holds the model's predicted words per tag and compares word by word;
//   runQr        the loop, with a watchdog (no progress for N cycles: failure, not a hang).

#include <verilated.h>
#include <verilated_fst_c.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "qr_stream.hpp"
#include "rtl_sim.hpp"

namespace fga::tb {

struct QrRunConfig {
  std::uint64_t seed = 1;
  unsigned mutant = 0;            // +fga_mutant=N (the bench builds with FGA_MUTANTS)
  double idle_prob = 0.1;         // input valid low while a frame is being sent
  double backpressure_prob = 0.2; // out_ready_i low
  int max_in_flight = 0;          // blocks sent and not yet answered (0: no limit)
  double start_gap_prob = 0.0;    // random arrival: chance per cycle to hold back a new frame
  unsigned lane_limit = 8;        // clipped to the build's Lanes by the caller
  bool stop_on_mismatch = true;
  std::uint64_t watchdog_cycles = 60000;
  std::size_t abort_after_words = 0;  // > 0: stop once this many input words are accepted
  std::string trace_file;
};

// One frame to send and what must come back (the cycles word is not predicted).
struct QrItem {
  std::vector<QrWord> input;
  QrPrediction expected;
  std::string name;
  long long update_macs = 0;
};

struct QrRunStats {
  std::size_t blocks_sent = 0;       // frames whose last word was accepted
  std::size_t blocks_done = 0;       // output frames ended (TLAST)
  std::size_t blocks_compared = 0;   // output frames fully compared without a mismatch
  std::size_t words_compared = 0;
  std::size_t words_expected = 0;
  std::size_t mismatches = 0;        // words (and framing errors) that differ
  std::size_t mismatched_blocks = 0;
  std::size_t done_pulses = 0;
  bool watchdog_fired = false;
  std::string first_mismatch;
  std::uint64_t cycles = 0;
  std::uint32_t cycles_o_first_input = 0;
  std::uint32_t cycles_o_last_output = 0;
  std::uint32_t blocks_o = 0;
  std::uint32_t lane_busy_o = 0;
  std::vector<std::uint32_t> cycle_words;             // per item (index), 0 if none
  std::vector<long> words_at_done;                    // per item: words out at its done pulse (-1: none)
  std::vector<std::vector<std::uint32_t>> outputs;    // per item: words received (incl. cycles)
  double wall_s = 0.0;
};

// Clock, reset, tracing and random initial values: tb/rtl_sim.hpp; the engine's static
// and idle inputs here.
template <class Model>
class QrSim : public RtlSim<Model> {
 public:
  explicit QrSim(const QrRunConfig& cfg) : RtlSim<Model>(cfg.seed, cfg.trace_file, cfg.mutant) {}
  void setStatic(unsigned laneLimit) { this->top().lane_limit_i = laneLimit; }
  void reset() {
    RtlSim<Model>::reset([](Model& t) {
      t.in_valid_i = 0;
      t.in_last_i = 0;
      t.in_data_i = 0;
      t.out_ready_i = 0;
    });
  }
};

// Sends the items' frames in order; a new frame starts only while fewer than
// max_in_flight blocks are outstanding. Never looks at the output.
class QrDriver {
 public:
  QrDriver(const std::vector<QrItem>& items, const QrRunConfig& cfg, std::mt19937_64& rng)
      : items_(items), cfg_(cfg), rng_(rng) {}
  // This cycle's input: valid, data, last.
  // A word once offered stays offered, unchanged, until it is taken (AXI4-Stream).
  bool next(int outstanding, std::uint32_t* data, bool* last) {
    if (valid_) {
      const QrWord& w = items_[item_].input[word_];
      *data = w.data;
      *last = w.last;
      return true;
    }
    if (item_ >= items_.size()) return false;
    if (word_ == 0) {
      if (cfg_.max_in_flight > 0 && outstanding >= cfg_.max_in_flight) return false;
      if (u_(rng_) < cfg_.start_gap_prob) return false;
    }
    if (u_(rng_) < cfg_.idle_prob) return false;
    const QrWord& w = items_[item_].input[word_];
    *data = w.data;
    *last = w.last;
    valid_ = true;
    return true;
  }
  // The word offered this cycle was taken. Returns true when it ended a frame.
  bool accepted() {
    valid_ = false;
    ++words_;
    if (++word_ < items_[item_].input.size()) return false;
    word_ = 0;
    ++item_;
    return true;
  }
  bool done() const { return item_ >= items_.size(); }
  bool midFrame() const { return word_ > 0; }
  std::size_t item() const { return item_; }
  std::size_t wordsAccepted() const { return words_; }

 private:
  const std::vector<QrItem>& items_;
  const QrRunConfig& cfg_;
  std::mt19937_64& rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  std::size_t item_ = 0, word_ = 0, words_ = 0;
  bool valid_ = false;
};

// Random back-pressure on out_ready_i; reports each word that leaves.
class QrMonitor {
 public:
  QrMonitor(const QrRunConfig& cfg, std::mt19937_64& rng) : cfg_(cfg), rng_(rng) {}
  bool ready() { return u_(rng_) >= cfg_.backpressure_prob; }

 private:
  const QrRunConfig& cfg_;
  std::mt19937_64& rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
};

// Predicted words per tag; output frames must come in the order the blocks came.
class QrScoreboard {
 public:
  QrScoreboard(const std::vector<QrItem>& items, QrRunStats& stats) : items_(items), stats_(stats) {
    stats_.cycle_words.assign(items.size(), 0);
    stats_.words_at_done.assign(items.size(), -1);
    stats_.outputs.assign(items.size(), {});
  }
  void expect(std::size_t index, std::uint8_t tag) {
    if (pending_.count(tag)) note("tag " + std::to_string(tag) + " reused while in flight");
    pending_[tag] = index;
    order_.push_back(tag);
    stats_.words_expected += items_[index].expected.words.size();
  }
  // The engine's done pulse for tag: how many of its words have left by then.
  void done(std::uint8_t tag) {
    std::size_t index = SIZE_MAX;
    if (inFrame_ && current_ != SIZE_MAX && currentTag_ == tag) index = current_;
    auto it = pending_.find(tag);
    if (it != pending_.end()) index = it->second;
    if (index == SIZE_MAX) {
      note("done pulse for tag " + std::to_string(tag) + ", not in flight");
      return;
    }
    stats_.words_at_done[index] = long(stats_.outputs[index].size());
  }
  int outstanding() const { return int(pending_.size()) + (inFrame_ ? 1 : 0); }
  // One output word; returns false on a mismatch.
  bool word(std::uint32_t data, bool last) {
    bool ok = true;
    if (!inFrame_) {
      inFrame_ = true;
      pos_ = 0;
      frameBad_ = false;
      const std::uint8_t tag = std::uint8_t(data >> 24);
      if (!order_.empty() && order_.front() != tag)
        ok = fail("output frame with tag " + std::to_string(tag) + " before tag " +
                  std::to_string(order_.front()) + ", which came first");
      for (auto o = order_.begin(); o != order_.end(); ++o)
        if (*o == tag) {
          order_.erase(o);
          break;
        }
      auto it = pending_.find(tag);
      if (it == pending_.end()) {
        current_ = SIZE_MAX;
        ok = fail("output frame with header 0x" + hex(data) + ": tag " + std::to_string(tag) +
                  " not in flight");
      } else {
        current_ = it->second;
        currentTag_ = tag;
        pending_.erase(it);
      }
    }
    if (current_ != SIZE_MAX) {
      const QrItem& item = items_[current_];
      const std::vector<std::uint32_t>& exp = item.expected.words;
      stats_.outputs[current_].push_back(data);
      if (pos_ < exp.size()) {
        stats_.words_compared++;
        if (data != exp[pos_])
          ok = fail(item.name + ": word " + std::to_string(pos_) + " of " + std::to_string(exp.size() + 1) +
                    " (" + wordName(item, pos_) + "): expected 0x" + hex(exp[pos_]) + ", got 0x" + hex(data));
      } else if (pos_ == exp.size()) {
        stats_.cycle_words[current_] = data;
      } else {
        ok = fail(item.name + ": word " + std::to_string(pos_) + " beyond the frame's " +
                  std::to_string(exp.size() + 1));
      }
      if (last && pos_ != exp.size())
        ok = fail(item.name + ": TLAST on word " + std::to_string(pos_) + ", expected on " +
                  std::to_string(exp.size()));
      if (!last && pos_ == exp.size())
        ok = fail(item.name + ": no TLAST on the cycles word " + std::to_string(pos_));
    }
    ++pos_;
    if (last) {
      inFrame_ = false;
      stats_.blocks_done++;
      if (current_ != SIZE_MAX && !frameBad_) stats_.blocks_compared++;
      if (frameBad_) stats_.mismatched_blocks++;
    }
    return ok;
  }
  void clear() {
    pending_.clear();
    order_.clear();
    inFrame_ = false;
  }

  static std::string hex(std::uint32_t v) {
    char b[16];
    std::snprintf(b, sizeof b, "%08X", v);
    return b;
  }

 private:
  // Which output word position is: for messages.
  static std::string wordName(const QrItem& item, std::size_t pos) {
    const std::uint32_t h = item.expected.words[0];
    const int m = int(h & 0x3F), n = int((h >> 6) & 0x3F), e = int((h >> 12) & 0x3F);
    if (pos == 0) return "header";
    if (item.expected.rejected) return "status";
    std::size_t k = 1;
    for (int i = 0; i < e; ++i)  // the upper rows, first row first
      for (int c = i; c < n; ++c, ++k)
        if (k == pos) return "R/upper (" + std::to_string(i) + "," + std::to_string(c) + ")";
    for (int c = e; c < n; ++c)
      for (int r = e; r < m; ++r, ++k)
        if (k == pos) return "remainder (" + std::to_string(r) + "," + std::to_string(c) + ")";
    return k == pos ? "residual" : "status";
  }
  bool fail(const std::string& what) {
    stats_.mismatches++;
    frameBad_ = true;
    if (stats_.first_mismatch.empty()) stats_.first_mismatch = what;
    return false;
  }
  void note(const std::string& what) { fail(what); }

  const std::vector<QrItem>& items_;
  QrRunStats& stats_;
  std::map<std::uint8_t, std::size_t> pending_;  // tag -> item
  std::deque<std::uint8_t> order_;               // tags in flight, in the order they came
  bool inFrame_ = false;
  bool frameBad_ = false;
  std::size_t current_ = 0;
  std::uint8_t currentTag_ = 0;
  std::size_t pos_ = 0;
};

// Tag of item i: its index mod 256 (at most Contexts <= 8 in flight).
inline std::uint8_t qrTagOf(std::size_t index) { return std::uint8_t(index & 0xFF); }

// Runs items through an already reset sim; may be called again on the same sim.
template <class Model>
QrRunStats runQrItems(QrSim<Model>& sim, const std::vector<QrItem>& items, const QrRunConfig& cfg) {
  std::mt19937_64 rng(cfg.seed ^ 0x9E3779B97F4A7C15ull);
  QrRunStats stats;
  QrDriver driver(items, cfg, rng);
  QrMonitor monitor(cfg, rng);
  QrScoreboard board(items, stats);
  Model& m = sim.top();
  sim.setStatic(cfg.lane_limit);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t lastProgress = 0;
  bool firstInput = true;
  bool stop = false;
  while (!stop && (!driver.done() || board.outstanding() > 0)) {
    std::uint32_t data = 0;
    bool last = false;
    const bool valid = driver.next(board.outstanding(), &data, &last);
    m.in_valid_i = valid;
    m.in_data_i = valid ? data : 0xA5A5A5A5u;  // junk when idle: the engine must not look
    m.in_last_i = valid ? last : (rng() & 1);
    const bool ready = monitor.ready();
    m.out_ready_i = ready;
    sim.evalLow();
    // Handshakes happen at the coming edge, on the values before it.
    const bool inFire = valid && m.in_ready_o;
    const bool outFire = ready && m.out_valid_o;
    const std::uint32_t outData = m.out_data_o;
    const bool outLast = m.out_last_o;
    if (m.done_o) {
      stats.done_pulses++;
      board.done(std::uint8_t(m.done_tag_o));
    }
    if (inFire && firstInput) {
      stats.cycles_o_first_input = m.cycles_o;
      firstInput = false;
    }
    if (outFire) {
      stats.cycles_o_last_output = m.cycles_o;
      if (!board.word(outData, outLast) && cfg.stop_on_mismatch) stop = true;
      lastProgress = stats.cycles;
    }
    sim.edge();
    if (inFire) {
      if (!driver.midFrame()) board.expect(driver.item(), qrTagOf(driver.item()));
      if (driver.accepted()) stats.blocks_sent++;
      lastProgress = stats.cycles;
      if (cfg.abort_after_words && driver.wordsAccepted() >= cfg.abort_after_words) break;
    }
    stats.cycles++;
    if (stats.cycles - lastProgress > cfg.watchdog_cycles) {
      stats.watchdog_fired = true;  // a hang is a failure, not a stuck test
      break;
    }
  }
  if (stop || stats.watchdog_fired) sim.flushTrace();
  m.in_valid_i = 0;
  m.out_ready_i = 0;
  sim.evalLow();
  stats.blocks_o = m.blocks_o;
  stats.lane_busy_o = m.lane_busy_o;
  stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

// Items from blocks (model predictions) with tags by index.
inline std::vector<QrItem> qrItemsFromBlocks(const std::vector<QrBlock>& blocks) {
  std::vector<QrItem> items;
  items.reserve(blocks.size());
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    QrItem it;
    it.input = encodeQrBlock(blocks[i], qrTagOf(i));
    it.expected = predictQrBlock(blocks[i], qrTagOf(i));
    it.update_macs = it.expected.status.update_macs;
    it.name = "block " + std::to_string(i) + " [" + blocks[i].name + "]";
    items.push_back(std::move(it));
  }
  return items;
}

}  // namespace fga::tb
