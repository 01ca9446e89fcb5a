cmake_minimum_required(VERSION 3.25)
project(iom VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(IOM_WERROR "Treat compiler warnings as errors" OFF)
set(IOM_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")
option(IOM_BUILD_TESTS "Build the tests" ON)
option(IOM_BUILD_BENCH "Build the benchmarks" ON)
option(IOM_BUILD_FUZZ "Build libFuzzer harnesses (needs clang)" OFF)

# Every executable lands in build/bin (DESIGN.md §6).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

add_compile_options(-Wall -Wextra)
if(IOM_WERROR)
  add_compile_options(-Werror)
endif()
if(IOM_SANITIZE)
  add_compile_options(-fsanitize=${IOM_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${IOM_SANITIZE})
endif()

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d
             calib3d objdetect videoio dnn)
# The still-image modules. Only the robot client links opencv_videoio: it
# brings GStreamer, FFmpeg and libgphoto2 along, which iomd's image and
# runtime package set (scripts/install-deps runtime) should not carry.
set(IOM_OPENCV_LIBS opencv_core opencv_imgproc opencv_imgcodecs
    opencv_features2d opencv_calib3d opencv_objdetect opencv_dnn)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CURL REQUIRED)
find_package(CLI11 REQUIRED)
# Debian's cpp-httplib is a compiled library; its pkg-config flags select the
# OpenSSL/zlib/brotli ABI it was built with, so they must be used verbatim.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

if(IOM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

include_directories(${CMAKE_SOURCE_DIR})

# Helper: a GoogleTest executable registered with CTest.
function(iom_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT IOM_BUILD_TESTS)
    return()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock
                        GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                        ${CMAKE_BINARY_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    IOM_SOURCE_DIR="${CMAKE_SOURCE_DIR}" IOM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "IOM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endfunction()

# Components, in dependency order. A folder joins the build once it has a
# CMakeLists.txt, so parts can land one at a time.
set(IOM_COMPONENTS
  proto
  server/store server/recog server/vlm server/distill server/jobs
  server/memory server/http server/api server
  client policy robot robot/sim
  tests bench)
# -DIOM_ONLY="proto;server/store" builds a subset (while others are mid-edit).
set(IOM_ONLY "" CACHE STRING "Build only these component folders")
if(IOM_ONLY)
  set(IOM_COMPONENTS ${IOM_ONLY})
endif()
foreach(dir ${IOM_COMPONENTS})
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
