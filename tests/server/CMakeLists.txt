# Tests of the server module.
foreach(name command_parser_test operator_lease_test token_test router_test origin_policy_test
             static_files_test messages_test station_server_test slow_client_test
             telemetry_load_test teach_test kinematics_routes_test)
  krhr_add_gtest(NAME ${name} SOURCES ${name}.cpp LIBS krhr_server)
endforeach()
