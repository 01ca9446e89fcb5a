// The image gate: every kind of malformed input is refused with the right
// code before or at decoding, and nothing throws.
#include "server/recog/image.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

#include "server/recog/recognizer.h"
#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

using testing::Encode;
using testing::TexturedImage;

StatusCode Code(std::string_view bytes, const ImageLimits& limits = {}) {
  return InspectImage(bytes, limits).status().code();
}

void PutBe16(std::string& s, size_t pos, uint32_t v) {
  s[pos] = static_cast<char>(v >> 8);
  s[pos + 1] = static_cast<char>(v & 0xFF);
}
void PutBe32(std::string& s, size_t pos, uint32_t v) {
  PutBe16(s, pos, v >> 16);
  PutBe16(s, pos + 2, v & 0xFFFF);
}
// Offset of the SOF0 frame header that cv::imencode writes.
size_t Sof(const std::string& jpeg) { return jpeg.find("\xFF\xC0"); }

TEST(InspectImageTest, ReadsJpegAndPngHeaders) {
  const cv::Mat img = TexturedImage(320, 200, 1);
  auto png = InspectImage(Encode(img, ".png"), {});
  ASSERT_TRUE(png.ok()) << png.status().ToString();
  EXPECT_EQ(png->format, ImageFormat::kPng);
  EXPECT_EQ(png->width, 320);
  EXPECT_EQ(png->height, 200);
  auto jpeg = InspectImage(Encode(img, ".jpg"), {});
  ASSERT_TRUE(jpeg.ok()) << jpeg.status().ToString();
  EXPECT_EQ(jpeg->format, ImageFormat::kJpeg);
  EXPECT_EQ(jpeg->width, 320);
  EXPECT_EQ(jpeg->height, 200);
}

TEST(InspectImageTest, RejectsEmptyAndForeignFormats) {
  EXPECT_EQ(Code(""), StatusCode::kInvalidArgument);
  EXPECT_EQ(Code("hello, this is text"), StatusCode::kUnsupportedMedia);
  EXPECT_EQ(Code("GIF89a\x01\x00\x01\x00\x00\x00\x00;"),
            StatusCode::kUnsupportedMedia);
  EXPECT_EQ(Code(std::string("BM\x36\x00\x00\x00\x00\x00", 8) +
                 std::string(60, '\0')),
            StatusCode::kUnsupportedMedia);
  EXPECT_EQ(Code(std::string("RIFF\x10\x00\x00\x00WEBPVP8 ", 16)),
            StatusCode::kUnsupportedMedia);
  auto status = InspectImage("GIF87a....", {}).status();
  EXPECT_NE(status.message().find("GIF"), std::string::npos);
  // A real BMP from the encoder.
  EXPECT_EQ(Code(Encode(TexturedImage(16, 16, 2), ".bmp")),
            StatusCode::kUnsupportedMedia);
}

TEST(InspectImageTest, RejectsTruncatedFiles) {
  const cv::Mat img = TexturedImage(160, 120, 3);
  const std::string jpeg = Encode(img, ".jpg"), png = Encode(img, ".png");
  for (size_t cut : {size_t{3}, size_t{20}, Sof(jpeg) + 4, jpeg.size() / 2,
                     jpeg.size() - 2}) {
    EXPECT_EQ(Code(jpeg.substr(0, cut)), StatusCode::kInvalidArgument)
        << "jpeg cut at " << cut;
  }
  for (size_t cut : {size_t{8}, size_t{20}, png.size() / 2, png.size() - 1}) {
    EXPECT_EQ(Code(png.substr(0, cut)), StatusCode::kInvalidArgument)
        << "png cut at " << cut;
  }
  EXPECT_NE(InspectImage(jpeg.substr(0, jpeg.size() / 2), {})
                .status()
                .message()
                .find("truncated"),
            std::string::npos);
}

TEST(InspectImageTest, BoundsDimensionsBeforeDecoding) {
  const cv::Mat img = TexturedImage(64, 48, 4);
  std::string png = Encode(img, ".png"), jpeg = Encode(img, ".jpg");
  std::string huge_png = png;
  PutBe32(huge_png, 16, 100000);
  PutBe32(huge_png, 20, 100000);
  EXPECT_EQ(Code(huge_png), StatusCode::kPayloadTooLarge);
  std::string huge_jpeg = jpeg;
  PutBe16(huge_jpeg, Sof(jpeg) + 5, 65535);
  PutBe16(huge_jpeg, Sof(jpeg) + 7, 65535);
  EXPECT_EQ(Code(huge_jpeg), StatusCode::kPayloadTooLarge);
  // Within the side limits but over the pixel budget.
  ImageLimits limits;
  limits.max_pixels = 64 * 48 - 1;
  EXPECT_EQ(Code(png, limits), StatusCode::kPayloadTooLarge);
  limits = {};
  limits.max_bytes = png.size() - 1;
  EXPECT_EQ(Code(png, limits), StatusCode::kPayloadTooLarge);
}

TEST(InspectImageTest, RejectsZeroDimensions) {
  const cv::Mat img = TexturedImage(64, 48, 5);
  std::string png = Encode(img, ".png"), jpeg = Encode(img, ".jpg");
  PutBe32(png, 16, 0);
  EXPECT_EQ(Code(png), StatusCode::kInvalidArgument);
  PutBe16(jpeg, Sof(jpeg) + 5, 0);
  EXPECT_EQ(Code(jpeg), StatusCode::kInvalidArgument);
}

TEST(InspectImageTest, RejectsRandomBytesAfterValidMagic) {
  std::mt19937 rng(7);
  for (const std::string& magic :
       {std::string("\xFF\xD8\xFF", 3), std::string("\x89PNG\r\n\x1a\n", 8)}) {
    for (int trial = 0; trial < 50; ++trial) {
      std::string bytes = magic;
      const int n = 1 + static_cast<int>(rng() % 4000);
      for (int i = 0; i < n; ++i) bytes += static_cast<char>(rng() & 0xFF);
      EXPECT_FALSE(InspectImage(bytes, {}).ok()) << "trial " << trial;
    }
  }
}

// Structurally valid files whose pixel data is garbage fail at the decoder,
// as kInvalidArgument, without an exception escaping.
TEST(PrepareTest, RejectsCorruptPixelDataAndEveryMalformedKind) {
  auto rec = std::move(Recognizer::Create({})).value();
  const cv::Mat img = TexturedImage(160, 120, 6);
  std::string jpeg = Encode(img, ".jpg"), png = Encode(img, ".png");
  const size_t idat = png.find("IDAT") + 4;
  for (size_t i = idat + 2; i < idat + 200 && i < png.size() - 16; ++i) {
    png[i] = static_cast<char>(png[i] ^ 0x5A);
  }
  EXPECT_EQ(rec->Prepare(png).status().code(), StatusCode::kInvalidArgument);
  const size_t sos = jpeg.find("\xFF\xDA");
  std::string garbled = jpeg.substr(0, sos + 2) + std::string(10, '\xFF') +
                        std::string(20, '\x00') + "\xFF\xD9";
  EXPECT_FALSE(rec->Prepare(garbled).ok());
  EXPECT_EQ(rec->Prepare("").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(rec->Prepare("GIF89a").status().code(),
            StatusCode::kUnsupportedMedia);
  EXPECT_EQ(rec->Prepare(jpeg.substr(0, jpeg.size() / 2)).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(NormalizeToJpegTest, ShrinksToMaxSideAndKeepsSmallImages) {
  const std::string png = Encode(TexturedImage(800, 400, 8), ".png");
  auto jpeg = NormalizeToJpeg(png, 200, 80, {});
  ASSERT_TRUE(jpeg.ok()) << jpeg.status().ToString();
  auto info = InspectImage(*jpeg, {});
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->format, ImageFormat::kJpeg);
  EXPECT_EQ(info->width, 200);
  EXPECT_EQ(info->height, 100);
  auto small = NormalizeToJpeg(testing::CoilBytes("obj1__0"), 640, 80, {});
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(InspectImage(*small, {})->width, 128);
  EXPECT_EQ(NormalizeToJpeg("nope", 640, 80, {}).status().code(),
            StatusCode::kUnsupportedMedia);
}

}  // namespace
}  // namespace iom::recog
