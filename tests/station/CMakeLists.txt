krhr_add_gtest(NAME station_bring_up_test SOURCES station_bring_up_test.cpp LIBS krhr_station)
krhr_add_gtest(NAME closed_loop_test SOURCES closed_loop_test.cpp LIBS krhr_station)
krhr_add_gtest(NAME safety_test SOURCES safety_test.cpp LIBS krhr_station krhr_alloc_counter)
krhr_add_gtest(NAME black_box_test SOURCES black_box_test.cpp LIBS krhr_station krhr_store)
