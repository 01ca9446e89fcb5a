// KeyView blobs: exact round trip; every corruption is detected.
#include "server/recog/key_view.h"

#include <gtest/gtest.h>

#include <random>

#include "server/recog/recognizer.h"
#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

KeyView SampleKey() {
  auto rec = std::move(Recognizer::Create({})).value();
  auto p = rec->Prepare(testing::CoilBytes("obj5__0"));
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return p->key;
}

void ExpectEqual(const KeyView& a, const KeyView& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.global, b.global);
  EXPECT_EQ(a.embedding, b.embedding);
  EXPECT_EQ(a.embedder_id, b.embedder_id);
  EXPECT_EQ(a.local_kind, b.local_kind);
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    EXPECT_EQ(a.keypoints[i].x, b.keypoints[i].x);
    EXPECT_EQ(a.keypoints[i].y, b.keypoints[i].y);
    EXPECT_EQ(a.keypoints[i].size, b.keypoints[i].size);
    EXPECT_EQ(a.keypoints[i].angle, b.keypoints[i].angle);
  }
  EXPECT_EQ(a.descriptors, b.descriptors);
}

TEST(KeyViewTest, RoundTripsARealKey) {
  const KeyView key = SampleKey();
  ASSERT_FALSE(key.keypoints.empty());
  ASSERT_FALSE(key.global.empty());
  auto decoded = DecodeKeyView(EncodeKeyView(key));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  ExpectEqual(key, *decoded);
}

TEST(KeyViewTest, RoundTripsEmbeddingAndEmptyKey) {
  KeyView key;
  key.embedding = {0.6f, 0.8f};
  key.embedder_id = "onnx-test";
  auto decoded = DecodeKeyView(EncodeKeyView(key));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  ExpectEqual(key, *decoded);
}

TEST(KeyViewTest, DetectsEveryCorruption) {
  const std::string blob = EncodeKeyView(SampleKey());
  EXPECT_EQ(DecodeKeyView("").status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(DecodeKeyView("IOMK").status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(DecodeKeyView("XOMK" + blob.substr(4)).status().code(),
            StatusCode::kDataLoss);
  for (size_t cut : {size_t{6}, size_t{30}, blob.size() / 2, blob.size() - 1}) {
    EXPECT_EQ(DecodeKeyView(blob.substr(0, cut)).status().code(),
              StatusCode::kDataLoss)
        << "cut at " << cut;
  }
  // Any single flipped bit past the version field is caught by the CRC.
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    std::string bad = blob;
    const size_t pos = 6 + rng() % (bad.size() - 6);
    bad[pos] = static_cast<char>(bad[pos] ^ (1 << (rng() % 8)));
    EXPECT_EQ(DecodeKeyView(bad).status().code(), StatusCode::kDataLoss)
        << "flipped byte " << pos;
  }
  EXPECT_EQ(DecodeKeyView(blob + "x").status().code(), StatusCode::kDataLoss);
}

TEST(KeyViewTest, RefusesOtherVersions) {
  std::string blob = EncodeKeyView(SampleKey());
  blob[4] = static_cast<char>(kKeyViewBlobVersion + 1);
  EXPECT_EQ(DecodeKeyView(blob).status().code(),
            StatusCode::kFailedPrecondition);
}

TEST(KeyViewTest, RandomBlobsNeverDecode) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    std::string bytes = "IOMK\x01";
    bytes += '\0';
    const int n = static_cast<int>(rng() % 600);
    for (int i = 0; i < n; ++i) bytes += static_cast<char>(rng() & 0xFF);
    EXPECT_FALSE(DecodeKeyView(bytes).ok());
  }
}

}  // namespace
}  // namespace iom::recog
