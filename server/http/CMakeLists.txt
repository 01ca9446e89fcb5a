# iom_http: the HTTP server adapter (the only user of cpp-httplib in server/),
# bearer-token auth and request limits. iom_metrics is not in the top-level
# component list, so it is added from here.
if(NOT TARGET iom_metrics)
  add_subdirectory(${CMAKE_SOURCE_DIR}/server/metrics
                   ${CMAKE_BINARY_DIR}/server/metrics)
endif()
