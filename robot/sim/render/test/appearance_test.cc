#include "robot/sim/render/appearance.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace iom::sim {
namespace {

bool SameColor(const Color& a, const Color& b) {
  return cv::norm(a - b) == 0.0;
}

TEST(AppearanceTest, CatalogListsTheTenTasks) {
  const auto tasks = CatalogTasks();
  ASSERT_EQ(tasks.size(), 10u);
  EXPECT_EQ(tasks[0], "microwave");
  EXPECT_EQ(tasks[9], "safe");
  for (std::string_view t : tasks)
    EXPECT_NE(TaskKindFromName(t), TaskKind::kGeneric) << t;
  EXPECT_EQ(TaskKindFromName("pressure-cooker"), TaskKind::kPressureCooker);
  EXPECT_EQ(TaskKindFromName("toaster"), TaskKind::kGeneric);
}

TEST(AppearanceTest, SameSeedSameAppearance) {
  for (std::string_view task : CatalogTasks()) {
    const Appearance a = RandomAppearance(task, 42);
    const Appearance b = RandomAppearance(task, 42);
    EXPECT_EQ(a.label.brand, b.label.brand);
    EXPECT_EQ(a.label.model, b.label.model);
    EXPECT_EQ(a.aspect, b.aspect);
    EXPECT_EQ(a.body_variant, b.body_variant);
    EXPECT_EQ(a.detail_seed, b.detail_seed);
    EXPECT_TRUE(SameColor(a.body, b.body));
    EXPECT_TRUE(SameColor(a.accent, b.accent));
  }
}

TEST(AppearanceTest, TaskSaltsTheSeed) {
  const Appearance door = RandomAppearance("door", 7);
  const Appearance safe = RandomAppearance("safe", 7);
  EXPECT_NE(door.label.brand + door.label.model,
            safe.label.brand + safe.label.model);
  EXPECT_EQ(door.kind, TaskKind::kDoor);
  EXPECT_EQ(safe.task, "safe");
}

TEST(AppearanceTest, RandomInstancesAreSpread) {
  std::set<std::string> names;
  std::set<int> variants;
  int similar_bodies = 0;
  Color previous;
  constexpr int kCount = 60;
  for (int i = 0; i < kCount; ++i) {
    const Appearance a =
        RandomAppearance("microwave", static_cast<uint64_t>(i));
    names.insert(a.label.brand + "/" + a.label.model);
    variants.insert(a.body_variant);
    if (i > 0 && cv::norm(a.body - previous) < 20) ++similar_bodies;
    previous = a.body;
    EXPECT_TRUE(a.marks.empty());
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(kCount));
  EXPECT_EQ(variants.size(), 4u);
  EXPECT_LT(similar_bodies, kCount / 5);
}

TEST(AppearanceTest, LookAlikeIsTheSameModelWithMarks) {
  const Appearance base = RandomAppearance("bottle", 3);
  const Appearance twin = LookAlike(base, 99);
  EXPECT_EQ(twin.kind, base.kind);
  EXPECT_EQ(twin.label.brand, base.label.brand);
  EXPECT_EQ(twin.label.model, base.label.model);
  EXPECT_EQ(twin.body_variant, base.body_variant);
  EXPECT_EQ(twin.cap, base.cap);
  EXPECT_NEAR(twin.aspect, base.aspect, 0.01 * base.aspect);
  EXPECT_LE(cv::norm(twin.body - base.body), 8.0);
  EXPECT_FALSE(twin.marks.empty());
  // Deterministic, and a different seed gives a different twin.
  const Appearance again = LookAlike(base, 99);
  ASSERT_EQ(again.marks.size(), twin.marks.size());
  EXPECT_EQ(again.marks[0].pos, twin.marks[0].pos);
  EXPECT_NE(LookAlike(base, 100).marks[0].pos, twin.marks[0].pos);
}

}  // namespace
}  // namespace iom::sim
