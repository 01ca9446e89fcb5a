// The key-view change sequence (migration 0004): every change to instances
// or key views bumps it, a cascading delete included; it never goes down and
// survives reopening the store.
#include <gtest/gtest.h>

#include <chrono>

#include "server/store/store.h"
#include "server/store/test/backends.h"
#include "server/store/test/test_util.h"

namespace iom::store {
namespace {

using KeyViewChangeSeqTest = testing::BackendTest;

int64_t Seq(Store& store) {
  int64_t seq = -1;
  EXPECT_OK(store.Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(seq, txn.KeyViewChangeSeq());
    return Status::Ok();
  }));
  return seq;
}

TEST_P(KeyViewChangeSeqTest, GrowsWithEveryChangeAndPersists) {
  int64_t last = 0;
  {
    Store* store = store_.get();
    last = Seq(*store);
    EXPECT_EQ(last, 0);
    int64_t instance = 0, view = 0;
    auto step = [&](const std::function<Status(WriteTxn&)>& change) {
      ASSERT_OK(store->Write(change));
      const int64_t now = Seq(*store);
      EXPECT_GT(now, last);
      last = now;
    };
    step([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(instance, txn.CreateInstance(std::nullopt));
      return Status::Ok();
    });
    step([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(view, txn.AddKeyView(instance, "d1", "", 1));
      return txn.AddKeyView(instance, "d2", "", 1).status();
    });
    step([&](WriteTxn& txn) {
      return txn.ReplaceKeyView(view, "d3", "", 2, 0);
    });
    step([&](WriteTxn& txn) { return txn.DeleteKeyView(view); });
    const int64_t before_cascade = last;
    step([&](WriteTxn& txn) { return txn.DeleteInstance(instance); });
    // The instance and its remaining view: two changes.
    EXPECT_EQ(last, before_cascade + 2);
    // A change that does not touch instances or key views leaves it.
    ASSERT_OK(store->Write(
        [](WriteTxn& txn) { return txn.UpsertTask("t", R"({"v":1})"); }));
    EXPECT_EQ(Seq(*store), last);
  }
  ASSERT_OK(Reopen());
  EXPECT_EQ(Seq(*store_), last);
}

KeyViewChanges Changes(Store& store, int64_t after, int limit) {
  KeyViewChanges changes;
  EXPECT_OK(store.Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(changes, txn.KeyViewChangesSince(after, limit));
    return Status::Ok();
  }));
  return changes;
}

// Per-row change information (migration 0005 / pg 0002): what a replica
// reads to follow the others' writes.
TEST_P(KeyViewChangeSeqTest, ChangesSinceNameWrittenAndDeletedViews) {
  int64_t a = 0, b = 0, v1 = 0, v2 = 0, v3 = 0;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(a, txn.CreateInstance(std::nullopt));
    IOM_ASSIGN_OR_RETURN(b, txn.CreateInstance(std::nullopt));
    IOM_ASSIGN_OR_RETURN(v1, txn.AddKeyView(a, "d1", "", std::nullopt));
    IOM_ASSIGN_OR_RETURN(v2, txn.AddKeyView(a, "d2", "", std::nullopt));
    IOM_ASSIGN_OR_RETURN(v3, txn.AddKeyView(b, "d3", "", std::nullopt));
    return Status::Ok();
  }));
  const int64_t after_adds = Seq(*store_);
  KeyViewChanges all = Changes(*store_, 0, 100);
  ASSERT_EQ(all.written.size(), 3u);
  EXPECT_TRUE(all.deleted.empty());
  EXPECT_FALSE(all.more);
  EXPECT_EQ(all.reached, after_adds);
  EXPECT_EQ(all.written[0].key_view_id, v1);
  EXPECT_EQ(all.written[0].instance_id, a);
  EXPECT_EQ(all.written[0].descriptor, "d1");
  EXPECT_EQ(all.written[2].key_view_id, v3);
  EXPECT_LT(all.written[0].seq, all.written[1].seq);
  EXPECT_LE(all.written[2].seq, after_adds);

  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.ReplaceKeyView(v1, "d1b", "", std::nullopt, 0));
    IOM_RETURN_IF_ERROR(txn.DeleteKeyView(v2));
    return txn.DeleteInstance(b);  // with v3
  }));
  KeyViewChanges since = Changes(*store_, after_adds, 100);
  ASSERT_EQ(since.written.size(), 1u);
  EXPECT_EQ(since.written[0].key_view_id, v1);
  EXPECT_EQ(since.written[0].descriptor, "d1b");
  EXPECT_GT(since.written[0].seq, after_adds);
  ASSERT_EQ(since.deleted.size(), 3u);
  EXPECT_EQ(since.deleted[0].key_view_id, v2);
  EXPECT_EQ(since.deleted[0].instance_id, a);
  bool instance_gone = false, v3_gone = false;
  for (const DeletedKeyView& d : since.deleted) {
    EXPECT_GT(d.seq, since.written[0].seq);
    instance_gone |= d.key_view_id == 0 && d.instance_id == b;
    v3_gone |= d.key_view_id == v3 && d.instance_id == b;
  }
  EXPECT_TRUE(instance_gone);
  EXPECT_TRUE(v3_gone);
  EXPECT_EQ(since.reached, Seq(*store_));
  EXPECT_TRUE(Changes(*store_, since.reached, 100).written.empty());
  EXPECT_TRUE(Changes(*store_, since.reached, 100).deleted.empty());

  // Bounded: pages of two reach the same end, nothing lost or repeated.
  int64_t at = after_adds;
  size_t written = 0, deleted = 0, pages = 0;
  for (;;) {
    KeyViewChanges page = Changes(*store_, at, 2);
    EXPECT_LE(page.written.size() + page.deleted.size(), 2u);
    written += page.written.size();
    deleted += page.deleted.size();
    EXPECT_GE(page.reached, at);
    at = page.reached;
    if (!page.more || ++pages > 10) break;
  }
  EXPECT_EQ(written, 1u);
  EXPECT_EQ(deleted, 3u);
  EXPECT_EQ(at, since.reached);

  // Survives reopening; a bad limit is refused.
  ASSERT_OK(Reopen());
  EXPECT_EQ(Changes(*store_, after_adds, 100).deleted.size(), 3u);
  EXPECT_EQ(store_
                ->Read([](ReadTxn& txn) {
                  return txn.KeyViewChangesSince(0, 0).status();
                })
                .code(),
            StatusCode::kInvalidArgument);
}

// A change after the given seq ends the wait with true (SQLite: the
// counter; PostgreSQL: the notification, on a listener already open);
// without one the wait ends false at its timeout.
TEST_P(KeyViewChangeSeqTest, WaitForChangeSeesAChange) {
  const auto wait = std::chrono::milliseconds(100);
  auto wait_until = [&](int64_t after, bool want) {
    for (int i = 0; i < 20; ++i) {
      StatusOr<bool> changed = store_->WaitForChange(after, wait);
      EXPECT_TRUE(changed.ok()) << changed.status().ToString();
      if (changed.ok() && *changed == want) return true;
    }
    return false;
  };
  const int64_t seq = Seq(*store_);
  EXPECT_TRUE(wait_until(seq, false));  // quiet (and the listener open)
  ASSERT_OK(store_->Write(
      [](WriteTxn& txn) { return txn.CreateInstance(std::nullopt).status(); }));
  EXPECT_TRUE(wait_until(seq, true));
  EXPECT_TRUE(wait_until(Seq(*store_), false));
}

IOM_INSTANTIATE_FOR_ALL_BACKENDS(KeyViewChangeSeqTest);

}  // namespace
}  // namespace iom::store
