# iom_store: the durable store (store.h) and its SQLite backend
# (sqlite_store.h). The SQL migrations in
# schema/sql are compiled into the library, so iomd runs from any directory.
get_filename_component(IOM_STORE_SQL_DIR
                       ${CMAKE_CURRENT_SOURCE_DIR}/../../schema/sql ABSOLUTE)
file(GLOB IOM_STORE_MIGRATION_FILES CONFIGURE_DEPENDS
     ${IOM_STORE_SQL_DIR}/*.sql)
set(IOM_STORE_MIGRATIONS_CC ${CMAKE_CURRENT_BINARY_DIR}/migrations_data.cc)
add_custom_command(
  OUTPUT ${IOM_STORE_MIGRATIONS_CC}
  COMMAND ${CMAKE_COMMAND} -DSQL_DIR=${IOM_STORE_SQL_DIR}
          -DOUTPUT=${IOM_STORE_MIGRATIONS_CC}
          -DHEADER=server/store/migrations.h -DNAMESPACE=iom::store
          -DTYPE=Migration -DFUNCTION=EmbeddedMigrations
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
  DEPENDS ${IOM_STORE_MIGRATION_FILES}
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
  COMMENT "Embedding SQL migrations"
  VERBATIM)

find_package(OpenSSL REQUIRED)  # SHA-256 of the copy checksums (copy.cc)
add_library(iom_store
  changes.cc
  codec.cc
  copy.cc
  migrations.cc
  open_store.cc
  records.cc
  rows.cc
  sqlite.cc
  sqlite_copy.cc
  sqlite_read_log.cc
  sqlite_read_recalls.cc
  sqlite_read_txn.cc
  sqlite_store.cc
  sqlite_write_log.cc
  sqlite_write_txn.cc
  ${IOM_STORE_MIGRATIONS_CC}
)
target_link_libraries(iom_store
  PUBLIC iom_proto
  PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json OpenSSL::Crypto)

# The shared suite (TEST_P over test/backends.cc) and the SQLite-only tests.
iom_test(store_test
  SOURCES
    test/backends.cc
    test/change_seq_test.cc
    test/concurrency_test.cc
    test/copy_test.cc
    test/migration_test.cc
    test/open_store_test.cc
    test/recall_log_test.cc
    test/sqlite_store_test.cc
    test/sqlite_test.cc
    test/store_log_test.cc
    test/store_test.cc
    test/test_util.cc
  LIBS iom_store
  LABELS unit)

iom_test(store_crash_test
  SOURCES test/crash_test.cc test/test_util.cc
  LIBS iom_store
  LABELS fault)
# The PostgreSQL backend (server/store/pg); the shared suite runs on it too,
# against the throwaway cluster of the fixture iom_pg_cluster.
add_subdirectory(pg)
if(TARGET store_test)
  target_link_libraries(store_test PRIVATE iom_store_pg iom_pg_test_db)
  iom_require_pg_cluster(store_test "Postgresql")
endif()
