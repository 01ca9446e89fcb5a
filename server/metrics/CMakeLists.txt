# iom_metrics: a small thread-safe Prometheus registry (see metrics.h).
# Not in the top-level component list: server/http adds this folder.
add_library(iom_metrics metrics.cc)
target_include_directories(iom_metrics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)
target_link_libraries(iom_metrics PUBLIC Threads::Threads)

iom_test(metrics_test
  SOURCES test/metrics_test.cc
  LIBS iom_metrics
  LABELS unit)
