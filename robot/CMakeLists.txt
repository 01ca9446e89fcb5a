# iom_robot: the robot client library (camera, skill executors, spool, the
# encounter loop) and the iom-robot binary. robot/sim is added by the top
# level on its own.
add_library(iom_robot
  camera.cc
  command_executor.cc
  durable_file.cc
  encounter_report.cc
  encounter_runner.cc
  executor.cc
  http_executor.cc
  scripted_executor.cc
  spool.cc
  spool_codec.cc
  spool_flusher.cc
  task_source.cc)
target_link_libraries(iom_robot
  PUBLIC iom_policy iom_proto iom_client nlohmann_json::nlohmann_json
         Threads::Threads
  PRIVATE ${IOM_OPENCV_LIBS} opencv_videoio PkgConfig::HTTPLIB spdlog::spdlog)

add_executable(iom-robot main.cc cli.cc)
target_link_libraries(iom-robot PRIVATE iom_robot CLI11::CLI11 spdlog::spdlog)

# Every robot test carries the label robot as well: `ctest -L robot`.
# Without a daemon: the camera on generated videos, the executors against
# real commands and a loopback HTTP skill endpoint, the spool on disk.
iom_test(robot_test
  SOURCES test/camera_test.cc test/executor_test.cc test/spool_test.cc
          test/robot_fixture.cc
  LIBS iom_robot iom_test_support PkgConfig::HTTPLIB ${IOM_OPENCV_LIBS} opencv_videoio
       spdlog::spdlog
  LABELS unit robot)
# Against real iomd processes: the encounter loop and the iom-robot binary.
iom_test(robot_integration_test
  SOURCES test/encounter_test.cc test/embedding_test.cc test/cli_test.cc
          test/robot_fixture.cc
  LIBS iom_robot iom_test_support PkgConfig::HTTPLIB ${IOM_OPENCV_LIBS} opencv_videoio
       spdlog::spdlog
  LABELS integration robot)
if(TARGET robot_integration_test)
  add_dependencies(robot_integration_test iom-robot)
  if(TARGET iomd)
    add_dependencies(robot_integration_test iomd)
  endif()
endif()
