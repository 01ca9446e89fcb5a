# iom-mock-vlm: a deterministic OpenAI-compatible VLM on loopback for tests
# (docs/vlm.md). It reads the prompt format of server/vlm/prompt_format.h.
find_package(JPEG REQUIRED)
find_package(PNG REQUIRED)

add_executable(iom-mock-vlm
  image_similarity.cc
  main.cc
  mock_answer.cc
  mock_config.cc
  mock_server.cc
)
target_link_libraries(iom-mock-vlm PRIVATE
  iom_vlm PkgConfig::HTTPLIB JPEG::JPEG PNG::PNG
  CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json Threads::Threads)
