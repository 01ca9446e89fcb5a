#include "robot/test/robot_fixture.h"

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "proto/catalog_lookup.h"
#include "tests/support/child_process.h"

namespace iom::robot::testing {

namespace {

// The view of `object` for frame i: 0°, 10°, 350°, 0°, ...
std::string CoilView(int object, int i) {
  static const char* const kDegrees[] = {"0", "10", "350"};
  return std::string(IOM_SOURCE_DIR) + "/tests/data/coil/obj" +
         std::to_string(object) + "__" + kDegrees[i % 3] + ".png";
}

cv::Mat OnCanvas(const cv::Mat& photo, int w, int h) {
  cv::Mat canvas(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  const int side = std::min(w, h);
  cv::Mat scaled;
  cv::resize(photo, scaled, cv::Size(side, side), 0, 0, cv::INTER_CUBIC);
  scaled.copyTo(canvas(cv::Rect((w - side) / 2, (h - side) / 2, side, side)));
  return canvas;
}

}  // namespace

bool WriteCoilVideo(const std::string& path, int object, int frames, int w,
                    int h) {
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5,
                         cv::Size(w, h));
  if (!writer.isOpened()) return false;
  for (int i = 0; i < frames; ++i) {
    const cv::Mat photo = cv::imread(CoilView(object, i), cv::IMREAD_COLOR);
    if (photo.empty()) return false;
    writer.write(OnCanvas(photo, w, h));
  }
  return true;
}

void WriteFile(const std::string& path, const std::string& text,
               bool executable) {
  std::ofstream(path, std::ios::binary) << text;
  if (executable) ::chmod(path.c_str(), 0755);
}

CommandResult RunRobot(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {std::string(IOM_BIN_DIR) + "/iom-robot"};
  argv.insert(argv.end(), args.begin(), args.end());
  iom::testing::RunOptions options;
  options.timeout = std::chrono::minutes(10);  // a robot run is never killed
  const iom::testing::ProcessOutput run = iom::testing::RunProcess(argv, options);
  return CommandResult{run.exit_code, run.out, run.err};
}

void RobotTest::SetUp() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  dir_ = std::filesystem::temp_directory_path() /
         ("iom_robot_" + std::to_string(::getpid()) + "_" +
          info->test_suite_name() + "_" + info->name());
  std::filesystem::remove_all(dir_);
  std::filesystem::create_directories(dir_);
}

void RobotTest::TearDown() {
  daemons_.clear();
  if (!HasFailure()) std::filesystem::remove_all(dir_);
}

std::string RobotTest::StartDaemon(const std::string& data) {
  iom::testing::DaemonOptions options;
  options.data_dir = Path(data);
  options.log_path =
      Path(data + ".iomd." + std::to_string(daemons_.size()) + ".log");
  daemons_.push_back(std::make_unique<iom::testing::DaemonProcess>(options));
  EXPECT_TRUE(daemons_.back()->Start()) << daemons_.back()->Log();
  return daemons_.back()->url();
}

std::unique_ptr<client::Client> RobotTest::ClientFor(
    const std::string& url) const {
  client::ClientOptions options;
  options.base_url = url;
  options.max_retries = 1;
  options.initial_backoff = std::chrono::milliseconds(20);
  options.connect_timeout = std::chrono::milliseconds(1000);
  options.read_timeout = std::chrono::milliseconds(10000);
  return std::make_unique<client::Client>(options);
}

const Task& RobotTest::Microwave() {
  if (!microwave_) {
    StatusOr<Task> task = BuiltinTask("microwave");
    EXPECT_TRUE(task.ok()) << task.status().ToString();
    microwave_ = std::make_unique<Task>(std::move(task).value());
  }
  return *microwave_;
}

}  // namespace iom::robot::testing
