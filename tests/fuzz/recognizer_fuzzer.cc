// A whole Recognizer::Prepare, as recall and encounters run it on the
// first frame: gate, decode, QR detection, global descriptor and local
// features, key-view JPEG. Then the key is matched against one stored view.
#include <memory>
#include <string_view>

#include "server/recog/recognizer.h"
#include "tests/fuzz/fuzz_targets.h"

namespace iom::fuzz {
namespace {

recog::Recognizer& SharedRecognizer() {
  static recog::Recognizer* recognizer = [] {
    recog::RecognizerConfig config;
    // The daemon's caps would let the fuzzer spend seconds on one 8k
    // frame; the code paths are the same at a smaller size.
    config.limits.max_width = 1024;
    config.limits.max_height = 1024;
    config.limits.max_pixels = 1024 * 768;
    StatusOr<std::unique_ptr<recog::Recognizer>> made =
        recog::Recognizer::Create(config);
    IOM_FUZZ_CHECK(made.ok());
    return made->release();
  }();
  return *recognizer;
}

}  // namespace

int FuzzRecognizer(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  recog::Recognizer& recognizer = SharedRecognizer();
  StatusOr<recog::PreparedImage> prepared = recognizer.Prepare(bytes);
  if (!prepared.ok()) return 0;
  // The first accepted frame becomes the stored view the others match.
  static bool stored = false;
  if (!stored) {
    IOM_FUZZ_CHECK(recognizer.AddView(1, 1, prepared->key).ok());
    stored = true;
  }
  const recog::Recognition r = recognizer.Recognize(prepared->key);
  IOM_FUZZ_CHECK(r.confidence >= 0 && r.confidence <= 1);
  (void)recognizer.IsNovelView(1, prepared->key);
  return 0;
}

}  // namespace iom::fuzz

IOM_FUZZ_ENTRY(FuzzRecognizer)
