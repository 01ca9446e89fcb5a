add_library(iom_proto
  status.cc
)
target_link_libraries(iom_proto PUBLIC nlohmann_json::nlohmann_json)
target_include_directories(iom_proto PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)

iom_test(proto_test
  SOURCES test/status_test.cc
  LIBS iom_proto
  LABELS unit)
