#include "server/recog/index_codec.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "server/recog/checksum.h"

namespace iom::recog {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the index file is written in native little-endian order");

constexpr std::string_view kMagic = "IOMI";
constexpr uint32_t kMaxName = 4096;

template <typename T>
void Put(std::string* out, const T& v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

template <typename T>
void PutArray(std::string* out, const std::vector<T>& v) {
  Put<uint64_t>(out, v.size());
  if (v.empty()) return;
  out->append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  bool ok() const { return ok_; }
  size_t remaining() const { return in_.size() - pos_; }
  template <typename T>
  T Get() {
    T v{};
    if (Need(sizeof(T))) {
      std::memcpy(&v, in_.data() + pos_, sizeof(T));
      pos_ += sizeof(T);
    }
    return v;
  }
  template <typename T>
  bool GetArray(std::vector<T>* v) {
    const uint64_t n = Get<uint64_t>();
    if (!ok_ || n > remaining() / sizeof(T)) return ok_ = false;
    v->resize(n);
    if (n == 0) return true;  // memcpy wants non-null pointers
    std::memcpy(v->data(), in_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return true;
  }
  std::string_view Bytes(size_t n) {
    if (!Need(n)) return {};
    std::string_view b = in_.substr(pos_, n);
    pos_ += n;
    return b;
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
  return Status(StatusCode::kDataLoss, "index file: " + what);
}

}  // namespace

std::string EncodeIndexMeta(const IndexMeta& meta) {
  std::string out(kMagic);
  Put<uint32_t>(&out, kIndexFileVersion);
  Put<uint32_t>(&out, meta.dim);
  Put<uint64_t>(&out, meta.tag);
  PutArray(&out, meta.labels);
  PutArray(&out, meta.vectors);
  Put<uint32_t>(&out, static_cast<uint32_t>(meta.graph_file.size()));
  out.append(meta.graph_file);
  Put<uint64_t>(&out, meta.graph_size);
  Put<uint32_t>(&out, meta.graph_crc);
  Put<uint32_t>(&out, Crc32(out));
  return out;
}

StatusOr<IndexMeta> DecodeIndexMeta(std::string_view bytes) {
  if (bytes.size() < kMagic.size() + 8 || bytes.substr(0, 4) != kMagic) {
    return Corrupt("bad magic or too short");
  }
  const std::string_view body = bytes.substr(0, bytes.size() - 4);
  Reader r(body);
  r.Bytes(kMagic.size());
  const uint32_t version = r.Get<uint32_t>();
  if (version != kIndexFileVersion) {
    return FailedPrecondition("index file version " + std::to_string(version) +
                              " (this build reads " +
                              std::to_string(kIndexFileVersion) + ")");
  }
  uint32_t crc = 0;
  std::memcpy(&crc, bytes.data() + body.size(), 4);
  if (crc != Crc32(body)) return Corrupt("checksum mismatch (torn write?)");
  IndexMeta meta;
  meta.dim = r.Get<uint32_t>();
  meta.tag = r.Get<uint64_t>();
  if (!r.GetArray(&meta.labels) || !r.GetArray(&meta.vectors)) {
    return Corrupt("bad label or vector block");
  }
  const uint32_t name_len = r.Get<uint32_t>();
  if (!r.ok() || name_len > kMaxName) return Corrupt("bad graph file name");
  meta.graph_file = std::string(r.Bytes(name_len));
  meta.graph_size = r.Get<uint64_t>();
  meta.graph_crc = r.Get<uint32_t>();
  if (!r.ok() || r.remaining() != 0) return Corrupt("bad trailer");
  if (meta.graph_file.empty() &&
      meta.vectors.size() != meta.labels.size() * size_t{meta.dim}) {
    return Corrupt("vector count does not match labels × dim");
  }
  if (meta.graph_file.find('/') != std::string::npos) {
    return Corrupt("graph file name has a directory");
  }
  for (float f : meta.vectors) {
    if (!std::isfinite(f)) return Corrupt("non-finite vector value");
  }
  return meta;
}

}  // namespace iom::recog
