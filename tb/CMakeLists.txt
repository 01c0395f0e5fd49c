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
