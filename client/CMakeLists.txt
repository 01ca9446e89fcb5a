# iom_client: the C++ client library of iomd's REST API (installable:
# find_package(iom) then target_link_libraries(x iom::client)), and iomctl.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Static by default: a robot links one self-contained archive. The archive
# keeps httplib as a link dependency, which iomConfig.cmake re-creates for
# consumers through pkg-config.
option(IOM_CLIENT_SHARED "Build iom_client as a shared library" OFF)
if(IOM_CLIENT_SHARED)
  set(IOM_CLIENT_STATIC OFF)
  set(_iom_client_type SHARED)
else()
  set(IOM_CLIENT_STATIC ON)
  set(_iom_client_type STATIC)
endif()

add_library(iom_client ${_iom_client_type}
  src/client.cc
  src/decode.cc
  src/encode.cc
  src/transport.cc
  # proto's encounter/recall codec (proto/encounter_codec.h, header-only)
  # encodes with proto's base64, which reports errors as iom::Status: the
  # two sources are compiled into the client so that its archive (or shared
  # library) stands alone when installed.
  ${CMAKE_SOURCE_DIR}/proto/base64.cc
  ${CMAKE_SOURCE_DIR}/proto/status.cc)
add_library(iom::client ALIAS iom_client)
# The shared vocabulary header (proto/procedure.h) as <iom/procedure.h>, so
# iom/types.h includes only iom/ headers, in the tree and installed.
set(IOM_CLIENT_GEN_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
configure_file(${CMAKE_SOURCE_DIR}/proto/procedure.h
  ${IOM_CLIENT_GEN_INCLUDE}/iom/procedure.h COPYONLY)
target_include_directories(iom_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${IOM_CLIENT_GEN_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(iom_client PUBLIC cxx_std_20)
# nlohmann_json is header-only and private: consumers never need it.
# OpenSSL's libcrypto: proto/base64.cc codes with EVP_EncodeBlock/DecodeBlock.
find_package(OpenSSL REQUIRED)
target_link_libraries(iom_client PRIVATE PkgConfig::HTTPLIB Threads::Threads
  OpenSSL::Crypto $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
set_target_properties(iom_client PROPERTIES EXPORT_NAME client
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

add_executable(iomctl
  iomctl/main.cc
  iomctl/instances.cc
  iomctl/tasks.cc
  iomctl/service.cc
  iomctl/migrate.cc
  iomctl/output.cc)
target_link_libraries(iomctl PRIVATE iom_client CLI11::CLI11
  nlohmann_json::nlohmann_json)

# Installation: library, headers, CMake package, iomctl.
set(IOM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/iom)
install(TARGETS iom_client EXPORT iomTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT iom_client
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT iom_client
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT iom_client)
install(DIRECTORY include/iom DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT iom_client)
install(FILES ${IOM_CLIENT_GEN_INCLUDE}/iom/procedure.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/iom COMPONENT iom_client)
install(EXPORT iomTargets NAMESPACE iom:: DESTINATION ${IOM_CMAKE_DIR}
  COMPONENT iom_client)
configure_package_config_file(cmake/iomConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/iomConfig.cmake
  INSTALL_DESTINATION ${IOM_CMAKE_DIR})
write_basic_package_version_file(
  ${CMAKE_CURRENT_BINARY_DIR}/iomConfigVersion.cmake VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/iomConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/iomConfigVersion.cmake
  DESTINATION ${IOM_CMAKE_DIR} COMPONENT iom_client)
install(TARGETS iomctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  COMPONENT iomctl)

if(NOT IOM_BUILD_TESTS)
  return()
endif()

# Starts build/bin/iomd as a real process (also used by tests/contract).
add_library(iom_iomd_process STATIC test/iomd_process.cc)
target_link_libraries(iom_iomd_process PUBLIC iom_test_paths iom_test_launch)

# Also against proto's parser (iom_proto): the codec round trip.
iom_test(client_codec_test
  SOURCES test/codec_test.cc
  LIBS iom_client iom_proto nlohmann_json::nlohmann_json
  LABELS unit)
iom_test(client_retry_test
  SOURCES test/retry_test.cc
  LIBS iom_client PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS unit)
set(_iom_daemon_tests client_test client_auth_test iomctl_test)
iom_test(client_test
  SOURCES test/client_test.cc
  LIBS iom_client iom_iomd_process
  LABELS integration)
iom_test(client_auth_test
  SOURCES test/auth_test.cc
  LIBS iom_client iom_iomd_process
  LABELS integration)
iom_test(iomctl_test
  SOURCES test/iomctl_test.cc
  LIBS iom_client iom_iomd_process nlohmann_json::nlohmann_json
  LABELS integration)
foreach(t ${_iom_daemon_tests})
  target_compile_definitions(${t} PRIVATE
    IOM_CLIENT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
  if(TARGET iomd)
    add_dependencies(${t} iomd)
  endif()
endforeach()
add_dependencies(iomctl_test iomctl)

# Installs the client to a temporary prefix, builds test/consumer against it
# with find_package(iom), and runs the consumer against a daemon.
iom_test(client_install_test
  SOURCES test/install_test.cc
  LIBS iom_iomd_process
  LABELS "integration;install")
target_compile_definitions(client_install_test PRIVATE
  IOM_CMAKE_COMMAND="${CMAKE_COMMAND}"
  IOM_CONSUMER_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/consumer"
  IOM_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
# A sanitized archive needs the sanitizer runtime in the consumer's link too.
if(IOM_SANITIZE)
  target_compile_definitions(client_install_test PRIVATE
    IOM_CONSUMER_FLAGS="-fsanitize=${IOM_SANITIZE}")
else()
  target_compile_definitions(client_install_test PRIVATE IOM_CONSUMER_FLAGS="")
endif()
add_dependencies(client_install_test iom_client)
if(TARGET iomd)
  add_dependencies(client_install_test iomd)
endif()
