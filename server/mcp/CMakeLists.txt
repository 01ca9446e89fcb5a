add_library(iom_mcp jsonrpc.cc tools.cc tool_schemas.cc mcp_server.cc)
target_link_libraries(iom_mcp
  PUBLIC iom_memory iom_proto iom_replies nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog)

iom_test(mcp_test
  SOURCES test/jsonrpc_test.cc test/mcp_server_test.cc
  LIBS iom_mcp
  LABELS unit mcp)
