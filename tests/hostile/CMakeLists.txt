# Hostile input against the real iomd (label "hostile"): a table of framing,
# header, JSON, image and id attacks, slow clients, and authentication
# (tokens file, scopes, 401 before the body, failed-auth rate limit).
if(NOT IOM_BUILD_TESTS)
  return()
endif()
iom_test(daemon_hostile_test
  SOURCES raw_http.cc hostile_requests_test.cc daemon_auth_test.cc
  LIBS iom_test_support iom_proto PkgConfig::HTTPLIB
       nlohmann_json::nlohmann_json Threads::Threads ${IOM_OPENCV_LIBS}
  LABELS hostile)
if(TARGET daemon_hostile_test)
  add_dependencies(daemon_hostile_test iomd)
  target_include_directories(daemon_hostile_test PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
