# fga_top end to end: one Verilated model (the whole RTL, mutants compiled in) in a
# library that the bench (tb/chain/tb_fga_top.cpp) and the demo (demo_fga_top.cpp) share.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FGA_TOP_SRCS})
add_library(fga_top_vl STATIC)
target_include_directories(fga_top_vl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/chain)
target_link_libraries(fga_top_vl PUBLIC fga_qr_tb)
# -O3 on its per-cycle code: the demo simulates 26,000 cycles a second with it,
# 22,000 at -O1 (fga-demo --keyframes 12 --full-window 30), for 50 s more compile.
fga_verilate(fga_top_vl PREFIX Vfga_top TOP_MODULE fga_top OPT_FAST -O3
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
# Contexts 3; tb/CMakeLists.txt's netlist section makes it when CMake configures and
# again when the RTL changes.
add_executable(tb_fga_top_proc chain/tb_fga_top.cpp)
target_include_directories(tb_fga_top_proc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/chain)
target_link_libraries(tb_fga_top_proc PRIVATE fga_qr_tb)
target_compile_definitions(tb_fga_top_proc PRIVATE FGA_TOP_NETLIST FGA_TOP_MAX_KEYFRAMES=8
                           FGA_TOP_MEM_WORDS=4096)
fga_verilate(tb_fga_top_proc PREFIX Vfga_top_proc TOP_MODULE fga_top_proc
  SOURCES ${FGA_TOP_NETLIST}
  VERILATOR_ARGS ${FGA_VERILATOR_ARGS} --unroll-count 1024 -Wno-MULTIDRIVEN)
gtest_discover_tests(tb_fga_top_proc DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "chain" TIMEOUT 1800)
