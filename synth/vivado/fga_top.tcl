# fga_top.tcl: Vivado non-project flow for fga_top on the ZC706's XC7Z045 (-2), out of
# context, with a 143 MHz clock on clk_i. Synthesis always; opt/place/route on request.
#
#   vivado -mode batch -source synth/vivado/fga_top.tcl                 ;# synthesis
#   vivado -mode batch -source synth/vivado/fga_top.tcl -tclargs impl   ;# + implementation
#   FGA_VIVADO_IMPL=1 vivado -mode batch -source synth/vivado/fga_top.tcl
#
# Writes build/vivado/ under the repository root (see README.md beside this file).
# Not run in this project's environment: Vivado is not installed there.

# ---------------------------------------------------------------- settings
set fga_part    xc7z045ffg900-2
set fga_top     fga_top
set fga_period  6.993  ;# ns: 143 MHz
# Implementation as well: set fga_impl 1 before sourcing, FGA_VIVADO_IMPL=1, or -tclargs impl.
if {![info exists fga_impl]} {
  set fga_impl 0
}
if {[info exists ::env(FGA_VIVADO_IMPL)] && $::env(FGA_VIVADO_IMPL) ne "" &&
    $::env(FGA_VIVADO_IMPL) ne "0"} {
  set fga_impl 1
}
if {[info exists argv] && [lsearch -exact $argv impl] >= 0} {
  set fga_impl 1
}

# Paths from the script's own location, so the flow runs from any directory.
set fga_script_dir [file dirname [file normalize [info script]]]
set fga_repo       [file normalize [file join $fga_script_dir .. ..]]
set fga_rtl        [file join $fga_repo rtl]
set fga_out        [file join $fga_repo build vivado]
file mkdir $fga_out

# ---------------------------------------------------------------- sources
# The package first: every module names fga_pkg:: items. Then every block's files.
set fga_pkg  [file join $fga_rtl fga_pkg.sv]
set fga_srcs [lsort [glob -nocomplain -directory $fga_rtl */*.sv]]
if {![file exists $fga_pkg] || [llength $fga_srcs] == 0} {
  error "fga_top.tcl: no RTL found under $fga_rtl"
}
read_verilog -sv $fga_pkg
read_verilog -sv $fga_srcs
puts "fga_top.tcl: [expr {[llength $fga_srcs] + 1}] SystemVerilog files from $fga_rtl"

# ---------------------------------------------------------------- constraints
# Only the clock: out of context, the ports are not pins and get no I/O delays.
set fga_xdc [file join $fga_out fga_top.xdc]
set fh [open $fga_xdc w]
puts $fh "create_clock -name clk -period $fga_period \[get_ports clk_i\]"
close $fh
read_xdc $fga_xdc

# ---------------------------------------------------------------- synthesis
synth_design -top $fga_top -part $fga_part -mode out_of_context
write_checkpoint -force [file join $fga_out fga_top_synth.dcp]
report_utilization    -file [file join $fga_out fga_top_synth_utilization.rpt]
report_utilization    -hierarchical -file [file join $fga_out fga_top_synth_utilization_hier.rpt]
report_timing_summary -file [file join $fga_out fga_top_synth_timing_summary.rpt]

# ---------------------------------------------------------------- implementation
if {$fga_impl} {
  opt_design
  place_design
  phys_opt_design
  route_design
  write_checkpoint -force [file join $fga_out fga_top_routed.dcp]
  report_utilization    -file [file join $fga_out fga_top_impl_utilization.rpt]
  report_timing_summary -file [file join $fga_out fga_top_impl_timing_summary.rpt]
}
puts "fga_top.tcl: reports in $fga_out"
