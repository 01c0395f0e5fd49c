# tb_fga_axil_regs: the AXI4-Lite register file of the top against a register model,
# with a randomly timed AXI4-Lite master and random core inputs (tests ChainAxil.*).
add_executable(tb_fga_axil_regs ${CMAKE_CURRENT_LIST_DIR}/tb_fga_axil_regs.cpp)
target_link_libraries(tb_fga_axil_regs PRIVATE fga_tb_common)
fga_verilate(tb_fga_axil_regs PREFIX Vfga_axil_regs TOP_MODULE fga_axil_regs
  SOURCES ${FGA_RTL_DIR}/fga_pkg.sv ${FGA_RTL_DIR}/top/fga_axil_regs.sv
  INCLUDE_DIRS ${FGA_RTL_DIR} ${FGA_RTL_DIR}/top
  VERILATOR_ARGS ${FGA_VERILATOR_ARGS})
gtest_discover_tests(tb_fga_axil_regs DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS "chain" TIMEOUT 300)
