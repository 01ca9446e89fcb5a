// Files of the saved recognition index (server/recog/index.h): written so
// that a crash leaves the old file or the new one, never a torn one, and
// read back with their CRC-32 (zlib).
//
// Thread-safety: free functions; concurrent writers of one path race (the
// last rename wins), which the daemon avoids by saving from one thread.
#ifndef IOM_SERVER_RECOG_INDEX_FILE_H_
#define IOM_SERVER_RECOG_INDEX_FILE_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "proto/status.h"

namespace iom::recog::index_file {

// Writes `bytes` to `path`: a temporary file in the same directory, fsync,
// rename over `path`, fsync of the directory.
Status WriteAtomic(const std::string& path, std::string_view bytes);
// Makes the finished file `from` durable and renames it to `to` (same
// directory), then fsyncs the directory.
Status Commit(const std::string& from, const std::string& to);
// The whole file; kNotFound when it does not exist.
StatusOr<std::string> ReadAll(const std::string& path);

struct FileSum {
  uint64_t size = 0;
  uint32_t crc = 0;
};
// Size and CRC-32 of a file, read in chunks; kNotFound when missing.
StatusOr<FileSum> Checksum(const std::string& path);

// Removes the files in the directory of `meta_path` whose names start with
// its file name plus "." and are not `keep` (a file name): graph files of
// older saves and temporaries of interrupted ones.
void RemoveSiblings(const std::string& meta_path, const std::string& keep);

}  // namespace iom::recog::index_file

#endif  // IOM_SERVER_RECOG_INDEX_FILE_H_
