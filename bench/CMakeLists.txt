# The GTSAM peer check of the golden model: agreement is a test (skipped with exit
# code 77 when the gtsam wheel is missing); timing is `make bench`.
foreach(dataset walking park kitti-gps)
  add_test(NAME GtsamAgreement.${dataset}
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/gtsam_baseline.py
            --model $<TARGET_FILE:fga-model> --dataset ${dataset} --check
            --out ${CMAKE_BINARY_DIR}/results)
  set_tests_properties(GtsamAgreement.${dataset} PROPERTIES LABELS "model;gtsam"
    SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
# kitti-gps is traced from the shared KITTI files (../shared/data beside the checkout,
# or FGA_DATA_DIR); without them that check cannot run.
if(NOT EXISTS ${PROJECT_SOURCE_DIR}/../shared/data/gtsam-kitti AND NOT DEFINED ENV{FGA_DATA_DIR})
  set_tests_properties(GtsamAgreement.kitti-gps PROPERTIES DISABLED TRUE)
endif()
