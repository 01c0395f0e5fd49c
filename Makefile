# fgacc: the user's face. `make help` lists the targets.
SHELL       := /bin/bash
BUILD       ?= build
JOBS        ?= 2
RESULTS     := $(BUILD)/results
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release
RTL_SRCS    := rtl/fga_pkg.sv $(sort $(wildcard rtl/*/*.sv))
# Top-level modules: every module that lint and the Yosys smoke check stand-alone.
TOPS        := $(sort $(basename $(notdir $(wildcard rtl/fp/fga_fp_add.sv rtl/fp/fga_fp_mul.sv \
                 rtl/fp/fga_fp_div.sv rtl/fp/fga_fp_sqrt.sv rtl/qr/fga_qr_engine.sv \
                 rtl/top/fga_top.sv))))
PY          ?= python3
DATASET     ?= walking
DEMO_KEYFRAMES ?= 40
DEMO_WINDOW ?= 10
TEST        ?=

.PHONY: help deps configure build test test-long lint yosys-smoke sim waves synth bench bench-qr \
        demo report model plots clean

help: ## this list
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | sed -E 's/:.*## /\t/' | expand -t 14

$(BUILD)/.deps-ok: scripts/install-deps.sh
	bash scripts/install-deps.sh

deps: $(BUILD)/.deps-ok ## install missing Debian and Python packages

$(BUILD)/CMakeCache.txt: | $(BUILD)/.deps-ok
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)

configure: $(BUILD)/CMakeCache.txt

# Verilator's CMake integration learns a model's new list of generated files only at the
# next configure, so the first build after an RTL change that alters that list fails to
# link; the second pass reconfigures and links (a real error fails both). The first pass
# keeps going (-k) so that every model is Verilated in it and the second pass finds them all.
CMAKE_BUILD = cmake --build $(BUILD) -j$(JOBS)
RETRY = || { echo "make: building again, with Verilator's new file list"; $(CMAKE_BUILD)
build: configure ## build the model, the Verilated benches and the netlists
	$(CMAKE_BUILD) -- -k $(RETRY); }

lint: deps ## Verilator -Wall lint of every top module in rtl/
	@for top in $(TOPS); do \
	  echo "lint $$top"; \
	  verilator --lint-only -Wall --unroll-count 1024 -Irtl -Irtl/fp $(RTL_SRCS) --top-module $$top || exit 1; \
	done

yosys-smoke: deps ## Yosys elaboration check (hierarchy, proc, check -assert) of every top
	@mkdir -p $(BUILD)/yosys
	@for top in $(TOPS); do \
	  echo "yosys smoke $$top"; \
	  yosys -q -l $(BUILD)/yosys/$$top.smoke.log -p "read_verilog -sv $(RTL_SRCS); \
	    hierarchy -check -top $$top; proc; check -assert" >/dev/null || \
	    { tail -20 $(BUILD)/yosys/$$top.smoke.log; exit 1; }; \
	done

# Lint and the Yosys smoke check run beside CMake's configure step (one core each):
# all three are serial, and the build after them takes both cores.
test: deps ## everything CI runs: lint, Yosys smoke, all tests
	@$(MAKE) --no-print-directory -j$(JOBS) lint yosys-smoke configure
	@$(MAKE) --no-print-directory build
	@rm -rf $(RESULTS)/fp_verify $(RESULTS)/qr_verify $(RESULTS)/chain_verify
	cd $(BUILD) && ctest -j$(JOBS) --output-on-failure
	$(PY) scripts/results.py merge-fp $(RESULTS)

test-long: build ## the FP unit and QR engine benches with 100x more vectors
	@rm -rf $(RESULTS)/fp_verify $(RESULTS)/qr_verify $(RESULTS)/chain_verify
	cd $(BUILD) && FGA_SCALE=100 ctest -j$(JOBS) -L "fp|qr" --output-on-failure
	$(PY) scripts/results.py merge-fp $(RESULTS)

sim: build ## the RTL regression (list in sim/regress.list)
	@rm -rf $(RESULTS)/fp_verify $(RESULTS)/qr_verify $(RESULTS)/chain_verify
	cd $(BUILD) && ctest -j$(JOBS) --output-on-failure -R "$$(paste -sd'|' ../sim/regress.list)"
	$(PY) scripts/results.py merge-fp $(RESULTS)

waves: build ## FST of one test: make waves TEST=ChainTop.LioWalkingWindow (or FpMul.DirectedSpecialPairs)
	@test -n "$(TEST)" || { echo "usage: make waves TEST=Suite.Name (see ctest -N in $(BUILD))"; exit 2; }
	cd $(BUILD) && FGA_TRACE_DIR=$(abspath $(BUILD))/waves ctest -R "^$(TEST)$$" --output-on-failure
	@save=sim/fp_unit.gtkw; case "$(TEST)" in Chain*) save=sim/fga_top.gtkw;; esac; \
	  ls $(BUILD)/waves/$(TEST).fst && echo "open with: gtkwave $(BUILD)/waves/$(TEST).fst $$save"

synth: deps ## Yosys synth_xilinx of each unit: build/results/synth.json, docs/results.md
	bash synth/synth.sh $(RESULTS)
	$(PY) scripts/results.py report $(RESULTS) docs/results.md

bench: build ## benchmarks: FP unit throughput, the model per profile, the GTSAM baseline
	cd $(BUILD) && ctest -L fp -R "FullThroughput|RandomMix" --output-on-failure
	$(PY) scripts/results.py merge-fp $(RESULTS)
	@for d in walking park kitti-gps; do \
	  $(BUILD)/bin/fga-model --dataset $$d --out $(RESULTS) || exit 1; \
	  $(PY) bench/gtsam_baseline.py --model $(BUILD)/bin/fga-model --dataset $$d \
	    --keyframes 30 --out $(RESULTS); rc=$$?; \
	  [ $$rc = 0 ] || [ $$rc = 77 ] || exit $$rc; \
	done

bench-qr: configure ## QR engine sweep (NU x lanes x blocks in flight): qr_engine.json and .png
	$(CMAKE_BUILD) --target bench_fga_qr_sweep $(RETRY) --target bench_fga_qr_sweep; }
	$(BUILD)/bin/bench_fga_qr_sweep --out $(RESULTS)/qr_engine.json
	$(PY) scripts/plot_qr.py --results $(RESULTS)

model: configure ## build the golden model's CLI build/bin/fga-model
	$(CMAKE_BUILD) --target fga-model $(RETRY) --target fga-model; }

plots: model ## trajectory and per-keyframe error plots (PNG in build/results)
	@for d in walking park kitti-gps; do \
	  test -f $(RESULTS)/model_$$d.json || $(BUILD)/bin/fga-model --dataset $$d --out $(RESULTS); \
	done
	$(PY) scripts/plot_model.py --results $(RESULTS)

demo: build ## the main job: the LIO smoother with the RTL solving (DATASET=walking|park|kitti-gps)
	@echo "fgacc demo: the $(DATASET) profile, LM fixed-lag smoother, every linear solve by the"
	@echo "Verilated fga_top (RTL), beside the FP32 model and the FP64 solver."
	@mkdir -p $(RESULTS)/demo_gtsam
	@$(PY) bench/gtsam_baseline.py --model $(BUILD)/bin/fga-model --dataset $(DATASET) \
	  --keyframes $(DEMO_WINDOW) --out $(RESULTS)/demo_gtsam >/dev/null; rc=$$?; \
	  [ $$rc = 0 ] || [ $$rc = 77 ] || echo "make demo: GTSAM baseline failed (rc $$rc); speedup vs GTSAM not given"
	$(BUILD)/bin/fga-demo --dataset $(DATASET) --keyframes $(DEMO_KEYFRAMES) --window $(DEMO_WINDOW) \
	  --gtsam $(RESULTS)/demo_gtsam/gtsam_$(DATASET).json --out $(RESULTS)
	$(PY) scripts/plot_demo.py --results $(RESULTS)

report: ## regenerate docs/results.md from build/results/*.json
	$(PY) scripts/results.py report $(RESULTS) docs/results.md

clean: ## remove build/
	rm -rf $(BUILD)
