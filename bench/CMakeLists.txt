# Benchmarks. Each component's benchmark joins once its folder exists.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/recog/CMakeLists.txt)
  add_subdirectory(recog)
endif()
