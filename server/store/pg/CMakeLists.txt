# iom_store_pg: the PostgreSQL backend of the store (libpq). The migrations
# of schema/pg are compiled in, like schema/sql for SQLite.
get_filename_component(IOM_PG_SQL_DIR
                       ${CMAKE_CURRENT_SOURCE_DIR}/../../../schema/pg ABSOLUTE)
file(GLOB IOM_PG_MIGRATION_FILES CONFIGURE_DEPENDS ${IOM_PG_SQL_DIR}/*.sql)
set(IOM_PG_MIGRATIONS_CC ${CMAKE_CURRENT_BINARY_DIR}/pg_migrations_data.cc)
add_custom_command(
  OUTPUT ${IOM_PG_MIGRATIONS_CC}
  COMMAND ${CMAKE_COMMAND} -DSQL_DIR=${IOM_PG_SQL_DIR}
          -DOUTPUT=${IOM_PG_MIGRATIONS_CC}
          -DHEADER=server/store/pg/migrations.h -DNAMESPACE=iom::store::pg
          -DTYPE=PgMigration -DFUNCTION=PgMigrations
          -P ${CMAKE_CURRENT_SOURCE_DIR}/../embed_sql.cmake
  DEPENDS ${IOM_PG_MIGRATION_FILES}
          ${CMAKE_CURRENT_SOURCE_DIR}/../embed_sql.cmake
  COMMENT "Embedding PostgreSQL migrations"
  VERBATIM)

add_library(iom_store_pg
  conn.cc
  migrations.cc
  open.cc
  pool.cc
  copy.cc
  read_log.cc
  read_txn.cc
  store.cc
  write_log.cc
  write_txn.cc
  ${IOM_PG_MIGRATIONS_CC}
)
# iom_store (records, codec, the interfaces) and iom_store_pg need each
# other: OpenStore's postgresql branch opens a PgStore. CMake repeats the
# two static libraries on the link line.
target_link_libraries(iom_store_pg
  PUBLIC iom_proto iom_store
  PRIVATE PkgConfig::PQ)
target_link_libraries(iom_store PRIVATE iom_store_pg)

# The throwaway cluster (test/pg_cluster.sh): started once per ctest run
# by the fixture iom_pg_cluster, stopped after its last test. Tests that
# need it are given FIXTURES_REQUIRED and IOM_TEST_PG_URL_FILE by
# iom_require_pg_cluster(); if the cluster cannot start they fail.
if(IOM_BUILD_TESTS)
  set(IOM_PG_CLUSTER_STATE ${CMAKE_BINARY_DIR}/pg-cluster)
  set(IOM_PG_CLUSTER_STATE ${IOM_PG_CLUSTER_STATE} PARENT_SCOPE)
  add_test(NAME pg_cluster_start
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/pg_cluster.sh start
            ${IOM_PG_CLUSTER_STATE})
  add_test(NAME pg_cluster_stop
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/pg_cluster.sh stop
            ${IOM_PG_CLUSTER_STATE})
  set_tests_properties(pg_cluster_start PROPERTIES
    FIXTURES_SETUP iom_pg_cluster LABELS "unit;postgresql")
  set_tests_properties(pg_cluster_stop PROPERTIES
    FIXTURES_CLEANUP iom_pg_cluster LABELS "unit;postgresql")

  # The discovered tests of `target` whose name matches `regex` need the
  # cluster (a file ctest includes after the discovered list, like the
  # labels of iom_test).
  function(iom_require_pg_cluster target regex)
    set(file ${CMAKE_CURRENT_BINARY_DIR}/${target}_pg_cluster.cmake)
    file(WRITE ${file}
      "foreach(t IN LISTS ${target}_TESTS)\n"
      "  if(t MATCHES \"${regex}\")\n"
      "    set_tests_properties(\"\${t}\" PROPERTIES\n"
      "      FIXTURES_REQUIRED iom_pg_cluster\n"
      "      ENVIRONMENT_MODIFICATION\n"
      "      \"IOM_TEST_PG_URL_FILE=set:${IOM_PG_CLUSTER_STATE}/url\")\n"
      "  endif()\n"
      "endforeach()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${file})
  endfunction()

  add_library(iom_pg_test_db STATIC test/pg_test_db.cc)
  target_link_libraries(iom_pg_test_db PUBLIC iom_store_pg)

  iom_test(pg_adapter_test
    SOURCES test/conn_test.cc test/migrations_test.cc test/pg_store_test.cc
    LIBS iom_store_pg iom_pg_test_db
    LABELS unit postgresql)
  iom_require_pg_cluster(pg_adapter_test ".")

  # iomd end to end on PostgreSQL (needs the daemon and the test support
  # of tests/, so only when they are part of the build).
  if("server" IN_LIST IOM_COMPONENTS AND "tests" IN_LIST IOM_COMPONENTS)
    iom_test(pg_daemon_test
      SOURCES test/pg_daemon_test.cc
      LIBS iom_pg_test_db iom_test_support iom_proto PkgConfig::HTTPLIB
           nlohmann_json::nlohmann_json
      LABELS integration postgresql)
    add_dependencies(pg_daemon_test iomd)
    iom_require_pg_cluster(pg_daemon_test ".")
    # Two replicas on one database (docs/operations.md#fleet).
    iom_test(pg_replicas_test
      SOURCES test/pg_replicas_test.cc
      LIBS iom_pg_test_db iom_test_support iom_proto PkgConfig::HTTPLIB
           nlohmann_json::nlohmann_json
      LABELS integration postgresql)
    add_dependencies(pg_replicas_test iomd)
    iom_require_pg_cluster(pg_replicas_test ".")
  endif()
endif()
