krhr_add_gtest(NAME controller_unit_test
               SOURCES reference_update_test.cpp params_test.cpp beta3_policy_test.cpp
               LIBS krhr_controller)
krhr_add_gtest(NAME support_floor_test SOURCES support_floor_test.cpp
               LIBS krhr_controller krhr_controller_config nlohmann_json::nlohmann_json)
