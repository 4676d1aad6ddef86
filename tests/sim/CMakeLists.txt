# Tests of the sim module.
krhr_add_gtest(NAME object_dictionary_test SOURCES object_dictionary_test.cpp LIBS krhr_sim)
krhr_add_gtest(NAME sdo_server_test SOURCES sdo_server_test.cpp LIBS krhr_sim)
krhr_add_gtest(NAME sim_drive_state_machine_test SOURCES sim_drive_state_machine_test.cpp
               LIBS krhr_sim)
krhr_add_gtest(NAME sim_drive_encoder_test SOURCES sim_drive_encoder_test.cpp LIBS krhr_sim)
krhr_add_gtest(NAME sim_drive_sdo_test SOURCES sim_drive_sdo_test.cpp LIBS krhr_sim)
krhr_add_gtest(NAME sim_drive_nmt_test SOURCES sim_drive_nmt_test.cpp LIBS krhr_sim)
krhr_add_gtest(NAME sim_drive_cia402_test SOURCES sim_drive_cia402_test.cpp LIBS krhr_sim)
krhr_add_gtest(NAME sim_drive_pdo_test SOURCES sim_drive_pdo_test.cpp LIBS krhr_sim)
krhr_add_gtest(NAME sim_drive_faults_test SOURCES sim_drive_faults_test.cpp LIBS krhr_sim)
krhr_add_gtest(NAME sim_drive_alloc_test SOURCES sim_drive_alloc_test.cpp
               LIBS krhr_sim krhr_alloc_counter)
krhr_add_gtest(NAME dynamics_test SOURCES dynamics_test.cpp LIBS krhr_sim krhr_alloc_counter)
krhr_add_gtest(NAME virtual_hand_test SOURCES virtual_hand_test.cpp LIBS krhr_sim)
krhr_add_gtest(NAME sim_config_test SOURCES sim_config_test.cpp LIBS krhr_sim_config)
krhr_add_gtest(NAME drive_tools_test SOURCES drive_tools_test.cpp LIBS krhr_sim krhr_canopen)
krhr_add_gtest(NAME drive_server_test SOURCES drive_server_test.cpp LIBS krhr_sim krhr_canopen)
krhr_add_gtest(NAME sim_fault_spec_test SOURCES sim_fault_spec_test.cpp LIBS krhr_sim)
