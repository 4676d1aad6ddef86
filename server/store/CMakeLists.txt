# krhr_store: the session store in SQLite (DESIGN.md section 7): schema migrations, the
# session writer (logger thread), review queries, CSV export, programs, retention.

# The SQL of schema/migrations/ is compiled into the library, so the binary needs no schema
# files at run time and schema/ stays the single source of truth.
file(GLOB krhr_migration_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/migrations/*.sql)
list(SORT krhr_migration_files)
list(JOIN krhr_migration_files "|" krhr_migration_list)
set(krhr_migrations_cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_migrations.cpp)
add_custom_command(
  OUTPUT ${krhr_migrations_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${krhr_migrations_cpp} -DINPUTS=${krhr_migration_list}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${krhr_migration_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding schema/migrations/*.sql"
  VERBATIM)

add_library(krhr_store STATIC
  batch_writer.cpp
  database.cpp
  database_path.cpp
  field_groups.cpp
  migrations.cpp
  min_max_decimator.cpp
  param_store.cpp
  program_store.cpp
  sample_columns.cpp
  sample_overview.cpp
  sample_queries.cpp
  session_queries.cpp
  session_report.cpp
  session_retention.cpp
  session_store.cpp
  session_writer.cpp
  statement.cpp
  store_connection.cpp
  store_lock.cpp
  store_room.cpp
  store_maintenance.cpp
  store_reserve.cpp
  transaction.cpp
  utc_time.cpp
  ${krhr_migrations_cpp}
)
target_include_directories(krhr_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_store
  PUBLIC krhr_rt_types SQLite::SQLite3 Threads::Threads
  PRIVATE krhr_build_flags)
