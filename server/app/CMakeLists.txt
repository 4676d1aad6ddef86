# The krhr binary: main() dispatches to the subcommands listed in commands.cpp.
add_executable(krhr
  main.cpp
  commands.cpp
  station_command.cpp
  station_options.cpp
  config_location.cpp
  session_logger.cpp
  kin_command.cpp
  workspace_command.cpp
  bus_plan_command.cpp
  sessions_command.cpp
  bus_tool_options.cpp
  sim_drives_command.cpp
  drives_command.cpp
)
target_include_directories(krhr PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr PRIVATE krhr_build_flags krhr_kinematics krhr_config krhr_canopen krhr_sim
                                   krhr_station krhr_sim_config krhr_controller_config)
target_link_libraries(krhr PRIVATE krhr_store krhr_server)
set_target_properties(krhr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS krhr RUNTIME DESTINATION bin)
# Data files next to the binary's prefix: <prefix>/share/krhr/{web,schema,config}, where
# locate_data_path() finds them.
include(GNUInstallDirs)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/krhr/web)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/schema/ DESTINATION ${CMAKE_INSTALL_DATADIR}/krhr/schema)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/krhr/config
        PATTERN "krhr.service" EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/config/krhr.service
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/systemd/system)
