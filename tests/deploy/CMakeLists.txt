# Deployment checks (docker/): CI has no Docker engine, so these check the
# compose file, the Dockerfile and nginx.conf against the repository and the
# binaries of this build, and start iomd the way the container does. Each is
# a python3 script; 77 means a needed tool is missing (skipped).
if(NOT IOM_BUILD_TESTS OR NOT TARGET iomd)
  return()
endif()
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "tests/deploy: no python3, deployment checks skipped")
  return()
endif()

set(_deploy_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(_bin ${CMAKE_BINARY_DIR}/bin)
function(iom_deploy_check name script)
  add_test(NAME ${name}
    COMMAND ${Python3_EXECUTABLE} ${_deploy_dir}/${script} ${CMAKE_SOURCE_DIR} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS deploy SKIP_RETURN_CODE 77
    TIMEOUT 300)
endfunction()

# (1) compose files parse; references exist; commands are built binaries.
iom_deploy_check(deploy_compose check_compose.py ${_bin} ${CMAKE_BINARY_DIR})
# (2) the Dockerfile uses exactly scripts/install-deps and scripts/build.
iom_deploy_check(deploy_dockerfile check_dockerfile.py)
# (3) the runtime package set covers the binaries' shared libraries.
iom_deploy_check(deploy_runtime_deps check_runtime_deps.py ${_bin})
# (4) iomd starts as in the container, is ready, stops on SIGTERM.
iom_deploy_check(deploy_start check_start.py ${_bin})
# (5) nginx.conf: nginx -t, and a TLS proxy in front of a real iomd.
iom_deploy_check(deploy_nginx check_nginx.py ${_bin})
# (6) iomd logs its open-file limit and warns below --max-connections' need.
iom_deploy_check(deploy_rlimit check_rlimit.py ${_bin})
# (7) the fleet profile for real: a throwaway PostgreSQL, two iomd on it,
# nginx-fleet.conf in front; kill -9 of one replica under load loses nothing
# acknowledged.
iom_deploy_check(deploy_fleet check_fleet.py ${_bin})
# (8) docker/postgres-start, the fleet's postgres entrypoint, on this host;
# iomd connects as the replicas do (TCP, password file).
iom_deploy_check(deploy_postgres_start check_postgres_start.py ${_bin})
