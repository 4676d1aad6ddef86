cmake_minimum_required(VERSION 3.25)
project(krhr VERSION 0.1.0 DESCRIPTION "KRHR controller and operator station" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(KRHR_WERROR "Treat compiler warnings as errors" OFF)
option(KRHR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KRHR_BUILD_BENCH "Build the Google Benchmark target krhr_bench" ON)
set(KRHR_SANITIZE "" CACHE STRING "Sanitizers: '', 'address' (ASan+UBSan) or 'thread' (TSan)")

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
if(KRHR_SANITIZE STREQUAL "address")
  target_compile_options(krhr_build_flags INTERFACE -fsanitize=address,undefined
                                                    -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(krhr_build_flags INTERFACE -fsanitize=address,undefined)
elseif(KRHR_SANITIZE STREQUAL "thread")
  target_compile_options(krhr_build_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(krhr_build_flags INTERFACE -fsanitize=thread)
elseif(NOT KRHR_SANITIZE STREQUAL "")
  message(FATAL_ERROR "KRHR_SANITIZE must be '', 'address' or 'thread', not '${KRHR_SANITIZE}'")
endif()

add_subdirectory(control)
add_subdirectory(server)

if(KRHR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KRHR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
