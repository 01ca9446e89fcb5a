if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mock_vlm/CMakeLists.txt)
  add_subdirectory(mock_vlm)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/deploy/CMakeLists.txt)
  add_subdirectory(deploy)
endif()
