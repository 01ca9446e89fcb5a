// Key-view blobs, read back from the database at every start (a damaged or
// foreign file must fail as kDataLoss, not crash the daemon). Random bytes
// rarely carry a valid CRC-32 trailer, so when the input's first byte is
// odd the harness writes the right checksum over the rest, letting the
// fuzzer reach the field checks and the matcher behind them. A blob that
// decodes is re-encoded (must decode to the same bytes) and then stored in,
// and matched against, a Recognizer.
#include <array>
#include <memory>
#include <string>

#include "server/recog/key_view.h"
#include "server/recog/recognizer.h"
#include "tests/fuzz/fuzz_targets.h"

namespace iom::fuzz {
namespace {

// CRC-32 (IEEE 802.3, reflected), the checksum the blob format names.
uint32_t Crc32(const std::string& data) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k)
        c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t crc = ~0u;
  for (unsigned char ch : data) crc = table[(crc ^ ch) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

recog::Recognizer& SharedRecognizer() {
  static recog::Recognizer* recognizer = [] {
    StatusOr<std::unique_ptr<recog::Recognizer>> made =
        recog::Recognizer::Create(recog::RecognizerConfig());
    IOM_FUZZ_CHECK(made.ok());
    return made->release();
  }();
  return *recognizer;
}

}  // namespace

int FuzzKeyView(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::string blob(reinterpret_cast<const char*>(data) + 1, size - 1);
  if ((data[0] & 1u) != 0 && blob.size() >= 4) {
    const uint32_t crc = Crc32(blob.substr(0, blob.size() - 4));
    for (int i = 0; i < 4; ++i) {
      blob[blob.size() - 4 + i] = static_cast<char>((crc >> (8 * i)) & 0xFFu);
    }
  }
  StatusOr<recog::KeyView> key = recog::DecodeKeyView(blob);
  if (!key.ok()) {
    IOM_FUZZ_CHECK(key.status().code() == StatusCode::kDataLoss ||
                   key.status().code() == StatusCode::kFailedPrecondition);
    return 0;
  }
  const std::string again = recog::EncodeKeyView(*key);
  IOM_FUZZ_CHECK(again == blob);
  // Stored under a fresh view id each time (as loading a database does);
  // the recognizer may refuse a key of another format, but must not crash
  // on it, nor when matching it against what it holds.
  static int64_t next_view = 1;
  recog::Recognizer& recognizer = SharedRecognizer();
  const int64_t view = next_view++;
  (void)recognizer.AddView(view % 7 + 1, view, *key);
  const recog::Recognition r = recognizer.Recognize(*key);
  IOM_FUZZ_CHECK(r.confidence >= 0 && r.confidence <= 1);
  (void)recognizer.IsNovelView(view % 7 + 1, *key);
  if (view % 64 == 0) {
    for (int64_t id = 1; id <= 7; ++id) recognizer.RemoveInstance(id);
  }
  return 0;
}

}  // namespace iom::fuzz

IOM_FUZZ_ENTRY(FuzzKeyView)
