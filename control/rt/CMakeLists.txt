# krhr_rt_types: the plain data that crosses from the control thread to other threads
# (samples, events, the SPSC ring). Header-only; the server side may use it.
add_library(krhr_rt_types INTERFACE)
target_include_directories(krhr_rt_types INTERFACE ${PROJECT_SOURCE_DIR})

# krhr_rt: the loop, its clocks, real-time set-up and timing statistics.
add_library(krhr_rt STATIC
  control_loop.cpp
  cycle_clock.cpp
  realtime_setup.cpp
)
target_include_directories(krhr_rt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_rt PUBLIC krhr_rt_types Threads::Threads PRIVATE krhr_build_flags)

# krhr_station: the control side assembled (drives, simulation, controller, loop, channels).
add_library(krhr_station STATIC
  sim_fault_schedule.cpp
  station.cpp
  station_task.cpp
)
target_include_directories(krhr_station PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_station PUBLIC krhr_rt krhr_controller krhr_canopen krhr_sim
                                          krhr_drives_config PRIVATE krhr_build_flags)
