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
