#include "server/store/changes.h"

#include <thread>
#include <utility>

#include "server/store/store.h"

namespace iom::store::internal {

// Every change up to the last one kept is in the two lists: a full list
// holds all of its kind up to its own last seq, and the oldest `limit` of
// the union end at or before that.
KeyViewChanges MergeKeyViewChanges(std::vector<WrittenKeyView> written,
                                   std::vector<DeletedKeyView> deleted,
                                   int limit, int64_t current) {
  const size_t cap = static_cast<size_t>(limit);
  const bool full = written.size() >= cap || deleted.size() >= cap;
  KeyViewChanges out;
  size_t w = 0, d = 0;
  int64_t last = 0;
  while (w + d < cap && (w < written.size() || d < deleted.size())) {
    const bool take_written =
        d == deleted.size() ||
        (w < written.size() && written[w].seq < deleted[d].seq);
    last = take_written ? written[w++].seq : deleted[d++].seq;
  }
  out.more = full;
  out.reached = full ? last : current;
  written.resize(w);
  deleted.resize(d);
  out.written = std::move(written);
  out.deleted = std::move(deleted);
  return out;
}

}  // namespace iom::store::internal

namespace iom::store {

StatusOr<bool> Store::WaitForChange(int64_t after_seq,
                                    std::chrono::milliseconds timeout) {
  int64_t seq = 0;
  IOM_RETURN_IF_ERROR(Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(seq, txn.KeyViewChangeSeq());
    return Status::Ok();
  }));
  if (seq > after_seq) return true;
  std::this_thread::sleep_for(timeout);
  return false;
}

}  // namespace iom::store
