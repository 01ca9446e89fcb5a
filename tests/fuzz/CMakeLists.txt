# Bad-input tests. Every harness (*_fuzzer.cc) is a plain function
# (fuzz_targets.h), so it serves two programs:
#  - fuzz_regression_test, in every build with tests: replays the seed
#    corpora, the committed crash inputs (regressions/) and fixed-seed
#    mutations of the seeds under whatever compiler and sanitizer the build
#    uses;
#  - one libFuzzer binary per harness, with -DIOM_BUILD_FUZZ=ON and clang
#    (scripts/fuzz configures that build: build-fuzz, ASan+UBSan, coverage
#    instrumentation of the libraries through -fsanitize=fuzzer-no-link).
set(IOM_FUZZ_HARNESSES
  api_json task image recognizer base64 multipart key_view tokens)
set(IOM_FUZZ_LIBS iom_proto iom_recog iom_http ${IOM_OPENCV_LIBS})

set(harness_sources "")
foreach(h ${IOM_FUZZ_HARNESSES})
  list(APPEND harness_sources ${h}_fuzzer.cc)
endforeach()

if(IOM_BUILD_TESTS)
  iom_test(fuzz_regression_test
    SOURCES regression_test.cc seeds.cc ${harness_sources}
    LIBS ${IOM_FUZZ_LIBS}
    LABELS fuzz)
  if(TARGET fuzz_regression_test)
    target_include_directories(fuzz_regression_test PRIVATE
                               ${OpenCV_INCLUDE_DIRS})
  endif()
endif()

if(IOM_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IOM_BUILD_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  foreach(h ${IOM_FUZZ_HARNESSES})
    add_executable(fuzz_${h} ${h}_fuzzer.cc)
    target_compile_definitions(fuzz_${h} PRIVATE IOM_FUZZ_MAIN=1)
    target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${h} PRIVATE ${IOM_FUZZ_LIBS})
    set_target_properties(fuzz_${h} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                          ${CMAKE_BINARY_DIR}/fuzz)
  endforeach()
  # The harnesses without their libFuzzer entry points (kHarnesses names
  # them all).
  add_executable(iom-fuzz-seeds seeds_main.cc seeds.cc ${harness_sources})
  target_link_libraries(iom-fuzz-seeds PRIVATE ${IOM_FUZZ_LIBS})
  target_include_directories(iom-fuzz-seeds PRIVATE ${OpenCV_INCLUDE_DIRS})
  set_target_properties(iom-fuzz-seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                        ${CMAKE_BINARY_DIR}/fuzz)
endif()
