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
                OUTPUT_FILE ${FGA_CELLS_SIM} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "could not filter ${FGA_CELLS_SIM_SYSTEM}")
endif()
set(FGA_VERILATOR_ARGS --assert --x-assign unique --x-initial unique -O3
    -Wno-fatal -Wno-lint -Wno-style)
set(FGA_BENCH_TAG_WIDTH 8)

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
  string(REPLACE "fga_fp_" "" op ${unit})
  file(GLOB unit_helpers CONFIGURE_DEPENDS ${FGA_RTL_DIR}/fp/fga_${op}_*.sv)
  set(FGA_RTL_FP_SRCS ${FGA_RTL_FP_COMMON} ${unit_helpers} ${FGA_RTL_DIR}/fp/${unit}.sv)
  add_executable(${exe} ${source})
  target_link_libraries(${exe} PRIVATE fga_fp_oracle)
  # The default Depth as the RTL declares it: the bench checks that the latency is that.
  file(STRINGS ${FGA_RTL_DIR}/fp/${unit}.sv depth_line
       REGEX "parameter int unsigned Depth +=")
  string(REGEX REPLACE ".*Depth += *([0-9]+).*" "\\1" depth "${depth_line}")
  target_compile_definitions(${exe} PRIVATE FGA_UNIT_DEPTH=${depth})
  verilate(${exe} PREFIX V${unit} TOP_MODULE ${unit} TRACE_FST
    SOURCES ${FGA_RTL_FP_SRCS}
    INCLUDE_DIRS ${FGA_RTL_DIR} ${FGA_RTL_DIR}/fp
    VERILATOR_ARGS ${FGA_VERILATOR_ARGS} -DFGA_MUTANTS -GTagWidth=${FGA_BENCH_TAG_WIDTH})
  foreach(kind proc xc7)
    set(netlist ${CMAKE_CURRENT_BINARY_DIR}/netlist/${unit}_${kind}.v)
    # verilate() reads its sources when CMake configures, so the netlist is made then,
    # and again whenever an RTL source changes (they are configure dependencies).
    set(stale FALSE)
    foreach(src ${FGA_RTL_FP_SRCS} ${PROJECT_SOURCE_DIR}/synth/netlist.sh)
      if(NOT EXISTS ${netlist} OR ${src} IS_NEWER_THAN ${netlist})
        set(stale TRUE)
      endif()
    endforeach()
    if(stale)
      message(STATUS "Yosys ${kind} netlist of ${unit}")
      execute_process(
        COMMAND ${PROJECT_SOURCE_DIR}/synth/netlist.sh ${unit} ${kind} ${netlist}
                -set TagWidth ${FGA_BENCH_TAG_WIDTH} -- ${FGA_RTL_FP_SRCS}
        RESULT_VARIABLE rc)
      if(NOT rc EQUAL 0)
        file(REMOVE ${netlist})
        message(FATAL_ERROR "Yosys ${kind} netlist of ${unit} failed")
      endif()
    endif()
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FGA_RTL_FP_SRCS})
    set(netlist_srcs ${netlist})
    set(extra_args)
    if(kind STREQUAL "xc7")
      list(APPEND netlist_srcs ${FGA_CELLS_SIM} ${CMAKE_CURRENT_SOURCE_DIR}/netlist/fga_carry4_sim.v)
      # cells_sim.v is Yosys's library, not ours: its warnings are not ours to fix.
      list(APPEND extra_args -Wno-MULTIDRIVEN -Wno-COMBDLY
           -Wno-INITIALDLY --bbox-unsup)
    endif()
    verilate(${exe} PREFIX V${unit}_${kind} TOP_MODULE ${unit}_${kind} TRACE_FST
      SOURCES ${netlist_srcs}
      VERILATOR_ARGS ${FGA_VERILATOR_ARGS} ${extra_args})
  endforeach()
  gtest_discover_tests(${exe} DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "fp" TIMEOUT 900 FIXTURES_SETUP fp_samples)
endfunction()

foreach(unit fga_fp_add fga_fp_mul fga_fp_div fga_fp_sqrt)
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
  file(STRINGS ${FGA_RTL_DIR}/qr/fga_qr_engine.sv line REGEX "parameter +int +unsigned +${name} +=")
  string(REGEX REPLACE ".*${name} += *([A-Za-z0-9_:]+).*" "\\1" value "${line}")
  if(NOT value MATCHES "^[0-9]+$")
    string(REGEX REPLACE ".*::" "" const "${value}")
    file(STRINGS ${FGA_RTL_DIR}/fga_pkg.sv line REGEX "${const} += *[0-9]+")
    string(REGEX REPLACE ".*${const} += *([0-9]+).*" "\\1" value "${line}")
  endif()
  if(NOT value MATCHES "^[0-9]+$")
    message(FATAL_ERROR "no default for ${name} in fga_qr_engine.sv / fga_pkg.sv")
  endif()
  set(${out} ${value} PARENT_SCOPE)
endfunction()

file(GLOB FGA_RTL_QR_SRCS CONFIGURE_DEPENDS ${FGA_RTL_DIR}/qr/*.sv)
file(GLOB FGA_RTL_FP_ALL CONFIGURE_DEPENDS ${FGA_RTL_DIR}/fp/*.sv)
set(FGA_QR_SRCS ${FGA_RTL_DIR}/fga_pkg.sv ${FGA_RTL_FP_ALL} ${FGA_RTL_QR_SRCS})
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FGA_QR_SRCS})
# --unroll-count: the engine's per-column state loops run over Contexts x MaxCols entries.
set(FGA_QR_VERILATOR_ARGS ${FGA_VERILATOR_ARGS} --unroll-count 1024 -DFGA_MUTANTS)
fga_qr_default(NU FGA_QR_NU)
fga_qr_default(Lanes FGA_QR_LANES)
fga_qr_default(Contexts FGA_QR_CONTEXTS)
fga_qr_default(Groups FGA_QR_GROUPS)
message(STATUS "fga_qr_engine defaults: NU ${FGA_QR_NU}, Lanes ${FGA_QR_LANES}, "
               "Contexts ${FGA_QR_CONTEXTS}, Groups ${FGA_QR_GROUPS}")
# fga_qr_engine_model(<exe> <prefix> [verilator args]): one Verilated engine in <exe>.
function(fga_qr_engine_model exe prefix)
  verilate(${exe} PREFIX ${prefix} TOP_MODULE fga_qr_engine TRACE_FST
    SOURCES ${FGA_QR_SRCS}
    INCLUDE_DIRS ${FGA_RTL_DIR} ${FGA_RTL_DIR}/fp ${FGA_RTL_DIR}/qr
    VERILATOR_ARGS ${FGA_QR_VERILATOR_ARGS} ${ARGN})
endfunction()
set(FGA_QR_DEFS FGA_QR_NU=${FGA_QR_NU} FGA_QR_LANES=${FGA_QR_LANES}
    FGA_QR_CONTEXTS=${FGA_QR_CONTEXTS} FGA_QR_GROUPS=${FGA_QR_GROUPS})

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
# understood of the RTL), made when CMake configures and again when the RTL changes.
set(FGA_QR_NETLIST_PARAMS -set NU 2 -set Lanes 2 -set Contexts 2 -set Groups 1)
set(FGA_QR_NETLIST ${CMAKE_CURRENT_BINARY_DIR}/netlist/fga_qr_engine_proc.v)
set(stale FALSE)
foreach(src ${FGA_QR_SRCS} ${PROJECT_SOURCE_DIR}/synth/netlist.sh)
  if(NOT EXISTS ${FGA_QR_NETLIST} OR ${src} IS_NEWER_THAN ${FGA_QR_NETLIST})
    set(stale TRUE)
  endif()
endforeach()
if(stale)
  message(STATUS "Yosys proc netlist of fga_qr_engine (NU 2, Lanes 2, Contexts 2)")
  execute_process(
    COMMAND ${PROJECT_SOURCE_DIR}/synth/netlist.sh fga_qr_engine proc ${FGA_QR_NETLIST}
            ${FGA_QR_NETLIST_PARAMS} -- ${FGA_QR_SRCS}
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    file(REMOVE ${FGA_QR_NETLIST})
    message(FATAL_ERROR "Yosys proc netlist of fga_qr_engine failed")
  endif()
endif()
add_executable(tb_fga_qr_engine_proc qr/tb_fga_qr_engine.cpp)
target_link_libraries(tb_fga_qr_engine_proc PRIVATE fga_qr_tb)
target_compile_definitions(tb_fga_qr_engine_proc PRIVATE FGA_QR_NETLIST FGA_QR_NU=2 FGA_QR_LANES=2
                           FGA_QR_CONTEXTS=2 FGA_QR_GROUPS=1)
verilate(tb_fga_qr_engine_proc PREFIX Vfga_qr_engine_proc TOP_MODULE fga_qr_engine_proc TRACE_FST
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
