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
