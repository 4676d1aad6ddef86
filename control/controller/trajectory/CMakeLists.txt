# krhr_trajectory: teach-and-playback paths (planning with checks, and real-time playback).
add_library(krhr_trajectory STATIC
  path_planner.cpp
  path_runner.cpp
  planned_path.cpp
)
target_include_directories(krhr_trajectory PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_trajectory PUBLIC krhr_kinematics PRIVATE krhr_build_flags)
