find_package(benchmark REQUIRED)

# krhr_bench: every benchmark of the project in one Google Benchmark binary (not part of the tests).
#   cmake --build --preset release --target krhr_bench && build/release/bench/krhr_bench
add_executable(krhr_bench
  controller_bench.cpp
  trajectory_bench.cpp
  kinematics_bench.cpp
  store_bench.cpp
  mcap_export_bench.cpp
  station_sim_bench.cpp
)
target_link_libraries(krhr_bench PRIVATE benchmark::benchmark benchmark::benchmark_main
                                         krhr_build_flags krhr_kinematics)
target_link_libraries(krhr_bench PRIVATE krhr_store krhr_export krhr_controller krhr_station)
target_include_directories(krhr_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(krhr_bench PRIVATE KRHR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# krhr_latency: the real control loop beside cyclictest (Debian rt-tests) for the same time;
# prints both wake-up latency p99 and max and their ratio.
#   build/release/bench/krhr_latency --seconds 30
add_executable(krhr_latency latency_check.cpp)
target_link_libraries(krhr_latency PRIVATE krhr_station krhr_build_flags)
target_include_directories(krhr_latency PRIVATE ${PROJECT_SOURCE_DIR})

# krhr_csv_export_bench: the CSV export of a 10-minute session at 250 Hz against `sqlite3 -csv`,
# in the store and over HTTP from the station (the krhr binary of the same tree).
# krhr_make_session: a made-up session of any length for bench/review_bench.mjs.
foreach(tool krhr_csv_export_bench krhr_make_session)
  string(REPLACE "krhr_" "" source ${tool})
  add_executable(${tool} ${source}.cpp)
  target_link_libraries(${tool} PRIVATE krhr_store krhr_kinematics krhr_build_flags)
  target_include_directories(${tool} PRIVATE ${PROJECT_SOURCE_DIR})
endforeach()
add_dependencies(krhr_csv_export_bench krhr)
target_compile_definitions(krhr_csv_export_bench PRIVATE KRHR_BINARY="$<TARGET_FILE:krhr>"
                                                         KRHR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
