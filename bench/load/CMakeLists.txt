# iom-load: the load benchmark (docs/reliability.md). Not a test.
if(NOT IOM_BUILD_BENCH)
  return()
endif()
add_executable(iom-load launcher.cc load_main.cc workload.cc)
target_link_libraries(iom-load PRIVATE iom_proto iom_test_launch PkgConfig::HTTPLIB
  ${IOM_OPENCV_LIBS} nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
target_include_directories(iom-load PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(iom-load PRIVATE
  IOM_DEFAULT_IOMD="${CMAKE_BINARY_DIR}/bin/iomd")
if(TARGET iomd)
  add_dependencies(iom-load iomd)
endif()

# iom-slow-load: recall latency during a slow-head flood (docs/reliability.md).
add_executable(iom-slow-load launcher.cc slow_main.cc slow_flood.cc
  workload.cc)
target_link_libraries(iom-slow-load PRIVATE iom_proto iom_test_launch
  PkgConfig::HTTPLIB
  ${IOM_OPENCV_LIBS} nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
target_include_directories(iom-slow-load PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(iom-slow-load PRIVATE
  IOM_DEFAULT_IOMD="${CMAKE_BINARY_DIR}/bin/iomd")
