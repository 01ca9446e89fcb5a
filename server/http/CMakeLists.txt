# iom_http: the HTTP server adapter (the only user of cpp-httplib in server/),
# bearer-token auth and request limits. iom_metrics is not in the top-level
# component list, so it is added from here.
if(NOT TARGET iom_metrics)
  add_subdirectory(${CMAKE_SOURCE_DIR}/server/metrics
                   ${CMAKE_BINARY_DIR}/server/metrics)
endif()

find_package(OpenSSL REQUIRED)

add_library(iom_http
  auth.cc
  connections.cc
  errors.cc
  event_loop.cc
  fair_limits.cc
  http_server.cc
  limits.cc
  message.cc
  multipart.cc
  pipeline.cc
  request_id.cc
  router.cc
  scope.cc
  socket_io.cc
  worker_pool.cc
)
target_link_libraries(iom_http
  PUBLIC iom_proto iom_metrics nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::HTTPLIB OpenSSL::Crypto spdlog::spdlog Threads::Threads)

iom_test(http_test
  SOURCES
    test/auth_test.cc
    test/errors_test.cc
    test/limits_test.cc
    test/multipart_test.cc
    test/router_test.cc
  LIBS iom_http
  LABELS unit)

# A real server on loopback, driven with httplib::Client and raw sockets.
iom_test(http_server_test
  SOURCES
    test/http_server_test.cc
    test/http_server_limits_test.cc
    test/http_server_fairness_test.cc
    test/test_client.cc
  LIBS iom_http iom_test_launch PkgConfig::HTTPLIB spdlog::spdlog
       nlohmann_json::nlohmann_json
  LABELS integration)
