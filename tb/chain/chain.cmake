# fga_top end to end: one Verilated model (the whole RTL, mutants compiled in) in a
# library that the bench (tb/chain/tb_fga_top.cpp) and the demo (demo_fga_top.cpp) share.
file(GLOB FGA_RTL_CHAIN_SRCS CONFIGURE_DEPENDS ${FGA_RTL_DIR}/mem/*.sv ${FGA_RTL_DIR}/bsub/*.sv
     ${FGA_RTL_DIR}/top/*.sv)
set(FGA_TOP_SRCS ${FGA_QR_SRCS} ${FGA_RTL_CHAIN_SRCS})
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FGA_TOP_SRCS})
add_library(fga_top_vl STATIC)
target_include_directories(fga_top_vl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/chain)
target_link_libraries(fga_top_vl PUBLIC fga_qr_tb)
verilate(fga_top_vl PREFIX Vfga_top TOP_MODULE fga_top TRACE_FST
  SOURCES ${FGA_TOP_SRCS}
  INCLUDE_DIRS ${FGA_RTL_DIR} ${FGA_RTL_DIR}/fp ${FGA_RTL_DIR}/qr
  VERILATOR_ARGS ${FGA_QR_VERILATOR_ARGS})

add_executable(tb_fga_top chain/tb_fga_top.cpp)
target_link_libraries(tb_fga_top PRIVATE fga_top_vl)
gtest_discover_tests(tb_fga_top DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "chain" TIMEOUT 1800)

add_executable(fga-demo chain/demo_fga_top.cpp)
target_link_libraries(fga-demo PRIVATE fga_top_vl)

# The same bench on the Yosys proc netlist of a small configuration (what Yosys
# understood of the RTL): 8 keyframes, 4,096 value words, engine NU 3 / Lanes 2 /
# Contexts 2; made when CMake configures and again when the RTL changes.
set(FGA_TOP_NETLIST_PARAMS -set MaxKeyframes 8 -set MemWords 4096 -set NU 3 -set Lanes 2
    -set Contexts 2)
set(FGA_TOP_NETLIST ${CMAKE_CURRENT_BINARY_DIR}/netlist/fga_top_proc.v)
set(stale FALSE)
foreach(src ${FGA_TOP_SRCS} ${PROJECT_SOURCE_DIR}/synth/netlist.sh)
  if(NOT EXISTS ${FGA_TOP_NETLIST} OR ${src} IS_NEWER_THAN ${FGA_TOP_NETLIST})
    set(stale TRUE)
  endif()
endforeach()
if(stale)
  message(STATUS "Yosys proc netlist of fga_top (8 keyframes, NU 3, Lanes 2, Contexts 2)")
  execute_process(
    COMMAND ${PROJECT_SOURCE_DIR}/synth/netlist.sh fga_top proc ${FGA_TOP_NETLIST}
            ${FGA_TOP_NETLIST_PARAMS} -- ${FGA_TOP_SRCS}
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    file(REMOVE ${FGA_TOP_NETLIST})
    message(FATAL_ERROR "Yosys proc netlist of fga_top failed")
  endif()
endif()
add_executable(tb_fga_top_proc chain/tb_fga_top.cpp)
target_include_directories(tb_fga_top_proc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/chain)
target_link_libraries(tb_fga_top_proc PRIVATE fga_qr_tb)
target_compile_definitions(tb_fga_top_proc PRIVATE FGA_TOP_NETLIST FGA_TOP_MAX_KEYFRAMES=8
                           FGA_TOP_MEM_WORDS=4096)
verilate(tb_fga_top_proc PREFIX Vfga_top_proc TOP_MODULE fga_top_proc TRACE_FST
  SOURCES ${FGA_TOP_NETLIST}
  VERILATOR_ARGS ${FGA_VERILATOR_ARGS} --unroll-count 1024 -Wno-MULTIDRIVEN)
gtest_discover_tests(tb_fga_top_proc DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "chain" TIMEOUT 1800)
