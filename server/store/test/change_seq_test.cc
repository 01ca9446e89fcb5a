// The key-view change sequence (migration 0004): every change to instances
// or key views bumps it, a cascading delete included; it never goes down and
// survives reopening the store.
#include <gtest/gtest.h>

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

IOM_INSTANTIATE_FOR_ALL_BACKENDS(KeyViewChangeSeqTest);

}  // namespace
}  // namespace iom::store
