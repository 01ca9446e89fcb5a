add_library(iom_api routes.cc metrics_bridge.cc mcp_routes.cc inspect_routes.cc)
target_link_libraries(iom_api PUBLIC iom_http iom_memory iom_metrics iom_store
                      iom_proto iom_mcp iom_ui iom_replies)
