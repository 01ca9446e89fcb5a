# iom_robot: the robot client library (skill executors, spool, the
# encounter loop; the camera adapter is iom_robot_camera) and the iom-robot binary. robot/sim is added by the top
# level on its own.
add_library(iom_robot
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
  PRIVATE ${IOM_OPENCV_LIBS} PkgConfig::HTTPLIB spdlog::spdlog)

# The OpenCV VideoCapture camera on its own: only iom-robot and the camera
# tests link opencv_videoio (and its codec stack); iom-sim runs the same
# encounter loop on a simulated camera without it.
add_library(iom_robot_camera camera.cc)
target_link_libraries(iom_robot_camera
  PUBLIC iom_proto
  PRIVATE ${IOM_OPENCV_LIBS} opencv_videoio)

add_executable(iom-robot main.cc cli.cc)
target_link_libraries(iom-robot PRIVATE iom_robot iom_robot_camera CLI11::CLI11
  spdlog::spdlog)

# Every robot test carries the label robot as well: `ctest -L robot`.
# Without a daemon: the camera on generated videos, the executors against
# real commands and a loopback HTTP skill endpoint, the spool on disk.
iom_test(robot_test
  SOURCES test/camera_test.cc test/executor_test.cc test/spool_test.cc
          test/robot_fixture.cc
  LIBS iom_robot iom_robot_camera iom_test_support PkgConfig::HTTPLIB ${IOM_OPENCV_LIBS} opencv_videoio
       spdlog::spdlog
  LABELS unit robot)
# Against real iomd processes: the encounter loop and the iom-robot binary.
iom_test(robot_integration_test
  SOURCES test/encounter_test.cc test/embedding_test.cc test/cli_test.cc
          test/robot_fixture.cc
  LIBS iom_robot iom_robot_camera iom_test_support PkgConfig::HTTPLIB ${IOM_OPENCV_LIBS} opencv_videoio
       spdlog::spdlog
  LABELS integration robot)
if(TARGET robot_integration_test)
  add_dependencies(robot_integration_test iom-robot)
  if(TARGET iomd)
    add_dependencies(robot_integration_test iomd)
  endif()
endif()
