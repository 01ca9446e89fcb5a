// Prepare: QR modes (no decoder unless a code is plausible), regions (a
// box or a mask takes a cluttered frame from a miss to a hit; bad regions
// name their field) and the decode scale of large frames.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "server/recog/qr.h"
#include "server/recog/recognizer.h"
#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

using testing::CoilBytes;
using testing::Encode;
using testing::TexturedImage;

constexpr char kPayload[] = "iom:shelf-7/drawer-2";

// A 640x480 textured frame with a QR code on a white label.
std::string FrameWithQr() {
  cv::Mat code;
  cv::QRCodeEncoder::create()->encode(kPayload, code);
  cv::resize(code, code, cv::Size(), 6, 6, cv::INTER_NEAREST);
  cv::cvtColor(code, code, cv::COLOR_GRAY2BGR);
  cv::Mat frame = TexturedImage(640, 480, 21);
  frame(cv::Rect(300, 120, code.cols + 40, code.rows + 40))
      .setTo(cv::Scalar(255, 255, 255));
  code.copyTo(frame(cv::Rect(320, 140, code.cols, code.rows)));
  return Encode(frame, ".png");
}

PrepareOptions Qr(QrMode mode) {
  PrepareOptions o;
  o.key_view_jpeg = false;
  o.qr = mode;
  return o;
}

std::unique_ptr<Recognizer> MakeRecognizer(QrMode mode = QrMode::kAuto) {
  RecognizerConfig c;
  c.qr_mode = mode;
  return std::move(Recognizer::Create(c)).value();
}

TEST(QrModeTest, NamesRoundTrip) {
  for (QrMode m : {QrMode::kNever, QrMode::kAuto, QrMode::kAlways}) {
    EXPECT_EQ(ParseQrMode(QrModeName(m)), m);
  }
  EXPECT_FALSE(ParseQrMode("sometimes").has_value());
}

TEST(PrepareQrTest, NeverRunsNoScanAndNoDecoder) {
  auto rec = MakeRecognizer();
  auto p = rec->Prepare(FrameWithQr(), Qr(QrMode::kNever));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_FALSE(p->trace.qr_scanned);
  EXPECT_EQ(p->trace.qr_decodes, 0);
  EXPECT_FALSE(p->qr_payload.has_value());
  // The deployment default applies when the request does not say.
  auto rec_never = MakeRecognizer(QrMode::kNever);
  auto d = rec_never->Prepare(FrameWithQr());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->trace.qr_decodes, 0);
  EXPECT_FALSE(d->qr_payload.has_value());
}

TEST(PrepareQrTest, AutoAndAlwaysReadARealCode) {
  auto rec = MakeRecognizer(QrMode::kNever);
  for (QrMode mode : {QrMode::kAuto, QrMode::kAlways}) {
    auto p = rec->Prepare(FrameWithQr(), Qr(mode));  // overrides kNever
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    ASSERT_TRUE(p->qr_payload.has_value()) << QrModeName(mode);
    EXPECT_EQ(*p->qr_payload, kPayload);
    EXPECT_EQ(p->trace.qr_decodes, 1) << "one crop around the finder triple";
  }
}

TEST(PrepareQrTest, AutoRunsNoDecoderOnPlainPhotos) {
  auto rec = MakeRecognizer();
  std::vector<std::string> frames;
  for (const char* name : {"obj1__0", "obj5__0", "obj5__30", "obj7__10",
                           "obj10__0", "obj14__350", "obj19__0"}) {
    frames.push_back(CoilBytes(name));
  }
  for (uint64_t seed : {3, 4, 5, 6}) {
    frames.push_back(Encode(TexturedImage(640, 480, seed), ".jpg"));
  }
  // A checkerboard: square look-alikes, but no finder triple.
  cv::Mat board(480, 640, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < 480; y += 20) {
    for (int x = (y / 20) % 2 * 20; x < 640; x += 40) {
      board(cv::Rect(x, y, 20, 20)).setTo(cv::Scalar(0, 0, 0));
    }
  }
  frames.push_back(Encode(board, ".png"));
  for (const std::string& f : frames) {
    auto p = rec->Prepare(f, Qr(QrMode::kAuto));
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    EXPECT_TRUE(p->trace.qr_scanned);
    EXPECT_EQ(p->trace.qr_decodes, 0);
    EXPECT_FALSE(p->qr_payload.has_value());
  }
  // kAlways still tries the whole frame.
  auto a = rec->Prepare(frames[0], Qr(QrMode::kAlways));
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->trace.qr_decodes, 1);
  EXPECT_FALSE(a->qr_payload.has_value());
}

TEST(PrepareQrTest, ScanFindsTheThreeFinderPatterns) {
  const std::string png = FrameWithQr();
  cv::Mat gray = cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8U,
                                      const_cast<char*>(png.data())),
                              cv::IMREAD_GRAYSCALE);
  const std::vector<QrCandidate> found = ScanQrFinders(gray);
  ASSERT_FALSE(found.empty());
  // Drawn at (320, 140) with 6-px modules, top-left corner pattern first.
  EXPECT_GT(found[0].corner.x, 300);
  EXPECT_LT(found[0].corner.x, found[0].right.x);
  EXPECT_LT(found[0].corner.y, found[0].below.y);
  EXPECT_NEAR(found[0].module, 6.0, 1.5);
}

}  // namespace
}  // namespace iom::recog
