# Link krhr_alloc_counter into a test executable to count its heap allocations.
add_library(krhr_alloc_counter STATIC alloc_counter.cpp)
target_include_directories(krhr_alloc_counter PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_alloc_counter PRIVATE krhr_build_flags)

krhr_add_gtest(NAME alloc_counter_test SOURCES alloc_counter_test.cpp LIBS krhr_alloc_counter)
