#include "server/recog/view_state.h"

#include <cstring>

#include "server/recog/checksum.h"

namespace iom::recog {
namespace {

constexpr std::string_view kMagic = "IOMS";
constexpr size_t kViewBytes = 8 + 8 + 4;

template <typename T>
void Put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(v));
}

template <typename T>
T Get(std::string_view b, size_t* pos) {
  T v;
  std::memcpy(&v, b.data() + *pos, sizeof(v));
  *pos += sizeof(v);
  return v;
}

Status Corrupt(const std::string& what) {
  return Status(StatusCode::kDataLoss, "saved index views: " + what);
}

}  // namespace

std::string EncodeViewState(const ViewState& state) {
  std::string out(kMagic);
  out.reserve(32 + state.views.size() * kViewBytes + state.votes.size());
  Put<uint32_t>(&out, kViewStateVersion);
  Put<uint64_t>(&out, state.tag);
  Put<uint64_t>(&out, state.views.size());
  for (const SavedView& v : state.views) {
    Put<uint64_t>(&out, v.view_id);
    Put<int64_t>(&out, v.instance_id);
    Put<uint32_t>(&out, v.blob_crc);
  }
  Put<uint64_t>(&out, state.votes.size());
  out.append(state.votes);
  Put<uint32_t>(&out, Crc32(out));
  return out;
}

StatusOr<ViewState> DecodeViewState(std::string_view b) {
  // magic, version, tag, n, m, CRC
  constexpr size_t kFixed = 4 + 4 + 8 + 8 + 8 + 4;
  if (b.size() < kFixed || b.substr(0, 4) != kMagic) {
    return Corrupt("bad magic or too short");
  }
  size_t pos = 4;
  const uint32_t version = Get<uint32_t>(b, &pos);
  if (version != kViewStateVersion) {
    return FailedPrecondition("saved index views: version " +
                              std::to_string(version));
  }
  const std::string_view body = b.substr(0, b.size() - 4);
  size_t crc_pos = b.size() - 4;
  if (Get<uint32_t>(b, &crc_pos) != Crc32(body)) {
    return Corrupt("checksum mismatch");
  }
  ViewState state;
  state.tag = Get<uint64_t>(b, &pos);
  const uint64_t n = Get<uint64_t>(b, &pos);
  if (n > (body.size() - pos) / kViewBytes) return Corrupt("bad view count");
  state.views.resize(n);
  for (SavedView& v : state.views) {
    v.view_id = Get<uint64_t>(b, &pos);
    v.instance_id = Get<int64_t>(b, &pos);
    v.blob_crc = Get<uint32_t>(b, &pos);
  }
  if (body.size() - pos < 8) return Corrupt("short");
  const uint64_t m = Get<uint64_t>(b, &pos);
  if (m != body.size() - pos) return Corrupt("bad vote table size");
  state.votes = std::string(body.substr(pos));
  return state;
}

}  // namespace iom::recog
