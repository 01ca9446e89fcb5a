# iom_vlm: the VLM client (libcurl) and its prompt builders. Only
# curl_transport.cc includes <curl/curl.h>.
add_library(iom_vlm
  circuit_breaker.cc
  client.cc
  concurrency_limiter.cc
  curl_transport.cc
  prompt_builder.cc
  retry_policy.cc
  stats.cc
  vlm_config.cc
  wire.cc
)
target_link_libraries(iom_vlm
  PUBLIC iom_proto nlohmann_json::nlohmann_json
  PRIVATE CURL::libcurl spdlog::spdlog Threads::Threads)

iom_test(vlm_test
  SOURCES
    test/circuit_breaker_test.cc
    test/concurrency_limiter_test.cc
    test/config_test.cc
    test/prompt_builder_test.cc
    test/retry_policy_test.cc
    test/wire_test.cc
  LIBS iom_vlm
  LABELS unit)

if(IOM_BUILD_TESTS)
  find_package(JPEG REQUIRED)  # test images
endif()
# Runs the client against the real mock VLM process (build/bin/iom-mock-vlm).
iom_test(vlm_integration_test
  SOURCES
    test/mock_process.cc
    test/test_images.cc
    test/client_fault_test.cc
    test/client_integration_test.cc
    test/mock_answer_integration_test.cc
  LIBS iom_vlm iom_test_launch PkgConfig::HTTPLIB JPEG::JPEG
  LABELS integration)
if(TARGET vlm_integration_test)
  # The mock is defined later (tests/), which add_dependencies allows.
  add_dependencies(vlm_integration_test iom-mock-vlm)
endif()
