#!/usr/bin/env bash
# make synth: Yosys synth_xilinx (xc7) of each FP unit at its default configuration, of
# the QR engine at the configurations in QR_CONFIGS, of the back-substitution unit at
# BSUB_CONFIGS and of fga_top (the whole accelerator) at TOP_CONFIGS.
# Writes RESULTS/synth/<module>[_<config>].{log,stat.json} and RESULTS/synth.json.
#   synth/synth.sh RESULTS_DIR
# UNITS (default: the four FP units), QR_CONFIGS, BSUB_CONFIGS and TOP_CONFIGS (defaults below; ""
# skips them: the engine's default configuration and fga_top take Yosys 10 to 15 minutes
# of CPU each) select what runs; synth.json keeps the entries of earlier runs that
# this run did not redo.
# Logic levels: cells (LUT, MUXF7/8, CARRY4) on the longest path between flip-flops
# or ports, from `ltp -noff` after deleting flip-flops and DSP/RAM blocks (ltp does
# not treat FDRE as a flip-flop, so registers must go first).
# SHARE (default "share") is the resource-sharing pass of the parameterized tops' flow;
# SHARE="share -fast" gives Yosys easier SAT problems (the config is labelled with it).
# FLOW (default "hier") is how the parameterized tops are mapped: "hier" maps each module
# (each parameterization) once and flattens the mapped netlist for the counts and the
# logic levels; "flat" flattens first, optimizes across module boundaries and maps the
# whole design at once (a few per cent fewer LUTs on the FP units, but ABC on fga_top's
# ~440,000-gate netlist runs for hours). Configs are labelled with the flow.
set -euo pipefail
results=${1:-build/results}
here=$(cd "$(dirname "$0")/.." && pwd)
out="$results/synth"
mkdir -p "$out"
common="rtl/fga_pkg.sv rtl/fp/fga_pipe_stage.sv rtl/fp/fga_lzc.sv rtl/fp/fga_fp_round_prep.sv \
rtl/fp/fga_fp_round_pack.sv"
rows=()
cd "$here"
for unit in ${UNITS-fga_fp_add fga_fp_mul fga_fp_div fga_fp_sqrt}; do
  [ -f "rtl/fp/$unit.sv" ] || continue
  op=${unit#fga_fp_}
  srcs="$common $(shopt -s nullglob; echo rtl/fp/fga_${op}_*.sv) rtl/fp/$unit.sv"
  log="$out/$unit.log"
  echo "synth $unit"
  yosys -l "$log" -p "read_verilog -sv $srcs; hierarchy -check -top $unit; proc; \
    check -assert; chformal -remove; \
    synth_xilinx -family xc7 -flatten -noiopad -noclkbuf -nosrl -nowidelut; \
    tee -q -o $out/$unit.stat.json stat -json; \
    delete t:FD* t:DSP48E1 t:RAMB18E1 t:RAMB36E1; ltp -noff" >/dev/null || {
      echo "synth.sh: yosys failed on $unit, see $log" >&2; exit 1; }
  depth=$(sed -n -E 's/^\s*parameter int unsigned Depth\s*=\s*([0-9]+).*/\1/p' "rtl/fp/$unit.sv" \
          | head -1)
  levels=$(sed -n -E 's/^Longest topological path in .* \(length=([0-9]+)\).*/\1/p' "$log" | tail -1)
  rows+=("$unit|Depth=$depth (default)|$out/$unit.stat.json|$levels")
done
# A parameterized top at one configuration "name:param=value,param=value" ("name:" =
# the RTL's defaults): synth_config TOP "SOURCES" CONFIG.
synth_config() {
  local top=$1 srcs=$2 cfg=$3
  local name=${cfg%%:*} params=${cfg#*:} chparam="" log levels label
  local flow=${FLOW:-hier} share=${SHARE:-share} xopts flat=""
  case $flow in
    hier) xopts="-family xc7 -noiopad -noclkbuf -nosrl -nowidelut"; flat="flatten; opt_clean;" ;;
    flat) xopts="-family xc7 -flatten -noiopad -noclkbuf -nosrl -nowidelut" ;;
    *) echo "synth.sh: FLOW must be hier or flat, not '$flow'" >&2; exit 2 ;;
  esac
  [ -n "$params" ] && chparam="chparam $(echo "$params" | sed -E 's/([A-Za-z]+)=([0-9]+)/-set \1 \2/g; s/,/ /g') $top;"
  log="$out/${top}_$name.log"
  echo "synth $top ($name: ${params:-RTL defaults})"
  # synth_xilinx's script with its coarse step spelled out, so that SHARE can replace its
  # SAT-based resource sharing (the engine at NU 5 spent over 40 minutes in it).
  yosys -l "$log" -p "read_verilog -sv $srcs; $chparam hierarchy -check -top $top; \
    proc; check -assert; chformal -remove; \
    synth_xilinx $xopts -run :coarse; \
    techmap -map +/cmp2lut.v -map +/cmp2lcu.v -D LUT_WIDTH=6; alumacc; $share; opt; \
    memory -nomap; opt_clean; synth_xilinx $xopts -run map_memory:; $flat \
    tee -q -o $out/${top}_$name.stat.json stat -json; \
    delete t:FD* t:DSP48E1 t:RAMB18E1 t:RAMB36E1 t:RAM*; ltp -noff" >/dev/null || {
      echo "synth.sh: yosys failed on $top ($name), see $log" >&2; exit 1; }
  levels=$(sed -n -E 's/^Longest topological path in .* \(length=([0-9]+)\).*/\1/p' "$log" | tail -1)
  label="${params:-default}, $flow"
  [ "$share" = share ] || label="$label ($share)"
  rows+=("$top|$label|$out/${top}_$name.stat.json|$levels")
}
# The QR engine, the back-substitution unit, then the accelerator top.
qr_srcs="rtl/fga_pkg.sv $(ls rtl/fp/*.sv rtl/qr/*.sv | tr '\n' ' ')"
for cfg in ${QR_CONFIGS-small:NU=1,Lanes=2,Contexts=2 default:}; do
  synth_config fga_qr_engine "$qr_srcs" "$cfg"
done
bsub_srcs="rtl/fga_pkg.sv $(ls rtl/fp/*.sv rtl/bsub/*.sv | tr '\n' ' ')"
for cfg in ${BSUB_CONFIGS-default:}; do
  synth_config fga_bsub "$bsub_srcs" "$cfg"
done
top_srcs="rtl/fga_pkg.sv $(ls rtl/fp/*.sv rtl/qr/*.sv rtl/mem/*.sv rtl/bsub/*.sv rtl/top/*.sv | tr '\n' ' ')"
for cfg in ${TOP_CONFIGS-default:}; do
  synth_config fga_top "$top_srcs" "$cfg"
done
python3 - "$results/synth.json" "${rows[@]}" <<'PY'
import json, sys
out, rows = sys.argv[1], sys.argv[2:]
mods = []
try:
    earlier = json.load(open(out))["modules"]
except (OSError, ValueError, KeyError):
    earlier = []
for r in rows:
    name, config, stat, levels = r.split("|")
    cells = json.load(open(stat))["design"]["num_cells_by_type"]
    count = lambda *names: sum(v for k, v in cells.items() if any(k.startswith(n) for n in names))
    # LUT sites of each Xilinx 7-series distributed RAM primitive (UG474, SLICEM).
    lut_sites = lambda k: {"RAM32X1S": 1, "RAM64X1S": 1, "RAM32X1D": 2, "RAM64X1D": 2,
                           "RAM128X1S": 2, "RAM128X1D": 4, "RAM256X1S": 4, "RAM32M": 4,
                           "RAM64M": 4}.get(k, 0)
    mods.append({"name": name, "config": config,
                 "lut": count("LUT1", "LUT2", "LUT3", "LUT4", "LUT5", "LUT6"),
                 "ff": count("FD"), "dsp": count("DSP48"),
                 "bram": count("RAMB36") + 0.5 * count("RAMB18"),
                 "carry4": count("CARRY4"), "muxf7_f8": count("MUXF7", "MUXF8"),
                 "lutram": count("RAM32", "RAM64", "RAM128", "RAM256"),
                 # LUT sites taken by LUT RAM (Vivado counts them in its LUT total, as
                 # "LUT as Memory"); lut_total is what compares with a Vivado LUT figure.
                 "lut_as_memory": sum(v * lut_sites(k) for k, v in cells.items()),
                 "logic_levels": int(levels) if levels else None})
    mods[-1]["lut_total"] = mods[-1]["lut"] + mods[-1]["lut_as_memory"]
redone = {(m["name"], m["config"]) for m in mods}
mods = [m for m in earlier if (m["name"], m["config"]) not in redone] + mods
json.dump({"tool": "Yosys 0.23 synth_xilinx -family xc7 -noiopad -noclkbuf -nosrl -nowidelut"
                   " (FP units -flatten; tops by the flow in their config)",
           "modules": mods}, open(out, "w"), indent=1)
for m in mods:
    print("%-12s %-20s LUT %5d (+%d as memory)  FF %5d  DSP %2d  CARRY4 %3d  levels %s" % (
        m["name"], m["config"], m["lut"], m.get("lut_as_memory", 0), m["ff"], m["dsp"],
        m["carry4"], m["logic_levels"]))
print("wrote", out)
PY
