// The OpenCV camera adapter: sources are classified, a missing or
// unreadable file fails clearly, frames are downscaled JPEGs and a file
// runs out.
#include "robot/camera.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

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

}  // namespace
}  // namespace iom::robot
