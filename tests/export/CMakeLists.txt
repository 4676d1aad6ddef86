# Tests of the export module: the MCAP writer, the channels and their JSON, the session export.
krhr_add_gtest(NAME export_mcap_records_test SOURCES mcap_records_test.cpp
               LIBS krhr_mcap PkgConfig::ZSTD)
target_include_directories(export_mcap_records_test PRIVATE ${PROJECT_SOURCE_DIR})
krhr_add_gtest(NAME export_mcap_writer_test SOURCES mcap_writer_test.cpp
               LIBS krhr_mcap PkgConfig::ZSTD)
target_include_directories(export_mcap_writer_test PRIVATE ${PROJECT_SOURCE_DIR})
krhr_add_gtest(NAME export_json_text_test SOURCES json_text_test.cpp LIBS krhr_export)
krhr_add_gtest(NAME export_channels_test SOURCES channels_test.cpp LIBS krhr_export)
target_include_directories(export_channels_test PRIVATE ${PROJECT_SOURCE_DIR})
krhr_add_gtest(NAME export_session_mcap_test SOURCES session_mcap_test.cpp
               LIBS krhr_export PkgConfig::ZSTD)
target_include_directories(export_session_mcap_test PRIVATE ${PROJECT_SOURCE_DIR})
