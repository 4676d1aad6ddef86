add_subdirectory(store)
add_subdirectory(export)

# krhr_server: the operator station server (HTTP + WebSocket on one port, REST, telemetry).
find_package(Boost 1.74 REQUIRED)
add_library(krhr_server STATIC
  api/command_parser.cpp
  api/json_depth.cpp
  api/kinematics_routes.cpp
  api/mcap_export_route.cpp
  api/messages.cpp
  api/metrics.cpp
  api/operator_lease.cpp
  api/param_restore.cpp
  api/param_set_routes.cpp
  api/rest_api.cpp
  api/router.cpp
  api/session_routes.cpp
  api/token.cpp
  net/foxglove_hub.cpp
  net/foxglove_session.cpp
  net/http_session.cpp
  net/listener.cpp
  net/origin_policy.cpp
  net/static_files.cpp
  net/station_server.cpp
  net/websocket_session.cpp
  teach/program_json.cpp
  teach/teach_session.cpp
)
target_include_directories(krhr_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_server PUBLIC krhr_station krhr_config krhr_store krhr_export Boost::headers
                                         nlohmann_json::nlohmann_json Threads::Threads
                                  PRIVATE krhr_build_flags)

add_subdirectory(app)
