# Tests of the server module.
foreach(name command_parser_test operator_lease_test token_test auth_throttle_test router_test
             origin_policy_test connection_limits_test operator_token_test
             static_files_test messages_test station_server_test slow_client_test
             telemetry_load_test teach_test kinematics_routes_test recorded_bodies_test
             param_set_routes_test
             param_restore_test pong_flow_control_test foxglove_stream_test
             operator_authority_test response_budget_test streamed_responses_test)
  krhr_add_gtest(NAME ${name} SOURCES ${name}.cpp LIBS krhr_server)
endforeach()
krhr_add_gtest(NAME session_api_test SOURCES session_api_test.cpp LIBS krhr_server)
# The krhr binary as a child process recording sessions (5 s run, kill -9, retention).
krhr_add_gtest(NAME station_recording_test SOURCES station_recording_test.cpp LIBS krhr_server)
target_compile_definitions(station_recording_test PRIVATE KRHR_BINARY="$<TARGET_FILE:krhr>")
add_dependencies(station_recording_test krhr)
