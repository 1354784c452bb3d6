# Unit tests mirror the source tree: calib/kronecker.cc -> tests/calib/kronecker_test.cc.
include(GoogleTest)

# Real data sets live outside the project (../shared/data); tests skip, saying why, without them.
set(EYELOOP_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder of the shared real data sets (handeye/...); tests that need it skip when it is absent")

add_library(eyeloop_test_utilities INTERFACE)
target_include_directories(eyeloop_test_utilities INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(eyeloop_test_utilities INTERFACE
  EYELOOP_SHARED_DATA_DIR="${EYELOOP_SHARED_DATA_DIR}"
  EYELOOP_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(eyeloop_test_utilities INTERFACE GTest::gtest GTest::gtest_main Eigen3::Eigen)

# eyeloop_add_test(<folder>/<name>_test LIBRARIES ...)
function(eyeloop_add_test path)
  cmake_parse_arguments(ARG "" "" "LIBRARIES" ${ARGN})
  string(REPLACE "/" "_" target ${path})
  add_executable(${target} ${path}.cc)
  target_link_libraries(${target} PRIVATE eyeloop_test_utilities ${ARG_LIBRARIES})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

eyeloop_add_test(calib/station_test LIBRARIES eyeloop::calib)
