// Looking a task up by name in a loaded catalog.
#ifndef IOM_PROTO_CATALOG_LOOKUP_H_
#define IOM_PROTO_CATALOG_LOOKUP_H_

#include <string_view>
#include <vector>

#include "proto/catalog.h"

namespace iom {

// The built-in task `name`; kNotFound if the catalog has none.
StatusOr<Task> BuiltinTask(std::string_view name);

}  // namespace iom

#endif  // IOM_PROTO_CATALOG_LOOKUP_H_
