// Small file helpers for the robot's on-disk state (the encounter spool, the
// task model cache): whole-file reads, and writes that survive a crash or a
// power cut at any point (temp file + fsync + rename + fsync of the
// directory), so a reader sees either the old file or the complete new one.
//
// Thread-safety: the functions are reentrant; concurrent writers of the same
// path each leave a complete file (the last rename wins).
#ifndef IOM_ROBOT_DURABLE_FILE_H_
#define IOM_ROBOT_DURABLE_FILE_H_

#include <string>

#include "proto/status.h"

namespace iom::robot {

// Creates `dir` and its parents if missing.
Status EnsureDirectory(const std::string& dir);

// Writes `bytes` to `path` durably (mode 0600: the spool holds camera frames
// and the cache what the daemon answered). The temp file is `.tmp-*` in the
// same directory; a crash can leave one behind, which readers ignore.
Status WriteFileDurably(const std::string& path, const std::string& bytes);

// Removes `path` and makes the removal durable; a missing file is fine.
Status RemoveFileDurably(const std::string& path);

// Renames `from` to `to` (same file system) durably.
Status RenameDurably(const std::string& from, const std::string& to);

// The whole file; kNotFound if it does not exist.
StatusOr<std::string> ReadWholeFile(const std::string& path);

}  // namespace iom::robot

#endif  // IOM_ROBOT_DURABLE_FILE_H_
