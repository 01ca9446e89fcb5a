# The wire contract: proto/openapi.yaml against a running iomd and the
# routes server/api/routes.cc registers. Needs the daemon and the client's
# process fixture; skipped in subset builds without them.
if(TARGET iomd AND TARGET iom_iomd_process)
  iom_test(contract_test
    SOURCES contract_test.cc
    LIBS iom_iomd_process iom_proto PkgConfig::HTTPLIB
         nlohmann_json::nlohmann_json
    LABELS integration contract)
  add_dependencies(contract_test iomd)
endif()

# proto/openapi.yaml passes a standard linter (Redocly CLI, `recommended`
# rules, version pinned in tests/openapi/package-lock.json) with no error.
if(IOM_BUILD_TESTS)
  add_test(NAME openapi_lint
    COMMAND ${CMAKE_SOURCE_DIR}/tests/openapi/lint.sh
            ${CMAKE_BINARY_DIR}/openapi-lint)
  # The first run downloads the linter (~230 npm packages).
  set_tests_properties(openapi_lint PROPERTIES LABELS contract TIMEOUT 900)
endif()
