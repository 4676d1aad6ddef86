# The real-time side. Nothing here may include or link anything under server/.
add_subdirectory(kinematics)
add_subdirectory(config)
add_subdirectory(can)
add_subdirectory(canopen)
add_subdirectory(sim)
add_subdirectory(controller)
add_subdirectory(rt)
