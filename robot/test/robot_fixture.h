// Shared pieces of the robot tests: a temp directory per test, real iomd
// processes on it, synthetic videos written with cv::VideoWriter, files and
// the iom-robot binary run as a child.
#ifndef IOM_ROBOT_TEST_ROBOT_FIXTURE_H_
#define IOM_ROBOT_TEST_ROBOT_FIXTURE_H_

#include <gtest/gtest.h>
#include <iom/client.h>

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "proto/task.h"
#include "tests/support/daemon_process.h"
#include "tests/support/loopback.h"

namespace iom {
// Readable gtest failures for op logs.
inline void PrintTo(const ExecutedOp& op, std::ostream* os) {
  *os << op.op << ":" << OutcomeName(op.outcome);
}
}  // namespace iom

namespace iom::robot::testing {

// A Motion-JPEG .avi of `frames` frames at w×h from the COIL-100
// photographs of `object` in tests/data/coil/ (1, 5, 7 or 14: its 0°, 10°
// and 350° views in turn, as a robot's approach would see it), each scaled
// to the frame's height and centred on black, like the turntable shots.
// Returns false if an image is missing or OpenCV cannot write the video.
bool WriteCoilVideo(const std::string& path, int object, int frames,
                    int w = 640, int h = 480);
void WriteFile(const std::string& path, const std::string& text,
               bool executable = false);

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
// A loopback port nothing listens on while the object lives
// (tests/support/loopback.h).
using iom::testing::RefusingPort;

// Runs build/bin/iom-robot with `args` (no shell), capturing its output.
CommandResult RunRobot(const std::vector<std::string>& args);

class RobotTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

  std::string Path(const std::string& name) const {
    return (dir_ / name).string();
  }
  // Starts an iomd on data dir `data` (reusing it if it exists); its URL.
  std::string StartDaemon(const std::string& data = "data");
  iom::testing::DaemonProcess& daemon() { return *daemons_.back(); }
  std::unique_ptr<client::Client> ClientFor(const std::string& url) const;
  // The microwave model, or abort the test.
  const Task& Microwave();

  std::filesystem::path dir_;
  std::vector<std::unique_ptr<iom::testing::DaemonProcess>> daemons_;
  std::unique_ptr<Task> microwave_;
};

}  // namespace iom::robot::testing

#endif  // IOM_ROBOT_TEST_ROBOT_FIXTURE_H_
