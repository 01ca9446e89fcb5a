// Versioned, checksummed binary encoding of KeyView (little-endian).
//
// Layout, version 1:
//   "IOMK" u16 version, u8 local_kind, u8 reserved (0), u32 width, u32 height,
//   u32 n + n f32 global, u32 n + n f32 embedding, u32 n + n bytes
//   embedder_id, u32 n + n × (f32 x, y, size, angle) keypoints,
//   n × DescriptorBytes(kind) descriptor bytes, optionally u8 'S', u8 n,
//   n bytes shape cue (absent in older blobs, which decode with no cue),
//   u32 CRC-32 of all before.
#include "server/recog/key_view.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>

#include "server/recog/checksum.h"

namespace iom::recog {
namespace {

constexpr std::string_view kMagic = "IOMK";
constexpr uint32_t kMaxGlobal = 4096;
constexpr uint32_t kMaxEmbedding = 16384;
constexpr uint32_t kMaxEmbedderId = 512;
constexpr uint32_t kMaxKeypoints = 50000;
constexpr uint32_t kMaxSide = 1 << 16;
constexpr uint8_t kShapeTag = 'S';

class Writer {
 public:
  void U8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U16(uint16_t v) {
    U8(v & 0xFF);
    U8(v >> 8);
  }
  void U32(uint32_t v) {
    U16(v & 0xFFFF);
    U16(v >> 16);
  }
  void F32(float v) { U32(std::bit_cast<uint32_t>(v)); }
  void Floats(const std::vector<float>& v) {
    U32(static_cast<uint32_t>(v.size()));
    for (float f : v) F32(f);
  }
  void Bytes(std::string_view b) { out_.append(b); }
  std::string& out() { return out_; }

 private:
  std::string out_;
};

// Bounds-checked reader; every failure is sticky and reported once.
class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  bool ok() const { return ok_; }
  size_t remaining() const { return in_.size() - pos_; }
  uint8_t U8() {
    if (!Need(1)) return 0;
    return static_cast<uint8_t>(in_[pos_++]);
  }
  // Operands are read in separate statements: the order of evaluation
  // inside one expression is unspecified.
  uint16_t U16() {
    const uint16_t lo = U8();
    return static_cast<uint16_t>(lo | (U8() << 8));
  }
  uint32_t U32() {
    const uint32_t lo = U16();
    return lo | (uint32_t{U16()} << 16);
  }
  float F32() { return std::bit_cast<float>(U32()); }
  std::string_view Bytes(size_t n) {
    if (!Need(n)) return {};
    std::string_view b = in_.substr(pos_, n);
    pos_ += n;
    return b;
  }
  // Reads a count-prefixed float array; false when over `cap`, short or
  // non-finite.
  bool Floats(uint32_t cap, std::vector<float>* v) {
    const uint32_t n = U32();
    if (!ok_ || n > cap || !Need(size_t{n} * 4)) return ok_ = false;
    v->resize(n);
    for (float& f : *v) {
      f = F32();
      if (!std::isfinite(f)) return ok_ = false;
    }
    return true;
  }

 private:
  bool Need(size_t n) {
    if (!ok_ || n > remaining()) ok_ = false;
    return ok_;
  }
  std::string_view in_;
  size_t pos_ = 0;
  bool ok_ = true;
};

Status Corrupt(const std::string& what) {
  return Status(StatusCode::kDataLoss, "key view blob: " + what);
}

bool ValidKind(uint8_t k) {
  return k <= static_cast<uint8_t>(LocalFeatureKind::kSift);
}

}  // namespace

uint32_t Crc32(std::string_view data) {
  // zlib's crc32 takes a uInt length: feed larger inputs in pieces.
  uLong crc = crc32(0L, Z_NULL, 0);
  while (!data.empty()) {
    const size_t n = std::min<size_t>(data.size(), 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data.data()),
                static_cast<uInt>(n));
    data.remove_prefix(n);
  }
  return static_cast<uint32_t>(crc);
}

std::string_view LocalFeatureKindName(LocalFeatureKind kind) {
  switch (kind) {
    case LocalFeatureKind::kOrb:
      return "orb";
    case LocalFeatureKind::kAkaze:
      return "akaze";
    case LocalFeatureKind::kSift:
      return "sift";
    case LocalFeatureKind::kNone:
      break;
  }
  return "none";
}

int DescriptorBytes(LocalFeatureKind kind) {
  switch (kind) {
    case LocalFeatureKind::kOrb:
      return 32;
    case LocalFeatureKind::kAkaze:
      return 61;
    case LocalFeatureKind::kSift:
      return 128;
    case LocalFeatureKind::kNone:
      break;
  }
  return 0;
}

std::string EncodeKeyView(const KeyView& key) {
  Writer w;
  w.Bytes(kMagic);
  w.U16(kKeyViewBlobVersion);
  w.U8(static_cast<uint8_t>(key.local_kind));
  w.U8(0);
  w.U32(static_cast<uint32_t>(key.width));
  w.U32(static_cast<uint32_t>(key.height));
  w.Floats(key.global);
  w.Floats(key.embedding);
  w.U32(static_cast<uint32_t>(key.embedder_id.size()));
  w.Bytes(key.embedder_id);
  w.U32(static_cast<uint32_t>(key.keypoints.size()));
  for (const Keypoint& k : key.keypoints) {
    w.F32(k.x);
    w.F32(k.y);
    w.F32(k.size);
    w.F32(k.angle);
  }
  w.Bytes(
      std::string_view(reinterpret_cast<const char*>(key.descriptors.data()),
                       key.descriptors.size()));
  if (!key.shape.empty() && key.shape.size() <= 255) {
    w.U8(kShapeTag);
    w.U8(static_cast<uint8_t>(key.shape.size()));
    w.Bytes(std::string_view(reinterpret_cast<const char*>(key.shape.data()),
                             key.shape.size()));
  }
  w.U32(Crc32(w.out()));
  return std::move(w.out());
}

uint32_t KeyViewBlobCrc(std::string_view blob) {
  if (blob.size() < 4) return 0;
  Reader r(blob.substr(blob.size() - 4));
  return r.U32();
}

StatusOr<KeyView> DecodeKeyView(std::string_view blob) {
  if (blob.size() < kMagic.size() + 2 + 4 || blob.substr(0, 4) != kMagic) {
    return Corrupt("bad magic or too short");
  }
  const std::string_view body = blob.substr(0, blob.size() - 4);
  Reader crc_reader(blob.substr(blob.size() - 4));
  Reader r(body);
  r.Bytes(kMagic.size());
  const uint16_t version = r.U16();
  if (version != kKeyViewBlobVersion) {
    return FailedPrecondition("key view blob version " +
                              std::to_string(version) + " (this build reads " +
                              std::to_string(kKeyViewBlobVersion) + ")");
  }
  if (crc_reader.U32() != Crc32(body)) return Corrupt("checksum mismatch");
  KeyView key;
  const uint8_t kind = r.U8();
  if (!ValidKind(kind) || r.U8() != 0) return Corrupt("bad feature kind");
  key.local_kind = static_cast<LocalFeatureKind>(kind);
  const uint32_t w = r.U32(), h = r.U32();
  if (w > kMaxSide || h > kMaxSide) return Corrupt("bad dimensions");
  key.width = static_cast<int>(w);
  key.height = static_cast<int>(h);
  if (!r.Floats(kMaxGlobal, &key.global)) return Corrupt("bad global");
  if (!r.Floats(kMaxEmbedding, &key.embedding)) return Corrupt("bad embedding");
  const uint32_t id_len = r.U32();
  if (id_len > kMaxEmbedderId) return Corrupt("bad embedder id");
  key.embedder_id = std::string(r.Bytes(id_len));
  const uint32_t n = r.U32();
  if (!r.ok() || n > kMaxKeypoints || r.remaining() / 16 < n) {
    return Corrupt("bad keypoint count");
  }
  key.keypoints.resize(n);
  for (Keypoint& k : key.keypoints) {
    k = {r.F32(), r.F32(), r.F32(), r.F32()};
    if (!std::isfinite(k.x) || !std::isfinite(k.y) || !std::isfinite(k.size) ||
        !std::isfinite(k.angle)) {
      return Corrupt("non-finite keypoint");
    }
  }
  const size_t desc_bytes = size_t{n} * DescriptorBytes(key.local_kind);
  const std::string_view d = r.Bytes(desc_bytes);
  if (!r.ok()) return Corrupt("bad descriptor block");
  key.descriptors.assign(d.begin(), d.end());
  if (r.remaining() > 0) {
    if (r.U8() != kShapeTag) return Corrupt("bad trailing section");
    const std::string_view shape = r.Bytes(r.U8());
    if (!r.ok() || shape.empty()) return Corrupt("bad shape cue");
    key.shape.assign(shape.begin(), shape.end());
  }
  if (r.remaining() != 0) return Corrupt("trailing bytes");
  return key;
}

}  // namespace iom::recog
