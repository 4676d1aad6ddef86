# Tests of the can module.
krhr_add_gtest(NAME virtual_bus_test SOURCES virtual_bus_test.cpp LIBS krhr_can krhr_alloc_counter)
krhr_add_gtest(NAME socketcan_test SOURCES socketcan_test.cpp LIBS krhr_can)
krhr_add_gtest(NAME can_trace_test SOURCES can_trace_test.cpp LIBS krhr_can)
krhr_add_gtest(NAME trace_recorder_test SOURCES trace_recorder_test.cpp
               LIBS krhr_can krhr_alloc_counter)
krhr_add_gtest(NAME tracing_bus_test SOURCES tracing_bus_test.cpp LIBS krhr_can krhr_alloc_counter)
krhr_add_gtest(NAME cannelloni_codec_test SOURCES cannelloni_codec_test.cpp LIBS krhr_can)
krhr_add_gtest(NAME can_endpoint_test SOURCES can_endpoint_test.cpp LIBS krhr_can)
krhr_add_gtest(NAME udp_can_bus_test SOURCES udp_can_bus_test.cpp LIBS krhr_can krhr_alloc_counter)
