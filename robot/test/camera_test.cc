// The OpenCV camera adapter: sources are classified, a missing or
// unreadable file fails clearly, frames are downscaled JPEGs and a file
// runs out.
#include "robot/camera.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "robot/test/robot_fixture.h"

namespace iom::robot {
namespace {

using testing::RobotTest;

cv::Size DecodedSize(const std::string& jpeg) {
  const cv::Mat m = cv::imdecode(std::vector<uchar>(jpeg.begin(), jpeg.end()),
                                 cv::IMREAD_COLOR);
  return m.size();
}

TEST(RobotCameraSourceTest, Classifies) {
  EXPECT_EQ(ClassifyCameraSource("0"), CameraKind::kDevice);
  EXPECT_EQ(ClassifyCameraSource("12"), CameraKind::kDevice);
  EXPECT_EQ(ClassifyCameraSource("rtsp://cam/1"), CameraKind::kStream);
  EXPECT_EQ(ClassifyCameraSource("http://cam:8080/video"), CameraKind::kStream);
  EXPECT_EQ(ClassifyCameraSource("approach.avi"), CameraKind::kFile);
  EXPECT_EQ(ClassifyCameraSource("/dev/video2"), CameraKind::kFile);
}

class RobotCameraTest : public RobotTest {};

TEST_F(RobotCameraTest, MissingFileIsAClearError) {
  const std::string path = Path("nowhere.avi");
  StatusOr<std::unique_ptr<VideoCamera>> camera = VideoCamera::Open(path);
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.status().code(), StatusCode::kNotFound);
  EXPECT_NE(camera.status().message().find(path), std::string::npos);
  EXPECT_NE(camera.status().message().find("no such file"), std::string::npos);
}

TEST_F(RobotCameraTest, FileOpenCvCannotReadIsAClearError) {
  testing::WriteFile(Path("junk.avi"), "this is not a video");
  StatusOr<std::unique_ptr<VideoCamera>> camera =
      VideoCamera::Open(Path("junk.avi"));
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(camera.status().message().find("junk.avi"), std::string::npos);
}

TEST_F(RobotCameraTest, FramesAreDownscaledJpegsUntilTheFileEnds) {
  const std::string video = Path("big.avi");
  ASSERT_TRUE(testing::WriteCoilVideo(video, 5, 4, 1280, 960));
  StatusOr<std::unique_ptr<VideoCamera>> camera = VideoCamera::Open(video);
  ASSERT_TRUE(camera.ok()) << camera.status().ToString();
  EXPECT_EQ((*camera)->kind(), CameraKind::kFile);

  StatusOr<std::string> small = (*camera)->Capture({320, 80});
  ASSERT_TRUE(small.ok()) << small.status().ToString();
  EXPECT_EQ(small->substr(0, 3), std::string("\xFF\xD8\xFF"));  // JPEG magic
  EXPECT_EQ(DecodedSize(*small), cv::Size(320, 240));           // aspect kept

  StatusOr<std::string> medium = (*camera)->Capture({640, 90});
  ASSERT_TRUE(medium.ok());
  EXPECT_EQ(DecodedSize(*medium), cv::Size(640, 480));

  StatusOr<std::string> full = (*camera)->Capture({4000, 90});  // no upscale
  ASSERT_TRUE(full.ok());
  EXPECT_EQ(DecodedSize(*full), cv::Size(1280, 960));

  ASSERT_TRUE((*camera)->Capture({320, 80}).ok());
  StatusOr<std::string> past_end = (*camera)->Capture({320, 80});
  ASSERT_FALSE(past_end.ok());
  EXPECT_EQ(past_end.status().code(), StatusCode::kNotFound);
}

// The image-sequence backend docs/robot.md lists: `--camera 'img%d.png'`
// names files img0.png, img1.png, ... (or from 1), here COIL-100
// photographs from tests/data, and the pattern itself is not a file.
TEST_F(RobotCameraTest, ImageSequencePatternReadsItsFilesInOrder) {
  const std::string coil = std::string(IOM_SOURCE_DIR) + "/tests/data/coil/";
  const std::vector<std::string> views = {"obj14__0.png", "obj14__10.png",
                                          "obj14__350.png"};
  for (size_t i = 0; i < views.size(); ++i) {
    std::filesystem::copy_file(coil + views[i],
                               Path("img" + std::to_string(i + 1) + ".png"));
  }
  const std::string pattern = Path("img%d.png");
  StatusOr<std::unique_ptr<VideoCamera>> camera = VideoCamera::Open(pattern);
  ASSERT_TRUE(camera.ok()) << camera.status().ToString();
  EXPECT_EQ((*camera)->kind(), CameraKind::kFile);
  for (size_t i = 0; i < views.size(); ++i) {
    StatusOr<std::string> frame = (*camera)->Capture({640, 90});
    ASSERT_TRUE(frame.ok()) << i << ": " << frame.status().ToString();
    const cv::Mat expected = cv::imread(coil + views[i], cv::IMREAD_COLOR);
    EXPECT_EQ(DecodedSize(*frame), expected.size()) << i;
  }
  StatusOr<std::string> past_end = (*camera)->Capture({640, 90});
  ASSERT_FALSE(past_end.ok());
  EXPECT_EQ(past_end.status().code(), StatusCode::kNotFound);
}

TEST_F(RobotCameraTest, ZeroPaddedSequenceFromZero) {
  const std::string coil = std::string(IOM_SOURCE_DIR) + "/tests/data/coil/";
  std::filesystem::copy_file(coil + "obj1__0.png", Path("f000.png"));
  std::filesystem::copy_file(coil + "obj1__10.png", Path("f001.png"));
  StatusOr<std::unique_ptr<VideoCamera>> camera =
      VideoCamera::Open(Path("f%03d.png"));
  ASSERT_TRUE(camera.ok()) << camera.status().ToString();
  EXPECT_TRUE((*camera)->Capture({640, 90}).ok());
  EXPECT_TRUE((*camera)->Capture({640, 90}).ok());
  EXPECT_FALSE((*camera)->Capture({640, 90}).ok());
}

TEST_F(RobotCameraTest, SequenceWithoutItsFirstImageIsAClearError) {
  const std::string pattern = Path("none%d.png");
  StatusOr<std::unique_ptr<VideoCamera>> camera = VideoCamera::Open(pattern);
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.status().code(), StatusCode::kNotFound);
  EXPECT_NE(camera.status().message().find(pattern), std::string::npos);
  EXPECT_NE(camera.status().message().find("none0.png"), std::string::npos);
}

}  // namespace
}  // namespace iom::robot
