# iom-mock-vlm: a deterministic OpenAI-compatible VLM on loopback for tests
# (docs/vlm.md). It reads the prompt format of server/vlm/prompt_format.h.
add_executable(iom-mock-vlm
  image_similarity.cc
  main.cc
  mock_answer.cc
  mock_config.cc
  mock_server.cc
)
target_link_libraries(iom-mock-vlm PRIVATE
  iom_vlm PkgConfig::HTTPLIB ${OpenCV_LIBS} CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json Threads::Threads)
