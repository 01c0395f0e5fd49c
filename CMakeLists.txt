# fgacc: C++ golden model, Verilated RTL benches (GoogleTest), tools.
cmake_minimum_required(VERSION 3.18)
project(fgacc LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# Plain C++17, not gnu++17: GNU mode implies -ffp-contract=fast (SPEC section 5).
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# No -march=native, no -ffast-math anywhere; float arithmetic is never fused.
add_compile_options(-ffp-contract=off -fno-fast-math)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
include(GoogleTest)
enable_testing()

add_subdirectory(model)
add_subdirectory(tb)
add_subdirectory(bench)
