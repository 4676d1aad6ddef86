# krhr_rt_types: the plain data that crosses from the control thread to other threads
# (samples, events, the SPSC ring). Header-only; the server side may use it.
add_library(krhr_rt_types INTERFACE)
target_include_directories(krhr_rt_types INTERFACE ${PROJECT_SOURCE_DIR})
