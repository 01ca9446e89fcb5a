iom_test(daemon_api_test
  SOURCES daemon_api_test.cc daemon_limits_test.cc daemon_durability_test.cc
          daemon_vlm_test.cc
  LIBS iom_test_support iom_proto PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS integration)
if(TARGET daemon_api_test)
  add_dependencies(daemon_api_test iomd iom-mock-vlm)
endif()
