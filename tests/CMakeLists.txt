# One GoogleTest executable per tests/cpp/<module>/test_<name>.cpp, discovered by ctest at test
# time; one ctest entry per pytest file in python/tests, run with the built module on PYTHONPATH.
# RIGSENSE_BUILD_CPP_TESTS=OFF leaves the GoogleTest part out (scripts/test builds and runs the C++
# tests once, in the sanitizer build, and the Release build for the Python tests and the apps).
option(RIGSENSE_BUILD_CPP_TESTS "Build the GoogleTest suite (with RIGSENSE_BUILD_TESTS)" ON)
if(RIGSENSE_BUILD_CPP_TESTS)
find_package(GTest REQUIRED)
include(GoogleTest)

# The headers that nearly every test parses are precompiled once, in an empty test program with
# the tests' own flags (an executable, so -fPIE as theirs), and every test reuses that PCH:
# parsing them was most of a small test's compile time (about 3 of 4 s), and there are 50
# tests, built twice by scripts/test.
add_executable(rigsense_test_pch "${CMAKE_CURRENT_SOURCE_DIR}/support/pch_owner.cpp")
target_link_libraries(rigsense_test_pch PRIVATE rigsense_base GTest::gtest GTest::gtest_main)
target_compile_options(rigsense_test_pch PRIVATE -Wall -Wextra -Winvalid-pch)
target_precompile_headers(rigsense_test_pch PRIVATE
  <gtest/gtest.h> <Eigen/Dense> <opencv2/core.hpp> <opencv2/imgproc.hpp>
  <algorithm> <cmath> <filesystem> <fstream> <random> <string> <vector>)

include(RigsenseTreePaths)

file(GLOB_RECURSE RIGSENSE_CPP_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/*/test_*.cpp")
# RIGSENSE_CPP_TESTS_PER_MODULE=ON (scripts/test's sanitizer build) makes one executable per module,
# <module>_tests, its test files compiled as unity batches of RIGSENSE_TEST_UNITY_BATCH_SIZE: the
# headers and inline code the files share are compiled once a batch and there are 9 links, not 70.
# Its ctest entries are one per suite (<module>.<Suite>, the suite's cases in one process: a
# process takes about 0.5 s to start under AddressSanitizer, over half that stage's time with one
# a case); the per-file executables keep one entry a case (<module>.<Suite>.<Test>). The
# concurrency tests keep their own executables (the ThreadSanitizer stage builds them by name).
option(RIGSENSE_CPP_TESTS_PER_MODULE "One GoogleTest executable per module, compiled in unity batches" OFF)
set(RIGSENSE_TEST_UNITY_BATCH_SIZE 0 CACHE STRING "Test files per unity batch, 0 for one batch a module (RIGSENSE_CPP_TESTS_PER_MODULE)")
# One ctest entry per GoogleTest suite of `target` (tests/cmake/GTestSuites.cmake), listed when
# ctest starts, as gtest_discover_tests' PRE_TEST mode lists the cases.
function(rigsense_discover_gtest_suites target test_module)
  set(ctest_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_suites.cmake")
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_suites_include.cmake")
  set(exe "$<TARGET_FILE:${target}>")
  file(GENERATE OUTPUT "${include_file}" CONTENT
"if(EXISTS \"${exe}\")
  if(NOT EXISTS \"${ctest_file}\" OR \"${exe}\" IS_NEWER_THAN \"${ctest_file}\")
    execute_process(COMMAND \"${CMAKE_COMMAND}\" \"-DTEST_EXECUTABLE=${exe}\" -DTEST_PREFIX=${test_module}.
                            \"-DTEST_WORKING_DIR=${CMAKE_CURRENT_BINARY_DIR}\" \"-DCTEST_FILE=${ctest_file}\"
                            -DTIMEOUT_S=60 -P \"${CMAKE_CURRENT_SOURCE_DIR}/cmake/GTestSuites.cmake\"
                    RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR \"listing the suites of ${exe} failed\")
    endif()
  endif()
  include(\"${ctest_file}\")
else()
  add_test(${target}_NOT_BUILT ${target}_NOT_BUILT)
endif()
")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${include_file}")
endfunction()

function(rigsense_add_cpp_test target test_module)
  add_executable(${target} ${ARGN})
  rigsense_link_module(${target} ${test_module})
  target_link_libraries(${target} PRIVATE GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(${target} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/support")
  target_link_libraries(${target} PRIVATE rigsense_test_tree_paths)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Winvalid-pch)
  # Only the shared libraries a test uses are loaded: OpenCV's CMake config names viz and videoio
  # for every module, and under AddressSanitizer each library costs start-up time (an empty
  # program linked like the tests: 0.47 s, 0.25 s without those two).
  target_link_options(${target} PRIVATE LINKER:--as-needed)
  target_precompile_headers(${target} REUSE_FROM rigsense_test_pch)
  if(RIGSENSE_CPP_TESTS_PER_MODULE AND target STREQUAL "${test_module}_tests")
    rigsense_discover_gtest_suites(${target} ${test_module})
  else()
    gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${test_module}." DISCOVERY_TIMEOUT 60)
  endif()
endfunction()
set(RIGSENSE_TEST_MODULES "")
foreach(test_source IN LISTS RIGSENSE_CPP_TESTS)
  get_filename_component(test_module "${test_source}" DIRECTORY)
  get_filename_component(test_module "${test_module}" NAME)
  get_filename_component(test_name "${test_source}" NAME_WE)
  if(RIGSENSE_CPP_TESTS_PER_MODULE AND NOT test_name MATCHES "concurrency")
    list(APPEND RIGSENSE_TEST_MODULES ${test_module})
    list(APPEND RIGSENSE_TEST_SOURCES_${test_module} "${test_source}")
  else()
    rigsense_add_cpp_test(${test_module}_${test_name} ${test_module} "${test_source}")
  endif()
endforeach()
list(REMOVE_DUPLICATES RIGSENSE_TEST_MODULES)
foreach(test_module IN LISTS RIGSENSE_TEST_MODULES)
  rigsense_add_cpp_test(${test_module}_tests ${test_module} ${RIGSENSE_TEST_SOURCES_${test_module}})
  set_target_properties(${test_module}_tests PROPERTIES UNITY_BUILD ON
                        UNITY_BUILD_BATCH_SIZE ${RIGSENSE_TEST_UNITY_BATCH_SIZE})
endforeach()
endif()

if(RIGSENSE_BUILD_PYTHON)
  file(GLOB RIGSENSE_PY_TESTS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/python/tests/test_*.py")
  # glibc's malloc gives a freed block of a few MB back to the kernel (munmap, or trimming the
  # heap's top) and the next one of that size is faulted in again, page by page; the tests' arrays
  # of a few MB (images, depth maps, audio) did that thousands of times (perf: page faults in
  # numpy). Keeping blocks up to 32 MB on the heap and up to 256 MB of free heap top, the Python
  # tests but test_face_eyes took 300 CPU-s instead of 331 (files two at a time; test_tracking_table
  # 3.6 against 6.6, test_rig_speech 4.8 against 9.4, test_rig_voice 5.3 against 9.1) and the
  # largest peak memory grew 15 % (test_sim_session: 451 against 392 MB). Only the allocator's
  # policy changes, not the code or its results (mallopt(3)).
  set(RIGSENSE_PY_TEST_MALLOC "MALLOC_MMAP_THRESHOLD_=33554432;MALLOC_TRIM_THRESHOLD_=268435456")
  foreach(py_test IN LISTS RIGSENSE_PY_TESTS)
    get_filename_component(name "${py_test}" NAME_WE)
    add_test(NAME python.${name}
             COMMAND ${RIGSENSE_PYTHON} -m pytest -q -p no:cacheprovider "${py_test}"
             WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
    set_tests_properties(python.${name} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${RIGSENSE_PYTHON_BUILD_DIR};RIGSENSE_DATA=${RIGSENSE_DATA_DIR};RIGSENSE_REFERENCE=${RIGSENSE_REFERENCE_DIR};RIGSENSE_BUILD_DIR=${PROJECT_BINARY_DIR};${RIGSENSE_PY_TEST_MALLOC}"
      SKIP_RETURN_CODE 5)
  endforeach()
endif()

# The installed tree works for a consumer: install to a scratch prefix, build examples/consumer.
if(RIGSENSE_BUILD_APPS AND NOT RIGSENSE_SANITIZE)
  add_test(NAME packaging.consumer_builds_against_install
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DCONFIGURED_MODEL_DIR=${CMAKE_INSTALL_FULL_DATADIR}/rigsense/models
                   -P "${PROJECT_SOURCE_DIR}/cmake/TestConsumer.cmake")
  set_tests_properties(packaging.consumer_builds_against_install PROPERTIES TIMEOUT 600)
endif()
