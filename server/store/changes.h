// The backend-independent half of ReadTxn::KeyViewChangesSince (txn.h):
// each backend fetches up to `limit` written views and up to `limit`
// tombstones above `after`, oldest first, and MergeKeyViewChanges keeps
// the oldest `limit` of the two and says how far they reach.
//
// Thread-safety: a pure function.
#ifndef IOM_SERVER_STORE_CHANGES_H_
#define IOM_SERVER_STORE_CHANGES_H_

#include <cstdint>
#include <vector>

#include "server/store/txn.h"

namespace iom::store::internal {

// `written` and `deleted` sorted by seq, each at most `limit` long;
// `current` the store's change seq on the same snapshot.
KeyViewChanges MergeKeyViewChanges(std::vector<WrittenKeyView> written,
                                   std::vector<DeletedKeyView> deleted,
                                   int limit, int64_t current);

}  // namespace iom::store::internal

#endif  // IOM_SERVER_STORE_CHANGES_H_
