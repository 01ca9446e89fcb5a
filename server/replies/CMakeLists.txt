# The JSON of the memory's typed replies and views: rendered once here, for the REST
# routes (server/api) and the MCP tools (server/mcp), so neither depends on
# the other.
add_library(iom_replies reply_json.cc view_json.cc)
target_link_libraries(iom_replies PUBLIC iom_memory nlohmann_json::nlohmann_json)
