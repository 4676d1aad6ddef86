# krhr_sim: simulated CiA 402 drives (sim_drive*, object_dictionary*, sdo_server*,
# drive_faults*), robot dynamics, virtual hand. See README 'Code layout'.
add_library(krhr_sim STATIC
  bus_bridge.cpp
  drive_faults.cpp
  drive_server.cpp
  object_dictionary.cpp
  robot_dynamics.cpp
  robot_dynamics_kinematics.cpp
  robot_dynamics_terms.cpp
  sdo_server.cpp
  sim_drive.cpp
  sim_drive_config.cpp
  sim_drive_encoder.cpp
  sim_drive_heartbeat.cpp
  sim_drive_hooks.cpp
  sim_drive_objects.cpp
  sim_drive_pdo.cpp
  sim_drive_state_machine.cpp
  sim_fault.cpp
  simulated_robot.cpp
  virtual_hand.cpp
)
target_include_directories(krhr_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_sim PUBLIC krhr_can krhr_kinematics krhr_drives_config PRIVATE krhr_build_flags)
