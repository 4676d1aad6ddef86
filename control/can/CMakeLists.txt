# krhr_can: see README 'Code layout'.
add_library(krhr_can STATIC
  can_endpoint.cpp
  can_trace.cpp
  cannelloni_codec.cpp
  fd_wait.cpp
  socketcan_bus.cpp
  socketcan_codec.cpp
  trace_recorder.cpp
  tracing_bus.cpp
  udp_can_bus.cpp
  virtual_bus.cpp
)
target_include_directories(krhr_can PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_can PUBLIC Threads::Threads PRIVATE Boost::headers krhr_build_flags)
