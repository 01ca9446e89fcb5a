add_subdirectory(render)

add_library(iom_sim world.cc sim_robot.cc evaluator.cc evaluator_iom.cc
  report.cc plot.cc)
target_link_libraries(iom_sim
  PUBLIC iom_sim_render iom_robot iom_policy iom_proto iom_client
         nlohmann_json::nlohmann_json
  PRIVATE ${IOM_OPENCV_LIBS} spdlog::spdlog)

add_executable(iom-sim sim_main.cc)
target_link_libraries(iom-sim PRIVATE iom_sim CLI11::CLI11 spdlog::spdlog)

iom_test(sim_test
  SOURCES test/world_test.cc test/eval_test.cc test/sim_robot_test.cc
  LIBS iom_sim iom_test_support
  LABELS integration)
if(TARGET sim_test)
  add_dependencies(sim_test iomd)
endif()
