# Link krhr_alloc_counter into a test executable to count its heap allocations.
add_library(krhr_alloc_counter STATIC alloc_counter.cpp)
target_include_directories(krhr_alloc_counter PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_alloc_counter PRIVATE krhr_build_flags)

# krhr_test_net: the loopback WebSocket and HTTP clients of tests/server/ws_test_client.hpp,
# compiled once (every unit links it; a static library adds nothing to those that do not use it).
add_library(krhr_test_net STATIC ${PROJECT_SOURCE_DIR}/tests/server/ws_test_client.cpp)
target_include_directories(krhr_test_net PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_test_net PUBLIC Boost::headers nlohmann_json::nlohmann_json
                                           Threads::Threads PRIVATE krhr_build_flags)
krhr_use_pch(krhr_test_net net)
# As the server's session units (server/CMakeLists.txt): Beast's client stack, -O0 under a sanitizer.
if(KRHR_SANITIZE)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/server/ws_test_client.cpp
                              TARGET_DIRECTORY krhr_test_net
                              PROPERTIES COMPILE_OPTIONS -O0 SKIP_PRECOMPILE_HEADERS ON)
endif()

# The counter's own test, unless only some folders are built (the TSan and fuzz stages of CI).
if(NOT KRHR_TEST_FOLDERS OR "support" IN_LIST KRHR_TEST_FOLDERS)
  krhr_add_gtest(NAME alloc_counter_test SOURCES alloc_counter_test.cpp LIBS krhr_alloc_counter)
endif()
