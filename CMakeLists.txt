cmake_minimum_required(VERSION 3.25)
project(krhr VERSION 0.1.0 DESCRIPTION "KRHR controller and operator station" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(KRHR_WERROR "Treat compiler warnings as errors" OFF)
option(KRHR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KRHR_BUILD_BENCH "Build the Google Benchmark target krhr_bench" ON)
set(KRHR_SANITIZE "" CACHE STRING
    "Sanitizers: '', 'address' (ASan+UBSan), 'thread' (TSan) or 'fuzzer' (clang: libFuzzer+ASan+UBSan)")
# With clang and ASan: the parsers the fuzz harnesses exercise get libFuzzer's coverage
# instrumentation and tests/fuzz/ builds one libFuzzer executable per harness (CTest fuzz.<target>)
# next to the suite, so one ASan tree serves the tests and the fuzzers (the `ci` preset).
option(KRHR_FUZZERS "With clang and KRHR_SANITIZE=address: build the libFuzzer targets too" OFF)
if(KRHR_FUZZERS AND NOT (CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND KRHR_SANITIZE STREQUAL "address"))
  message(FATAL_ERROR "KRHR_FUZZERS needs clang and KRHR_SANITIZE=address")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

# Every krhr target links this: warnings, sanitizers, version.
add_library(krhr_build_flags INTERFACE)
target_compile_options(krhr_build_flags INTERFACE -Wall -Wextra -Wpedantic
                                                  $<$<BOOL:${KRHR_WERROR}>:-Werror>)
target_compile_definitions(krhr_build_flags INTERFACE KRHR_VERSION="${PROJECT_VERSION}")
# The code that must know it runs under a sanitizer (its allocator, its runtime's operator new)
# asks these, not the compiler's own feature tests: KRHR_SANITIZER names the sanitizer,
# KRHR_SANITIZER_THREAD is set under ThreadSanitizer.
if(NOT KRHR_SANITIZE STREQUAL "")
  target_compile_definitions(krhr_build_flags INTERFACE KRHR_SANITIZER="${KRHR_SANITIZE}"
                             $<$<STREQUAL:${KRHR_SANITIZE},thread>:KRHR_SANITIZER_THREAD=1>)
endif()
if(KRHR_SANITIZE STREQUAL "address")
  # UBSan without its `null` and `alignment` checks: those two instrument every pointer use and
  # doubled the compile time of the suite (Eigen, Beast). ASan reports a null dereference itself,
  # x86-64 tolerates misaligned loads, and the fuzz targets (clang) keep the full UBSan.
  # Nor `vptr`: its runtime tests the vtable's memory through a pipe, which fails in a process
  # out of file descriptors, and then reports every object as of the wrong type (seen in
  # ConnectionCaps.OutOfDescriptors*, which exhausts them on purpose; a non-recoverable check
  # cannot be suppressed).
  set(krhr_sanitize -fsanitize=address,undefined -fno-sanitize=null,alignment,vptr)
  target_compile_options(krhr_build_flags INTERFACE ${krhr_sanitize} -fno-omit-frame-pointer
                                                    -fno-sanitize-recover=all)
  target_link_options(krhr_build_flags INTERFACE ${krhr_sanitize})
elseif(KRHR_SANITIZE STREQUAL "thread")
  target_compile_options(krhr_build_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(krhr_build_flags INTERFACE -fsanitize=thread)
elseif(KRHR_SANITIZE STREQUAL "fuzzer")
  # libFuzzer's coverage instrumentation with ASan and the full UBSan (clang only); the fuzz
  # executables add -fsanitize=fuzzer at link (tests/fuzz/).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "KRHR_SANITIZE=fuzzer needs clang (the `fuzz` preset sets clang++)")
  endif()
  target_compile_options(krhr_build_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                    -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(krhr_build_flags INTERFACE -fsanitize=address,undefined)
elseif(NOT KRHR_SANITIZE STREQUAL "")
  message(FATAL_ERROR
          "KRHR_SANITIZE must be '', 'address', 'thread' or 'fuzzer', not '${KRHR_SANITIZE}'")
endif()

# Precompiled headers: the standard library, Eigen and nlohmann-json for every target, plus
# GoogleTest for the tests and Asio/Beast for the server. Each set is compiled once (by
# krhr_pch_<set>) and reused by every target of the set. They serve a cold build (a fresh CI
# machine); with ccache they are off by default: GCC writes a different .gch at every build, so
# every compile that includes one would miss the cache.
if(CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache")
  set(krhr_pch_default OFF)
else()
  set(krhr_pch_default ON)
endif()
option(KRHR_PCH "Precompile the heavy third-party headers" ${krhr_pch_default})
set(krhr_pch_core <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio> <cstring>
                  <filesystem> <fstream> <functional> <limits> <map> <memory> <mutex> <optional>
                  <span> <sstream> <stdexcept> <string> <string_view> <thread> <utility>
                  <vector> <Eigen/Core> <Eigen/Geometry> <Eigen/LU> <nlohmann/json.hpp>)
set(krhr_pch_test ${krhr_pch_core} <gtest/gtest.h> <boost/beast/http/verb.hpp>
                  <boost/beast/websocket/rfc6455.hpp>)
set(krhr_pch_net ${krhr_pch_core} <boost/asio.hpp> <boost/asio/strand.hpp> <boost/beast/core.hpp>
                 <boost/beast/http.hpp> <boost/beast/websocket.hpp>)
# krhr_use_pch(<target> core|test|net)
function(krhr_use_pch target set)
  if(NOT KRHR_PCH)
    return()
  endif()
  if(NOT TARGET krhr_pch_${set})
    file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/krhr_pch_${set}.cpp CONTENT "// precompiled headers: ${set}\n")
    add_library(krhr_pch_${set} OBJECT ${PROJECT_BINARY_DIR}/krhr_pch_${set}.cpp)
    # The definitions of the users must match those of the host (-Winvalid-pch): Boost's for
    # `net` and `test` (their users all link Boost::headers), GoogleTest's for `test`.
    target_link_libraries(krhr_pch_${set} PRIVATE krhr_build_flags Eigen3::Eigen
                                                  nlohmann_json::nlohmann_json)
    if(NOT set STREQUAL "core")
      target_link_libraries(krhr_pch_${set} PRIVATE Boost::headers)
    endif()
    if(set STREQUAL "test")
      target_link_libraries(krhr_pch_${set} PRIVATE GTest::gtest)
    endif()
    target_precompile_headers(krhr_pch_${set} PRIVATE ${krhr_pch_${set}})
  endif()
  target_precompile_headers(${target} REUSE_FROM krhr_pch_${set})
endfunction()

add_subdirectory(control)
add_subdirectory(server)

# Every library and executable of control/ and server/ compiles with a precompiled header set:
# `net` where Beast is used (the server and the binary), `core` elsewhere.
function(krhr_pch_for_directory dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$")
      if(target MATCHES "^krhr(_server|_api)?$")
        krhr_use_pch(${target} net)
      else()
        krhr_use_pch(${target} core)
      endif()
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(subdir IN LISTS subdirs)
    krhr_pch_for_directory(${subdir})
  endforeach()
endfunction()
krhr_pch_for_directory(${PROJECT_SOURCE_DIR}/control)
krhr_pch_for_directory(${PROJECT_SOURCE_DIR}/server)

if(KRHR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KRHR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
