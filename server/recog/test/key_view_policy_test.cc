// Key views over the whole encounter: DecideKeyView adds views that add
// information, skips near duplicates, and at max_views_per_instance
// replaces the most redundant one (never the first) or skips.
#include <gtest/gtest.h>

#include "server/recog/key_view_policy.h"
#include "server/recog/recognizer.h"
#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

using Action = KeyViewDecision::Action;

StoredViewSimilarity View(int64_t id, double to_new, double nearest,
                          double mean) {
  return {.view_id = id,
          .to_new = to_new,
          .nearest_sibling = nearest,
          .mean_sibling = mean};
}

TEST(ChooseKeyViewTest, AddsUnderTheCapAndSkipsDuplicates) {
  EXPECT_EQ(ChooseKeyView({}, 3, 0.99).action, Action::kAdd);
  EXPECT_EQ(ChooseKeyView({View(1, 0.5, 0, 0)}, 3, 0.99).action, Action::kAdd);
  EXPECT_EQ(ChooseKeyView({View(1, 0.995, 0, 0)}, 3, 0.99).action,
            Action::kSkip);
}

TEST(ChooseKeyViewTest, AtTheCapTheMostRedundantGoes) {
  // Views 2 and 3 nearly the same viewpoint; the new view is unlike all.
  const std::vector<StoredViewSimilarity> views = {
      View(1, 0.1, 0.6, 0.5), View(2, 0.1, 0.98, 0.7),
      View(3, 0.2, 0.98, 0.8)};
  const KeyViewDecision d = ChooseKeyView(views, 3, 0.99);
  EXPECT_EQ(d.action, Action::kReplace);
  EXPECT_EQ(d.replace_view_id, 3);  // tie on nearest: the more central one
  EXPECT_FALSE(d.reason.empty());
}

TEST(ChooseKeyViewTest, AtTheCapAMoreRedundantNewViewIsSkipped) {
  const std::vector<StoredViewSimilarity> views = {
      View(1, 0.9, 0.3, 0.2), View(2, 0.1, 0.3, 0.2), View(3, 0.1, 0.2, 0.2)};
  EXPECT_EQ(ChooseKeyView(views, 3, 0.99).action, Action::kSkip);
}

TEST(ChooseKeyViewTest, TheFirstViewIsNeverReplaced) {
  const std::vector<StoredViewSimilarity> views = {View(7, 0.1, 0.97, 0.9),
                                                   View(9, 0.1, 0.5, 0.5)};
  const KeyViewDecision d = ChooseKeyView(views, 2, 0.99);
  EXPECT_EQ(d.action, Action::kReplace);
  EXPECT_EQ(d.replace_view_id, 9);
}

KeyView Key(const Recognizer& rec, const std::string& name) {
  PrepareOptions o;
  o.key_view_jpeg = false;
  auto p = rec.Prepare(testing::CoilBytes(name), o);
  EXPECT_TRUE(p.ok()) << name;
  return p.ok() ? p->key : KeyView{};
}

TEST(DecideKeyViewTest, AddSkipReplaceOnRealViews) {
  RecognizerConfig c;
  c.max_views_per_instance = 3;
  auto rec = std::move(Recognizer::Create(c)).value();
  const KeyView front = Key(*rec, "obj5__0");
  ASSERT_TRUE(rec->AddView(5, 1, front).ok());
  auto d = rec->DecideKeyView(5, front);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->action, Action::kSkip) << d->reason;  // the same frame
  d = rec->DecideKeyView(5, Key(*rec, "obj5__30"));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->action, Action::kAdd) << d->reason;
  ASSERT_TRUE(rec->AddView(5, 2, Key(*rec, "obj5__30")).ok());
  // Unlike both views so far (stands in for the object's back).
  d = rec->DecideKeyView(5, Key(*rec, "obj1__0"));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->action, Action::kAdd) << d->reason;
  ASSERT_TRUE(rec->AddView(5, 3, Key(*rec, "obj1__0")).ok());
  // At the cap: views 1 and 2 are near each other; 1 is the first, so a
  // new unlike view replaces 2.
  d = rec->DecideKeyView(5, Key(*rec, "obj7__0"));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->action, Action::kReplace) << d->reason;
  EXPECT_EQ(d->replace_view_id, 2) << d->reason;
  rec->RemoveView(2);
  EXPECT_EQ(rec->view_count(), 2u);
  // A key of another format is refused.
  KeyView other = front;
  other.global.resize(3);
  EXPECT_EQ(rec->DecideKeyView(5, other).status().code(),
            StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace iom::recog
