# Runs the -O0 and the -O2 build of the FP32 hash program and fails unless their
# outputs are identical. Usage: cmake -DO0=<exe> -DO2=<exe> -P compare_hashes.cmake
execute_process(COMMAND ${O0} OUTPUT_VARIABLE out0 RESULT_VARIABLE rc0)
execute_process(COMMAND ${O2} OUTPUT_VARIABLE out2 RESULT_VARIABLE rc2)
message(STATUS "-O0:\n${out0}-O2:\n${out2}")
if(NOT rc0 EQUAL 0 OR NOT rc2 EQUAL 0)
  message(FATAL_ERROR "hash program failed (${rc0}, ${rc2})")
endif()
if(NOT out0 STREQUAL out2 OR out0 STREQUAL "")
  message(FATAL_ERROR "FP32 solver hash differs between -O0 and -O2")
endif()
