add_subdirectory(trajectory)

# krhr_controller: modes, hand-guiding law, redundancy, gravity, safety supervisor.
add_library(krhr_controller STATIC
  beta3_policy.cpp
  controller.cpp
  controller_motion.cpp
  fault_detail.cpp
  params.cpp
  safety_walls.cpp
  support_floor.cpp
)
target_include_directories(krhr_controller PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_controller PUBLIC krhr_kinematics krhr_trajectory krhr_rt_types PRIVATE krhr_build_flags)
