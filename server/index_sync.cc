#include "server/index_sync.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "server/recog/recognizer.h"
#include "server/store/store.h"

namespace iom::daemon {
namespace {

// Changes per read: bounded memory for a replica far behind.
constexpr int kPage = 500;

}  // namespace

IndexSync::IndexSync(store::Store* store, recog::Recognizer* recognizer,
                     int64_t from_seq, int poll_ms)
    : store_(store),
      recognizer_(recognizer),
      poll_ms_(std::max(poll_ms, 1)),
      applied_(from_seq),
      seen_(from_seq) {}

IndexSync::~IndexSync() { Stop(); }

void IndexSync::Start() {
  thread_ = std::thread([this] { Run(); });
}

void IndexSync::Stop() {
  stopping_ = true;
  if (thread_.joinable()) thread_.join();
}

// Written views and tombstones merged in seq order, so a view deleted
// after it was written ends deleted, one written again after a delete
// ends present.
void IndexSync::Apply(const store::KeyViewChanges& changes) {
  size_t w = 0, d = 0;
  while (w < changes.written.size() || d < changes.deleted.size()) {
    const bool written = d == changes.deleted.size() ||
                         (w < changes.written.size() &&
                          changes.written[w].seq < changes.deleted[d].seq);
    if (written) {
      const store::WrittenKeyView& v = changes.written[w++];
      StatusOr<recog::KeyView> key = recog::DecodeKeyView(v.descriptor);
      Status added =
          key.ok() ? recognizer_->AddView(v.instance_id, v.key_view_id, *key)
                   : key.status();
      if (!added.ok()) {
        spdlog::warn("index sync: view={} instance={} not applied=\"{}\"",
                     v.key_view_id, v.instance_id, added.ToString());
      }
      continue;
    }
    const store::DeletedKeyView& g = changes.deleted[d++];
    if (g.key_view_id == 0) {
      recognizer_->RemoveInstance(g.instance_id);
    } else {
      recognizer_->RemoveView(g.key_view_id);
    }
  }
}

Status IndexSync::CatchUp() {
  for (;;) {
    store::KeyViewChanges changes;
    const int64_t after = applied_.load();
    IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(changes, txn.KeyViewChangesSince(after, kPage));
      return Status::Ok();
    }));
    Apply(changes);
    applied_ = std::max(after, changes.reached);
    seen_ = std::max(seen_.load(), changes.reached);
    if (!changes.written.empty() || !changes.deleted.empty()) {
      spdlog::debug("index sync: applied written={} deleted={} seq={}",
                    changes.written.size(), changes.deleted.size(),
                    changes.reached);
    }
    if (!changes.more || stopping_) return Status::Ok();
  }
}

void IndexSync::Run() {
  // Short waits so Stop is prompt; the store is read when a change is
  // signalled, and at the latest every poll_ms.
  const auto wait = std::chrono::milliseconds(std::min(poll_ms_, 250));
  auto next_poll = std::chrono::steady_clock::now();
  bool warned = false;
  while (!stopping_) {
    StatusOr<bool> changed = store_->WaitForChange(applied_.load(), wait);
    const auto now = std::chrono::steady_clock::now();
    if (changed.ok() && !*changed && now < next_poll) continue;
    next_poll = now + std::chrono::milliseconds(poll_ms_);
    Status caught = CatchUp();
    if (!caught.ok() && !warned) {
      spdlog::warn("index sync: catch-up failed=\"{}\" (retrying)",
                   caught.ToString());
    }
    warned = !caught.ok();
  }
}

}  // namespace iom::daemon
