add_subdirectory(store)
add_subdirectory(export)

# krhr_api: what the server answers, without the network: the WebSocket command parser, the REST
# routes, messages, the operator lease, the teach session. Linked by krhr_server and by the fuzz
# targets (tests/fuzz/), which so need no Asio networking code.
find_package(Boost 1.74 REQUIRED)
add_library(krhr_api STATIC
  api/auth_throttle.cpp
  api/command_parser.cpp
  api/json_depth.cpp
  api/kinematics_routes.cpp
  api/lease_gate.cpp
  api/mcap_export_route.cpp
  api/messages.cpp
  api/metrics.cpp
  api/process_heap.cpp
  api/recorded_bodies.cpp
  api/operator_lease.cpp
  api/param_restore.cpp
  api/param_set_routes.cpp
  api/peer_key.cpp
  api/response_budget.cpp
  api/rest_api.cpp
  api/router.cpp
  api/session_routes.cpp
  api/store_status.cpp
  api/token.cpp
  teach/program_json.cpp
  teach/program_rules.cpp
  teach/teach_session.cpp
)
target_include_directories(krhr_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_api PUBLIC krhr_controller krhr_config krhr_store krhr_export
                                      krhr_canopen Boost::headers nlohmann_json::nlohmann_json
                                      Threads::Threads
                               PRIVATE krhr_build_flags)

# krhr_server: the operator station server (HTTP + WebSocket on one port, plain or TLS, REST,
# telemetry, the Foxglove stream).
find_package(OpenSSL REQUIRED)
add_library(krhr_server STATIC
  net/connection_limits.cpp
  net/foxglove_hub.cpp
  net/foxglove_session.cpp
  net/http_session.cpp
  net/listener.cpp
  net/origin_policy.cpp
  net/self_signed_certificate.cpp
  net/static_files.cpp
  net/station_server.cpp
  net/tls_context.cpp
  net/tls_detector.cpp
  net/websocket_session.cpp
)
target_include_directories(krhr_server PUBLIC ${PROJECT_SOURCE_DIR})
# OpenSSL: TLS of the server (Beast's ssl_stream in its headers) and `krhr tls-selfsigned`.
target_link_libraries(krhr_server PUBLIC krhr_api krhr_station OpenSSL::SSL OpenSSL::Crypto
                                  PRIVATE krhr_build_flags)
# Under a sanitizer the three session units compile without optimisation. Each instantiates
# Beast's HTTP or WebSocket stack over both plain and TLS streams; with -O1 and the sanitizers'
# instrumentation they took a quarter of the ASan tree's compile time, and -O0 compiles them
# about 2.5 times faster. What they run is bounded by the network, not by the control loop.
if(KRHR_SANITIZE)
  set_source_files_properties(net/http_session.cpp net/websocket_session.cpp
                              net/foxglove_session.cpp
                              PROPERTIES COMPILE_OPTIONS -O0 SKIP_PRECOMPILE_HEADERS ON)
endif()

add_subdirectory(app)
