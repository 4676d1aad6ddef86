# krhr_mcap: an MCAP writer (https://mcap.dev/spec): records, CRC-32, zstd chunks, indexes and
# summary. Knows nothing of krhr; zstd is Debian's libzstd (libzstd-dev), found with pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)

add_library(krhr_mcap STATIC
  mcap/crc32.cpp
  mcap/records.cpp
  mcap/writer.cpp
  mcap/zstd_compressor.cpp
)
target_include_directories(krhr_mcap PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_mcap PRIVATE PkgConfig::ZSTD krhr_build_flags)

# krhr_export: the channels krhr publishes (topics, JSON Schemas, JSON messages), shared by the
# MCAP export of a session and the live Foxglove WebSocket stream, and the session export.
add_library(krhr_export STATIC
  channel_messages.cpp
  channels.cpp
  json_text.cpp
  sample_groups.cpp
  session_mcap.cpp
)
target_include_directories(krhr_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_export PUBLIC krhr_mcap krhr_store nlohmann_json::nlohmann_json
                                  PRIVATE krhr_build_flags)
