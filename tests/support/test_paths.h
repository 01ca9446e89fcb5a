// Where a test finds the source tree and the built executables.
//
// Every test target force-includes this header. The paths live in one
// generated source file (iom_test_paths.cc in the build tree) instead of
// -D flags, so that the compile command of every other test source is the
// same in every clone, and a compiler cache shared between clones hits.
#ifndef IOM_TESTS_SUPPORT_TEST_PATHS_H_
#define IOM_TESTS_SUPPORT_TEST_PATHS_H_

extern "C" const char* iom_test_source_dir();
extern "C" const char* iom_test_bin_dir();
extern "C" const char* iom_test_build_dir();

#define IOM_SOURCE_DIR (iom_test_source_dir())
#define IOM_BIN_DIR (iom_test_bin_dir())
#define IOM_BUILD_DIR (iom_test_build_dir())

#endif  // IOM_TESTS_SUPPORT_TEST_PATHS_H_
