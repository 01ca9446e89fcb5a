// Regions: a detector's box or a mask takes a COIL object pasted into a
// cluttered scene from a miss to a hit; bad regions are kInvalidArgument
// naming their field; large frames are decoded at a reduction.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "server/recog/recognizer.h"
#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

using testing::CoilBytes;
using testing::Encode;
using testing::TexturedImage;

constexpr int kRegistered[] = {1, 5, 7, 14};
// Where the object sits in the cluttered frame: off-centre and small, so
// without a region the clutter dominates colour and local features.
const cv::Rect kWhere(440, 40, 128, 128);

cv::Mat Coil(const std::string& name) {
  const std::string bytes = CoilBytes(name);
  return cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U,
                              const_cast<char*>(bytes.data())),
                      cv::IMREAD_COLOR);
}

// A busy 640x480 scene (dense random shapes) with obj5 at 10 degrees.
cv::Mat ClutteredScene() {
  cv::Mat scene = TexturedImage(640, 480, 7);
  cv::Mat more = TexturedImage(640, 480, 8);
  cv::addWeighted(scene, 0.5, more, 0.5, 0, scene);
  Coil("obj5__10").copyTo(scene(kWhere));
  return scene;
}

std::string MaskPng(cv::Size size, const cv::Rect& object) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  mask(object).setTo(255);
  return Encode(mask, ".png");
}

class RegionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rec_ = std::move(Recognizer::Create({})).value();
    for (int obj : kRegistered) {
      const std::string name = "obj" + std::to_string(obj) + "__0";
      auto p = rec_->Prepare(CoilBytes(name), Options());
      ASSERT_TRUE(p.ok()) << p.status().ToString();
      ASSERT_TRUE(rec_->AddView(obj, obj * 100, p->key).ok());
    }
  }
  static PrepareOptions Options(std::optional<Region> region = std::nullopt) {
    PrepareOptions o;
    o.key_view_jpeg = false;
    o.region = std::move(region);
    return o;
  }
  Recognition Recall(const std::string& frame, std::optional<Region> region) {
    auto p = rec_->Prepare(frame, Options(std::move(region)));
    EXPECT_TRUE(p.ok()) << p.status().ToString();
    return p.ok() ? rec_->Recognize(p->key) : Recognition{};
  }
  StatusCode Code(const std::string& frame, const Region& region,
                  std::string* message) {
    auto p = rec_->Prepare(frame, Options(region));
    *message = p.status().message();
    return p.status().code();
  }
  std::unique_ptr<Recognizer> rec_;
};

TEST_F(RegionTest, ABoxTakesAClutteredFrameFromAMissToAHit) {
  const std::string frame = Encode(ClutteredScene(), ".jpg");
  const Recognition whole = Recall(frame, std::nullopt);
  EXPECT_FALSE(whole.hit) << whole.reason;
  Region box;
  box.box = RegionBox{kWhere.x, kWhere.y, kWhere.width, kWhere.height};
  const Recognition boxed = Recall(frame, box);
  EXPECT_TRUE(boxed.hit) << boxed.reason;
  EXPECT_EQ(boxed.instance_id.value_or(-1), 5) << boxed.reason;
}

TEST_F(RegionTest, AMaskWorksLikeTheBox) {
  const cv::Mat scene = ClutteredScene();
  Region mask;
  mask.mask_png = MaskPng(scene.size(), kWhere);
  const Recognition r = Recall(Encode(scene, ".jpg"), mask);
  EXPECT_TRUE(r.hit) << r.reason;
  EXPECT_EQ(r.instance_id.value_or(-1), 5) << r.reason;
}

TEST_F(RegionTest, KeyViewJpegIsTheRegion) {
  PrepareOptions o;
  o.region = Region{.box = RegionBox{kWhere.x, kWhere.y, 128, 128}};
  auto p = rec_->Prepare(Encode(ClutteredScene(), ".jpg"), o);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->info.width, 640);  // of the frame as sent
  const cv::Mat jpeg = cv::imdecode(
      cv::Mat(1, static_cast<int>(p->key_view_jpeg.size()), CV_8U,
              p->key_view_jpeg.data()),
      cv::IMREAD_COLOR);
  EXPECT_EQ(jpeg.size(), cv::Size(128, 128));
}

TEST_F(RegionTest, BadRegionsNameTheirField) {
  const std::string frame = Encode(TexturedImage(320, 240, 3), ".png");
  struct Case {
    Region region;
    std::string field;
  };
  const std::string jpeg_mask =
      Encode(cv::Mat(240, 320, CV_8U, cv::Scalar(255)), ".jpg");
  const std::vector<Case> cases = {
      {{.box = RegionBox{300, 10, 40, 40}}, "region.box"},   // past the edge
      {{.box = RegionBox{-1, 10, 40, 40}}, "region.box"},    // negative
      {{.box = RegionBox{10, 10, 0, 40}}, "region.box"},     // empty
      {{.box = RegionBox{10, 10, 2147483647, 40}}, "region.box"},  // overflow
      {{.mask_png = MaskPng(cv::Size(160, 120), cv::Rect(0, 0, 9, 9))},
       "region.mask"},                                       // wrong size
      {{.mask_png = jpeg_mask}, "region.mask"},              // not a PNG
      {{.mask_png = "not an image"}, "region.mask"},
      {{.mask_png = MaskPng(cv::Size(320, 240), cv::Rect(0, 0, 0, 0))},
       "region.mask"},                                       // no object
      {{.box = RegionBox{0, 0, 9, 9},
        .mask_png = MaskPng(cv::Size(320, 240), cv::Rect(0, 0, 9, 9))},
       "region"},                                            // both
      {{}, "region"},                                        // neither
  };
  for (const Case& c : cases) {
    std::string message;
    EXPECT_EQ(Code(frame, c.region, &message), StatusCode::kInvalidArgument)
        << c.field;
    EXPECT_EQ(message.rfind(c.field + ":", 0), 0u) << message;
  }
}

TEST(PrepareDecodeTest, LargeFramesAreDecodedAtAReduction) {
  auto rec = std::move(Recognizer::Create({})).value();
  cv::Mat big;
  cv::resize(TexturedImage(640, 360, 9), big, cv::Size(1920, 1080));
  const std::string jpeg = Encode(big, ".jpg");
  PrepareOptions o;
  o.key_view_jpeg = false;
  auto p = rec->Prepare(jpeg, o);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->trace.decode_scale, 2);  // 960 px still >= the 640-px key
  EXPECT_EQ(p->info.width, 1920);
  EXPECT_EQ(p->key.width, 640);
  // PNG has no scaled decode: OpenCV decodes in full and resizes.
  auto png = rec->Prepare(Encode(big, ".png"), o);
  ASSERT_TRUE(png.ok()) << png.status().ToString();
  EXPECT_EQ(png->trace.decode_scale, 2);
  EXPECT_EQ(png->key.width, 640);
  // Odd sizes: libjpeg rounds the reduced size up.
  cv::Mat odd;
  cv::resize(big, odd, cv::Size(1281, 721));
  auto rounded = rec->Prepare(Encode(odd, ".jpg"), o);
  ASSERT_TRUE(rounded.ok()) << rounded.status().ToString();
  EXPECT_EQ(rounded->trace.decode_scale, 2);
  EXPECT_EQ(rounded->info.width, 1281);
  // A small box needs every pixel.
  o.region = Region{.box = RegionBox{800, 400, 300, 200}};
  auto boxed = rec->Prepare(jpeg, o);
  ASSERT_TRUE(boxed.ok()) << boxed.status().ToString();
  EXPECT_EQ(boxed->trace.decode_scale, 1);
}

}  // namespace
}  // namespace iom::recog
