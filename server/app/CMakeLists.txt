# The krhr binary: main() dispatches to the subcommands listed in commands.cpp.
add_executable(krhr
  main.cpp
  commands.cpp
  station_command.cpp
  station_options.cpp
  config_location.cpp
  kin_command.cpp
  workspace_command.cpp
  bus_plan_command.cpp
  sessions_command.cpp
)
target_include_directories(krhr PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr PRIVATE krhr_build_flags krhr_kinematics krhr_config krhr_canopen
                                   krhr_station krhr_sim_config krhr_controller_config)
target_link_libraries(krhr PRIVATE krhr_store)
set_target_properties(krhr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS krhr RUNTIME DESTINATION bin)
