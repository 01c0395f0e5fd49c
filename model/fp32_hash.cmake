# FP32 solver: compiler-flag guard and the -O0 / -O2 output-hash check (SPEC section 5).
# Included at the end of model/CMakeLists.txt.

include(CheckCXXCompilerFlag)
# GCC < 13 rejects -fexcess-precision=standard for C++. It is moot with SSE math
# (FLT_EVAL_METHOD == 0, asserted in fp32_solver.cpp), so drop it where unsupported.
check_cxx_compiler_flag(-fexcess-precision=standard FGA_HAS_EXCESS_PRECISION_STANDARD)
if(NOT FGA_HAS_EXCESS_PRECISION_STANDARD)
  get_target_property(fga_fp32_opts fga_model_fp32 COMPILE_OPTIONS)
  list(REMOVE_ITEM fga_fp32_opts -fexcess-precision=standard)
  set_target_properties(fga_model_fp32 PROPERTIES COMPILE_OPTIONS "${fga_fp32_opts}")
endif()

set(FGA_FP32_HASH_SRC ${CMAKE_CURRENT_SOURCE_DIR}/src/fp32_solver.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_fp32_hash/fp32_hash_main.cpp)
foreach(level O0 O2)
  add_executable(fp32_hash_${level} ${FGA_FP32_HASH_SRC})
  target_include_directories(fp32_hash_${level} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fp32_hash_${level} PRIVATE Eigen3::Eigen)
  # Target options come after CMAKE_CXX_FLAGS_<CONFIG>, so -${level} wins.
  target_compile_options(fp32_hash_${level} PRIVATE -${level} -ffp-contract=off -fno-fast-math
                         -mfpmath=sse)
endforeach()
add_test(NAME fp32_hash_O0_vs_O2
         COMMAND ${CMAKE_COMMAND} -DO0=$<TARGET_FILE:fp32_hash_O0> -DO2=$<TARGET_FILE:fp32_hash_O2>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/test_fp32_hash/compare_hashes.cmake)
set_tests_properties(fp32_hash_O0_vs_O2 PROPERTIES LABELS "model")
