# krhr_config: the robot configuration file (config/robot.json), parsed and validated at set-up.
add_library(krhr_config STATIC robot_config.cpp)
target_include_directories(krhr_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_config PUBLIC krhr_kinematics nlohmann_json::nlohmann_json
                                  PRIVATE krhr_build_flags)

# krhr_sim_config: the `sim` section (physics of the simulated robot).
add_library(krhr_sim_config STATIC sim_config.cpp)
target_include_directories(krhr_sim_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_sim_config PUBLIC krhr_kinematics nlohmann_json::nlohmann_json
                                      PRIVATE krhr_build_flags)

# krhr_drives_config: the `drives` section (buses, rate, PDO timing, units, parking pose).
add_library(krhr_drives_config STATIC drives_config.cpp)
target_include_directories(krhr_drives_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_drives_config PUBLIC nlohmann_json::nlohmann_json
                                         PRIVATE krhr_build_flags)

# krhr_controller_config: the `controller` section (initial live parameters, payload, walls).
add_library(krhr_controller_config STATIC controller_config.cpp support_check.cpp)
target_include_directories(krhr_controller_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_controller_config PUBLIC krhr_controller nlohmann_json::nlohmann_json
                                             PRIVATE krhr_build_flags)
