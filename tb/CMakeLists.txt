# Verilated RTL benches (GoogleTest). Each FP unit gets one RTL model (with the
# mutants compiled in, selected at run time) and two Yosys netlist models.
find_package(verilator REQUIRED HINTS $ENV{VERILATOR_ROOT} /usr/share/verilator)
find_program(YOSYS yosys REQUIRED)

set(FGA_RTL_DIR ${PROJECT_SOURCE_DIR}/rtl)
# What every FP unit is built from; a unit adds its own file and its fga_<op>_*.sv helpers.
set(FGA_RTL_FP_COMMON ${FGA_RTL_DIR}/fga_pkg.sv ${FGA_RTL_DIR}/fp/fga_pipe_stage.sv
    ${FGA_RTL_DIR}/fp/fga_lzc.sv ${FGA_RTL_DIR}/fp/fga_fp_round_prep.sv
    ${FGA_RTL_DIR}/fp/fga_fp_round_pack.sv)
# Yosys's cell library for the xc7 netlists, less its CARRY4, which Verilator 5.006
# mis-evaluates (tb/netlist/fga_carry4_sim.v says why); filtered into the build tree.
set(FGA_CELLS_SIM_SYSTEM /usr/share/yosys/xilinx/cells_sim.v)
set(FGA_CELLS_SIM ${CMAKE_CURRENT_BINARY_DIR}/netlist/cells_sim_no_carry4.v)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/netlist)
execute_process(COMMAND sed "/^module CARRY4(/,/^endmodule/d" ${FGA_CELLS_SIM_SYSTEM}
                OUTPUT_FILE ${FGA_CELLS_SIM}.new RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "could not filter ${FGA_CELLS_SIM_SYSTEM}")
endif()
# Rewritten only when it changes: every xc7 netlist model depends on it, and a new
# timestamp at each configure re-Verilated and recompiled them all.
file(COPY_FILE ${FGA_CELLS_SIM}.new ${FGA_CELLS_SIM} ONLY_IF_DIFFERENT)
# ---------------------------------------------------------------- Yosys netlists
# The benches also simulate Yosys netlists of the RTL. verilate() reads its sources
# when CMake configures, so the netlists are made then, and again when a source
# changes (the sources are configure dependencies). fga_netlist(<out> <top> <kind>
# [-set P V]... -- <sources>) queues one if it is missing, older than a source or made
# with other arguments;
# fga_netlists_make() runs the queue at once, one Yosys process per netlist.
set(FGA_NETLIST_QUEUE)
function(fga_netlist out top kind)
  list(FIND ARGN "--" sep)
  math(EXPR first "${sep} + 1")
  list(SUBLIST ARGN ${first} -1 srcs)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${srcs})
  # The arguments it was made with (its parameters): a change remakes it too.
  set(args_file ${out}.args)
  set(prev_args "")
  if(EXISTS ${args_file})
    file(READ ${args_file} prev_args)
  endif()
  file(WRITE ${args_file} "${ARGN}")
  foreach(src ${srcs} ${PROJECT_SOURCE_DIR}/synth/netlist.sh)
    if(NOT EXISTS ${out} OR ${src} IS_NEWER_THAN ${out} OR NOT prev_args STREQUAL "${ARGN}")
      message(STATUS "Yosys ${kind} netlist of ${top}: queued")
      set(FGA_NETLIST_QUEUE ${FGA_NETLIST_QUEUE}
          COMMAND ${PROJECT_SOURCE_DIR}/synth/netlist.sh ${top} ${kind} ${out} ${ARGN}
          PARENT_SCOPE)
      set_property(GLOBAL APPEND PROPERTY FGA_NETLIST_OUTS ${out})
      return()
    endif()
  endforeach()
endfunction()
# execute_process runs its COMMANDs at the same time (as a pipeline whose pipes
# netlist.sh does not use); RESULTS_VARIABLE has one exit code per netlist.
function(fga_netlists_make)
  if(NOT FGA_NETLIST_QUEUE)
    return()
  endif()
  get_property(outs GLOBAL PROPERTY FGA_NETLIST_OUTS)
  list(LENGTH outs n)
  message(STATUS "Yosys: making ${n} netlists at once")
  execute_process(${FGA_NETLIST_QUEUE} RESULTS_VARIABLE rcs)
  set(failed)
  foreach(out rc IN ZIP_LISTS outs rcs)
    if(NOT rc EQUAL 0)
      file(REMOVE ${out})
      list(APPEND failed ${out})
    endif()
  endforeach()
  if(failed)
    message(FATAL_ERROR "Yosys netlist failed (its .log beside it says why): ${failed}")
  endif()
endfunction()

file(GLOB FGA_RTL_FP_ALL CONFIGURE_DEPENDS ${FGA_RTL_DIR}/fp/*.sv)
file(GLOB FGA_RTL_QR_SRCS CONFIGURE_DEPENDS ${FGA_RTL_DIR}/qr/*.sv)
file(GLOB FGA_RTL_CHAIN_SRCS CONFIGURE_DEPENDS ${FGA_RTL_DIR}/mem/*.sv ${FGA_RTL_DIR}/bsub/*.sv
     ${FGA_RTL_DIR}/top/*.sv)
set(FGA_QR_SRCS ${FGA_RTL_DIR}/fga_pkg.sv ${FGA_RTL_FP_ALL} ${FGA_RTL_QR_SRCS})
set(FGA_TOP_SRCS ${FGA_QR_SRCS} ${FGA_RTL_CHAIN_SRCS})
set(FGA_BENCH_TAG_WIDTH 8)
# Each FP unit's sources: the common ones, its fga_<op>_*.sv helpers and itself.
function(fga_fp_unit_srcs unit out)
  string(REPLACE "fga_fp_" "" op ${unit})
  file(GLOB helpers CONFIGURE_DEPENDS ${FGA_RTL_DIR}/fp/fga_${op}_*.sv)
  set(${out} ${FGA_RTL_FP_COMMON} ${helpers} ${FGA_RTL_DIR}/fp/${unit}.sv PARENT_SCOPE)
endfunction()
set(FGA_FP_UNITS fga_fp_add fga_fp_mul fga_fp_div fga_fp_sqrt)
foreach(unit ${FGA_FP_UNITS})
  fga_fp_unit_srcs(${unit} srcs)
  foreach(kind proc xc7)
    fga_netlist(${CMAKE_CURRENT_BINARY_DIR}/netlist/${unit}_${kind}.v ${unit} ${kind}
                -set TagWidth ${FGA_BENCH_TAG_WIDTH} -- ${srcs})
  endforeach()
endforeach()
# The engine and the top at small configurations (the benches read them back).
set(FGA_QR_NETLIST ${CMAKE_CURRENT_BINARY_DIR}/netlist/fga_qr_engine_proc.v)
fga_netlist(${FGA_QR_NETLIST} fga_qr_engine proc
            -set NU 2 -set Lanes 2 -set Contexts 2 -set Groups 1 -- ${FGA_QR_SRCS})
set(FGA_TOP_NETLIST ${CMAKE_CURRENT_BINARY_DIR}/netlist/fga_top_proc.v)
fga_netlist(${FGA_TOP_NETLIST} fga_top proc -set MaxKeyframes 8 -set MemWords 4096 -set NU 3
            -set Lanes 2 -set Contexts 3 -- ${FGA_TOP_SRCS})
fga_netlists_make()

# --output-split-cfuncs/-ctrace: functions of at most 500 statements. Unsplit, the
# engine's combinational update was one function of 8,700 lines that g++ -O1 took
# 334 s to compile (2.4 s split; the whole NU 2, Lanes 8 sweep model 105 s of CPU).
set(FGA_VERILATOR_ARGS --assert --x-assign unique --x-initial unique -O3
    --output-split-cfuncs 500 --output-split-ctrace 500 -Wno-fatal -Wno-lint -Wno-style)

# fga_verilate(<target> [OPT_FAST <flags>] <verilate() args>): verilate() with FST
# tracing and the Verilated code's own optimization levels, for a build that fits
# CI: the code that runs once (constructors, trace declarations: the *__Slow.cpp
# files) at -O0, the per-cycle code at -O1 unless OPT_FAST says otherwise. At the
# build type's -O3 the slow files took 40 % of the build's compile time (the
# fga_top netlist's trace declarations alone 4 minutes) and a per-cycle file 3.5
# times longer than at -O1; docs/verification.md gives the build and test times.
#
# Verilator's CMake support reads the list of the files it generates when CMake
# configures, and re-runs Verilator in the build when a source changed; an RTL change
# that adds, removes or renames a generated file (the split files are named by their
# content) then left the build compiling the list of before ("has no member named"
# errors until a clean). So the sources are configure dependencies, and a configure
# that finds one newer than the last configure of the target (the arguments file that
# verilate() writes at each configure) removes that file: verilate() then runs
# Verilator at once, and the build compiles the new list.
function(fga_verilate target)
  cmake_parse_arguments(FV "" "OPT_FAST" "" ${ARGN})
  cmake_parse_arguments(FVA "COVERAGE;TRACE;TRACE_FST;SYSTEMC;TRACE_STRUCTS"
    "PREFIX;TOP_MODULE;THREADS;TRACE_THREADS;DIRECTORY"
    "SOURCES;VERILATOR_ARGS;INCLUDE_DIRS;OPT_SLOW;OPT_FAST;OPT_GLOBAL" ${ARGN})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FVA_SOURCES})
  get_target_property(bdir ${target} BINARY_DIR)
  set(vdir ${bdir}/CMakeFiles/${target}.dir/${FVA_PREFIX}.dir)
  set(stamp ${vdir}/verilator_args.txt)
  if(EXISTS ${stamp})
    set(${FVA_PREFIX}_DEPS)
    if(EXISTS ${vdir}/${FVA_PREFIX}_copy.cmake)
      include(${vdir}/${FVA_PREFIX}_copy.cmake)  # ${FVA_PREFIX}_DEPS: the files it read
    endif()
    foreach(src ${FVA_SOURCES} ${${FVA_PREFIX}_DEPS})
      if(EXISTS ${src} AND ${src} IS_NEWER_THAN ${stamp})
        message(STATUS "Verilator: ${target}'s sources changed, re-Verilated now")
        file(REMOVE ${stamp})
        break()
      endif()
    endforeach()
  endif()
  if(NOT FV_OPT_FAST)
    set(FV_OPT_FAST -O1)
  endif()
  verilate(${target} TRACE_FST OPT_SLOW -O0 OPT_FAST ${FV_OPT_FAST} ${FV_UNPARSED_ARGUMENTS})
endfunction()

add_library(fga_tb_common STATIC tb_options.cpp tb_main.cpp)
target_include_directories(fga_tb_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(fga_tb_common PUBLIC FGA_RESULTS_DIR="${CMAKE_BINARY_DIR}/results")
target_link_libraries(fga_tb_common PUBLIC GTest::gtest)

# The host oracle: -frounding-math keeps operations (and their flags) unfolded.
add_library(fga_fp_oracle STATIC fp/fp_oracle.cpp fp/fp_vectors.cpp fp/fp_bench.cpp)
target_include_directories(fga_fp_oracle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fp
                           ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fga_fp_oracle PRIVATE -frounding-math -fno-fast-math -mfpmath=sse)
target_include_directories(fga_fp_oracle PUBLIC ${VERILATOR_ROOT}/include)
target_link_libraries(fga_fp_oracle PUBLIC fga_tb_common)

# fga_fp_unit_bench(<unit> <bench source>): RTL + proc + xc7 models in one executable.
function(fga_fp_unit_bench unit source)
  set(exe tb_${unit})
  fga_fp_unit_srcs(${unit} FGA_RTL_FP_SRCS)
  add_executable(${exe} ${source})
  target_link_libraries(${exe} PRIVATE fga_fp_oracle)
  # The default Depth as the RTL declares it: the bench checks that the latency is that.
  file(STRINGS ${FGA_RTL_DIR}/fp/${unit}.sv depth_line
       REGEX "parameter int unsigned Depth +=")
  string(REGEX REPLACE ".*Depth += *([0-9]+).*" "\\1" depth "${depth_line}")
  target_compile_definitions(${exe} PRIVATE FGA_UNIT_DEPTH=${depth})
  fga_verilate(${exe} PREFIX V${unit} TOP_MODULE ${unit}
    SOURCES ${FGA_RTL_FP_SRCS}
    INCLUDE_DIRS ${FGA_RTL_DIR} ${FGA_RTL_DIR}/fp
    VERILATOR_ARGS ${FGA_VERILATOR_ARGS} -DFGA_MUTANTS -GTagWidth=${FGA_BENCH_TAG_WIDTH})
  foreach(kind proc xc7)
    set(netlist ${CMAKE_CURRENT_BINARY_DIR}/netlist/${unit}_${kind}.v)
    set(netlist_srcs ${netlist})
    set(extra_args)
    if(kind STREQUAL "xc7")
      list(APPEND netlist_srcs ${FGA_CELLS_SIM} ${CMAKE_CURRENT_SOURCE_DIR}/netlist/fga_carry4_sim.v)
      # cells_sim.v is Yosys's library, not ours: its warnings are not ours to fix.
      list(APPEND extra_args -Wno-MULTIDRIVEN -Wno-COMBDLY
           -Wno-INITIALDLY --bbox-unsup)
    endif()
    fga_verilate(${exe} PREFIX V${unit}_${kind} TOP_MODULE ${unit}_${kind}
      SOURCES ${netlist_srcs}
      VERILATOR_ARGS ${FGA_VERILATOR_ARGS} ${extra_args})
  endforeach()
  gtest_discover_tests(${exe} DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "fp" TIMEOUT 900 FIXTURES_SETUP fp_samples)
endfunction()

foreach(unit ${FGA_FP_UNITS})
  if(EXISTS ${FGA_RTL_DIR}/fp/${unit}.sv AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fp/tb_${unit}.cpp)
    fga_fp_unit_bench(${unit} fp/tb_${unit}.cpp)
  endif()
endforeach()

# Second oracle: SoftFloat (softfloatpy) on a sample of every unit's RTL results.
# python3 from PATH at test time: the pip packages live in that interpreter.
add_test(NAME FpSoftfloatSecondOracle
  COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/softfloat_check.py
          ${CMAKE_BINARY_DIR}/results/fp_samples)
set_tests_properties(FpSoftfloatSecondOracle PROPERTIES LABELS "fp" SKIP_RETURN_CODE 77
  FIXTURES_REQUIRED fp_samples)

# ---------------------------------------------------------------- QR engine
# Host side (encoder, model predictions, FP64 checks) without the RTL, and its tests.
add_library(fga_qr_tb STATIC qr/qr_stream.cpp qr/qr_blocks.cpp qr/qr_results.cpp)
target_include_directories(fga_qr_tb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/qr
                           ${VERILATOR_ROOT}/include ${VERILATOR_ROOT}/include/vltstd)
target_link_libraries(fga_qr_tb PUBLIC fga_model fga_tb_common)
add_executable(test_qr_stream qr/test_qr_stream.cpp)
target_link_libraries(test_qr_stream PRIVATE fga_qr_tb)
gtest_discover_tests(test_qr_stream DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "qr")

# The RTL's default of an engine parameter (a literal in fga_qr_engine.sv, or the
# fga_pkg constant it names).
function(fga_qr_default name out)
  # A parameter or a localparam (Pipes: the package's QR_PIPES).
  file(STRINGS ${FGA_RTL_DIR}/qr/fga_qr_engine.sv line
       REGEX "(parameter|localparam) +int +unsigned +${name} +=")
  string(REGEX REPLACE ".*${name} += *([A-Za-z0-9_:]+).*" "\\1" value "${line}")
  if(NOT value MATCHES "^[0-9]+$")
    string(REGEX REPLACE ".*::" "" const "${value}")
    file(STRINGS ${FGA_RTL_DIR}/fga_pkg.sv line REGEX "localparam +int +unsigned +${const} += *[0-9]+")
    string(REGEX REPLACE ".*${const} += *([0-9]+).*" "\\1" value "${line}")
  endif()
  if(NOT value MATCHES "^[0-9]+$")
    message(FATAL_ERROR "no default for ${name} in fga_qr_engine.sv / fga_pkg.sv")
  endif()
  set(${out} ${value} PARENT_SCOPE)
endfunction()

set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FGA_QR_SRCS})
# --unroll-count: the engine's per-column state loops run over Contexts x MaxCols entries.
set(FGA_QR_VERILATOR_ARGS ${FGA_VERILATOR_ARGS} --unroll-count 1024 -DFGA_MUTANTS)
fga_qr_default(NU FGA_QR_NU)
fga_qr_default(Lanes FGA_QR_LANES)
fga_qr_default(Contexts FGA_QR_CONTEXTS)
fga_qr_default(Groups FGA_QR_GROUPS)
fga_qr_default(Pipes FGA_QR_PIPES)  # (a localparam: the issue pipes of every Update unit)
message(STATUS "fga_qr_engine defaults: NU ${FGA_QR_NU}, Lanes ${FGA_QR_LANES}, "
               "Contexts ${FGA_QR_CONTEXTS}, Groups ${FGA_QR_GROUPS}, Pipes ${FGA_QR_PIPES}")
# fga_qr_engine_model(<exe> <prefix> [verilator args]): one Verilated engine in <exe>.
function(fga_qr_engine_model exe prefix)
  fga_verilate(${exe} PREFIX ${prefix} TOP_MODULE fga_qr_engine
    SOURCES ${FGA_QR_SRCS}
    INCLUDE_DIRS ${FGA_RTL_DIR} ${FGA_RTL_DIR}/fp ${FGA_RTL_DIR}/qr
    VERILATOR_ARGS ${FGA_QR_VERILATOR_ARGS} ${ARGN})
endfunction()
set(FGA_QR_DEFS FGA_QR_NU=${FGA_QR_NU} FGA_QR_LANES=${FGA_QR_LANES}
    FGA_QR_CONTEXTS=${FGA_QR_CONTEXTS} FGA_QR_GROUPS=${FGA_QR_GROUPS} FGA_QR_PIPES=${FGA_QR_PIPES})

add_executable(tb_fga_qr_engine qr/tb_fga_qr_engine.cpp)
target_link_libraries(tb_fga_qr_engine PRIVATE fga_qr_tb)
target_compile_definitions(tb_fga_qr_engine PRIVATE ${FGA_QR_DEFS})
fga_qr_engine_model(tb_fga_qr_engine Vfga_qr_engine)
gtest_discover_tests(tb_fga_qr_engine DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "qr" TIMEOUT 1800)
# The phase log and its reader: one 39x31 block alone gives a timeline of all 30 pivots.
add_test(NAME QrEngineColumnTimeline
  COMMAND sh -c "$<TARGET_FILE:tb_fga_qr_engine> --gtest_filter='*SingleBlockLatency*' --phase-log > column_timeline.log && python3 ${PROJECT_SOURCE_DIR}/scripts/column_timeline.py column_timeline.log | tee column_timeline.txt | grep -q 'over 29 steps'")
set_tests_properties(QrEngineColumnTimeline PROPERTIES LABELS "qr" TIMEOUT 600)

# The same bench on the Yosys proc netlist of a small configuration (what Yosys
# understood of the RTL; the netlist section above makes it).
add_executable(tb_fga_qr_engine_proc qr/tb_fga_qr_engine.cpp)
target_link_libraries(tb_fga_qr_engine_proc PRIVATE fga_qr_tb)
target_compile_definitions(tb_fga_qr_engine_proc PRIVATE FGA_QR_NETLIST FGA_QR_NU=2 FGA_QR_LANES=2
                           FGA_QR_CONTEXTS=2 FGA_QR_GROUPS=1)
fga_verilate(tb_fga_qr_engine_proc PREFIX Vfga_qr_engine_proc TOP_MODULE fga_qr_engine_proc
  SOURCES ${FGA_QR_NETLIST}
  VERILATOR_ARGS ${FGA_VERILATOR_ARGS} --unroll-count 1024 -Wno-MULTIDRIVEN)
gtest_discover_tests(tb_fga_qr_engine_proc DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS "qr" TIMEOUT 1800)

# The sweep (make bench-qr, not make test): one model per number of Update units.
add_executable(bench_fga_qr_sweep EXCLUDE_FROM_ALL qr/bench_fga_qr_sweep.cpp)
target_link_libraries(bench_fga_qr_sweep PRIVATE fga_qr_tb)
target_compile_definitions(bench_fga_qr_sweep PRIVATE ${FGA_QR_DEFS})
foreach(nu 1 2 4 5 8)
  fga_qr_engine_model(bench_fga_qr_sweep Vqr_sweep_nu${nu} -GNU=${nu} -GLanes=8 -GContexts=4 -GGroups=1)
endforeach()
fga_qr_engine_model(bench_fga_qr_sweep Vqr_sweep_nu8g2 -GNU=8 -GLanes=8 -GContexts=4 -GGroups=2)

# ---------------------------------------------------------------- chain solver
# One CMake fragment per block bench in tb/chain/ (back substitution, registers, the
# whole core); each defines its executables and tests.
file(GLOB FGA_CHAIN_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/chain/*.cmake)
foreach(fragment ${FGA_CHAIN_CMAKE})
  include(${fragment})
endforeach()
