// Recognizer end to end on real photographs (tests/data/coil): recall of
// registered objects across view changes, misses for held-out objects, QR
// keys, several key views, concurrency, key formats and the ONNX option.
#include "server/recog/recognizer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <thread>

#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

using testing::CoilBytes;

constexpr int kRegistered[] = {1, 5, 7, 14};

std::string Name(int obj, int deg) {
  return "obj" + std::to_string(obj) + "__" + std::to_string(deg);
}

class RecognizerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto r = Recognizer::Create({});
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    rec_ = std::move(r).value();
    for (int obj : kRegistered) {
      ASSERT_TRUE(rec_->AddView(obj, obj * 100, Key(Name(obj, 0))).ok());
    }
  }
  KeyView Key(const std::string& name) const {
    auto p = rec_->Prepare(CoilBytes(name));
    EXPECT_TRUE(p.ok()) << name << ": " << p.status().ToString();
    return p.ok() ? p->key : KeyView{};
  }
  std::unique_ptr<Recognizer> rec_;
};

TEST_F(RecognizerTest, RecallsRegisteredObjectsTenDegreesAway) {
  EXPECT_EQ(rec_->instance_count(), 4u);
  EXPECT_EQ(rec_->view_count(), 4u);
  for (int obj : kRegistered) {
    for (int deg : {10, 350}) {
      const Recognition r = rec_->Recognize(Key(Name(obj, deg)));
      EXPECT_TRUE(r.hit) << Name(obj, deg) << ": " << r.reason;
      EXPECT_EQ(r.instance_id.value_or(-1), obj) << r.reason;
      ASSERT_FALSE(r.candidates.empty());
      EXPECT_EQ(r.candidates[0].instance_id, obj);
      // confidence: the decision's probability that the best is right;
      // candidate scores: each instance's own evidence.
      EXPECT_GT(r.confidence, 0.0);
      EXPECT_LE(r.confidence, 1.0);
      for (size_t i = 1; i < r.candidates.size(); ++i) {
        EXPECT_LE(r.candidates[i].score, r.candidates[i - 1].score);
      }
    }
  }
}

TEST_F(RecognizerTest, HeldOutObjectsAreMisses) {
  for (const char* name : {"obj10__0", "obj10__10", "obj19__0", "obj19__350"}) {
    const Recognition r = rec_->Recognize(Key(name));
    EXPECT_FALSE(r.hit) << name << ": " << r.reason;
    EXPECT_FALSE(r.instance_id.has_value());
    EXPECT_FALSE(r.candidates.empty());  // runners-up are still reported
    EXPECT_NE(r.reason.find("miss"), std::string::npos);
  }
}

TEST_F(RecognizerTest, EmptyStoreIsAMiss) {
  auto empty = std::move(Recognizer::Create({})).value();
  const Recognition r = empty->Recognize(Key("obj1__0"));
  EXPECT_FALSE(r.hit);
  EXPECT_TRUE(r.candidates.empty());
}

TEST_F(RecognizerTest, RemoveInstanceForgetsIt) {
  rec_->RemoveInstance(5);
  rec_->RemoveInstance(12345);  // unknown: no-op
  EXPECT_EQ(rec_->instance_count(), 3u);
  const Recognition r = rec_->Recognize(Key("obj5__10"));
  EXPECT_NE(r.instance_id.value_or(-1), 5);
  for (const Candidate& c : r.candidates) EXPECT_NE(c.instance_id, 5);
}

TEST_F(RecognizerTest, SeveralViewsPerInstanceAndNovelty) {
  const KeyView same = Key("obj5__0");
  EXPECT_FALSE(rec_->IsNovelView(5, same));  // identical to the stored view
  EXPECT_TRUE(rec_->IsNovelView(99, same));  // an instance with no views
  const KeyView turned = Key("obj5__30");
  ASSERT_TRUE(rec_->AddView(5, 501, turned).ok());
  ASSERT_TRUE(rec_->AddView(5, 501, turned).ok());  // same id: replaced
  EXPECT_EQ(rec_->view_count(), 5u);
  EXPECT_EQ(rec_->instance_count(), 4u);
  EXPECT_EQ(rec_->AddView(7, 501, turned).code(), StatusCode::kConflict);
  const Recognition r = rec_->Recognize(Key("obj5__30"));
  EXPECT_TRUE(r.hit);
  EXPECT_EQ(r.instance_id.value_or(-1), 5);
  // Full instances take no more views.
  RecognizerConfig one;
  one.max_views_per_instance = 1;
  auto small = std::move(Recognizer::Create(one)).value();
  ASSERT_TRUE(small->AddView(5, 1, same).ok());
  EXPECT_FALSE(small->IsNovelView(5, turned));
}

TEST_F(RecognizerTest, StoredBlobsLoadAndForeignFormatsAreRefused) {
  const KeyView key = Key("obj7__10");
  auto decoded = DecodeKeyView(EncodeKeyView(key));
  ASSERT_TRUE(decoded.ok());
  auto fresh = std::move(Recognizer::Create({})).value();
  ASSERT_TRUE(fresh->AddView(7, 1, *decoded).ok());
  EXPECT_EQ(fresh->Recognize(Key("obj7__0")).instance_id.value_or(-1), 7);
  KeyView other = key;
  other.local_kind = LocalFeatureKind::kSift;
  other.descriptors.resize(other.keypoints.size() * 128);
  EXPECT_EQ(fresh->AddView(8, 2, other).code(),
            StatusCode::kFailedPrecondition);
  KeyView short_global = key;
  short_global.global.resize(3);
  EXPECT_EQ(fresh->AddView(8, 3, short_global).code(),
            StatusCode::kFailedPrecondition);
}

TEST(RecognizerQrTest, FindsAQrCodeDrawnIntoAFrame) {
  auto rec = std::move(Recognizer::Create({})).value();
  cv::Mat code;
  cv::QRCodeEncoder::create()->encode("iom:shelf-7/drawer-2", code);
  ASSERT_FALSE(code.empty());
  cv::resize(code, code, cv::Size(), 6, 6, cv::INTER_NEAREST);
  cv::cvtColor(code, code, cv::COLOR_GRAY2BGR);
  cv::Mat frame = testing::TexturedImage(640, 480, 21);
  const cv::Rect where(300, 120, code.cols + 40, code.rows + 40);
  frame(where).setTo(cv::Scalar(255, 255, 255));  // a label's white margin
  code.copyTo(frame(cv::Rect(320, 140, code.cols, code.rows)));
  auto prepared = rec->Prepare(testing::Encode(frame, ".png"));
  ASSERT_TRUE(prepared.ok()) << prepared.status().ToString();
  ASSERT_TRUE(prepared->qr_payload.has_value());
  EXPECT_EQ(*prepared->qr_payload, "iom:shelf-7/drawer-2");
  EXPECT_FALSE(prepared->key_view_jpeg.empty());
  auto plain = rec->Prepare(CoilBytes("obj1__0"), {.key_view_jpeg = false});
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->qr_payload.has_value());
  EXPECT_TRUE(plain->key_view_jpeg.empty());
}

TEST(RecognizerConcurrencyTest, AddViewAndRecognizeFromSeveralThreads) {
  auto rec = std::move(Recognizer::Create({})).value();
  std::vector<KeyView> distractors;
  for (int i = 0; i < 12; ++i) {
    auto p = rec->Prepare(
        testing::Encode(testing::TexturedImage(320, 240, 100 + i), ".jpg"),
        {.key_view_jpeg = false});
    ASSERT_TRUE(p.ok());
    distractors.push_back(p->key);
  }
  auto key = [&](const std::string& n) {
    return rec->Prepare(CoilBytes(n))->key;
  };
  ASSERT_TRUE(rec->AddView(1, 1, key("obj1__0")).ok());
  const KeyView query = key("obj1__10");
  std::atomic<int> wrong{0}, recalls{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (int w = 0; w < 2; ++w) {
    threads.emplace_back([&, w] {
      for (int i = 0; i < 60; ++i) {
        const int64_t id = 1000 + w * 1000 + i;
        EXPECT_TRUE(rec->AddView(id, id, distractors[i % 12]).ok());
        if (i % 3 == 0) rec->RemoveInstance(id);
      }
    });
  }
  for (int r = 0; r < 3; ++r) {
    threads.emplace_back([&] {
      while (!stop.load()) {
        const Recognition got = rec->Recognize(query);
        if (got.instance_id.value_or(-1) != 1) ++wrong;
        ++recalls;
      }
    });
  }
  threads[0].join();
  threads[1].join();
  stop = true;
  for (size_t i = 2; i < threads.size(); ++i) threads[i].join();
  EXPECT_GT(recalls.load(), 0);
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_EQ(rec->instance_count(), 1u + 2 * 40);
  EXPECT_EQ(rec->view_count(), 1u + 2 * 40);
}

TEST(RecognizerConfigTest, RejectsBadSettingsAndBadModels) {
  RecognizerConfig bad;
  bad.accept_threshold = 1.5;
  EXPECT_EQ(Recognizer::Create(bad).status().code(),
            StatusCode::kInvalidArgument);
  bad = {};
  bad.shortlist_size = 0;
  EXPECT_EQ(Recognizer::Create(bad).status().code(),
            StatusCode::kInvalidArgument);
  RecognizerConfig missing;
  missing.onnx_model_path = "/nonexistent/model.onnx";
  auto m = Recognizer::Create(missing);
  EXPECT_EQ(m.status().code(), StatusCode::kNotFound);
  EXPECT_NE(m.status().message().find("/nonexistent/model.onnx"),
            std::string::npos);
  const std::string path = ::testing::TempDir() + "/garbage.onnx";
  std::ofstream(path) << "this is not a protobuf";
  RecognizerConfig garbage;
  garbage.onnx_model_path = path;
  auto g = Recognizer::Create(garbage);
  EXPECT_EQ(g.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(g.status().message().find("ONNX"), std::string::npos);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace iom::recog
