add_library(iom_daemon config.cc daemon.cc index_keeper.cc index_sync.cc migrate.cc)
target_compile_definitions(iom_daemon PUBLIC IOM_VERSION="${PROJECT_VERSION}")
target_link_libraries(iom_daemon
  PUBLIC iom_proto
  PRIVATE iom_api iom_http iom_memory iom_store iom_recog iom_vlm iom_jobs
          iom_metrics CLI11::CLI11 spdlog::spdlog)

add_executable(iomd main.cc)
target_link_libraries(iomd PRIVATE iom_daemon spdlog::spdlog)
install(TARGETS iomd RUNTIME DESTINATION bin)

# `iomd migrate` on real SQLite directories.
iom_test(migrate_test
  SOURCES test/migrate_test.cc
  LIBS iom_daemon iom_store
  LABELS unit)

# Configuration precedence (flags > IOM_* > config file) on the real parser.
iom_test(config_test
  SOURCES test/config_test.cc
  LIBS iom_daemon
  LABELS unit)
