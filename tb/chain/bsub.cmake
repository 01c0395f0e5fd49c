# Back-substitution engine (rtl/bsub/fga_bsub.sv): every delta word bit for bit against
# the FP32 model (backSubstituteFp32 chained over the keyframes), flags, mutants.
set(FGA_BSUB_SRCS ${FGA_RTL_DIR}/fga_pkg.sv ${FGA_RTL_FP_ALL} ${FGA_RTL_DIR}/bsub/fga_bsub.sv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FGA_BSUB_SRCS})
add_executable(tb_fga_bsub ${CMAKE_CURRENT_SOURCE_DIR}/chain/tb_fga_bsub.cpp)
# fga_qr_tb: the LIO windows of the QR bench (and, through it, fga_model, fga_tb_common).
target_link_libraries(tb_fga_bsub PRIVATE fga_qr_tb fga_model fga_tb_common)
fga_verilate(tb_fga_bsub PREFIX Vfga_bsub TOP_MODULE fga_bsub
  SOURCES ${FGA_BSUB_SRCS}
  INCLUDE_DIRS ${FGA_RTL_DIR} ${FGA_RTL_DIR}/fp
  VERILATOR_ARGS ${FGA_VERILATOR_ARGS} -DFGA_MUTANTS)
gtest_discover_tests(tb_fga_bsub DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "chain" TIMEOUT 600)
