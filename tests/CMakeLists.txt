if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mock_vlm/CMakeLists.txt)
  add_subdirectory(mock_vlm)
endif()

# The one child-process launcher and the loopback socket helpers, for the
# tests and the benchmarks (bench/load) alike: no test framework in it.
add_library(iom_test_launch STATIC support/child_process.cc
                                   support/loopback.cc)
target_include_directories(iom_test_launch PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)

# Shared test support: a real iomd child process, synthetic camera frames.
if(IOM_BUILD_TESTS)
  add_library(iom_test_support STATIC support/daemon_process.cc
                                      support/scenes.cc)
  target_link_libraries(iom_test_support PUBLIC ${IOM_OPENCV_LIBS}
                        iom_test_paths iom_test_launch)
endif()

# /metrics keeps its names and label sets (server/metrics/test): a real
# iomd's scrape against the golden list taken before prometheus-cpp.
if(IOM_BUILD_TESTS AND TARGET iomd)
  iom_test(metrics_names_test
    SOURCES ${CMAKE_SOURCE_DIR}/server/metrics/test/metrics_names_test.cc
    LIBS iom_test_support PkgConfig::HTTPLIB
    LABELS integration)
  add_dependencies(metrics_names_test iomd)
endif()

# The layering (tools/layering/check_layering.py): a forbidden include
# fails, and so does a docs/architecture.md whose graph is not the one the
# includes draw; the self-test runs the checker on fixture trees with one
# forbidden include each (and a clean one).
if(IOM_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME layering_check
      COMMAND ${Python3_EXECUTABLE}
              ${CMAKE_SOURCE_DIR}/tools/layering/check_layering.py
              --root ${CMAKE_SOURCE_DIR}
              --check-doc ${CMAKE_SOURCE_DIR}/docs/architecture.md)
    add_test(NAME layering_check_self_test
      COMMAND ${Python3_EXECUTABLE}
              ${CMAKE_SOURCE_DIR}/tools/layering/test/check_layering_test.py)
    set_tests_properties(layering_check layering_check_self_test
      PROPERTIES LABELS unit)
  endif()
endif()

foreach(dir integration fault hostile contract fuzz deploy mcp python ui)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Several labels per test reach ctest, and -L selects by each of them
# (docs/testing.md): the client install test is both integration and
# install, the robot tests both unit/integration and robot.
if(IOM_BUILD_TESTS AND TARGET client_install_test AND TARGET robot_test)
  add_test(NAME ctest_labels_select_by_each
    COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND}
            -DBUILD_DIR=${CMAKE_BINARY_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/labels_check.cmake)
  set_tests_properties(ctest_labels_select_by_each PROPERTIES LABELS unit)
endif()
