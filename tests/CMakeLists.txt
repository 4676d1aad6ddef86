find_package(GTest REQUIRED)
include(GoogleTest)

# KRHR_TEST_EXECUTABLES: "folder" links every unit of a folder into one executable,
# <folder>_tests (tests/server -> server_tests): one link and one test listing per folder instead
# of one per unit. "unit" gives each unit its own executable, named after it (quicker to relink
# while working on one unit). Either way every TEST is its own CTest entry.
set(KRHR_TEST_EXECUTABLES "folder" CACHE STRING "Test executables: 'folder' or 'unit'")
set_property(CACHE KRHR_TEST_EXECUTABLES PROPERTY STRINGS folder unit)
# KRHR_TEST_FOLDERS: only these folders of tests/ (a list; empty: all). The ThreadSanitizer stage of
# CI builds only the folders whose code runs threads.
set(KRHR_TEST_FOLDERS "" CACHE STRING "Test folders to build (empty: all)")
# Prefix of every CTest name (the ThreadSanitizer stage's tests are "tsan.<Suite>.<Test>").
set(KRHR_TEST_PREFIX "" CACHE STRING "Prefix of the CTest names of the GoogleTest cases")

# krhr_add_gtest(NAME <unit> SOURCES <files...> LIBS <libs...>)
# A unit is a target named NAME that compiles SOURCES (an object library in "folder" mode, an
# executable in "unit" mode), so a call site may add compile definitions, include directories and
# dependencies to it. Units have no main(): GTest::gtest_main provides it.
function(krhr_add_gtest)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  if(KRHR_TEST_EXECUTABLES STREQUAL "unit")
    add_executable(${ARG_NAME} ${ARG_SOURCES})
    krhr_test_target(${ARG_NAME} ${ARG_LIBS})
    gtest_discover_tests(${ARG_NAME} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${KRHR_TEST_PREFIX}"
                         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    return()
  endif()
  add_library(${ARG_NAME} OBJECT ${ARG_SOURCES})
  krhr_test_target(${ARG_NAME} ${ARG_LIBS})
  # The folder's executable, made by the first unit of the folder.
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  string(REPLACE "/" "_" exe "${folder}_tests")
  if(NOT TARGET ${exe})
    add_executable(${exe})
    target_link_libraries(${exe} PRIVATE GTest::gtest_main krhr_build_flags)
    gtest_discover_tests(${exe} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${KRHR_TEST_PREFIX}"
                         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_property(GLOBAL APPEND PROPERTY KRHR_TEST_EXES ${exe})
  endif()
  target_link_libraries(${exe} PRIVATE ${ARG_NAME})
endfunction()

# What every unit compiles and links with.
function(krhr_test_target target)
  target_link_libraries(${target} PUBLIC ${ARGN} GTest::gtest krhr_test_net)
  target_link_libraries(${target} PRIVATE krhr_build_flags)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    target_link_libraries(${target} PRIVATE GTest::gtest_main)
  endif()
  target_compile_definitions(${target} PRIVATE KRHR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  krhr_use_pch(${target} test)
endfunction()

# One CTest entry per scenario of a node runner (tests/browser, ecosystem, interop):
# `node RUNNER <scenario> --krhr <krhr> ARGS...`, named <PREFIX>_<scenario>, labelled PREFIX,
# serial (each runs the 1 kHz simulation on 2 cores). Exit code 77 = skipped: node or the
# runner's packages missing outside CI (under CI=... a failure).
find_program(KRHR_NODE node)
function(krhr_add_node_scenarios)
  cmake_parse_arguments(arg "" "PREFIX;RUNNER;TIMEOUT" "SCENARIOS;ARGS" ${ARGN})
  foreach(scenario IN LISTS arg_SCENARIOS)
    set(name ${arg_PREFIX}_${scenario})
    if(KRHR_NODE)
      add_test(NAME ${name} COMMAND ${KRHR_NODE} ${arg_RUNNER} ${scenario}
                                    --krhr $<TARGET_FILE:krhr> ${arg_ARGS})
    else()
      add_test(NAME ${name}
               COMMAND sh -c "echo '${arg_PREFIX} test: node not found (run .ci/setup)'; [ -z \"$CI\" ] && exit 77; exit 1")
    endif()
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${arg_TIMEOUT}
                                            RUN_SERIAL TRUE LABELS ${arg_PREFIX})
  endforeach()
endfunction()

option(KRHR_CI_STAGES "Also build and test the ThreadSanitizer and fuzz stages" OFF)
set(KRHR_TSAN_TEST_FOLDERS rt can store server app CACHE STRING
    "Test folders the ThreadSanitizer stage builds and runs")
# The `ci` preset: every test runs under one sanitizer, once. The folders whose code runs threads
# build and run in the ThreadSanitizer stage only; this tree (ASan+UBSan) has the others, the
# fuzzers, and the krhr that the browser, node and interop tests start.
option(KRHR_THREADED_TESTS_IN_TSAN_ONLY
       "With KRHR_CI_STAGES: KRHR_TSAN_TEST_FOLDERS are built and run by the TSan stage only" OFF)

# The include rules between modules (docs/architecture.md), over the source tree; once, in the
# tree that holds every folder (not in the stages that build some).
if(NOT KRHR_TEST_FOLDERS)
  add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
endif()

add_subdirectory(support)
set(krhr_test_folders kinematics can canopen sim controller trajectory rt station store export
                      server app fuzz browser ecosystem interop tls)
foreach(folder IN LISTS krhr_test_folders)
  if(KRHR_CI_STAGES AND KRHR_THREADED_TESTS_IN_TSAN_ONLY AND folder IN_LIST KRHR_TSAN_TEST_FOLDERS)
    continue()
  endif()
  if(NOT KRHR_TEST_FOLDERS OR folder IN_LIST KRHR_TEST_FOLDERS)
    add_subdirectory(${folder})
  endif()
endforeach()

# `all_tests`: every test executable (the ThreadSanitizer stage builds only this).
get_property(krhr_test_exes GLOBAL PROPERTY KRHR_TEST_EXES)
add_custom_target(all_tests DEPENDS ${krhr_test_exes})

# --- The sanitizer stages (KRHR_CI_STAGES, on in the `sanitizers` preset) ---
# `cmake --build --preset sanitizers` also builds, once this ASan+UBSan tree is built:
#   build/sanitizers/tsan: ThreadSanitizer, the krhr binary and the test folders whose code runs
#                  threads (KRHR_TSAN_TEST_FOLDERS); their CTest names start with "tsan.".
#   build/sanitizers/fuzz: clang, the libFuzzer executables of tests/fuzz, CTest entries
#                  fuzz.<target> (only when this tree does not hold them already: KRHR_FUZZERS).
# and `ctest --preset sanitizers` runs their tests with this tree's. Both are configured from this
# source tree with this tree's compiler and compiler launcher.
if(KRHR_CI_STAGES)
  include(ExternalProject)
  set(launcher)
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER:STRING=${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  set(stage_args -DCMAKE_CXX_COMPILER:FILEPATH=${CMAKE_CXX_COMPILER}
                 -DCMAKE_BUILD_TYPE:STRING=RelWithDebInfo
                 "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO:STRING=-O1 -g1" -DKRHR_BUILD_BENCH:BOOL=OFF
                 -DKRHR_CI_STAGES:BOOL=OFF ${launcher})
  string(REPLACE ";" "|" tsan_folders "${KRHR_TSAN_TEST_FOLDERS}")
  # One stage after the other, once this tree is built, each with every core: the memory of
  # at most one compiler per core (an ASan or TSan compile of the Beast code takes ~1 GB).
  cmake_host_system_information(RESULT cores QUERY NUMBER_OF_LOGICAL_CORES)
  ExternalProject_Add(tsan_stage
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${PROJECT_BINARY_DIR}/tsan
    LIST_SEPARATOR |
    CMAKE_GENERATOR Ninja
    CMAKE_CACHE_ARGS ${stage_args} -DKRHR_SANITIZE:STRING=thread -DKRHR_WERROR:BOOL=ON
                     -DKRHR_TEST_FOLDERS:STRING=${tsan_folders}
                     -DKRHR_TEST_PREFIX:STRING=tsan.
    BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> -j ${cores} --target krhr all_tests
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    USES_TERMINAL_BUILD ON
    DEPENDS krhr all_tests)
  # The fuzzers are in this tree already when it is a clang ASan tree (KRHR_FUZZERS).
  if(NOT KRHR_FUZZERS)
    ExternalProject_Add(fuzz_stage
      SOURCE_DIR ${PROJECT_SOURCE_DIR}
      BINARY_DIR ${PROJECT_BINARY_DIR}/fuzz
      CMAKE_GENERATOR Ninja
      CMAKE_CACHE_ARGS ${stage_args} -DCMAKE_CXX_COMPILER:FILEPATH=clang++
                       -DKRHR_SANITIZE:STRING=fuzzer -DKRHR_TEST_FOLDERS:STRING=fuzz
      BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> -j ${cores} --target fuzz_targets
      INSTALL_COMMAND ""
      BUILD_ALWAYS ON
      USES_TERMINAL_BUILD ON
      DEPENDS tsan_stage)
  endif()
  # Their tests join this tree's (once they were built).
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/ci_stage_tests.cmake CONTENT [[
foreach(stage tsan fuzz)
  if(EXISTS "@PROJECT_BINARY_DIR@/${stage}/CTestTestfile.cmake")
    subdirs("@PROJECT_BINARY_DIR@/${stage}")
  endif()
endforeach()
]] @ONLY)
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
               ${CMAKE_CURRENT_BINARY_DIR}/ci_stage_tests.cmake)
endif()
