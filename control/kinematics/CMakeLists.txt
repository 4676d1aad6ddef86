# krhr_kinematics: geometry, leg and platform FK/IK, Jacobians, margins, workspace (GEOMETRY.md).
add_library(krhr_kinematics STATIC
  geometry.cpp
  gripper.cpp
  kin_status.cpp
  kinematics_state.cpp
  leg_kinematics.cpp
  platform_jacobians.cpp
  platform_kinematics.cpp
  statics.cpp
  validity.cpp
  workspace.cpp
)
target_include_directories(krhr_kinematics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_kinematics PUBLIC Eigen3::Eigen PRIVATE krhr_build_flags)
