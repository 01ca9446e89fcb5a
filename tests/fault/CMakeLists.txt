# Fault tests (label "fault"): crash loop under SIGKILL, disk full and I/O
# errors, VLM faults, graceful shutdown under load. They start the real iomd
# and the mock VLM (tests/support) and check the database file directly with
# libsqlite3. IOM_FAULT_LONG=1 runs the long variants (200 kills).
if(NOT IOM_BUILD_TESTS)
  return()
endif()

# LD_PRELOAD shim failing writes and syncs under one directory on demand
# (fault_shim.cc): disk full without root or a special filesystem.
add_library(iom_fault_shim SHARED fault_shim.cc)
target_link_libraries(iom_fault_shim PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(iom_fault_shim PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

iom_test(daemon_fault_test
  SOURCES fault_fixture.cc crash_loop_test.cc disk_fault_test.cc
          vlm_fault_test.cc shutdown_test.cc
  LIBS iom_test_support iom_proto SQLite::SQLite3 PkgConfig::HTTPLIB
       nlohmann_json::nlohmann_json Threads::Threads
  LABELS fault)
if(TARGET daemon_fault_test)
  add_dependencies(daemon_fault_test iomd iom-mock-vlm iom_fault_shim)
  target_compile_definitions(daemon_fault_test PRIVATE
    IOM_FAULT_SHIM="$<TARGET_FILE:iom_fault_shim>")
endif()
