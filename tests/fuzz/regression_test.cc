// Replays every harness on its seed corpus, on every input that once made
// a harness fail (regressions/<harness>/, named after the bug), and on a
// fixed set of deterministic mutations of those seeds. It runs in every
// build (gcc, ASan+UBSan, TSan), so the fuzzers' findings stay fixed
// without clang or libFuzzer.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "tests/fuzz/fuzz_targets.h"
#include "tests/fuzz/seeds.h"

namespace iom::fuzz {
namespace {

namespace fs = std::filesystem;

const std::string kSourceDir = IOM_SOURCE_DIR;

std::vector<Seed> FilesIn(const fs::path& dir) {
  std::vector<Seed> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file() || entry.path().filename() == "README.md") {
      continue;
    }
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    out.push_back({entry.path().filename().string(), s.str()});
  }
  std::sort(out.begin(), out.end(),
            [](const Seed& a, const Seed& b) { return a.name < b.name; });
  return out;
}

std::vector<Seed> Corpus(const std::string& harness) {
  const fs::path here = fs::path(kSourceDir) / "tests/fuzz";
  std::vector<Seed> all = FilesIn(here / "corpus" / harness);
  for (const std::string& dir : FixtureDirs(harness)) {
    std::vector<Seed> more = FilesIn(fs::path(kSourceDir) / dir);
    all.insert(all.end(), more.begin(), more.end());
  }
  std::vector<Seed> generated = GeneratedSeeds(harness, kSourceDir);
  all.insert(all.end(), generated.begin(), generated.end());
  return all;
}

// libFuzzer-like edits: bit flips, byte overwrites with interesting values,
// truncation, duplication of a slice, insertion of a splice of another seed.
std::string Mutate(const std::string& in, const std::string& other,
                   std::mt19937& rng) {
  std::string s = in;
  auto pick = [&](size_t n) {
    return n == 0 ? size_t{0}
                  : std::uniform_int_distribution<size_t>(0, n - 1)(rng);
  };
  static const char kInteresting[] = {'\0', '\xff', '\x7f', '\x80', '"',
                                      '\\', '{',    '[',    ':',    '9'};
  const int edits = 1 + static_cast<int>(pick(4));
  for (int e = 0; e < edits; ++e) {
    switch (pick(5)) {
      case 0:
        if (!s.empty()) s[pick(s.size())] ^= static_cast<char>(1u << pick(8));
        break;
      case 1:
        if (!s.empty()) {
          s[pick(s.size())] = kInteresting[pick(sizeof(kInteresting))];
        }
        break;
      case 2:
        s.resize(pick(s.size() + 1));
        break;
      case 3:
        if (!s.empty()) {
          const size_t at = pick(s.size());
          s.insert(at, s.substr(at, 1 + pick(16)));
        }
        break;
      default:
        if (!other.empty()) {
          const size_t from = pick(other.size());
          s.insert(pick(s.size() + 1), other.substr(from, 1 + pick(64)));
        }
        break;
    }
  }
  return s;
}

int RunHarness(Harness fn, const std::string& bytes) {
  return fn(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

class FuzzRegressionTest : public ::testing::TestWithParam<HarnessInfo> {};

TEST_P(FuzzRegressionTest, SeedsRegressionsAndMutantsRunClean) {
  const HarnessInfo h = GetParam();
  const std::vector<Seed> corpus = Corpus(h.name);
  ASSERT_FALSE(corpus.empty()) << "no seeds for " << h.name;
  for (const Seed& s : corpus) {
    SCOPED_TRACE(s.name);
    EXPECT_EQ(RunHarness(h.fn, s.bytes), 0);
  }
  for (const Seed& s :
       FilesIn(fs::path(kSourceDir) / "tests/fuzz/regressions" / h.name)) {
    SCOPED_TRACE("regression " + s.name);
    EXPECT_EQ(RunHarness(h.fn, s.bytes), 0);
  }
  // Decoding real images is slow under sanitizers: fewer mutants there.
  const bool slow =
      std::string(h.name) == "recognizer" || std::string(h.name) == "image";
  const int per_seed = slow ? 4 : 60;
  std::mt19937 rng(20240611u);
  for (size_t i = 0; i < corpus.size(); ++i) {
    for (int k = 0; k < per_seed; ++k) {
      const std::string mutant =
          Mutate(corpus[i].bytes, corpus[(i + 1) % corpus.size()].bytes, rng);
      EXPECT_EQ(RunHarness(h.fn, mutant), 0);
    }
  }
  // Empty and one-byte inputs.
  EXPECT_EQ(RunHarness(h.fn, ""), 0);
  for (int b = 0; b < 256; ++b) {
    EXPECT_EQ(RunHarness(h.fn, std::string(1, static_cast<char>(b))), 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Harnesses, FuzzRegressionTest,
                         ::testing::ValuesIn(kHarnesses),
                         [](const ::testing::TestParamInfo<HarnessInfo>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace iom::fuzz
