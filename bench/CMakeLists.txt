find_package(benchmark REQUIRED)

# krhr_bench: every benchmark of the project in one Google Benchmark binary (not part of the tests).
#   cmake --build --preset release --target krhr_bench && build/release/bench/krhr_bench
add_executable(krhr_bench
  kinematics_bench.cpp
  store_bench.cpp
)
target_link_libraries(krhr_bench PRIVATE benchmark::benchmark benchmark::benchmark_main
                                         krhr_build_flags krhr_kinematics)
target_link_libraries(krhr_bench PRIVATE krhr_store)
target_include_directories(krhr_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(krhr_bench PRIVATE KRHR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
