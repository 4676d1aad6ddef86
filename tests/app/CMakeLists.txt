# Tests of the krhr binary's subcommands: run the built binary as a subprocess.
foreach(name kin_command_test workspace_command_test)
  krhr_add_gtest(NAME ${name} SOURCES ${name}.cpp LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE KRHR_BINARY="$<TARGET_FILE:krhr>")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  add_dependencies(${name} krhr)
endforeach()

# `krhr [serve]` as a child process, with real HTTP and WebSocket clients (tests/server/
# ws_test_client.hpp); robustness_test: the same under abuse from loopback (issue 16).
find_package(Boost 1.74 REQUIRED)
foreach(name station_command_test robustness_test)
  krhr_add_gtest(NAME ${name} SOURCES ${name}.cpp
                 LIBS nlohmann_json::nlohmann_json Boost::headers Threads::Threads)
  target_compile_definitions(${name} PRIVATE KRHR_BINARY="$<TARGET_FILE:krhr>")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  add_dependencies(${name} krhr)
endforeach()

# The station's safety against bad configurations, second processes, full disks and clients
# that never read (issue 13): the binary as child processes.
foreach(name config_refusal_test store_owner_test full_disk_test bounded_reads_test
             sim_fault_rehearsal_test)
  krhr_add_gtest(NAME ${name} SOURCES ${name}.cpp
                 LIBS krhr_store nlohmann_json::nlohmann_json Boost::headers Threads::Threads)
  target_compile_definitions(${name} PRIVATE KRHR_BINARY="$<TARGET_FILE:krhr>")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  add_dependencies(${name} krhr)
endforeach()
