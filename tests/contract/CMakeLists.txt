# The wire contract: proto/openapi.yaml against a running iomd and the
# routes server/api/routes.cc registers. Needs the daemon and the client's
# process fixture; skipped in subset builds without them.
if(TARGET iomd AND TARGET iom_iomd_process)
  iom_test(contract_test
    SOURCES contract_test.cc
    LIBS iom_iomd_process PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
    LABELS integration)
  add_dependencies(contract_test iomd)
endif()
