# iom_metrics: the daemon's Prometheus registry over prometheus-cpp's core
# (Debian prometheus-cpp-dev; see metrics.h). Not in the top-level component
# list: server/http adds this folder.
find_package(prometheus-cpp REQUIRED CONFIG)
add_library(iom_metrics metrics.cc)
target_include_directories(iom_metrics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)
target_link_libraries(iom_metrics PUBLIC Threads::Threads
                      PRIVATE prometheus-cpp::core)

iom_test(metrics_test
  SOURCES test/metrics_test.cc
  LIBS iom_metrics
  LABELS unit)
