krhr_add_gtest(NAME rt_handoff_test SOURCES seqlock_test.cpp spsc_ring_test.cpp
               LIBS krhr_rt_types Threads::Threads)
krhr_add_gtest(NAME rt_loop_test SOURCES control_loop_test.cpp timing_stats_test.cpp
               LIBS krhr_rt krhr_alloc_counter)
