// Internal: the compact views of a saved recognition index
// ("<path>.views", beside the DescriptorIndex files of index.h), so that a
// start with compact key views (view_cache.h) neither decodes the stored
// blobs nor refills the vote tables.
//
// Layout, version 1, native little-endian (a cache of this machine's
// store, never exchanged): "IOMS", u32 version, u64 tag (the store's
// key-view change sequence, as the .global file's), u64 n, n x (u64 view
// id, i64 instance id, u32 blob CRC), u64 m + m bytes of
// VoteIndex::Encode, u32 CRC-32 (zlib) of everything before it.
#ifndef IOM_SERVER_RECOG_VIEW_STATE_H_
#define IOM_SERVER_RECOG_VIEW_STATE_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "proto/status.h"

namespace iom::recog {

inline constexpr uint32_t kViewStateVersion = 1;

struct SavedView {
  uint64_t view_id = 0;
  int64_t instance_id = 0;
  uint32_t blob_crc = 0;
};

struct ViewState {
  uint64_t tag = 0;
  std::vector<SavedView> views;
  std::string votes;  // VoteIndex::Encode, empty without vote tables
};

std::string EncodeViewState(const ViewState& state);
// kDataLoss for a torn or corrupt file; kFailedPrecondition for another
// version.
StatusOr<ViewState> DecodeViewState(std::string_view bytes);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_VIEW_STATE_H_
