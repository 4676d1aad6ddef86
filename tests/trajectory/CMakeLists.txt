krhr_add_gtest(NAME trajectory_test
               SOURCES min_jerk_test.cpp path_planner_test.cpp path_runner_test.cpp
               LIBS krhr_trajectory krhr_alloc_counter)
