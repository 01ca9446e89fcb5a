include(${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake)
file(GLOB IOM_TASK_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schema/tasks/*.json)
iom_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/builtin_tasks.cc
  NAMESPACE iom FUNCTION EmbeddedTaskFiles FILES ${IOM_TASK_FILES})

add_library(iom_proto
  status.cc
  task.cc
  task_parse.cc
  task_derive.cc
  task_json.cc
  rule_distiller.cc
  catalog.cc
  base64.cc
  json_util.cc
  api.cc
  api_image.cc
  frame.cc
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_tasks.cc
)
# OpenSSL's libcrypto: base64 (EVP_EncodeBlock/EVP_DecodeBlock, base64.cc).
find_package(OpenSSL REQUIRED)
target_link_libraries(iom_proto PUBLIC nlohmann_json::nlohmann_json
                      PRIVATE OpenSSL::Crypto)
target_include_directories(iom_proto PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)

iom_test(proto_test
  SOURCES test/status_test.cc test/task_test.cc test/task_validation_test.cc
          test/catalog_test.cc test/rule_distiller_test.cc
          test/api_test.cc
  LIBS iom_proto
  LABELS unit)
