#include "robot/sim/render/render.h"

#include <gtest/gtest.h>

#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <vector>

namespace iom::sim {
namespace {

double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const cv::Scalar m = cv::mean(diff);
  return (m[0] + m[1] + m[2]) / 3.0;
}

bool Identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() &&
         MeanAbsDiff(a, b) == 0.0;
}

cv::Mat Canonical(const Appearance& a, const RenderState& s = {}) {
  return Render(a, ViewConditions{}, s);
}

std::vector<std::string> AllTasks() {
  std::vector<std::string> tasks(CatalogTasks().begin(), CatalogTasks().end());
  tasks.push_back("toaster");  // not in the catalog: the generic appliance
  return tasks;
}

TEST(RenderTest, SameInputsGiveIdenticalBytes) {
  const Appearance a = RandomAppearance("microwave", 5);
  const ViewConditions v = RandomView(11, 0.9);
  const RenderState s{.open = 0.4, .turn = 0.2};
  const cv::Mat first = Render(a, v, s);
  const cv::Mat second = Render(a, v, s);
  ASSERT_EQ(first.type(), CV_8UC3);
  ASSERT_TRUE(first.isContinuous() && second.isContinuous());
  EXPECT_EQ(0, std::memcmp(first.data, second.data,
                           first.total() * first.elemSize()));
  EXPECT_EQ(EncodeJpeg(first), EncodeJpeg(second));
}

TEST(RenderTest, ConcurrentRendersMatchSequentialOnes) {
  constexpr int kFrames = 6;
  auto frame = [](int i) {
    const std::string task(CatalogTasks()[static_cast<size_t>(i)]);
    return Render(RandomAppearance(task, static_cast<uint64_t>(i)),
                  RandomView(static_cast<uint64_t>(i), 0.8),
                  {.open = 0.5, .lift = 0.5});
  };
  std::vector<cv::Mat> expected, got(kFrames);
  for (int i = 0; i < kFrames; ++i) expected.push_back(frame(i));
  std::vector<std::thread> threads;
  for (int t = 0; t < 3; ++t) {
    threads.emplace_back([&, t] {
      for (int i = t; i < kFrames; i += 3)
        got[static_cast<size_t>(i)] = frame(i);
    });
  }
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_TRUE(Identical(expected[static_cast<size_t>(i)],
                          got[static_cast<size_t>(i)]))
        << i;
  }
}

TEST(RenderTest, DifferentSeedsGiveDifferentImages) {
  const ViewConditions v = RandomView(3, 0.5);
  EXPECT_GT(MeanAbsDiff(Render(RandomAppearance("door", 1), v, {}),
                        Render(RandomAppearance("door", 2), v, {})),
            5.0);
  const Appearance a = RandomAppearance("door", 1);
  EXPECT_GT(MeanAbsDiff(Render(a, RandomView(3, 0.5), {}),
                        Render(a, RandomView(4, 0.5), {})),
            5.0);
}

TEST(RenderTest, EveryTaskRendersAtSeveralDifficulties) {
  for (const std::string& task : AllTasks()) {
    for (double d : {0.0, 0.3, 0.7, 1.0}) {
      const Appearance a = RandomAppearance(task, 17);
      const cv::Mat img =
          Render(a, RandomView(23, d), {.open = d, .turn = d, .lift = d});
      ASSERT_EQ(img.size(), cv::Size(640, 480)) << task << " " << d;
      ASSERT_EQ(img.type(), CV_8UC3);
      cv::Scalar mean, stddev;
      cv::meanStdDev(img, mean, stddev);
      EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 15.0) << task << " " << d;
    }
  }
}

TEST(RenderTest, OutOfRangeConditionsAreClamped) {
  ViewConditions wild;
  wild.seed = 1;
  wild.yaw_deg = 89.9;
  wild.pitch_deg = -400;
  wild.scale = 9;
  wild.offset_x = std::numeric_limits<double>::quiet_NaN();
  wild.gain = 50;
  wild.bias = -1000;
  wild.noise_sigma = 1e6;
  wild.blur_sigma = std::numeric_limits<double>::infinity();
  wild.background = 3;
  wild.clutter = 1 << 30;
  wild.occlusion = 7;
  const RenderState open{.open = 5, .turn = -1e9, .lift = -3};
  for (const std::string& task : AllTasks()) {
    const cv::Mat img =
        Render(RandomAppearance(task, 1), wild, open, {320, 240});
    EXPECT_EQ(img.size(), cv::Size(320, 240)) << task;
  }
  EXPECT_EQ(Render(RandomAppearance("door", 1), {}, {}, {1, 0}).size(),
            cv::Size(16, 16));
}

TEST(RenderTest, OtherSizesRender) {
  const Appearance a = RandomAppearance("lamp", 2);
  EXPECT_EQ(Render(a, RandomView(1, 0.5), {}, {320, 240}).size(),
            cv::Size(320, 240));
  EXPECT_EQ(Render(a, RandomView(1, 0.5), {}, {1280, 720}).size(),
            cv::Size(1280, 720));
}

TEST(RenderTest, StateChangesTheImage) {
  const RenderState moved{.open = 1.0,
                          .turn = 0.25,
                          .lift = 1.0,
                          .released = true,
                          .light_on = true};
  for (const std::string& task : AllTasks()) {
    const Appearance a = RandomAppearance(task, 8);
    EXPECT_GT(MeanAbsDiff(Canonical(a), Canonical(a, moved)), 0.5) << task;
  }
  for (const std::string task :
       {"microwave", "door", "cabinet", "window", "safe", "coffee-machine"}) {
    const Appearance a = RandomAppearance(task, 9);
    EXPECT_GT(MeanAbsDiff(Canonical(a), Canonical(a, {.open = 1.0})), 2.0)
        << task;
  }
  for (const std::string task : {"bottle", "pen", "pressure-cooker"}) {
    const Appearance a = RandomAppearance(task, 9);
    EXPECT_GT(MeanAbsDiff(Canonical(a), Canonical(a, {.lift = 1.0})), 1.0)
        << task;
    EXPECT_GT(MeanAbsDiff(Canonical(a), Canonical(a, {.turn = 0.25})), 0.0)
        << task;
  }
}

TEST(RenderTest, LookAlikesDifferFarLessThanRandomPairs) {
  for (const std::string& task : AllTasks()) {
    double twins = 0, strangers = 0;
    for (uint64_t i = 0; i < 4; ++i) {
      const Appearance a = RandomAppearance(task, 100 + i);
      twins += MeanAbsDiff(Canonical(a), Canonical(LookAlike(a, i)));
      strangers +=
          MeanAbsDiff(Canonical(a), Canonical(RandomAppearance(task, 200 + i)));
    }
    EXPECT_GT(twins, 0.0) << task;
    EXPECT_LT(twins * 4, strangers)
        << task << ": twins " << twins << " vs " << strangers;
  }
}

TEST(RenderTest, DifficultyZeroIsTheCleanCanonicalView) {
  const Appearance a = RandomAppearance("safe", 4);
  const ViewConditions v0 = RandomView(1, 0.0);
  EXPECT_EQ(v0.yaw_deg, 0.0);
  EXPECT_EQ(v0.clutter, 0);
  EXPECT_EQ(v0.occlusion, 0.0);
  EXPECT_EQ(v0.noise_sigma, 0.0);
  EXPECT_EQ(v0.jpeg_quality, 95);
  const cv::Mat img = Render(a, v0, {});
  EXPECT_TRUE(Identical(img, Render(a, RandomView(987654, 0.0), {})));
  EXPECT_TRUE(Identical(img, Canonical(a)));
  // A plain backdrop with the object centred, filling a good part of it.
  cv::Mat object;
  cv::inRange(img, cv::Scalar(196, 196, 196), cv::Scalar(196, 196, 196),
              object);
  cv::bitwise_not(object, object);
  const cv::Rect box = cv::boundingRect(object);
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), cv::Vec3b(196, 196, 196));
  EXPECT_EQ(img.at<cv::Vec3b>(479, 639), cv::Vec3b(196, 196, 196));
  EXPECT_NEAR(box.x + box.width / 2.0, 320.0, 40.0);
  EXPECT_NEAR(box.y + box.height / 2.0, 240.0, 40.0);
  EXPECT_GT(std::max(box.width / 640.0, box.height / 480.0), 0.5);
  EXPECT_LT(std::max(box.width / 640.0, box.height / 480.0), 0.9);
}

TEST(RenderTest, HarderViewsDepartFurtherFromCanonical) {
  double easy = 0, hard = 0;
  for (uint64_t i = 0; i < 6; ++i) {
    const Appearance a = RandomAppearance(std::string(CatalogTasks()[i]), i);
    const cv::Mat canonical = Canonical(a);
    easy += MeanAbsDiff(canonical, Render(a, RandomView(i, 0.15), {}));
    hard += MeanAbsDiff(canonical, Render(a, RandomView(i, 1.0), {}));
  }
  EXPECT_GT(easy, 0.0);
  EXPECT_GT(hard, 1.5 * easy);
}

TEST(RenderTest, OcclusionCoversPartOfTheObject) {
  const Appearance a = RandomAppearance("cabinet", 6);
  ViewConditions v;
  v.seed = 5;
  const cv::Mat clear = Render(a, v, {});
  v.occlusion = 0.3;
  const cv::Mat covered = Render(a, v, {});
  EXPECT_GT(MeanAbsDiff(clear, covered), 1.0);
}

TEST(RenderTest, JpegRoundTrip) {
  const cv::Mat img =
      Render(RandomAppearance("coffee-machine", 1), RandomView(2, 0.4), {});
  const std::string jpeg = EncodeJpeg(img, 90);
  ASSERT_GT(jpeg.size(), 1000u);
  EXPECT_EQ(static_cast<unsigned char>(jpeg[0]), 0xFF);
  EXPECT_EQ(static_cast<unsigned char>(jpeg[1]), 0xD8);
  const StatusOr<cv::Mat> decoded = DecodeImage(jpeg);
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  ASSERT_EQ(decoded->size(), img.size());
  ASSERT_EQ(decoded->type(), CV_8UC3);
  EXPECT_LT(MeanAbsDiff(*decoded, img), 3.0);
  EXPECT_LT(EncodeJpeg(img, 30).size(), jpeg.size());
}

TEST(RenderTest, BadImagesAreRejected) {
  EXPECT_EQ(DecodeImage("").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(DecodeImage("not an image at all").status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(EncodeJpeg(cv::Mat()).empty());
  EXPECT_TRUE(EncodeJpeg(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0))).empty());
}

}  // namespace
}  // namespace iom::sim
