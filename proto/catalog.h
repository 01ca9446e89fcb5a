// The task catalog: the built-in tasks (schema/tasks/*.json, embedded in the
// binary at build time) and loading further task files from a directory.
#ifndef IOM_PROTO_CATALOG_H_
#define IOM_PROTO_CATALOG_H_

#include <string>
#include <vector>

#include "proto/status.h"
#include "proto/task.h"

namespace iom {

// The tasks shipped with IOM, parsed and validated; sorted by name.
// A broken built-in file is a build defect, reported as kInternal.
StatusOr<std::vector<Task>> BuiltinTasks();

// Every *.json file in `dir`, parsed; the first invalid file fails the whole
// load with its file name in the message.
StatusOr<std::vector<Task>> LoadTaskDir(const std::string& dir);

}  // namespace iom

#endif  // IOM_PROTO_CATALOG_H_
