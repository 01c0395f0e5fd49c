#!/usr/bin/env bash
# Writes a Yosys netlist of one top module for simulation with Verilator.
#   synth/netlist.sh TOP proc|xc7 OUT.v [-set PARAM VALUE]... -- SOURCES...
# proc: the elaborated design after proc (what Yosys understood of the RTL);
# xc7:  the synth_xilinx netlist (simulate it with Yosys's xilinx/cells_sim.v), with
#       -nosrl: Yosys 0.23 maps enabled register chains to SRL16E with CE tied high
#       (found by the xc7 netlist bench; docs/verification.md).
set -euo pipefail
top=$1 kind=$2 out=$3
shift 3
params=()
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do
  params+=("chparam -set $2 $3 $top;")
  shift 3
done
shift
srcs="$*"
case "$kind" in
  proc) flow="proc; check -assert; opt_clean; flatten; opt_clean" ;;
  xc7)  flow="proc; check -assert; chformal -remove; synth_xilinx -family xc7 -flatten -noiopad -noclkbuf -nosrl -nowidelut" ;;
  *) echo "netlist.sh: unknown kind '$kind' (proc or xc7)" >&2; exit 2 ;;
esac
mkdir -p "$(dirname "$out")"
log="${out%.v}.log"
if ! yosys -q -l "$log" -p "read_verilog -sv $srcs; ${params[*]} \
    hierarchy -check -top $top; $flow; rename -top ${top}_$kind; write_verilog -noattr $out" \
    >/dev/null; then
  echo "netlist.sh: yosys failed for $top ($kind), see $log" >&2
  tail -20 "$log" >&2
  exit 1
fi
