if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mock_vlm/CMakeLists.txt)
  add_subdirectory(mock_vlm)
endif()

# Shared test support: a real iomd child process, synthetic camera frames.
if(IOM_BUILD_TESTS)
  add_library(iom_test_support STATIC support/child_process.cc
                                      support/daemon_process.cc
                                      support/scenes.cc)
  target_link_libraries(iom_test_support PUBLIC ${IOM_OPENCV_LIBS}
                        iom_test_paths)
endif()

foreach(dir integration fault hostile contract fuzz deploy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
