iom_test(daemon_api_test
  SOURCES daemon_api_test.cc daemon_limits_test.cc daemon_durability_test.cc
          daemon_vlm_test.cc daemon_index_test.cc
  LIBS iom_test_support iom_proto PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS integration)
if(TARGET daemon_api_test)
  add_dependencies(daemon_api_test iomd iom-mock-vlm)
endif()

iom_test(daemon_views_test
  SOURCES views_fixture.cc daemon_key_views_test.cc daemon_regions_test.cc
          daemon_ingest_test.cc
  LIBS iom_test_support iom_proto PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS integration)
if(TARGET daemon_views_test)
  add_dependencies(daemon_views_test iomd)
endif()

# The README's curl session, extracted from README.md and run with bash
# against a real iomd (free port, fresh data dir), twice; every answer's
# fields are checked. 77: bash or curl missing (skipped).
if(IOM_BUILD_TESTS AND TARGET iomd)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME readme_curl_session
      COMMAND ${Python3_EXECUTABLE}
              ${CMAKE_CURRENT_SOURCE_DIR}/readme_session_test.py
              ${CMAKE_SOURCE_DIR} $<TARGET_FILE:iomd>)
    set_tests_properties(readme_curl_session PROPERTIES
      LABELS "integration;contract" SKIP_RETURN_CODE 77 TIMEOUT 600)
  endif()
endif()
