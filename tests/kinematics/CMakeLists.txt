# Tests of the kinematics module (and of the robot configuration it is loaded from).
krhr_add_gtest(NAME leg_kinematics_test SOURCES leg_kinematics_test.cpp LIBS krhr_kinematics)
krhr_add_gtest(NAME platform_kinematics_test SOURCES platform_kinematics_test.cpp
               LIBS krhr_kinematics)
krhr_add_gtest(NAME platform_jacobians_test SOURCES platform_jacobians_test.cpp
               LIBS krhr_kinematics)
krhr_add_gtest(NAME kinematics_state_test SOURCES kinematics_state_test.cpp
               LIBS krhr_kinematics krhr_alloc_counter)
krhr_add_gtest(NAME workspace_test SOURCES workspace_test.cpp LIBS krhr_kinematics)
krhr_add_gtest(NAME geometry_test SOURCES geometry_test.cpp LIBS krhr_kinematics)
krhr_add_gtest(NAME robot_config_test SOURCES robot_config_test.cpp LIBS krhr_config)
