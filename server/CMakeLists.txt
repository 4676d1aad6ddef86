add_subdirectory(store)

# krhr_api: what the server answers, without the network: the WebSocket command parser, the REST
# routes, messages, the operator lease, the teach session. Linked by krhr_server and by the fuzz
# targets (tests/fuzz/), which so need no Asio networking code.
find_package(Boost 1.74 REQUIRED)
add_library(krhr_api STATIC
  api/command_parser.cpp
  api/json_depth.cpp
  api/kinematics_routes.cpp
  api/messages.cpp
  api/metrics.cpp
  api/operator_lease.cpp
  api/rest_api.cpp
  api/router.cpp
  api/session_routes.cpp
  api/token.cpp
  teach/program_json.cpp
  teach/teach_session.cpp
)
target_include_directories(krhr_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_api PUBLIC krhr_controller krhr_config krhr_store krhr_canopen
                                      Boost::headers nlohmann_json::nlohmann_json Threads::Threads
                               PRIVATE krhr_build_flags)

# krhr_server: the operator station server (HTTP + WebSocket on one port, REST, telemetry).
add_library(krhr_server STATIC
  net/http_session.cpp
  net/listener.cpp
  net/origin_policy.cpp
  net/static_files.cpp
  net/station_server.cpp
  net/websocket_session.cpp
)
target_include_directories(krhr_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_server PUBLIC krhr_api krhr_station PRIVATE krhr_build_flags)

add_subdirectory(app)
