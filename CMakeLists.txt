cmake_minimum_required(VERSION 3.25)
# Set before project() so that they win over CMake's own defaults.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING
    "Release flags (-O2: -O3 compiles slower and measured no faster here)")
# The sanitizer build (scripts/test-asan): -O1 keeps ASan's reports exact
# while compiling and running far faster than -O0; -g1 gives stacks their
# function names and lines; asserts stay on.
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g1" CACHE STRING "Sanitize build flags")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "" CACHE STRING "")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "" CACHE STRING "")
project(iom VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Release at -O2 without -g is the default: it is what iomd ships as and what
# the README's two commands build (-g roughly doubles the object files and
# the link time on a 2-core machine). Developers who debug configure with
# -DCMAKE_BUILD_TYPE=RelWithDebInfo or Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

# A compiler cache outside the clone, shared by every clone on the machine:
# CCACHE_BASEDIR makes the paths ccache hashes relative to the source tree,
# so a clone in another folder hits the same entries.
option(IOM_CCACHE "Compile through ccache when it is installed" ON)
find_program(IOM_CCACHE_PROGRAM ccache)
if(IOM_CCACHE AND IOM_CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
      CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=1
      ${IOM_CCACHE_PROGRAM})
endif()

option(IOM_WERROR "Treat compiler warnings as errors" OFF)
set(IOM_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")
option(IOM_BUILD_TESTS "Build the tests" ON)
option(IOM_BUILD_BENCH "Build the benchmarks" ON)
option(IOM_BUILD_FUZZ "Build libFuzzer harnesses (needs clang)" OFF)

# Every executable lands in build/bin (docs/design.md, layout); tests in
# build/tests.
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
  # GCC's -Wmaybe-uninitialized is documented to give false positives
  # together with -fsanitize and optimisation (seen in <regex> via httplib.h
  # at -O1); the sanitizers themselves check what it would guess at.
  add_compile_options(-Wno-maybe-uninitialized)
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
# opencv_objdetect is linked by the recog tests alone (they draw QR codes with
# its encoder): no shipped binary needs it, so the runtime set leaves it out.
set(IOM_OPENCV_LIBS opencv_core opencv_imgproc opencv_imgcodecs
    opencv_features2d opencv_calib3d opencv_dnn)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CURL REQUIRED)
find_package(CLI11 REQUIRED)
# Debian's cpp-httplib is a compiled library; its pkg-config flags select the
# OpenSSL/zlib/brotli ABI it was built with, so they must be used verbatim.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# QR decoding (server/recog/qr.cc): Debian's zbar (libzbar-dev), small, where
# OpenCV's contrib decoder would bring Qt, HDF5 and Tesseract into the image.
pkg_check_modules(ZBAR REQUIRED IMPORTED_TARGET zbar)
# The PostgreSQL backend of the store (server/store/pg): Debian's libpq-dev.
pkg_check_modules(PQ REQUIRED IMPORTED_TARGET libpq)
# CRC-32 of key-view blobs and of the saved recognition index (server/recog).
find_package(ZLIB REQUIRED)

if(IOM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

include_directories(${CMAKE_SOURCE_DIR})

# The paths tests need, compiled once per build (tests/support/test_paths.h).
if(IOM_BUILD_TESTS)
  configure_file(cmake/test_paths.cc.in ${CMAKE_BINARY_DIR}/iom_test_paths.cc
                 @ONLY)
  add_library(iom_test_paths STATIC ${CMAKE_BINARY_DIR}/iom_test_paths.cc)
  target_compile_options(iom_test_paths INTERFACE
    -include tests/support/test_paths.h)
endif()

# Helper: a GoogleTest executable registered with CTest. LABELS takes any
# number of labels (ctest -L selects by each).
function(iom_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT IOM_BUILD_TESTS)
    return()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} iom_test_paths
                        GTest::gtest GTest::gmock GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                        ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "IOM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  # Labels are set by a file ctest includes after the discovered list: a
  # list of labels passed through gtest_discover_tests' PROPERTIES loses its
  # ';' on the way and only the first label would stick.
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labels_file}
    "foreach(t IN LISTS ${name}_TESTS)\n"
    "  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${T_LABELS}\")\n"
    "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()

# Components, in dependency order. A folder joins the build once it has a
# CMakeLists.txt, so parts can land one at a time.
set(IOM_COMPONENTS
  proto
  server/store server/recog server/vlm server/distill server/jobs
  server/memory server/replies server/mcp server/http server/ui server/api server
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
