// Seeds that are computed rather than committed: key-view blobs in the
// current blob format (from the COIL fixture images), and small JPEG/PNG
// variants (tiny, grey, progressive, 16-bit) so that the image harnesses
// start from fast, valid inputs. Used by fuzz_regression_test and by
// iom-fuzz-seeds, which writes them for scripts/fuzz.
#ifndef IOM_TESTS_FUZZ_SEEDS_H_
#define IOM_TESTS_FUZZ_SEEDS_H_

#include <string>
#include <utility>
#include <vector>

namespace iom::fuzz {

struct Seed {
  std::string name;
  std::string bytes;
};

// The generated seeds of `harness` ("image", "recognizer", "key_view";
// empty for the others). `source_dir` is the repository root.
std::vector<Seed> GeneratedSeeds(const std::string& harness,
                                 const std::string& source_dir);

// Seed folders kept elsewhere in the repository for `harness` (the task
// catalog, the COIL images), relative to the repository root.
std::vector<std::string> FixtureDirs(const std::string& harness);

}  // namespace iom::fuzz

#endif  // IOM_TESTS_FUZZ_SEEDS_H_
