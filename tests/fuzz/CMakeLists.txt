# Fuzzing (issue 16): one harness per parser that faces the network or a file a person edits
# (harness.hpp). With KRHR_SANITIZE=fuzzer (clang: the `fuzz` preset) or KRHR_FUZZERS (clang with
# ASan: the `ci` preset) each becomes a libFuzzer executable fuzz_<target> and a CTest entry
# fuzz.<target> that fuzzes for KRHR_FUZZ_SECONDS from the seeds in corpus/<target>/
# (tools/fuzz.sh). Every other build, and the `ci` preset too, runs the harnesses over the seeds
# and the regression inputs as GoogleTest cases.
#
# <target>: <harness sources>; <libraries>.
set(krhr_fuzz_targets command_parser rest_request config_loader program_json candump_line
                      cannelloni_frame)
set(krhr_fuzz_command_parser_sources command_parser_fuzz.cpp)
set(krhr_fuzz_command_parser_libs krhr_api)
set(krhr_fuzz_rest_request_sources rest_request_fuzz.cpp rest_env.cpp)
set(krhr_fuzz_rest_request_libs krhr_api)
set(krhr_fuzz_config_loader_sources config_loader_fuzz.cpp)
set(krhr_fuzz_config_loader_libs krhr_config krhr_drives_config krhr_sim_config
                                 krhr_controller_config)
set(krhr_fuzz_program_json_sources program_json_fuzz.cpp rest_env.cpp)
set(krhr_fuzz_program_json_libs krhr_api)
set(krhr_fuzz_candump_line_sources candump_line_fuzz.cpp)
set(krhr_fuzz_candump_line_libs krhr_can)
set(krhr_fuzz_cannelloni_frame_sources cannelloni_frame_fuzz.cpp)
set(krhr_fuzz_cannelloni_frame_libs krhr_can)

set(KRHR_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz.<target> CTest entry fuzzes")

if(KRHR_SANITIZE STREQUAL "fuzzer" OR KRHR_FUZZERS)
  set(fuzzers)
  if(KRHR_FUZZERS)
    # Coverage for libFuzzer where the harnesses lead; the rest of the tree stays plain ASan (the
    # tests linking these libraries get the sanitizer runtime's no-op coverage callbacks).
    set(instrumented)
    foreach(target IN LISTS krhr_fuzz_targets)
      list(APPEND instrumented ${krhr_fuzz_${target}_libs})
    endforeach()
    list(REMOVE_DUPLICATES instrumented)
    # Without the precompiled headers: clang refuses a PCH built without the instrumentation.
    foreach(lib IN LISTS instrumented)
      target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
      set_target_properties(${lib} PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
    endforeach()
  endif()
  foreach(target IN LISTS krhr_fuzz_targets)
    add_executable(fuzz_${target} libfuzzer_main.cpp ${krhr_fuzz_${target}_sources})
    target_link_libraries(fuzz_${target} PRIVATE ${krhr_fuzz_${target}_libs} krhr_build_flags)
    target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(fuzz_${target} PRIVATE KRHR_FUZZ_TARGET=${target}
                                                      KRHR_FUZZ_TARGET_NAME="${target}"
                                                      KRHR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer-no-link)
    set_target_properties(fuzz_${target} PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    add_test(NAME fuzz.${target}
             COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz.sh --no-build --build-dir ${PROJECT_BINARY_DIR}
                     ${target} ${KRHR_FUZZ_SECONDS})
    # One core each, started first: a fuzzer shares the machine with the other tests.
    set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz COST 1000
                                                   TIMEOUT ${KRHR_FUZZ_SECONDS}0)
    list(APPEND fuzzers fuzz_${target})
  endforeach()
  add_custom_target(fuzz_targets DEPENDS ${fuzzers})
endif()
if(NOT KRHR_SANITIZE STREQUAL "fuzzer")
  set(sources regression_test.cpp)
  set(libs)
  foreach(target IN LISTS krhr_fuzz_targets)
    list(APPEND sources ${krhr_fuzz_${target}_sources})
    list(APPEND libs ${krhr_fuzz_${target}_libs})
  endforeach()
  list(REMOVE_DUPLICATES sources)
  list(REMOVE_DUPLICATES libs)
  krhr_add_gtest(NAME fuzz_regression_test SOURCES ${sources} LIBS ${libs})
endif()
