// Internal: the meta file of a saved DescriptorIndex (index.h).
//
// Layout, version 1, native little-endian (the file is a cache of the store
// on this machine, never exchanged): "IOMI", u32 version, u32 dim, u64 tag
// (the store's key-view change sequence at the save), u64 n, n × u64
// labels, u64 m + m f32 vectors (the dense matrix, exact mode only), u32
// len + graph file name ("" in exact mode), u64 graph size, u32 graph
// CRC-32, then u32 CRC-32 (zlib) of everything before it.
#ifndef IOM_SERVER_RECOG_INDEX_CODEC_H_
#define IOM_SERVER_RECOG_INDEX_CODEC_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "proto/status.h"

namespace iom::recog {

inline constexpr uint32_t kIndexFileVersion = 1;

struct IndexMeta {
  uint32_t dim = 0;
  uint64_t tag = 0;
  std::vector<uint64_t> labels;
  std::vector<float> vectors;  // labels.size() × dim, or empty with a graph
  std::string graph_file;      // name in the meta file's directory
  uint64_t graph_size = 0;
  uint32_t graph_crc = 0;
};

std::string EncodeIndexMeta(const IndexMeta& meta);
// kDataLoss for a torn or corrupt file (short, bad magic, CRC, counts);
// kFailedPrecondition for another version.
StatusOr<IndexMeta> DecodeIndexMeta(std::string_view bytes);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_INDEX_CODEC_H_
