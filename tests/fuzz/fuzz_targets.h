// The libFuzzer harnesses of IOM, one function per parser that sees bytes
// from outside the process (request bodies, task files, images, multipart
// uploads, key-view blobs read back from disk, tokens files).
//
// Each harness is a plain function so that two programs can call it: the
// libFuzzer binary built with IOM_BUILD_FUZZ (clang, -fsanitize=fuzzer),
// whose LLVMFuzzerTestOneInput forwards to it, and fuzz_regression_test,
// built with every ordinary build, which replays the seed corpora and every
// input that once crashed (tests/fuzz/regressions/<harness>/) so a fixed
// crash stays fixed under gcc, ASan and plain builds alike.
//
// A harness returns 0 and aborts (IOM_FUZZ_CHECK) when a property that must
// hold for every input fails, e.g. a canonical task that no longer parses.
#ifndef IOM_TESTS_FUZZ_FUZZ_TARGETS_H_
#define IOM_TESTS_FUZZ_FUZZ_TARGETS_H_

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace iom::fuzz {

using Harness = int (*)(const uint8_t* data, size_t size);

int FuzzApiJson(const uint8_t* data, size_t size);
int FuzzTask(const uint8_t* data, size_t size);
int FuzzImage(const uint8_t* data, size_t size);
int FuzzRecognizer(const uint8_t* data, size_t size);
int FuzzBase64(const uint8_t* data, size_t size);
int FuzzMultipart(const uint8_t* data, size_t size);
int FuzzKeyView(const uint8_t* data, size_t size);
int FuzzTokens(const uint8_t* data, size_t size);

struct HarnessInfo {
  const char* name;  // also the corpus folder name
  Harness fn;
};

inline constexpr HarnessInfo kHarnesses[] = {
    {"api_json", &FuzzApiJson}, {"task", &FuzzTask},
    {"image", &FuzzImage},      {"recognizer", &FuzzRecognizer},
    {"base64", &FuzzBase64},    {"multipart", &FuzzMultipart},
    {"key_view", &FuzzKeyView}, {"tokens", &FuzzTokens},
};

}  // namespace iom::fuzz

// A property violation: report and abort, which libFuzzer records as a
// crash with the input that caused it.
#define IOM_FUZZ_CHECK(cond)                                              \
  do {                                                                    \
    if (!(cond)) {                                                        \
      std::fprintf(stderr, "%s:%d: fuzz property failed: %s\n", __FILE__, \
                   __LINE__, #cond);                                      \
      std::abort();                                                       \
    }                                                                     \
  } while (0)

// The libFuzzer entry point of a harness binary (one per binary).
#ifdef IOM_FUZZ_MAIN
#define IOM_FUZZ_ENTRY(fn)                                                  \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { \
    return ::iom::fuzz::fn(data, size);                                     \
  }
#else
#define IOM_FUZZ_ENTRY(fn)
#endif

#endif  // IOM_TESTS_FUZZ_FUZZ_TARGETS_H_
