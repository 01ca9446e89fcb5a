if(NOT IOM_BUILD_BENCH)
  return()
endif()
add_executable(iom-sim-recog-bench main.cc)
target_link_libraries(iom-sim-recog-bench PRIVATE iom_recog iom_sim_render
                      CLI11::CLI11)
