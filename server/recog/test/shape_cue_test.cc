// The second appearance cue (edge orientations): computed on real
// photographs, tolerant of lighting, different for the colour look-alike
// pair of the development set (COIL 4 and 19), kept in the key-view blob
// as an optional section that older blobs simply lack, and used by the
// decision only when it singles out the same instance as colour.
#include "server/recog/shape_cue.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <bit>
#include <opencv2/imgcodecs.hpp>

#include "server/recog/decision.h"
#include "server/recog/key_view.h"
#include "server/recog/recognizer.h"
#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

cv::Mat Photo(const std::string& name) {
  const std::string b = testing::CoilBytes(name);
  return cv::imdecode(cv::Mat(1, static_cast<int>(b.size()), CV_8U,
                              const_cast<char*>(b.data())),
                      cv::IMREAD_COLOR);
}

std::vector<uint8_t> Cue(const std::string& name) {
  return ShapeCue(Photo(name));
}

// A recognizer whose Prepare computes the cue (off by default).
std::unique_ptr<Recognizer> WithCue(ScoreModel score = {}) {
  RecognizerConfig c;
  c.shape_cue = true;
  c.score = score;
  return std::move(Recognizer::Create(c)).value();
}

TEST(ShapeCueTest, ComputedOnPhotographsEmptyOnAFlatFrame) {
  const std::vector<uint8_t> cue = Cue("obj4__0");
  ASSERT_EQ(cue.size(), static_cast<size_t>(kShapeCueBytes));
  EXPECT_NEAR(ShapeSimilarity(cue, cue), 1.0, 1e-9);
  const cv::Mat flat(128, 128, CV_8UC3, cv::Scalar(90, 120, 40));
  EXPECT_TRUE(ShapeCue(flat).empty());
  EXPECT_EQ(ShapeSimilarity(cue, {}), 0.0);
  EXPECT_EQ(ShapeSimilarity({}, {}), 0.0);
}

TEST(ShapeCueTest, ToleratesDimmerLight) {
  for (const char* name : {"obj4__0", "obj19__0", "obj2__0"}) {
    const cv::Mat img = Photo(name);
    cv::Mat dim;
    img.convertTo(dim, -1, 0.6, 0);
    EXPECT_GT(ShapeSimilarity(ShapeCue(img), ShapeCue(dim)), 0.95) << name;
  }
}

// The tomato (4) and the fire truck (19) are the most alike in colour of
// the development set; their edges are not: each turned view is closer to
// its own object's registered view than to the other object's.
TEST(ShapeCueTest, SeparatesTheColourLookAlikes) {
  const std::vector<uint8_t> tomato = Cue("obj4__0"), truck = Cue("obj19__0");
  EXPECT_GT(ShapeSimilarity(Cue("obj4__10"), tomato),
            ShapeSimilarity(Cue("obj4__10"), truck));
  EXPECT_GT(ShapeSimilarity(Cue("obj19__350"), truck),
            ShapeSimilarity(Cue("obj19__350"), tomato));
}

// A blob in the layout written before the cue existed, built byte by byte.
std::string OldLayoutBlob() {
  std::string b = "IOMK";
  auto u8 = [&b](uint8_t v) { b.push_back(static_cast<char>(v)); };
  auto u32 = [&u8](uint32_t v) {
    for (int i = 0; i < 4; ++i) u8((v >> (8 * i)) & 0xFF);
  };
  u8(1), u8(0);  // version 1
  u8(static_cast<uint8_t>(LocalFeatureKind::kOrb)), u8(0);
  u32(128), u32(96);
  u32(2), u32(std::bit_cast<uint32_t>(0.6f)),
      u32(std::bit_cast<uint32_t>(0.8f));
  u32(0);  // embedding
  u32(0);  // embedder id
  u32(0);  // keypoints
  u32(static_cast<uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(b.data()), b.size())));
  return b;
}

TEST(ShapeCueTest, OldBlobsDecodeWithoutTheCueNewOnesKeepIt) {
  auto old = DecodeKeyView(OldLayoutBlob());
  ASSERT_TRUE(old.ok()) << old.status().ToString();
  EXPECT_EQ(old->width, 128);
  EXPECT_EQ(old->global, (std::vector<float>{0.6f, 0.8f}));
  EXPECT_TRUE(old->shape.empty());
  // A key without a cue encodes in exactly the old layout.
  EXPECT_EQ(EncodeKeyView(*old), OldLayoutBlob());

  auto p = WithCue()->Prepare(testing::CoilBytes("obj5__0"));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  ASSERT_EQ(p->key.shape.size(), static_cast<size_t>(kShapeCueBytes));
  auto back = DecodeKeyView(EncodeKeyView(p->key));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->shape, p->key.shape);
  EXPECT_EQ(back->descriptors, p->key.descriptors);
}

TEST(ShapeCueTest, NotComputedByDefault) {
  auto rec = std::move(Recognizer::Create({})).value();
  auto p = rec->Prepare(testing::CoilBytes("obj5__0"));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_TRUE(p->key.shape.empty());
}

TEST(ShapeCueTest, AStoredViewWithoutTheCueGivesNoShapeEvidence) {
  auto rec = WithCue();
  auto stored = rec->Prepare(testing::CoilBytes("obj5__0"));
  auto query = rec->Prepare(testing::CoilBytes("obj5__10"));
  ASSERT_TRUE(stored.ok() && query.ok());
  KeyView old = stored->key;
  old.shape.clear();
  ASSERT_TRUE(rec->AddView(5, 1, old).ok());
  const Recognition r = rec->Recognize(query->key);
  ASSERT_FALSE(r.candidates.empty());
  EXPECT_EQ(r.candidates[0].shape_similarity, 0.0);
  EXPECT_TRUE(r.hit) << r.reason;  // still recalled on what it has
}

// At the values the calibration fitted on all 8 development objects
// (docs/recognition.md), with the cue computed: the weakly textured object
// turned 30° is recalled on appearance, and the tomato (4, not registered)
// is not taken for the fire truck (19) of the same red.
ScoreModel FittedSecondCue() {
  ScoreModel m;
  m.shape_colour_min = 0.75;
  m.shape_min = 0.89;
  return m;
}

TEST(ShapeCueTest, TurnedObjectRecalledLookAlikeNotConfused) {
  auto rec = WithCue(FittedSecondCue());
  auto key = [&rec](const std::string& name) {
    auto p = rec->Prepare(testing::CoilBytes(name));
    EXPECT_TRUE(p.ok()) << p.status().ToString();
    return p.ok() ? p->key : KeyView{};
  };
  int64_t view = 1;
  for (int obj : {1, 2, 5, 7, 14, 19}) {
    ASSERT_TRUE(
        rec->AddView(obj, view++, key("obj" + std::to_string(obj) + "__0"))
            .ok());
  }
  for (const char* name : {"obj2__30", "obj2__330"}) {
    const Recognition r = rec->Recognize(key(name));
    EXPECT_TRUE(r.hit) << name << ": " << r.reason;
    EXPECT_EQ(r.instance_id.value_or(-1), 2) << r.reason;
  }
  for (const char* name : {"obj4__0", "obj4__10"}) {
    const Recognition r = rec->Recognize(key(name));
    EXPECT_FALSE(r.hit) << name << ": " << r.reason;
    ASSERT_FALSE(r.candidates.empty());
    EXPECT_EQ(r.candidates[0].instance_id, 19);  // the look-alike ranks first
  }
  // The truck turned is still the truck.
  const Recognition t = rec->Recognize(key("obj19__350"));
  EXPECT_TRUE(t.hit) << t.reason;
  EXPECT_EQ(t.instance_id.value_or(-1), 19) << t.reason;
}

Candidate Evidence(int64_t id, double g, double shape) {
  Candidate c;
  c.instance_id = id;
  c.global_similarity = g;
  c.hue_similarity = g;
  c.shape_similarity = shape;
  return c;
}

// Below the colour floor colour accepts only with the shape cue's
// agreement: the best instance ahead on both, and its shape above the
// floor.
TEST(ShapeRuleTest, AcceptsOnColourOnlyWhenTheShapeAgrees) {
  ScoreModel m;
  m.colour_min = 0.85;
  m.colour_margin = 0.05;
  m.shape_colour_min = 0.7;
  m.shape_min = 0.8;
  auto accept = [&m](std::vector<Candidate> c) {
    DecideBest(m, &c);
    return Accept(m, c, 0, 1.01);
  };
  EXPECT_TRUE(accept({Evidence(1, 0.40, 0.70), Evidence(2, 0.78, 0.90)}));
  // A rival with more alike edges: the look-alike case.
  EXPECT_FALSE(accept({Evidence(1, 0.40, 0.95), Evidence(2, 0.78, 0.90)}));
  // Shape below its floor, colour below the lower floor, no margin.
  EXPECT_FALSE(accept({Evidence(1, 0.40, 0.50), Evidence(2, 0.78, 0.75)}));
  EXPECT_FALSE(accept({Evidence(1, 0.40, 0.50), Evidence(2, 0.65, 0.90)}));
  EXPECT_FALSE(accept({Evidence(1, 0.75, 0.50), Evidence(2, 0.78, 0.90)}));
  // No cue stored (old blobs): only the colour floor accepts.
  EXPECT_FALSE(accept({Evidence(1, 0.40, 0), Evidence(2, 0.78, 0)}));
  EXPECT_TRUE(accept({Evidence(1, 0.40, 0), Evidence(2, 0.90, 0)}));
  // Disabled (the default off values): never on shape.
  m.shape_colour_min = 2.0;
  EXPECT_FALSE(accept({Evidence(1, 0.40, 0.70), Evidence(2, 0.78, 0.90)}));
}

}  // namespace
}  // namespace iom::recog
