# Golden model: library, FP32 solver (strict float rules), CLI, tests.
# Sources are globbed so that new files need no edit here (re-run cmake).
file(GLOB FGA_MODEL_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(GLOB FGA_MODEL_FP32_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/fp32_*.cpp)
if(FGA_MODEL_FP32_SRC)
  list(REMOVE_ITEM FGA_MODEL_SRC ${FGA_MODEL_FP32_SRC})
endif()

if(NOT FGA_MODEL_SRC AND NOT FGA_MODEL_FP32_SRC)
  return()
endif()

# The FP32 solver in the RTL's operation order: native float only, SSE math,
# no contraction, no reassociation (SPEC section 5).
add_library(fga_model_fp32 STATIC ${FGA_MODEL_FP32_SRC})
target_include_directories(fga_model_fp32 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(fga_model_fp32 PRIVATE -ffp-contract=off -fno-fast-math -mfpmath=sse
                       -fexcess-precision=standard)
target_link_libraries(fga_model_fp32 PUBLIC Eigen3::Eigen)

add_library(fga_model STATIC ${FGA_MODEL_SRC})
target_include_directories(fga_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(fga_model PUBLIC FGA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fga_model PUBLIC Eigen3::Eigen fga_model_fp32)

file(GLOB FGA_MODEL_TOOLS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
foreach(tool_src ${FGA_MODEL_TOOLS})
  get_filename_component(tool ${tool_src} NAME_WE)
  string(REPLACE "_" "-" tool_name ${tool})
  add_executable(${tool_name} ${tool_src})
  target_link_libraries(${tool_name} PRIVATE fga_model)
endforeach()

file(GLOB FGA_MODEL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*.cpp)
if(FGA_MODEL_TESTS)
  add_executable(test_model ${FGA_MODEL_TESTS})
  target_link_libraries(test_model PRIVATE fga_model GTest::gtest GTest::gtest_main)
  gtest_discover_tests(test_model DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "model")
endif()

# FP32 solver flag guard and -O0/-O2 hash check (owned by the linear-algebra model).
include(${CMAKE_CURRENT_SOURCE_DIR}/fp32_hash.cmake)
